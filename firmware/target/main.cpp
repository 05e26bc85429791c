// Cortex-M7 firmware (QEMU mps2-an500): the paper's protocol (section 6.6) on target, in
// double (the plain solve and dbl-sp, the single-precision-FPU path of ik6r/sp_fpu.hpp) and in
// float, with the Table 3/4 layout of the host, followed by the deterministic per-call cost
// (instructions under QEMU -icount), the solver's stack high-water mark, the cost of the
// double kernels alone, and Table 4 beside the paper's board (firmware/README.md).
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
#include "ik6r/paper/protocol.hpp"
#include "instruction_clock.hpp"
#include "soft_double.hpp"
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
using firmware::Path;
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
CallCost measureCost(Call call, Variant variant, const Path& path) noexcept {
  const PoseSet<S>& set = poseSet<S>();
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = firmware::pathOptions<S>(variant, path);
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

// Poses the protocol never gives: a wrist with phi5 = 0 and a wrist point on axis 1, which the
// default thresholds hold (phi4, phi1 := current; dbl-sp hands them to the plain solve). The
// stack probe takes them with default options, since they are the deepest call chains.
template <class S>
void heldPoses(const BasicArm<S>& arm, Pose<S> (&pose)[2], Joints<S> (&current)[2]) noexcept {
  const Joints<S> q{S(0.3), S(1.2), S(1.9), S(0.5), S(0), S(-0.7)};
  current[0] = current[1] = q;
  pose[0] = forward(arm, q);  // phi5 = 0: the wrist singularity
  Joints<S> q1 = q;
  q1[4] = S(0.6);
  pose[1] = forward(arm, q1);
  const Vec3<S> wrist = pose[1].p - arm.d6 * pose[1].R.col(0);
  pose[1].p = pose[1].p - Vec3<S>{wrist.x, wrist.y, S(0)};  // wrist point onto axis 1
}

template <class S>
std::size_t measureStack(Call call, Variant variant, const Path& path) noexcept {
  const PoseSet<S>& set = poseSet<S>();
  const BasicArm<S> arm = paperArm<S>();
  const Options<S> options = firmware::pathOptions<S>(variant, path);
  std::size_t deepest = 0;
  for (std::size_t i = 0; i < set.count && i < kStackProbePoses; ++i) {
    auto run = [&] { invoke(call, arm, options, i); };
    const std::size_t used = firmware::stackBytesUsed(run);
    deepest = used > deepest ? used : deepest;
  }
  Options<S> held_options;
  held_options.variant = variant;
  held_options.sp_fpu = path.sp_fpu;
  Pose<S> held[2];
  Joints<S> current[2];
  heldPoses(arm, held, current);
  for (int i = 0; i < 2; ++i) {
    auto run = [&] {
      if (call == Call::inverse)
        g_sink = static_cast<std::uint32_t>(
            (new (g_result_storage) Solutions<S>(inverse(arm, held[i], current[i], held_options)))->status);
      else
        g_sink = static_cast<std::uint32_t>(
            (new (g_result_storage) Nearest<S>(nearest(arm, held[i], current[i], held_options)))->index);
    };
    const std::size_t used = firmware::stackBytesUsed(run);
    deepest = used > deepest ? used : deepest;
  }
  return deepest;
}

// Mean instructions per call of every path and variant, for Table 4: [path][variant][call].
enum PathIndex { kDouble, kDoubleSp, kFloat, kPaths };
double g_mean_cost[kPaths][6][2];

template <class S>
void runPath(const Arguments& args, S* max_errors, const Path& path, PathIndex index) noexcept {
  preparePoses<S>(args.samples, args.seed);
  CallCost inverse_cost[6];
  for (std::size_t v = 0; v < 6; ++v) inverse_cost[v] = measureCost<S>(Call::inverse, paper::kVariants[v], path);
  auto cost = [&](Variant v) { return inverse_cost[static_cast<int>(v)].mean; };
  firmware::writeTables<S>(print, cost, "insn", args.samples, args.seed, max_errors, path);
  for (std::size_t v = 0; v < 6; ++v) {
    const Variant variant = paper::kVariants[v];
    const CallCost n = measureCost<S>(Call::nearest, variant, path);
    const CallCost& a = inverse_cost[v];
    g_mean_cost[index][v][0] = a.mean;
    g_mean_cost[index][v][1] = n.mean;
    printf("COST scalar=%s variant=%s call=inverse mean=%.1f min=%.0f max=%.0f unit=instructions poses=%zu\n",
           path.label, to_string(variant), a.mean, a.min, a.max, poseSet<S>().count);
    printf("COST scalar=%s variant=%s call=nearest mean=%.1f min=%.0f max=%.0f unit=instructions poses=%zu\n",
           path.label, to_string(variant), n.mean, n.min, n.max, poseSet<S>().count);
  }
  for (const Call call : {Call::inverse, Call::nearest}) {
    std::size_t deepest = 0;
    for (const Variant v : paper::kVariants) {
      const std::size_t used = measureStack<S>(call, v, path);
      deepest = used > deepest ? used : deepest;
    }
    printf("STACK scalar=%s call=%s bytes=%zu poses=%zu+2-held variants=all\n", path.label, to_string(call), deepest,
           poseSet<S>().count < kStackProbePoses ? poseSet<S>().count : kStackProbePoses);
  }
}

// ---- the double kernels alone -------------------------------------------------------------
// Instructions per call of one operation, in a loop of kKernelCalls over varied inputs, less
// the same loop with the operation left out. Every operation is a call to a noinline function
// (its call and return counted, as in the solver, where most are calls too).
constexpr int kKernelCalls = 2000;
volatile double g_kernel_a[64], g_kernel_b[64];
volatile double g_kernel_sink;
volatile float g_kernel_fa[64], g_kernel_fb[64];
volatile float g_kernel_fsink;

template <class F>
__attribute__((noinline)) double loopInstructions(F f) noexcept {
  const std::uint32_t t0 = InstructionClock::ticks();
  for (int i = 0; i < kKernelCalls; ++i) f(i & 63);
  return InstructionClock::instructions(InstructionClock::ticks() - t0);
}

__attribute__((noinline)) double opAdd(double a, double b) noexcept { return a + b; }
__attribute__((noinline)) double opMul(double a, double b) noexcept { return a * b; }
__attribute__((noinline)) double opDiv(double a, double b) noexcept { return a / b; }
__attribute__((noinline)) double opLess(double a, double b) noexcept { return a < b ? 1.0 : 0.0; }
__attribute__((noinline)) double opToFloat(double a, double) noexcept { return static_cast<double>(static_cast<float>(a)); }
__attribute__((noinline)) double opSqrt(double a, double) noexcept { return std::sqrt(a); }
__attribute__((noinline)) double opAtan2(double a, double b) noexcept { return std::atan2(a, b); }
__attribute__((noinline)) double opSin(double a, double) noexcept { return std::sin(a); }
__attribute__((noinline)) double opSoftSqrt(double a, double) noexcept { return detail::soft::sqrt(a); }
__attribute__((noinline)) double opSoftAtan2(double a, double b) noexcept { return detail::soft::atan2(a, b); }
__attribute__((noinline)) double opSoftReciprocal(double a, double) noexcept { return detail::soft::reciprocal(a); }
__attribute__((noinline)) double opNone(double a, double) noexcept { return a; }
__attribute__((noinline)) float opAtan2f(float a, float b) noexcept { return std::atan2(a, b); }
__attribute__((noinline)) float opNonef(float a, float) noexcept { return a; }

void measureKernels() noexcept {
  paper::Rng rng(7);
  for (int i = 0; i < 64; ++i) {
    g_kernel_a[i] = rng.uniform(0.05, 2.0) * (i & 1 ? -1.0 : 1.0);
    g_kernel_b[i] = rng.uniform(0.05, 2.0) * (i & 2 ? -1.0 : 1.0);
    g_kernel_fa[i] = static_cast<float>(g_kernel_a[i]);
    g_kernel_fb[i] = static_cast<float>(g_kernel_b[i]);
  }
  auto run = [](double (*op)(double, double), bool positive) {
    return loopInstructions([op, positive](int i) {
      const double a = g_kernel_a[i];
      g_kernel_sink = op(positive ? std::fabs(a) : a, g_kernel_b[i]);
    });
  };
  const double none = run(opNone, false), none_positive = run(opNone, true);
  struct Kernel {
    const char* name;
    double (*op)(double, double);
    bool positive;
    const char* what;
  };
  const Kernel kernels[] = {
      {"dadd", opAdd, false, "libgcc __aeabi_dadd"},
      {"dmul", opMul, false, "libgcc __aeabi_dmul"},
      {"ddiv", opDiv, false, "libgcc __aeabi_ddiv"},
      {"dcmplt", opLess, false, "libgcc __aeabi_dcmplt"},
      {"d2f", opToFloat, false, "libgcc __aeabi_d2f and __aeabi_f2d"},
      {"sqrt", opSqrt, true, "C library sqrt (picolibc)"},
      {"atan2", opAtan2, false, "C library atan2 (picolibc)"},
      {"sin", opSin, false, "C library sin (picolibc)"},
      {"soft-sqrt", opSoftSqrt, true, "fixed-point sqrt (solver/src/soft_double.hpp)"},
      {"soft-atan2", opSoftAtan2, false, "fixed-point atan2 (solver/src/soft_double.hpp)"},
      {"soft-reciprocal", opSoftReciprocal, false, "fixed-point 1/x (solver/src/soft_double.hpp)"},
  };
  for (const Kernel& k : kernels) {
    const double per_call = (run(k.op, k.positive) - (k.positive ? none_positive : none)) / kKernelCalls;
    printf("KERNEL name=%s mean=%.1f unit=instructions calls=%d  (%s, call and return included)\n", k.name, per_call,
           kKernelCalls, k.what);
  }
  const double nonef = loopInstructions([](int i) { g_kernel_fsink = opNonef(g_kernel_fa[i], g_kernel_fb[i]); });
  const double atan2f = loopInstructions([](int i) { g_kernel_fsink = opAtan2f(g_kernel_fa[i], g_kernel_fb[i]); });
  printf("KERNEL name=atan2f mean=%.1f unit=instructions calls=%d  (C library atan2f, single precision FPU)\n",
         (atan2f - nonef) / kKernelCalls, kKernelCalls);
}

// ---- Table 4 beside the paper's board -----------------------------------------------------
// The paper's Table 4, embedded board (OpenCR: STM32F746, Cortex-M7 at 260 MHz, double): mean
// time of one IK call (all 8 solutions), us; IKFast 1856.2 us.
constexpr double kPaperBoardUs[6] = {378.3, 313.7, 310.1, 316.1, 252.0, 252.9};
constexpr double kPaperBoardMeanError[6] = {3.05e-15, 3.05e-15, 3.13e-15, 3.19e-15, 3.20e-15, 3.27e-15};
constexpr double kPaperIkFastUs = 1856.2;
constexpr double kPaperClockMHz = 260.0;

void writeTable4() noexcept {
  print(
      "\nTable 4 on target beside the paper's board (OpenCR, Cortex-M7 at 260 MHz, double). Ours: mean QEMU\n"
      "instructions per inverse() call (all 8 solutions) over the cost poses, and the time that would take at\n"
      "260 MHz retiring 1 or 2 instructions per cycle (the M7 is dual issue; see firmware/README.md for what\n"
      "the range leaves out). nearest() is the pruned search of section 6.2 (the one solution a controller uses).\n");
  printf("%-10s %9s %12s | %-6s %12s %9s %9s %8s | %12s %9s\n", "variant", "paper us", "paper cycles", "path",
         "instructions", "us @1/cyc", "us @2/cyc", "vs paper", "nearest insn", "us @1/cyc");
  const char* labels[kPaths] = {"double", "dbl-sp", "float"};
  for (std::size_t v = 0; v < 6; ++v) {
    const double paper_cycles = kPaperBoardUs[v] * kPaperClockMHz;
    for (int p = 0; p < kPaths; ++p) {
      const double insn = g_mean_cost[p][v][0], near = g_mean_cost[p][v][1];
      const double us1 = insn / kPaperClockMHz, us2 = insn / (2 * kPaperClockMHz);
      char paper[64] = "";
      if (p == 0) std::snprintf(paper, sizeof paper, "%9.1f %12.0f", kPaperBoardUs[v], paper_cycles);
      printf("%-10s %22s | %-6s %12.1f %9.1f %9.1f %7.2fx | %12.1f %9.1f\n", p == 0 ? to_string(paper::kVariants[v]) : "",
             p == 0 ? paper : "", labels[p], insn, us1, us2, insn / paper_cycles, near, near / kPaperClockMHz);
      printf("TABLE4 variant=%s path=%s insn=%.1f us_ipc1=%.2f us_ipc2=%.2f paper_us=%.1f paper_cycles=%.0f"
             " paper_mean_error=%.2e nearest_insn=%.1f\n",
             to_string(paper::kVariants[v]), labels[p], insn, us1, us2, kPaperBoardUs[v], paper_cycles,
             kPaperBoardMeanError[v], near);
    }
  }
  printf("%-10s %9.1f %12.0f | (IKFast on the paper's board, for scale)\n", "IKFast", kPaperIkFastUs,
         kPaperIkFastUs * kPaperClockMHz);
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
  runPath<double>(args, g_max_errors_double, firmware::plainPath<double>(), kDouble);
  runPath<double>(args, g_max_errors_double, firmware::kSpFpuPath, kDoubleSp);
  runPath<float>(args, g_max_errors_float, firmware::plainPath<float>(), kFloat);
  measureKernels();
  writeTable4();
  for (const Variant v : paper::kVariants) {
    firmware::writeSolutions<double>(print, v, args.samples, args.seed);
    firmware::writeSolutions<double>(print, v, args.samples, args.seed, firmware::kSpFpuPath);
  }
  print("DONE\n");
  return 0;
}
