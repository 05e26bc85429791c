// ik6r-mockboard: a simulated bus of legacy Dynamixel PRO motors on a pty or TCP, for tests,
// the benchmark and `ik6r-server --serial mock`. See --help.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <sstream>
#include <string>

#include "ik6r/arm_description.hpp"
#include "ik6r/dxl/joint_mapping.hpp"
#include "mockboard_server.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ik6r-mockboard [--pty [--link PATH] | --listen tcp://HOST:PORT] [options]\n"
    "  --pty                 create a pty pair; print the slave path as the first stdout line (default)\n"
    "  --link PATH           keep a symlink PATH -> the current pty slave (renewed on 'plug')\n"
    "  --listen URL          serve TCP (tcp://127.0.0.1:5555, tcp://0.0.0.0:5555; port 0 picks one);\n"
    "                        one client at a time, a new one replaces the old; prints tcp://HOST:PORT\n"
    "  --arm FILE|PRESET     motor IDs and models from an arm description (default: paper)\n"
    "  --initial-deg a,b,c,d,e,f   initial present positions, joint degrees (default: mid pose)\n"
    "  --control PATH        unix socket, one reply line per command line:\n"
    "                        stats | path | drop N | corrupt N | truncate N | junk N | latency MS |\n"
    "                        wire-baud N | echo on|off | fault ID | reboot ID | unplug | plug\n"
    "  --record FILE         append one JSON line per instruction received\n"
    "  --latency-ms MS, --drop N, --corrupt N, --fault ID   faults from the start\n"
    "  --wire-baud N         wire-time model of an RS-485 bus at N baud (default off): every byte\n"
    "                        received or sent costs 10/N s, so a status leaves once the request has\n"
    "                        arrived, the motor's Return Delay Time has passed and its own bytes are\n"
    "                        out (57600: a 6-motor sync read of 12 bytes takes ~27 ms); 0 = off;\n"
    "                        the control socket's 'wire-baud N' changes it while running\n"
    "  --echo                echo each instruction back before the reply (half-duplex adapter)\n"
    "  --model-number ID=N   motor ID reports Model Number N (e.g. 53769, a PRO(A), to test refusals)\n"
    "  --seed N              seed of the simulated noise (default 1)\n"
    "  --nonce N             this board's session nonce, 1..4294967295, in every motor's Model\n"
    "                        Information (address 2, 4 bytes): a driver that reconnects checks it.\n"
    "                        Default: a random value picked at start (kept across unplug/plug);\n"
    "                        a restart given the same N is the same board power-cycled\n"
    "  --quiet               no log lines on stderr\n"
    "  --help\n";

int usageError(const std::string& message) {
  std::fprintf(stderr, "ik6r-mockboard: %s (try --help)\n", message.c_str());
  return 2;
}

