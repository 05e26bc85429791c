#pragma once
// Transactions on a Dynamixel bus over a Transport: one instruction out, the matching status
// packets in. Before each transaction stale input is flushed (late replies of an earlier one
// are never credited to this one); the reply deadline follows the baud (the rule of
// DynamixelSDK's port handler): the wire time of the request and of every expected status, each status's
// worst-case Return Delay Time, plus a margin for the adapter's latency. A request written
// while an earlier one (a sync write, which has no reply) is still going out on the wire
// counts from when that one is done: at 57,600 baud a 6-goal sync write keeps the line busy for
// 7.6 ms after write() returned. Echoed instructions and statuses of other IDs are skipped; a
// reply's data length must equal what was asked. Not thread-safe: one thread owns the bus.
//
// No allocation per cycle: replies, ID lists and sync-write entries are fixed arrays, and the
// packets and frames of the sync transactions are the Bus's own, reused (their buffers keep
// their size after the first cycle).
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <utility>
#include <vector>

#include "ik6r/dxl/packet.hpp"
#include "ik6r/dxl/packet_parser.hpp"
#include "ik6r/dxl/transport.hpp"

namespace ik6r::dxl {

enum class TxStatus : std::uint8_t {
  ok,         // a status packet arrived (its error byte may still report a motor-side error)
  timeout,    // nothing (complete) arrived before the deadline
  corrupt,    // only frames with a bad CRC, or a reply of the wrong length
  link_down,  // the transport is gone (EOF, EIO, hang-up): reopen it
  invalid,    // the request could not be encoded
};
const char* to_string(TxStatus s) noexcept;

inline constexpr std::size_t kMaxReplyData = 128;  // data of one status packet the Bus keeps
inline constexpr std::size_t kMaxSyncIds = 32;     // motors in one sync read or sync write
inline constexpr std::size_t kMaxSyncData = 16;    // data bytes per motor in one sync write

// Bytes of a fixed capacity, stored in place: copying them never allocates.
template <std::size_t N>
class FixedBytes {
 public:
  using value_type = std::uint8_t;
  using size_type = std::size_t;
  using iterator = std::uint8_t*;
  using const_iterator = const std::uint8_t*;

  FixedBytes() noexcept = default;
  FixedBytes(std::initializer_list<std::uint8_t> bytes) noexcept { assign(bytes.begin(), bytes.size()); }
  FixedBytes(const std::vector<std::uint8_t>& bytes) noexcept { assign(bytes.data(), bytes.size()); }  // NOLINT
  // False (and empty) when `size` is over the capacity.
  bool assign(const std::uint8_t* bytes, std::size_t size) noexcept {
    if (size > N) {
      size_ = 0;
      return false;
    }
    if (size > 0) std::memcpy(bytes_.data(), bytes, size);
    size_ = size;
    return true;
  }
  bool push_back(std::uint8_t b) noexcept {
    if (size_ == N) return false;
    bytes_[size_++] = b;
    return true;
  }
  void clear() noexcept { size_ = 0; }

  const std::uint8_t* data() const noexcept { return bytes_.data(); }
  std::uint8_t* data() noexcept { return bytes_.data(); }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  static constexpr std::size_t capacity() noexcept { return N; }
  std::uint8_t operator[](std::size_t i) const noexcept { return bytes_[i]; }
  std::uint8_t& operator[](std::size_t i) noexcept { return bytes_[i]; }
  const std::uint8_t* begin() const noexcept { return bytes_.data(); }
  const std::uint8_t* end() const noexcept { return bytes_.data() + size_; }
  std::vector<std::uint8_t> vector() const { return {begin(), end()}; }

  friend bool operator==(const FixedBytes& a, const FixedBytes& b) noexcept {
    return a.size_ == b.size_ && std::memcmp(a.bytes_.data(), b.bytes_.data(), a.size_) == 0;
  }
  friend bool operator==(const FixedBytes& a, const std::vector<std::uint8_t>& b) noexcept {
    return a.size_ == b.size() && (a.size_ == 0 || std::memcmp(a.bytes_.data(), b.data(), a.size_) == 0);
  }
  friend bool operator!=(const FixedBytes& a, const std::vector<std::uint8_t>& b) noexcept { return !(a == b); }

 private:
  std::array<std::uint8_t, N> bytes_{};
  std::size_t size_ = 0;
};

// Up to N values, stored in place.
template <class T, std::size_t N>
class FixedList {
 public:
  using value_type = T;
  using size_type = std::size_t;
  using iterator = T*;
  using const_iterator = const T*;

  FixedList() = default;
  FixedList(std::initializer_list<T> items) {
    for (const T& item : items) push_back(item);
  }
  template <class U>
  FixedList(const std::vector<U>& items) {  // NOLINT: implicit, for tools and tests
    for (const U& item : items) push_back(T(item));
  }
  // False when full (the value is not added).
  bool push_back(const T& value) {
    if (size_ == N) return false;
    items_[size_++] = value;
    return true;
  }
  void clear() noexcept { size_ = 0; }
  // n values of `value` (at most N).
  void assign(std::size_t n, const T& value) {
    size_ = n < N ? n : N;
    for (std::size_t i = 0; i < size_; ++i) items_[i] = value;
  }

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  static constexpr std::size_t capacity() noexcept { return N; }
  const T& operator[](std::size_t i) const noexcept { return items_[i]; }
  T& operator[](std::size_t i) noexcept { return items_[i]; }
  const T* begin() const noexcept { return items_.data(); }
  const T* end() const noexcept { return items_.data() + size_; }
  T* begin() noexcept { return items_.data(); }
  T* end() noexcept { return items_.data() + size_; }

