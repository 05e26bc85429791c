#pragma once
// Protocol 2.0 packets as values, and their encoding into bytes (the ROBOTIS e-Manual's Protocol 2.0).
// Pure functions: no I/O, no state. Decoding a byte stream lives in packet_parser.hpp.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace ik6r::dxl {

enum class Instruction : std::uint8_t {
  ping = 0x01,
  read = 0x02,
  write = 0x03,
  reg_write = 0x04,
  action = 0x05,
  factory_reset = 0x06,
  reboot = 0x08,
  clear = 0x10,
  status = 0x55,
  sync_read = 0x82,
  sync_write = 0x83,
  fast_sync_read = 0x8A,
  bulk_read = 0x92,
  bulk_write = 0x93,
  fast_bulk_read = 0x9A,
};

// True for the instruction codes of Protocol 2.0 (the parser rejects anything else).
bool isKnownInstruction(std::uint8_t code) noexcept;
const char* to_string(Instruction instruction) noexcept;

constexpr std::uint8_t kBroadcastId = 0xFE;
constexpr std::uint8_t kMaxId = 0xFC;
constexpr std::size_t kMaxFrameBytes = 1024;  // whole frame, stuffed (the SDK's packet cap)
constexpr std::size_t kHeaderBytes = 7;       // FF FF FD 00 ID LEN_L LEN_H
constexpr std::uint8_t kErrorAlert = 0x80;    // status error byte: hardware problem
constexpr std::uint8_t kErrorNumberMask = 0x7F;

// Error numbers of the status error byte (bits 0..6).
enum class ErrorNumber : std::uint8_t {
  none = 0,
  result_fail = 1,
  instruction = 2,
  crc = 3,
  data_range = 4,
  data_length = 5,
  data_limit = 6,
  access = 7,
};
const char* errorNumberName(std::uint8_t error_byte) noexcept;

// One packet, unstuffed. For a status packet instruction == status and `error` is the error
// byte; `params` never contains the error byte.
struct Packet {
  std::uint8_t id = 0;
  Instruction instruction = Instruction::ping;
  std::uint8_t error = 0;
  std::vector<std::uint8_t> params;

  bool isStatus() const noexcept { return instruction == Instruction::status; }
  bool operator==(const Packet& o) const {
    return id == o.id && instruction == o.instruction && error == o.error && params == o.params;
  }
};

enum class EncodeStatus : std::uint8_t { ok, invalid_id, too_long };
const char* to_string(EncodeStatus s) noexcept;

// Frames the packet: byte stuffing of instruction (+ error) + params, LEN after stuffing,
// CRC over the stuffed bytes. `out` is replaced.
EncodeStatus encode(const Packet& packet, std::vector<std::uint8_t>& out);
// Convenience for packets built by the functions below (which cannot fail unless a caller
// passes an oversized parameter list): returns an empty vector on failure.
std::vector<std::uint8_t> encode(const Packet& packet);

// Byte stuffing of a payload (instruction onwards, without CRC): an FD after each FF FF FD.
std::vector<std::uint8_t> addStuffing(const std::uint8_t* data, std::size_t size);
std::vector<std::uint8_t> removeStuffing(const std::uint8_t* data, std::size_t size);

// Little-endian helpers for control-table values.
void appendLe16(std::vector<std::uint8_t>& out, std::uint16_t value);
void appendLe32(std::vector<std::uint8_t>& out, std::uint32_t value);
std::uint16_t readLe16(const std::uint8_t* p) noexcept;
std::uint32_t readLe32(const std::uint8_t* p) noexcept;
std::vector<std::uint8_t> le32(std::int32_t value);
std::vector<std::uint8_t> le16(std::uint16_t value);

// Instruction packets.
Packet pingPacket(std::uint8_t id);
Packet readPacket(std::uint8_t id, std::uint16_t address, std::uint16_t length);
Packet writePacket(std::uint8_t id, std::uint16_t address, const std::vector<std::uint8_t>& data);
Packet rebootPacket(std::uint8_t id);
Packet syncReadPacket(std::uint16_t address, std::uint16_t length, const std::vector<std::uint8_t>& ids);
// Every entry's data must be `length` bytes long: an entry of another length gives no packet
// (a sync write's entries share one block length on the wire; a guess would move a motor).
std::optional<Packet> syncWritePacket(std::uint16_t address, std::uint16_t length,
                       const std::vector<std::pair<std::uint8_t, std::vector<std::uint8_t>>>& entries);
struct BulkReadItem {
  std::uint8_t id;
  std::uint16_t address;
  std::uint16_t length;
};
Packet bulkReadPacket(const std::vector<BulkReadItem>& items);

// Status packets (what a motor, or the mock board, answers).
Packet statusPacket(std::uint8_t id, std::uint8_t error, std::vector<std::uint8_t> data = {});

}  // namespace ik6r::dxl
