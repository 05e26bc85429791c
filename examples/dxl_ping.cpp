// Dynamixel Protocol 2.0 ping: which motors answer on a bus, and which models they are.
//
//   dxl_ping PORT [--baud N] [--margin-ms MS] [ID ...]
//     PORT         tcp://HOST:PORT (ik6r-mockboard --listen, ser2net) or a tty such as /dev/ttyUSB0
//     --baud       the bus rate for a tty (default 1000000); on TCP it only sizes the timeouts
//     --margin-ms  reply deadline beyond the wire time (default 100: generous, for a busy
//                  host or a USB adapter with a 16 ms latency timer)
//     ID           motor IDs to ping (default 1 2 3 4 5 6)
// Each ID gets up to 3 tries: a missed reply on a noisy bus is not yet an absent motor.
//
// Try it against the mock board:
//   ik6r-mockboard --listen tcp://127.0.0.1:5555 &
//   dxl_ping tcp://127.0.0.1:5555
//
// Links ik6r::serial only. Exit code 0 when every ID answered with a model the bridge knows.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "ik6r/dxl/bus.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/transport.hpp"

namespace {

bool parseInt(const char* text, long lo, long hi, long& out) {
  char* end = nullptr;
  out = std::strtol(text, &end, 10);
  return end != text && *end == '\0' && out >= lo && out <= hi;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dxl_ping PORT [--baud N] [--margin-ms MS] [ID ...]\n");
    return 2;
  }
  const std::string port = argv[1];
  long baud = 1000000, margin_ms = 100;
  std::vector<std::uint8_t> ids;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    long value = 0;
    if (arg == "--baud") {
      if (i + 1 >= argc || !parseInt(argv[++i], 9600, 10500000, value) || !ik6r::dxl::isSupportedBaud(int(value))) {
        std::fprintf(stderr, "dxl_ping: --baud needs a supported rate (e.g. 57600, 1000000, 4000000)\n");
        return 2;
      }
      baud = value;
    } else if (arg == "--margin-ms") {
      if (i + 1 >= argc || !parseInt(argv[++i], 1, 10000, value)) {
        std::fprintf(stderr, "dxl_ping: --margin-ms needs 1..10000\n");
        return 2;
      }
      margin_ms = value;
    } else if (parseInt(argv[i], 0, 252, value)) {
      ids.push_back(static_cast<std::uint8_t>(value));
    } else {
      std::fprintf(stderr, "dxl_ping: '%s' is not a motor ID (0..252)\n", argv[i]);
      return 2;
    }
  }
  if (ids.empty()) ids = {1, 2, 3, 4, 5, 6};

  std::unique_ptr<ik6r::dxl::Transport> transport;
  if (const ik6r::dxl::PortStatus opened = ik6r::dxl::openTransport(port, int(baud), transport); !opened.ok()) {
    std::fprintf(stderr, "dxl_ping: %s: %s\n", port.c_str(), opened.message.c_str());
    return 1;
  }
  ik6r::dxl::Bus bus(*transport, std::chrono::milliseconds(margin_ms));
  std::printf("pinging %zu IDs on %s\n", ids.size(), transport->describe().c_str());

  int answered = 0;
  for (const std::uint8_t id : ids) {
    ik6r::dxl::Reply reply = bus.ping(id);
    for (int attempt = 1; attempt < 3 && reply.status != ik6r::dxl::TxStatus::ok &&
                          reply.status != ik6r::dxl::TxStatus::link_down;
         ++attempt)
      reply = bus.ping(id);
    if (!reply.ok() || reply.data.size() < 3) {
      std::printf("  ID %3d: no answer (%s)\n", id, ik6r::dxl::to_string(reply.status));
      continue;
    }
    const auto number = static_cast<std::uint16_t>(reply.data[0] | (reply.data[1] << 8));
    const ik6r::dxl::ModelSpec* model = ik6r::dxl::findModelByNumber(number);
    std::printf("  ID %3d: model %5u (%s), firmware %u, error byte 0x%02x\n", id, number,
                model ? model->name : "not a model this bridge drives", reply.data[2], reply.error);
    if (model) ++answered;
  }
  std::printf("%d of %zu answered with a known model\n", answered, ids.size());
  return answered == int(ids.size()) ? 0 : 1;
}
