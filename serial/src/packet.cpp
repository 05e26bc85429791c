#include "ik6r/dxl/packet.hpp"


#include "ik6r/dxl/crc16.hpp"

namespace ik6r::dxl {

bool isKnownInstruction(std::uint8_t code) noexcept {
  switch (static_cast<Instruction>(code)) {
    case Instruction::ping: case Instruction::read: case Instruction::write:
    case Instruction::reg_write: case Instruction::action: case Instruction::factory_reset:
    case Instruction::reboot: case Instruction::clear: case Instruction::status:
    case Instruction::sync_read: case Instruction::sync_write: case Instruction::fast_sync_read:
    case Instruction::bulk_read: case Instruction::bulk_write: case Instruction::fast_bulk_read:
      return true;
  }
  return false;
}

const char* to_string(Instruction instruction) noexcept {
  switch (instruction) {
    case Instruction::ping: return "ping";
    case Instruction::read: return "read";
    case Instruction::write: return "write";
    case Instruction::reg_write: return "reg_write";
    case Instruction::action: return "action";
    case Instruction::factory_reset: return "factory_reset";
    case Instruction::reboot: return "reboot";
    case Instruction::clear: return "clear";
    case Instruction::status: return "status";
    case Instruction::sync_read: return "sync_read";
    case Instruction::sync_write: return "sync_write";
    case Instruction::fast_sync_read: return "fast_sync_read";
    case Instruction::bulk_read: return "bulk_read";
    case Instruction::bulk_write: return "bulk_write";
    case Instruction::fast_bulk_read: return "fast_bulk_read";
  }
  return "unknown";
}

const char* errorNumberName(std::uint8_t error_byte) noexcept {
  switch (static_cast<ErrorNumber>(error_byte & kErrorNumberMask)) {
    case ErrorNumber::none: return "none";
    case ErrorNumber::result_fail: return "result fail";
    case ErrorNumber::instruction: return "instruction error";
    case ErrorNumber::crc: return "CRC error";
    case ErrorNumber::data_range: return "data range error";
    case ErrorNumber::data_length: return "data length error";
    case ErrorNumber::data_limit: return "data limit error";
    case ErrorNumber::access: return "access error";
  }
  return "unknown error";
}

const char* to_string(EncodeStatus s) noexcept {
  switch (s) {
    case EncodeStatus::ok: return "ok";
    case EncodeStatus::invalid_id: return "invalid id (0xFD and 0xFF are reserved)";
    case EncodeStatus::too_long: return "packet longer than 1024 bytes";
  }
  return "unknown";
}

std::vector<std::uint8_t> addStuffing(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> out;
  out.reserve(size + size / 3 + 1);
  for (std::size_t k = 0; k < size; ++k) {
    out.push_back(data[k]);
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 3] == 0xFF && out[n - 2] == 0xFF && out[n - 1] == 0xFD) out.push_back(0xFD);
  }
  return out;
}

std::vector<std::uint8_t> removeStuffing(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> out;
  out.reserve(size);
  for (std::size_t k = 0; k < size; ++k) {
    out.push_back(data[k]);
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 3] == 0xFF && out[n - 2] == 0xFF && out[n - 1] == 0xFD &&
        k + 1 < size && data[k + 1] == 0xFD) {
      ++k;  // the stuffed FD
    }
  }
  return out;
}

namespace {
// Appends b to a frame whose payload starts at `payload`, stuffing an FD after FF FF FD.
inline void pushStuffed(std::vector<std::uint8_t>& out, std::size_t payload, std::uint8_t b) {
  out.push_back(b);
  const std::size_t n = out.size();
  if (n >= payload + 3 && out[n - 3] == 0xFF && out[n - 2] == 0xFF && out[n - 1] == 0xFD) out.push_back(0xFD);
}
}  // namespace

