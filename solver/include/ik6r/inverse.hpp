#pragma once
// Inverse kinematics (paper sections 5 and 6): all 8 solutions in a fixed order, and the
// solution nearest to the current joints with the subgroup pruning of section 6.2.
#include "ik6r/arm.hpp"
#include "ik6r/status.hpp"
#include "ik6r/tolerance.hpp"

namespace ik6r {

// Paper section 6.6. Variant 1: eq. 42-44; 2: eq. 45-47; 3: eq. 45, 47, 48.
// implicit: 3R6 from matrix products (eq. 34-35); explicit: the closed forms of eq. 36.
enum class Variant : std::uint8_t { implicit_1, implicit_2, implicit_3, explicit_1, explicit_2, explicit_3 };
constexpr const char* to_string(Variant v) noexcept {
  switch (v) {
    case Variant::implicit_1: return "implicit-1";
    case Variant::implicit_2: return "implicit-2";
    case Variant::implicit_3: return "implicit-3";
    case Variant::explicit_1: return "explicit-1";
    case Variant::explicit_2: return "explicit-2";
    case Variant::explicit_3: return "explicit-3";
  }
  return "unknown";
}
// Every variant, in the enum's order.
inline constexpr Variant kVariants[6] = {Variant::implicit_1, Variant::implicit_2, Variant::implicit_3,
                                         Variant::explicit_1, Variant::explicit_2, Variant::explicit_3};

// Slot order: index = 4*shoulder + 2*elbow + wrist with
//   shoulder 0 = front (towards the wrist point, eq. 14 first case), 1 = back
//   elbow    0 = up, 1 = down (eq. 30, 33)
//   wrist    0 = noflip (phi5 >= 0, "wrist orientation 1"), 1 = flip
constexpr int slotIndex(int shoulder, int elbow, int wrist) noexcept { return 4 * shoulder + 2 * elbow + wrist; }
constexpr int slotShoulder(int index) noexcept { return (index >> 2) & 1; }
constexpr int slotElbow(int index) noexcept { return (index >> 1) & 1; }
constexpr int slotWrist(int index) noexcept { return index & 1; }

enum SlotFlag : std::uint16_t {
  kNearShoulderSingularity = 1u << 0,  // singularity.shoulder < Options::near_shoulder
  kNearElbowSingularity = 1u << 1,
  kNearWristSingularity = 1u << 2,
  kShoulderSingular = 1u << 3,  // wrist point on axis 1: phi1 held at the current value
  kElbowSingular = 1u << 4,     // stretched or folded within reach_tolerance
  kWristSingular = 1u << 5,     // |sin phi5| below threshold: phi4 held, phi6 takes the sum
  kApproximate = 1u << 6,       // outside the workspace: eq. 63-64 approximation
  kOutsideFoldLimit = 1u << 7,  // inside the triangle bound but past the fold limit of eq. 62
};

// Zero when value-initialised (SingularityDistance<S>{}, and in every Slot built but the
// Unfilled one, whose distances inverse() and nearest() write without zeroing them first).
template <class S>
struct SingularityDistance {
  S shoulder;  // m: wrist point to axis 1
  S elbow;     // m: how far |p25| is from the stretched or folded bound (< 0 outside)
  S wrist;     // |sin phi5|
};

template <class S>
struct Options {
  Variant variant = Variant::explicit_2;
  // Hard thresholds (paper section 6.4), defaults per scalar in ik6r/tolerance.hpp; the paper's
  // protocol sets both to zero.
  S shoulder_threshold = Tolerance<S>::shoulder_threshold;  // m; below it phi1 := current phi1
  S wrist_threshold = Tolerance<S>::wrist_threshold;        // |sin phi5|; below it phi4 := current (eq. 59)
  S reach_tolerance = Tolerance<S>::reach;                  // m; stretched/folded within this is exact
  // Warning distances for flags (the page's colour ramp starts there).
  S near_shoulder = S(0.05);
  S near_elbow = S(0.02);
  S near_wrist = S(0.1);
  bool check_limits = true;     // slots outside limits get Status::joint_limit
  bool approximate = true;      // outside the workspace: fill slots with eq. 63-64
  bool fold_limit = true;       // apply eq. 62 (the folded arm collides)
  bool robust_wrist = true;     // near sin phi5 = 0 take phi6 from the sum of eq. 58
  // Host builds with SIMD: explicit-2 solves the four shoulder/elbow pairs side by side (the
  // same arithmetic, the same bits); false forces the subgroup-by-subgroup path that a
  // microcontroller runs, so the two can be compared.
  bool simd = true;
  // double only: the path for a CPU whose FPU has single precision only (ik6r/sp_fpu.hpp):
  // the same equations and decisions, atan2, sqrt and 1/x in fixed point, comparisons on the
  // bits. Its slots agree with the default path's to rounding, at a fraction of the cost there.
  bool sp_fpu = false;
};

// inverse() writes every field of every slot, so it builds its result from this tag and
// skips zeroing 8 slots first; any other construction initialises everything.
struct Unfilled {
  explicit constexpr Unfilled() noexcept = default;
};

template <class S>
struct Slot {
  Joints<S> q;                // robot joint values
  Status status;
  std::uint16_t flags;        // SlotFlag bits
  std::uint8_t limit_mask;    // bit i: joint i+1 outside its limits
  SingularityDistance<S> distance;

