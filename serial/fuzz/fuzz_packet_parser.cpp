// libFuzzer entry for the packet parser and the mock board's instruction handling: arbitrary
// bytes in arbitrary chunks must never crash, hang or grow the buffer past its bound; every
// packet the parser returns must re-encode to a frame that decodes to the same packet; the
// simulated bus must take any such packet (truncated parameter lists included) without
// reading out of bounds, and answer only with frames that decode.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/packet.hpp"
#include "ik6r/dxl/packet_parser.hpp"
#include "ik6r/dxl/sim_bus.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ik6r::dxl;
  static const std::vector<SimMotorSetup> kMotors = {
      {1, findModel("H54-100-S500-R"), 0, 0}, {2, findModel("H54-200-S500-R"), 1000, 0},
      {5, findModel("H42-20-S300-R"), -1000, 0}};
  SimBus sim(kMotors, 1);
  PacketParser parser;
  std::vector<SimReply> replies;
  std::size_t offset = 0;
  while (offset < size) {
    // The first byte of each chunk picks the chunk length, so split frames get exercised.
    const std::size_t chunk = 1 + (data[offset] % 64);
    const std::size_t n = chunk < size - offset ? chunk : size - offset;
    parser.feed(data + offset, n);
    offset += n;
    if (parser.buffered() > PacketParser::kCapacity) std::abort();
    Packet packet;
    for (int guard = 0; guard < 100000; ++guard) {
      const ParseResult r = parser.next(packet);
      if (r == ParseResult::need_more) break;
      if (r != ParseResult::packet) continue;
      std::vector<std::uint8_t> frame;
      if (encode(packet, frame) != EncodeStatus::ok) std::abort();
      Packet again;
      if (decodeFrame(frame, again) != ParseResult::packet || !(again == packet)) std::abort();
      replies.clear();
      sim.handle(packet, replies);
      sim.advance(0.01);
      for (const SimReply& reply : replies) {
        Packet status;
        if (decodeFrame(reply.bytes, status) != ParseResult::packet || !status.isStatus()) std::abort();
      }
    }
  }
  return 0;
}
