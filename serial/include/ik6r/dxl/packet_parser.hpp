#pragma once
// Incremental decoder of a Protocol 2.0 byte stream (both directions: the driver reads status
// packets, the mock board reads instruction packets). Bounded memory, never throws on input.
// Resynchronises like the SDK's receiver: hunts for FF FF FD followed by anything but FD,
// drops one byte at a time on an impossible reserved byte, ID, length or instruction, waits
// for LEN + 7 bytes, checks the CRC over the stuffed bytes, then removes the stuffing.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ik6r/dxl/packet.hpp"

namespace ik6r::dxl {

enum class ParseResult : std::uint8_t {
  need_more,  // no complete frame buffered yet
  packet,     // `out` holds the next frame
  bad_crc,    // a complete frame failed its CRC; it was dropped (call next() again)
  malformed,  // a CRC-correct frame that is not a valid packet (status shorter than its error byte)
};

class PacketParser {
 public:
  PacketParser();
  // Appends bytes; if the buffer would exceed its bound the oldest bytes are discarded as junk.
  void feed(const std::uint8_t* data, std::size_t size);
  ParseResult next(Packet& out);
  void clear() noexcept;

  std::size_t buffered() const noexcept { return buffer_.size() - start_; }
  std::uint64_t junkBytes() const noexcept { return junk_bytes_; }
  std::uint64_t badCrcFrames() const noexcept { return bad_crc_frames_; }

  static constexpr std::size_t kCapacity = 4 * kMaxFrameBytes;

 private:
  void drop(std::size_t count) noexcept;
  std::vector<std::uint8_t> buffer_;
  std::vector<std::uint8_t> payload_;  // the frame being unstuffed (reused)
  std::size_t start_ = 0;
  std::uint64_t junk_bytes_ = 0;
  std::uint64_t bad_crc_frames_ = 0;
};

// Decodes exactly one complete frame (tests, fuzzing, the echo check). Returns need_more if
// `bytes` holds no complete frame.
ParseResult decodeFrame(const std::vector<std::uint8_t>& bytes, Packet& out);

}  // namespace ik6r::dxl