bool parseNumber(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

bool parseCount(const std::string& text, long long& out, long long max) {
  double v = 0;
  if (!parseNumber(text, v) || v < 0 || v > double(max) || std::floor(v) != v) return false;
  out = static_cast<long long>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ik6r::mockboard::Options options;
  bool have_pty = false, have_listen = false;
  std::vector<std::pair<long long, long long>> model_numbers;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    long long n = 0;
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (flag == "--pty") {
      have_pty = true;
    } else if (flag == "--listen") {
      if (!value(options.listen_url)) return usageError("--listen needs tcp://HOST:PORT");
      have_listen = true;
    } else if (flag == "--link") {
      if (!value(options.link_path)) return usageError("--link needs a path");
    } else if (flag == "--arm") {
      if (!value(options.arm)) return usageError("--arm needs a file or preset name");
    } else if (flag == "--initial-deg") {
      if (!value(v)) return usageError("--initial-deg needs six comma-separated degrees");
      std::stringstream in(v);
      std::string item;
      while (std::getline(in, item, ',')) {
        double d = 0;
        if (!parseNumber(item, d)) return usageError("--initial-deg: '" + item + "' is not a number");
        options.initial_deg.push_back(d);
      }
      if (options.initial_deg.size() != 6) return usageError("--initial-deg needs exactly six values");
    } else if (flag == "--control") {
      if (!value(options.control_path)) return usageError("--control needs a socket path");
    } else if (flag == "--record") {
      if (!value(options.record_path)) return usageError("--record needs a file");
    } else if (flag == "--seed") {
      if (!value(v) || !parseCount(v, n, (1LL << 53))) return usageError("--seed needs a non-negative integer");
      options.seed = static_cast<std::uint64_t>(n);
    } else if (flag == "--nonce") {
      if (!value(v) || !parseCount(v, n, 0xFFFFFFFFLL) || n == 0) return usageError("--nonce needs 1..4294967295");
      options.nonce = static_cast<std::uint32_t>(n);
    } else if (flag == "--latency-ms") {
      if (!value(v) || !parseNumber(v, options.latency_ms) || options.latency_ms < 0 || options.latency_ms > 60000)
        return usageError("--latency-ms needs 0..60000");
    } else if (flag == "--wire-baud") {
      if (!value(v) || !parseCount(v, n, 10500000) || !ik6r::mockboard::validWireBaud(n))
        return usageError("--wire-baud needs 0 (off) or a baud rate 9600..10500000");
      options.wire_baud = static_cast<int>(n);
    } else if (flag == "--drop" || flag == "--corrupt") {
      if (!value(v) || !parseCount(v, n, 1000000)) return usageError(flag + " needs a count");
      (flag == "--drop" ? options.drop : options.corrupt) = static_cast<int>(n);
    } else if (flag == "--model-number") {
      long long id = 0, number = 0;
      const std::size_t eq = value(v) ? v.find('=') : std::string::npos;
      if (eq == std::string::npos || !parseCount(v.substr(0, eq), id, 252) || !parseCount(v.substr(eq + 1), number, 65535))
        return usageError("--model-number needs ID=NUMBER");
      model_numbers.push_back({id, number});
    } else if (flag == "--fault") {
      if (!value(v) || !parseCount(v, n, 252)) return usageError("--fault needs a motor id");
      options.faulted_ids.push_back(static_cast<int>(n));
    } else if (flag == "--echo") {
      options.echo = true;
    } else if (flag == "--quiet") {
      options.quiet = true;
    } else {
      return usageError("unknown option '" + flag + "'");
    }
  }
  if (have_pty && have_listen) return usageError("--pty and --listen exclude each other");
  options.use_pty = !have_listen;
  if (!options.use_pty && !options.link_path.empty()) return usageError("--link only applies to --pty");

  ik6r::ArmDescription arm;
  try {
    arm = ik6r::loadArmDescription(options.arm);
  } catch (const std::exception& e) {
    return usageError(std::string("--arm: ") + e.what());
  }
  ik6r::dxl::JointMotors joints;
  if (const ik6r::dxl::PortStatus mapped = ik6r::dxl::mapJoints(arm, joints); !mapped.ok())
    return usageError("--arm: " + mapped.message);
  for (int id : options.faulted_ids) {
    bool known = false;
    for (const auto& j : joints) known = known || j.id == id;
    if (!known) return usageError("--fault: no motor with id " + std::to_string(id));
  }

  // Not derived from --seed: two boards started alike must still differ (a second server's
  // driver that reaches this board by a reused device name is told apart by it).
  if (options.nonce == 0) {
    std::random_device entropy;
    while (options.nonce == 0) options.nonce = static_cast<std::uint32_t>(entropy());
  }

  // Default pose: 0,90,90,0,45,0 deg for the paper arm (inside its limits, clear of its singularities); for
  // any other arm the middle of each limited joint's range.
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  constexpr double kPaperPoseDeg[6] = {0, 90, 90, 0, 45, 0};
  std::vector<ik6r::dxl::SimMotorSetup> motors;
  for (std::size_t i = 0; i < 6; ++i) {
    double q = 0;
    if (!options.initial_deg.empty()) {
      q = options.initial_deg[i] * kDeg;
    } else if (arm.name == "paper") {
      q = kPaperPoseDeg[i] * kDeg;
    } else if (!arm.arm.continuous[i]) {
      q = 0.5 * (arm.arm.lower[i] + arm.arm.upper[i]);
    }
    ik6r::dxl::SimMotorSetup setup{joints[i].id, joints[i].model, joints[i].toPulses(q), 0, options.nonce};
    for (const auto& [id, number] : model_numbers)
      if (id == joints[i].id) setup.model_number = static_cast<std::uint16_t>(number);
    motors.push_back(setup);
  }
  return ik6r::mockboard::runMockBoard(options, joints, motors);
}
