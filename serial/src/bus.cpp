#include "ik6r/dxl/bus.hpp"

#include <algorithm>

namespace ik6r::dxl {
namespace {

constexpr std::size_t kStatusOverhead = 11;  // header 7 + instruction + error + CRC 2
// Return Delay Time at its maximum, 254 x 2 us (address 9): the driver writes 0, but a
// bus found with torque on keeps whatever it has (factory 250 = 500 us).
constexpr std::chrono::microseconds kMaxReturnDelay(508);

Transport::Clock::duration wireTime(const Transport& transport, std::size_t bytes) {
  return std::chrono::duration_cast<Transport::Clock::duration>(
      std::chrono::duration<double>(transport.secondsPerByte() * double(bytes)));
}

}  // namespace

const char* to_string(TxStatus s) noexcept {
  switch (s) {
    case TxStatus::ok: return "ok";
    case TxStatus::timeout: return "timeout";
    case TxStatus::corrupt: return "corrupt reply";
    case TxStatus::link_down: return "link down";
    case TxStatus::invalid: return "invalid request";
  }
  return "unknown";
}

Bus::Bus(Transport& transport, std::chrono::microseconds reply_margin)
    : transport_(transport), margin_(reply_margin) {
  frame_.reserve(kMaxFrameBytes);
  tx_.params.reserve(kMaxFrameBytes);
  rx_.params.reserve(kMaxFrameBytes);
}

bool Bus::takeData(Reply& reply, const Packet& status) noexcept {
  return reply.data.assign(status.params.data(), status.params.size());
}

Transport::Clock::time_point Bus::replyDeadline(std::size_t reply_bytes, std::size_t statuses) const {
  const auto from = std::max(Transport::Clock::now(), tx_done_);
  return from + wireTime(transport_, reply_bytes) + std::chrono::duration_cast<Transport::Clock::duration>(
                                                         kMaxReturnDelay * std::int64_t(statuses) + margin_);
}

TxStatus Bus::send(const Packet& packet) {
  if (encode(packet, frame_) != EncodeStatus::ok) return TxStatus::invalid;
  ++counters_.transactions;
  transport_.discardInput();
  parser_.clear();
  // The adapter sends our bytes after any still queued from the request before (a sync write).
  tx_done_ = std::max(Transport::Clock::now(), tx_done_) + wireTime(transport_, frame_.size());
  counters_.wire_s += transport_.secondsPerByte() * double(frame_.size());
  const IoResult r = transport_.writeAll(frame_.data(), frame_.size(),
                                         tx_done_ + std::chrono::duration_cast<Transport::Clock::duration>(margin_));
  if (r == IoResult::link_down) return TxStatus::link_down;
  if (r == IoResult::timeout) {
    ++counters_.timeouts;
    return TxStatus::timeout;
  }
  return TxStatus::ok;
}

IoResult Bus::nextStatus(Packet& packet, bool& saw_corrupt, Transport::Clock::time_point deadline) {
  std::uint8_t chunk[512];
  for (;;) {
    const ParseResult r = parser_.next(packet);
    if (r == ParseResult::packet) {
      if (packet.isStatus()) return IoResult::ok;
      ++counters_.echoes;
      continue;
    }
    if (r == ParseResult::bad_crc || r == ParseResult::malformed) {
      if (r == ParseResult::bad_crc) ++counters_.bad_crc;
      saw_corrupt = true;
      continue;
    }
    std::size_t got = 0;
    const IoResult io = transport_.readSome(chunk, sizeof chunk, got, deadline);
    if (io == IoResult::timeout) ++counters_.timeouts;
    if (io != IoResult::ok) return io;
    parser_.feed(chunk, got);
  }
}

Reply Bus::receive(std::uint8_t id, long expected_length, Transport::Clock::time_point deadline) {
  Reply reply;
  bool saw_corrupt = false;
  Packet& packet = rx_;
  for (;;) {
    const IoResult io = nextStatus(packet, saw_corrupt, deadline);
    if (io == IoResult::link_down) {
      reply.status = TxStatus::link_down;
      return reply;
    }
    if (io == IoResult::timeout) {
      reply.status = saw_corrupt ? TxStatus::corrupt : TxStatus::timeout;
      return reply;
    }
    if (packet.id != id) {
      ++counters_.foreign;
      continue;
    }
    if ((expected_length >= 0 && packet.params.size() != static_cast<std::size_t>(expected_length)) ||
        packet.params.size() > kMaxReplyData) {
      // A late reply to an earlier request, or a short status (SDK PR #665): never data.
      ++counters_.wrong_length;
      saw_corrupt = true;
      continue;
    }
    reply.status = TxStatus::ok;
    reply.error = packet.error;
    takeData(reply, packet);
    return reply;
  }
}

Reply Bus::transact(const Packet& packet, long expected_length) {
  const TxStatus s = send(packet);
  if (s != TxStatus::ok) {
    Reply failed;
    failed.status = s;
    return failed;
  }
  if (packet.id == kBroadcastId) return Reply{TxStatus::ok, 0, {}};
  const std::size_t reply_bytes = kStatusOverhead + (expected_length > 0 ? std::size_t(expected_length) : 4);
  counters_.wire_s += transport_.secondsPerByte() * double(reply_bytes);
  return receive(packet.id, expected_length, replyDeadline(reply_bytes, 1));
}

Reply Bus::ping(std::uint8_t id) { return transact(pingPacket(id), 3); }

Reply Bus::read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  if (length > kMaxReplyData) return Reply{TxStatus::invalid, 0, {}};
  return transact(readPacket(id, address, length), length);
}