// Straight into `out` (no temporaries): a frame reused across calls stops allocating once it
// has its size.
EncodeStatus encode(const Packet& packet, std::vector<std::uint8_t>& out) {
  out.clear();
  if (packet.id == 0xFD || packet.id == 0xFF) return EncodeStatus::invalid_id;
  // Stuffing at most adds one byte in three: refuse what cannot fit before writing it.
  const std::size_t raw = packet.params.size() + (packet.isStatus() ? 2 : 1);
  if (raw + 2 + kHeaderBytes > kMaxFrameBytes) return EncodeStatus::too_long;
  for (const std::uint8_t b : {std::uint8_t{0xFF}, std::uint8_t{0xFF}, std::uint8_t{0xFD}, std::uint8_t{0x00}, packet.id})
    out.push_back(b);
  out.push_back(0);  // LEN, filled in below
  out.push_back(0);
  constexpr std::size_t payload = kHeaderBytes;
  pushStuffed(out, payload, static_cast<std::uint8_t>(packet.instruction));
  if (packet.isStatus()) pushStuffed(out, payload, packet.error);
  for (const std::uint8_t b : packet.params) pushStuffed(out, payload, b);
  const std::size_t length = out.size() - kHeaderBytes + 2;
  if (length + kHeaderBytes > kMaxFrameBytes) {
    out.clear();
    return EncodeStatus::too_long;
  }
  out[5] = static_cast<std::uint8_t>(length & 0xFFu);
  out[6] = static_cast<std::uint8_t>(length >> 8);
  const std::uint16_t crc = crc16(out.data(), out.size());
  appendLe16(out, crc);
  return EncodeStatus::ok;
}

std::vector<std::uint8_t> encode(const Packet& packet) {
  std::vector<std::uint8_t> out;
  if (encode(packet, out) != EncodeStatus::ok) out.clear();
  return out;
}

void appendLe16(std::vector<std::uint8_t>& out, std::uint16_t value) {
  out.push_back(static_cast<std::uint8_t>(value & 0xFFu));
  out.push_back(static_cast<std::uint8_t>(value >> 8));
}

void appendLe32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<std::uint8_t>((value >> shift) & 0xFFu));
}

std::uint16_t readLe16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

std::uint32_t readLe32(const std::uint8_t* p) noexcept {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}

std::vector<std::uint8_t> le32(std::int32_t value) {
  std::vector<std::uint8_t> out;
  appendLe32(out, static_cast<std::uint32_t>(value));
  return out;
}

std::vector<std::uint8_t> le16(std::uint16_t value) {
  std::vector<std::uint8_t> out;
  appendLe16(out, value);
  return out;
}

Packet pingPacket(std::uint8_t id) { return Packet{id, Instruction::ping, 0, {}}; }

Packet readPacket(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  Packet p{id, Instruction::read, 0, {}};
  appendLe16(p.params, address);
  appendLe16(p.params, length);
  return p;
}

Packet writePacket(std::uint8_t id, std::uint16_t address, const std::vector<std::uint8_t>& data) {
  Packet p{id, Instruction::write, 0, {}};
  appendLe16(p.params, address);
  p.params.insert(p.params.end(), data.begin(), data.end());
  return p;
}

Packet rebootPacket(std::uint8_t id) { return Packet{id, Instruction::reboot, 0, {}}; }

Packet syncReadPacket(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids) {
  Packet p{kBroadcastId, Instruction::sync_read, 0, {}};
  appendLe16(p.params, address);
  appendLe16(p.params, length);
  p.params.insert(p.params.end(), ids.begin(), ids.end());
  return p;
}

std::optional<Packet> syncWritePacket(std::uint16_t address, std::uint16_t length,
                       const std::vector<std::pair<std::uint8_t, std::vector<std::uint8_t>>>& entries) {
  Packet p{kBroadcastId, Instruction::sync_write, 0, {}};
  appendLe16(p.params, address);
  appendLe16(p.params, length);
  for (const auto& [id, data] : entries) {
    if (data.size() != length) return std::nullopt;
    p.params.push_back(id);
    p.params.insert(p.params.end(), data.begin(), data.end());
  }
  return p;
}

Packet bulkReadPacket(const std::vector<BulkReadItem>& items) {
  Packet p{kBroadcastId, Instruction::bulk_read, 0, {}};
  for (const BulkReadItem& item : items) {
    p.params.push_back(item.id);
    appendLe16(p.params, item.address);
    appendLe16(p.params, item.length);
  }
  return p;
}

Packet statusPacket(std::uint8_t id, std::uint8_t error, std::vector<std::uint8_t> data) {
  return Packet{id, Instruction::status, error, std::move(data)};
}

}  // namespace ik6r::dxl
