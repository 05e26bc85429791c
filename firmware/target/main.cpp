// Cortex-M7 firmware (QEMU mps2-an500): the paper's protocol (section 6.6) on target, in
// double and in float, with the Table 3/4 layout of the host, followed by the deterministic
// per-call cost (instructions under QEMU -icount) and the solver's stack high-water mark.
//
// Command line (semihosting): `samples=N seed=S`; defaults IK6R_FIRMWARE_SAMPLES and
// IK6R_FIRMWARE_SEED. Exit status 0 on success, 2 on a bad command line.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/paper_protocol.hpp"
#include "instruction_clock.hpp"
#include "paper_run.hpp"
#include "semihosting.hpp"
#include "stack_probe.hpp"

#ifndef IK6R_FIRMWARE_SAMPLES
#define IK6R_FIRMWARE_SAMPLES 100
#endif
#ifndef IK6R_FIRMWARE_SEED
#define IK6R_FIRMWARE_SEED 1
#endif

namespace {

using namespace ik6r;
using firmware::InstructionClock;
using firmware::semihostWrite;

constexpr std::size_t kMaxSamples = 10000;      // the paper's m
constexpr std::size_t kMaxTimedPoses = 1000;    // poses per cost measurement
constexpr std::size_t kStackProbePoses = 32;    // poses per stack measurement (the deepest counts)

double g_max_errors_double[kMaxSamples];
float g_max_errors_float[kMaxSamples];

template <class S>
struct PoseSet {
  Joints<S> joints[kMaxTimedPoses];
  Pose<S> pose[kMaxTimedPoses];
  std::size_t count = 0;
};
PoseSet<double> g_poses_double;
PoseSet<float> g_poses_float;
template <class S>
PoseSet<S>& poseSet() noexcept;
template <>
PoseSet<double>& poseSet<double>() noexcept { return g_poses_double; }
template <>
PoseSet<float>& poseSet<float>() noexcept { return g_poses_float; }

// Results land here (constructed in place, so no copy is timed) and feed a volatile sink,
// so the compiler cannot drop a call.
alignas(8) unsigned char g_result_storage[sizeof(Solutions<double>) > sizeof(Nearest<double>) ? sizeof(Solutions<double>)
                                                                                               : sizeof(Nearest<double>)];
volatile std::uint32_t g_sink;

void print(const char* text) noexcept { semihostWrite(text); }

template <class... A>
void printf(const char* format, A... args) noexcept {
  char line[512];
  std::snprintf(line, sizeof line, format, args...);
  semihostWrite(line);
}

struct Arguments {
  std::size_t samples = IK6R_FIRMWARE_SAMPLES;
  std::uint64_t seed = IK6R_FIRMWARE_SEED;
};

// Parses "prog samples=N seed=S". Returns false (after printing why) on anything else.
bool parseArguments(Arguments& args) noexcept {
  char line[256];
  if (!firmware::semihostCommandLine(line, sizeof line)) return true;  // no command line: defaults
  bool program_name = true;
  for (char* cursor = line; *cursor != '\0';) {
    while (*cursor == ' ') ++cursor;
    if (*cursor == '\0') break;
    char* word = cursor;
    while (*cursor != ' ' && *cursor != '\0') ++cursor;
    if (*cursor == ' ') *cursor++ = '\0';
    if (program_name) {
      program_name = false;
      continue;
    }
    char* end = nullptr;
    if (std::strncmp(word, "samples=", 8) == 0) {
      const unsigned long long n = std::strtoull(word + 8, &end, 10);
      if (end == word + 8 || *end != '\0' || n < 1 || n > kMaxSamples) {
        printf("error: samples must be an integer in [1, %zu], got '%s'\n", kMaxSamples, word + 8);
        return false;
      }
      args.samples = static_cast<std::size_t>(n);
    } else if (std::strncmp(word, "seed=", 5) == 0) {
      const unsigned long long s = std::strtoull(word + 5, &end, 10);
      if (end == word + 5 || *end != '\0') {
        printf("error: seed must be an unsigned integer, got '%s'\n", word + 5);
        return false;
      }
      args.seed = s;
    } else {
      printf("error: unknown argument '%s' (expected samples=N seed=S)\n", word);
      return false;
    }
  }
  return true;
}

// The poses the cost is measured on: the protocol's first joint vectors and their FK.
template <class S>
void preparePoses(std::size_t samples, std::uint64_t seed) noexcept {
  PoseSet<S>& set = poseSet<S>();
  const BasicArm<S> arm = paperArm<S>();
  paper::Rng rng(seed);
  set.count = samples < kMaxTimedPoses ? samples : kMaxTimedPoses;
  for (std::size_t i = 0; i < set.count; ++i) {
    set.joints[i] = firmware::toScalar<S>(paper::randomJoints(rng));
    set.pose[i] = forward(arm, set.joints[i]);
  }
}

struct CallCost {
  double mean = 0;  // exact to one tick over the whole set: total ticks / calls
  double min = 0;   // single calls, to one tick
  double max = 0;
};

enum class Call { inverse, nearest };
constexpr const char* to_string(Call c) noexcept { return c == Call::inverse ? "inverse" : "nearest"; }

template <class S>
__attribute__((always_inline)) inline void invoke(Call call, const BasicArm<S>& arm, const Options<S>& options,
                                                  std::size_t i) noexcept {
  const PoseSet<S>& set = poseSet<S>();
  if (call == Call::inverse) {
    const auto* r = new (g_result_storage) Solutions<S>(inverse(arm, set.pose[i], set.joints[i], options));
    g_sink = static_cast<std::uint32_t>(r->status);
  } else {
    const auto* r = new (g_result_storage) Nearest<S>(nearest(arm, set.pose[i], set.joints[i], options));
    g_sink = static_cast<std::uint32_t>(r->index);
  }
}

template <class S>
CallCost measureCost(Call call, Variant variant) noexcept {
  const PoseSet<S>& set = poseSet<S>();
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = paper::protocolOptions<S>(variant);
  CallCost cost;
  if (set.count == 0) return cost;
  const std::uint32_t start = InstructionClock::ticks();
  for (std::size_t i = 0; i < set.count; ++i) invoke(call, arm, options, i);
  const std::uint32_t total = InstructionClock::ticks() - start;
  cost.mean = InstructionClock::instructions(total) / static_cast<double>(set.count);
  std::uint32_t lo = 0xFFFFFFFFu, hi = 0;
  for (std::size_t i = 0; i < set.count; ++i) {
    const std::uint32_t t0 = InstructionClock::ticks();
    invoke(call, arm, options, i);
    const std::uint32_t t = InstructionClock::ticks() - t0;
    lo = t < lo ? t : lo;
    hi = t > hi ? t : hi;
  }
  cost.min = InstructionClock::instructions(lo);
  cost.max = InstructionClock::instructions(hi);
  return cost;
}

template <class S>
std::size_t measureStack(Call call, Variant variant) noexcept {
  const PoseSet<S>& set = poseSet<S>();
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = paper::protocolOptions<S>(variant);
  std::size_t deepest = 0;
  for (std::size_t i = 0; i < set.count && i < kStackProbePoses; ++i) {
    auto run = [&] { invoke(call, arm, options, i); };
    const std::size_t used = firmware::stackBytesUsed(run);
    deepest = used > deepest ? used : deepest;
  }
  return deepest;
}

template <class S>
void runScalar(const Arguments& args, S* max_errors) noexcept {
  preparePoses<S>(args.samples, args.seed);
  CallCost inverse_cost[6];
  for (std::size_t v = 0; v < 6; ++v) inverse_cost[v] = measureCost<S>(Call::inverse, paper::kVariants[v]);
  auto cost = [&](Variant v) { return inverse_cost[static_cast<int>(v)].mean; };
  firmware::writeTables<S>(print, cost, "insn", args.samples, args.seed, max_errors);
  for (std::size_t v = 0; v < 6; ++v) {
    const Variant variant = paper::kVariants[v];
    const CallCost n = measureCost<S>(Call::nearest, variant);
    const CallCost& a = inverse_cost[v];
    printf("COST scalar=%s variant=%s call=inverse mean=%.1f min=%.0f max=%.0f unit=instructions poses=%zu\n",
           firmware::scalarName<S>(), to_string(variant), a.mean, a.min, a.max, poseSet<S>().count);
    printf("COST scalar=%s variant=%s call=nearest mean=%.1f min=%.0f max=%.0f unit=instructions poses=%zu\n",
           firmware::scalarName<S>(), to_string(variant), n.mean, n.min, n.max, poseSet<S>().count);
  }
  for (const Call call : {Call::inverse, Call::nearest}) {
    std::size_t deepest = 0;
    for (const Variant v : paper::kVariants) {
      const std::size_t used = measureStack<S>(call, v);
      deepest = used > deepest ? used : deepest;
    }
    printf("STACK scalar=%s call=%s bytes=%zu poses=%zu variants=all\n", firmware::scalarName<S>(), to_string(call),
           deepest, poseSet<S>().count < kStackProbePoses ? poseSet<S>().count : kStackProbePoses);
  }
}

}  // namespace