  constexpr Slot() noexcept : q{}, status(Status::unreachable), flags(0), limit_mask(0), distance{} {}
  explicit Slot(Unfilled) noexcept {}
  constexpr bool valid() const noexcept { return status == Status::ok; }
};

template <class S>
struct Solutions {
  std::array<Slot<S>, 8> slot;
  Status status;        // ok if any slot is ok; else the best reason
  S workspace_margin;   // m; < 0 outside (the larger of the two shoulders)

  constexpr Solutions() noexcept : slot{}, status(Status::unreachable), workspace_margin{} {}
  explicit Solutions(Unfilled u) noexcept
      : slot{{Slot<S>(u), Slot<S>(u), Slot<S>(u), Slot<S>(u), Slot<S>(u), Slot<S>(u), Slot<S>(u), Slot<S>(u)}} {}

  int validCount() const noexcept {
    int n = 0;
    for (const auto& s : slot) n += s.valid() ? 1 : 0;
    return n;
  }
};

template <class S>
struct Nearest {
  Slot<S> solution{};
  int index = -1;  // slot index in the branch order above, -1 if none
  Status status = Status::unreachable;
};

// All 8 slots. `current` is used for the held angles at shoulder and wrist singularities and
// to pick the turn of continuous joints and of joints whose range exceeds one turn.
template <class S>
Solutions<S> inverse(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                     const Options<S>& options = {}) noexcept;

template <class S>
Solutions<S> inverse(const BasicArm<S>& arm, const Pose<S>& pose, const Options<S>& options = {}) noexcept {
  return inverse(arm, pose, Joints<S>{}, options);
}

// The solution with the least joint motion (eq. 49) from `current`, choosing subgroup by
// subgroup (shoulder, then elbow, then wrist) and computing only what the choice needs.
// A subgroup whose every continuation is invalid falls back to the next candidate. When no
// exact solution exists the approximate (or joint-limited) one is returned with its status.
template <class S>
Nearest<S> nearest(const BasicArm<S>& arm, const Pose<S>& pose, const Joints<S>& current,
                   const Options<S>& options = {}) noexcept;

// nearest()'s choice made from 8 slots already solved by inverse() with the same `current`
// and options: the same subgroup order and the same stop at the first exact solution, so it
// returns what nearest(arm, pose, current, options) returns, and its index is a slot of
// `solutions` by construction. For a caller that needs both (a reply with all 8 slots and the
// chosen one): one solve instead of two.
template <class S>
Nearest<S> nearest(const Solutions<S>& solutions, const Joints<S>& current, const Options<S>& options = {}) noexcept;

// Nearest by exhaustive search over inverse(): the reference nearest() is tested against.
template <class S>
Nearest<S> nearestOf(const Solutions<S>& solutions, const Joints<S>& current) noexcept;

// Sum of absolute joint differences (eq. 49).
template <class S>
S jointDistance(const Joints<S>& a, const Joints<S>& b) noexcept {
  S d = S(0);
  for (int i = 0; i < 6; ++i) d += std::fabs(a[i] - b[i]);
  return d;
}

extern template Solutions<float> inverse(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
extern template Solutions<double> inverse(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
extern template Nearest<float> nearest(const BasicArm<float>&, const Pose<float>&, const Joints<float>&, const Options<float>&) noexcept;
extern template Nearest<double> nearest(const BasicArm<double>&, const Pose<double>&, const Joints<double>&, const Options<double>&) noexcept;
extern template Nearest<float> nearest(const Solutions<float>&, const Joints<float>&, const Options<float>&) noexcept;
extern template Nearest<double> nearest(const Solutions<double>&, const Joints<double>&, const Options<double>&) noexcept;
extern template Nearest<float> nearestOf(const Solutions<float>&, const Joints<float>&) noexcept;
extern template Nearest<double> nearestOf(const Solutions<double>&, const Joints<double>&) noexcept;

}  // namespace ik6r
