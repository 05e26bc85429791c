#include "ik6r/dxl/packet_parser.hpp"

#include "ik6r/dxl/crc16.hpp"

namespace ik6r::dxl {

PacketParser::PacketParser() {
  // Room for the most feed() holds between compactions, and for one frame's payload.
  buffer_.reserve(2 * kCapacity + 1024);
  payload_.reserve(kMaxFrameBytes);
}

void PacketParser::feed(const std::uint8_t* data, std::size_t size) {
  if (start_ > 0 && (start_ == buffer_.size() || start_ >= kCapacity)) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
  // Bounded: keep the newest bytes (a frame in progress is at the end, junk at the front).
  if (buffered() > kCapacity) drop(buffered() - kCapacity);
}

void PacketParser::clear() noexcept {
  buffer_.clear();
  start_ = 0;
}

void PacketParser::drop(std::size_t count) noexcept {
  start_ += count;
  junk_bytes_ += count;
}

ParseResult PacketParser::next(Packet& out) {
  for (;;) {
    const std::uint8_t* b = buffer_.data() + start_;
    const std::size_t n = buffered();
    // Hunt for FF FF FD followed by a byte other than FD (FF FF FD FD is stuffing).
    std::size_t h = 0;
    bool found = false;
    for (; h + 3 < n; ++h) {
      if (b[h] == 0xFF && b[h + 1] == 0xFF && b[h + 2] == 0xFD && b[h + 3] != 0xFD) {
        found = true;
        break;
      }
    }
    if (!found) {
      // Keep up to 3 trailing bytes that may be the start of a header.
      const std::size_t keep = n < 3 ? n : 3;
      drop(n - keep);
      return ParseResult::need_more;
    }
    drop(h);
    b = buffer_.data() + start_;
    const std::size_t avail = buffered();
    if (avail < kHeaderBytes + 1) return ParseResult::need_more;
    const std::uint8_t id = b[4];
    const std::size_t length = readLe16(b + 5);
    const std::uint8_t inst = b[7];
    const bool status = inst == static_cast<std::uint8_t>(Instruction::status);
    if (b[3] != 0x00 || id == 0xFD || id == 0xFF || length < (status ? 4u : 3u) ||
        length + kHeaderBytes > kMaxFrameBytes || !isKnownInstruction(inst)) {
      drop(1);
      continue;
    }
    const std::size_t total = length + kHeaderBytes;
    if (avail < total) return ParseResult::need_more;
    const std::uint16_t expected = readLe16(b + total - 2);
    if (crc16(b, total - 2) != expected) {
      ++bad_crc_frames_;
      drop(1);  // a real header may hide inside a corrupted frame; rescan from the next byte
      return ParseResult::bad_crc;
    }
    // Unstuffed into the parser's own buffer and then into out.params: both keep their size,
    // so a parser and a Packet reused across frames allocate nothing once warm.
    std::vector<std::uint8_t>& payload = payload_;
    payload.clear();
    const std::uint8_t* s = b + kHeaderBytes;
    const std::size_t size = total - kHeaderBytes - 2;
    for (std::size_t k = 0; k < size; ++k) {
      payload.push_back(s[k]);
      const std::size_t m = payload.size();
      if (m >= 3 && payload[m - 3] == 0xFF && payload[m - 2] == 0xFF && payload[m - 1] == 0xFD && k + 1 < size && s[k + 1] == 0xFD)
        ++k;  // the stuffed FD
    }
    start_ += total;
    out.id = id;
    out.instruction = static_cast<Instruction>(inst);
    out.error = 0;
    if (status) {
      if (payload.size() < 2) return ParseResult::malformed;
      out.error = payload[1];
      out.params.assign(payload.begin() + 2, payload.end());
    } else {
      out.params.assign(payload.begin() + 1, payload.end());
    }
    return ParseResult::packet;
  }
}

ParseResult decodeFrame(const std::vector<std::uint8_t>& bytes, Packet& out) {
  PacketParser parser;
  parser.feed(bytes.data(), bytes.size());
  return parser.next(out);
}

}  // namespace ik6r::dxl
