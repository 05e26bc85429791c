// Host twin of the firmware's tables: the same protocol steps (firmware/protocol/paper_run.hpp)
// compiled for the build machine against ik6r::solver, so tests/firmware/check_firmware.py
// can compare target and host for one seed without depending on the backend's CLI.
//   ik6r-firmware-host-twin --samples N --seed S
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "paper_run.hpp"

namespace {

bool parseUnsigned(const char* text, unsigned long long& out) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  out = std::strtoull(text, &end, 10);
  return *end == '\0';
}

int usage(const char* why) {
  std::fprintf(stderr, "error: %s\nusage: ik6r-firmware-host-twin --samples N --seed S\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned long long samples = 100, seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    if (arg == "--samples") {
      if (!parseUnsigned(value, samples) || samples == 0) return usage("--samples needs a positive integer");
    } else if (arg == "--seed") {
      if (!parseUnsigned(value, seed)) return usage("--seed needs an unsigned integer");
    } else {
      return usage(("unknown argument '" + arg + "'").c_str());
    }
    ++i;
  }
  auto write = [](const char* line) { std::fputs(line, stdout); };
  auto no_cost = [](ik6r::Variant) { return 0.0; };
  char header[512];
  ik6r::paper::formatHeader(header, sizeof header, static_cast<std::size_t>(samples), seed);
  write(header);
  std::vector<double> errors_double(static_cast<std::size_t>(samples));
  std::vector<float> errors_float(static_cast<std::size_t>(samples));
  ik6r::firmware::writeTables<double>(write, no_cost, "not-timed", static_cast<std::size_t>(samples), seed,
                                      errors_double.data());
  ik6r::firmware::writeTables<double>(write, no_cost, "not-timed", static_cast<std::size_t>(samples), seed,
                                      errors_double.data(), ik6r::firmware::kSpFpuPath);
  ik6r::firmware::writeTables<float>(write, no_cost, "not-timed", static_cast<std::size_t>(samples), seed,
                                     errors_float.data());
  for (const ik6r::Variant v : ik6r::paper::kVariants) {
    ik6r::firmware::writeSolutions<double>(write, v, static_cast<std::size_t>(samples), seed);
    ik6r::firmware::writeSolutions<double>(write, v, static_cast<std::size_t>(samples), seed, ik6r::firmware::kSpFpuPath);
  }
  return 0;
}