Reply Bus::write(std::uint8_t id, std::uint16_t address, const std::vector<std::uint8_t>& data) {
  return transact(writePacket(id, address, data), 0);
}

Reply Bus::reboot(std::uint8_t id) { return transact(rebootPacket(id), 0); }

void Bus::beginSync(Instruction instruction, std::uint16_t address, std::uint16_t length) {
  tx_.id = kBroadcastId;
  tx_.instruction = instruction;
  tx_.error = 0;
  tx_.params.clear();
  appendLe16(tx_.params, address);
  appendLe16(tx_.params, length);
}

TxStatus Bus::syncWrite(std::uint16_t address, std::uint16_t length, const Entries& entries) {
  beginSync(Instruction::sync_write, address, length);
  for (const SyncEntry& e : entries) {
    if (e.data.size() != length) return TxStatus::invalid;
    tx_.params.push_back(e.id);
    tx_.params.insert(tx_.params.end(), e.data.begin(), e.data.end());
  }
  return send(tx_);
}

TxStatus Bus::syncRead(std::uint16_t address, std::uint16_t length, const IdList& ids, std::vector<Reply>& replies) {
  Replies fixed;
  const TxStatus s = syncRead(address, length, ids, fixed);
  replies.assign(fixed.begin(), fixed.end());
  return s;
}

TxStatus Bus::syncRead(std::uint16_t address, std::uint16_t length, const IdList& ids, Replies& replies) {
  replies.assign(ids.size(), Reply{});
  if (length > kMaxReplyData) {
    for (Reply& r : replies) r.status = TxStatus::invalid;
    return TxStatus::invalid;
  }
  beginSync(Instruction::sync_read, address, length);
  tx_.params.insert(tx_.params.end(), ids.begin(), ids.end());
  const TxStatus s = send(tx_);
  if (s != TxStatus::ok) {
    for (Reply& r : replies) r.status = s;
    return s == TxStatus::link_down ? s : TxStatus::ok;
  }
  // One deadline for the whole group, as the motors answer back to back.
  const std::size_t reply_bytes = ids.size() * (kStatusOverhead + length);
  counters_.wire_s += transport_.secondsPerByte() * double(reply_bytes);
  const auto deadline = replyDeadline(reply_bytes, ids.size());
  std::size_t pending = ids.size();
  bool saw_corrupt = false;
  Packet& packet = rx_;
  while (pending > 0) {
    const IoResult io = nextStatus(packet, saw_corrupt, deadline);
    if (io == IoResult::link_down) {
      for (Reply& reply : replies)
        if (reply.status == TxStatus::timeout) reply.status = TxStatus::link_down;
      return TxStatus::link_down;
    }
    if (io == IoResult::timeout) {
      if (saw_corrupt)
        for (Reply& reply : replies)
          if (reply.status == TxStatus::timeout) reply.status = TxStatus::corrupt;
      return TxStatus::ok;
    }
    std::size_t slot = ids.size();
    for (std::size_t k = 0; k < ids.size(); ++k)
      if (ids[k] == packet.id && replies[k].status == TxStatus::timeout) slot = k;
    if (slot == ids.size()) {
      ++counters_.foreign;
      continue;
    }
    if (packet.params.size() != length) {
      ++counters_.wrong_length;
      saw_corrupt = true;
      continue;
    }
    --pending;
    Reply& reply = replies[slot];
    reply.error = packet.error;
    reply.status = TxStatus::ok;
    takeData(reply, packet);
  }
  return TxStatus::ok;
}

}  // namespace ik6r::dxl
