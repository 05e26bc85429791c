#pragma once
// The host's path for explicit variant 2: all four shoulder/elbow pairs side by side in SIMD
// lanes, with every atan2 of the pose in one batch. It does the same arithmetic as the portable
// path lane by lane (same operations, same order, no fused multiply-add), so its slots are the
// portable ones to the last bit; tests/solver/test_inverse_lanes.cpp holds it to that. It leaves
// a pose to the portable path (returns false) at a held shoulder or wrist singularity.
//
// On a machine with SIMD for double the lanes cost what one branch costs, so the subgroup
// pruning of section 6.2 saves nothing there and its three dependent atan2 batches cost
// latency; nearest() takes all 8 from here and walks them in the pruning's order instead.
// A microcontroller without double SIMD keeps the pruned portable path.
#include "inverse_common.hpp"

#if defined(__SSE2__) && !defined(IK6R_SOLVER_NO_LANES)
#define IK6R_SOLVER_LANES 1
#endif

namespace ik6r::detail {

#ifdef IK6R_SOLVER_LANES
template <class S>
bool inverseLanes(const BasicArm<S>& arm, const Goal<S>& g, const Joints<S>& current, const Options<S>& opt,
                  Solutions<S>& out) noexcept;
template <>
bool inverseLanes(const BasicArm<double>&, const Goal<double>&, const Joints<double>&, const Options<double>&,
                  Solutions<double>&) noexcept;
template <>
bool inverseLanes(const BasicArm<float>&, const Goal<float>&, const Joints<float>&, const Options<float>&,
                  Solutions<float>&) noexcept;
#endif

}  // namespace ik6r::detail
