#pragma once
// Transactions on a Dynamixel bus over a Transport: one instruction out, the matching status
// packets in. Before each transaction stale input is flushed (late replies of an earlier one
// are never credited to this one); the reply deadline follows the baud (the DynamixelSDK rule,
// dynamixel.md 3.2): the wire time of the request and of every expected status, each status's
// worst-case Return Delay Time, plus a margin for the adapter's latency. A request written
// while an earlier one (a sync write, which has no reply) is still going out on the wire
// counts from when that one is done: at 57,600 baud a 6-goal sync write keeps the line busy for
// 7.6 ms after write() returned. Echoed instructions and statuses of other IDs are skipped; a
// reply's data length must equal what was asked. Not thread-safe: one thread owns the bus.
#include <chrono>
#include <cstdint>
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

struct Reply {
  TxStatus status = TxStatus::timeout;
  std::uint8_t error = 0;           // status error byte (alert bit 0x80 + error number)
  std::vector<std::uint8_t> data;   // params of the status packet
  bool ok() const noexcept { return status == TxStatus::ok; }
};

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
  using Entries = std::vector<std::pair<std::uint8_t, std::vector<std::uint8_t>>>;

  explicit Bus(Transport& transport, std::chrono::microseconds reply_margin = std::chrono::milliseconds(20));

  Reply ping(std::uint8_t id);  // data: model LSB, MSB, firmware
  Reply read(std::uint8_t id, std::uint16_t address, std::uint16_t length);
  // Broadcast (0xFE) returns ok once sent: no motor answers it.
  Reply write(std::uint8_t id, std::uint16_t address, const std::vector<std::uint8_t>& data);
  Reply reboot(std::uint8_t id);
  // Sent only; sync write has no reply.
  TxStatus syncWrite(std::uint16_t address, std::uint16_t length, const Entries& entries);
  // One reply per id, in the order of `ids`. Returns link_down if the transport failed,
  // otherwise ok (look at each reply).
  TxStatus syncRead(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids,
                    std::vector<Reply>& replies);

  const BusCounters& counters() const noexcept { return counters_; }
  std::chrono::microseconds replyMargin() const noexcept { return margin_; }

 private:
  TxStatus send(const Packet& packet);
  // When `statuses` replies of `reply_bytes` in all should have arrived, counted from the end
  // of the last request on the wire.
  Transport::Clock::time_point replyDeadline(std::size_t reply_bytes, std::size_t statuses) const;
  // Reads until a status from `id` arrives; expected_length < 0 accepts any length.
  Reply receive(std::uint8_t id, long expected_length, Transport::Clock::time_point deadline);
  // The next status packet before `deadline`: echoes of our own instruction are skipped,
  // corrupt frames counted (and saw_corrupt set), a timeout counted. ok, timeout or link_down.
  IoResult nextStatus(Packet& packet, bool& saw_corrupt, Transport::Clock::time_point deadline);
  Reply transact(const Packet& packet, long expected_length);

  Transport& transport_;
  std::chrono::microseconds margin_;
  PacketParser parser_;
  BusCounters counters_;
  std::vector<std::uint8_t> frame_;
  Transport::Clock::time_point tx_done_{};  // estimate: our last request's last byte leaves the wire
};

}  // namespace ik6r::dxl