 private:
  std::array<T, N> items_{};
  std::size_t size_ = 0;
};

struct Reply {
  TxStatus status = TxStatus::timeout;
  std::uint8_t error = 0;                  // status error byte (alert bit 0x80 + error number)
  FixedBytes<kMaxReplyData> data;          // params of the status packet
  bool ok() const noexcept { return status == TxStatus::ok; }
};

using IdList = FixedList<std::uint8_t, kMaxSyncIds>;
using Replies = FixedList<Reply, kMaxSyncIds>;

// One motor's data in a sync write.
struct SyncEntry {
  std::uint8_t id = 0;
  FixedBytes<kMaxSyncData> data;
};
// A 4-byte little-endian value (Goal Position), without a vector.
inline SyncEntry syncEntry32(std::uint8_t id, std::int32_t value) noexcept {
  SyncEntry e;
  e.id = id;
  const auto v = static_cast<std::uint32_t>(value);
  for (int shift = 0; shift < 32; shift += 8) e.data.push_back(static_cast<std::uint8_t>((v >> shift) & 0xFFu));
  return e;
}

struct BusCounters {
  std::uint64_t transactions = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t bad_crc = 0;       // frames dropped for a CRC mismatch
  std::uint64_t wrong_length = 0;  // replies whose data length differs from the request
  std::uint64_t echoes = 0;        // our own instruction read back (half-duplex adapters)
  std::uint64_t foreign = 0;       // statuses from an ID we did not address (late or stray)
  double wire_s = 0;               // bus time of the bytes sent and the statuses asked for, at the
                                   // transport's 10 bits a byte (what the wire itself costs)
};

class Bus {
 public:
  using Entries = FixedList<SyncEntry, kMaxSyncIds>;

  explicit Bus(Transport& transport, std::chrono::microseconds reply_margin = std::chrono::milliseconds(20));

  Reply ping(std::uint8_t id);  // data: model LSB, MSB, firmware
  Reply read(std::uint8_t id, std::uint16_t address, std::uint16_t length);
  // Broadcast (0xFE) returns ok once sent: no motor answers it.
  Reply write(std::uint8_t id, std::uint16_t address, const std::vector<std::uint8_t>& data);
  Reply reboot(std::uint8_t id);
  // Sent only; sync write has no reply. Every entry's data must be `length` bytes (invalid
  // otherwise, nothing sent).
  TxStatus syncWrite(std::uint16_t address, std::uint16_t length, const Entries& entries);
  // One reply per id, in the order of `ids`. Returns link_down if the transport failed,
  // invalid for a length over kMaxReplyData, otherwise ok (look at each reply).
  TxStatus syncRead(std::uint16_t address, std::uint16_t length, const IdList& ids, Replies& replies);
  // The same into a vector (tools and tests; allocates).
  TxStatus syncRead(std::uint16_t address, std::uint16_t length, const IdList& ids, std::vector<Reply>& replies);

  const BusCounters& counters() const noexcept { return counters_; }
  std::chrono::microseconds replyMargin() const noexcept { return margin_; }

 private:
  TxStatus send(const Packet& packet);
  // tx_ as a broadcast sync instruction's header: its address and data length, no entries yet.
  void beginSync(Instruction instruction, std::uint16_t address, std::uint16_t length);
  // When `statuses` replies of `reply_bytes` in all should have arrived, counted from the end
  // of the last request on the wire.
  Transport::Clock::time_point replyDeadline(std::size_t reply_bytes, std::size_t statuses) const;
  // Reads until a status from `id` arrives; expected_length < 0 accepts any length.
  Reply receive(std::uint8_t id, long expected_length, Transport::Clock::time_point deadline);
  // The next status packet before `deadline`: echoes of our own instruction are skipped,
  // corrupt frames counted (and saw_corrupt set), a timeout counted. ok, timeout or link_down.
  IoResult nextStatus(Packet& packet, bool& saw_corrupt, Transport::Clock::time_point deadline);
  Reply transact(const Packet& packet, long expected_length);
  // Reply data taken from rx_ (false: more than kMaxReplyData).
  static bool takeData(Reply& reply, const Packet& status) noexcept;

  Transport& transport_;
  std::chrono::microseconds margin_;
  PacketParser parser_;
  BusCounters counters_;
  std::vector<std::uint8_t> frame_;  // the encoded request (reused)
  Packet tx_;                         // the sync transactions' request (reused)
  Packet rx_;                         // the status being received (reused)
  Transport::Clock::time_point tx_done_{};  // estimate: our last request's last byte leaves the wire
};

}  // namespace ik6r::dxl