extern "C" int firmware_main() {
  InstructionClock::start();
  Arguments args;
  if (!parseArguments(args)) return 2;
  print("ik6r firmware: Cortex-M7 (QEMU mps2-an500), -mfpu=fpv5-sp-d16 -mfloat-abi=hard\n");
  printf("cost clock: %lu instructions = %lu timer ticks, %.4f instructions/tick (QEMU -icount shift=0)\n",
         static_cast<unsigned long>(InstructionClock::calibrationInstructions()),
         static_cast<unsigned long>(InstructionClock::calibrationTicks()), InstructionClock::instructionsPerTick());
  print(
      "note: costs are retired instructions per call, not cycles. QEMU models no pipeline, no caches and no\n"
      "note: dual issue; a real M7 retires up to 2 instructions per cycle but stalls on memory and on\n"
      "note: long FPU ops (VDIV/VSQRT 14 cycles). The FPU is single precision: every double operation is a\n"
      "note: libgcc soft-float call (tens of instructions), so double costs far more than float here.\n");
  char line[512];
  paper::formatHeader(line, sizeof line, args.samples, args.seed);
  print(line);
  runScalar<double>(args, g_max_errors_double);
  runScalar<float>(args, g_max_errors_float);
  for (const Variant v : paper::kVariants) firmware::writeSolutions<double>(print, v, args.samples, args.seed);
  print("DONE\n");
  return 0;
}
