// The smallest application of the solver in one scalar (IK6R_PROBE_SCALAR: float or double):
// FK, all 8 IK solutions and nearest, once, on the first pose of the paper protocol (seed 1,
// explicit-2; ik6r-solver-dblsp.elf: double with Options::sp_fpu). Its link map shows how much code the solver and the libm functions it needs
// add to a firmware (main.cpp links both scalars and is no measure of that), and
// bench/firmware/profile.py traces it to see where the instructions of one call go.
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/paper/protocol.hpp"

#ifndef IK6R_PROBE_SCALAR
#error "IK6R_PROBE_SCALAR must be float or double"
#endif

namespace {
using Scalar = IK6R_PROBE_SCALAR;
volatile std::uint64_t g_seed = 1;  // volatile: the pose must not be folded at compile time
volatile int g_sink;
}  // namespace

extern "C" int firmware_main() {
  const ik6r::BasicArm<Scalar> arm = ik6r::paperArm<Scalar>();
  ik6r::paper::Rng rng(g_seed);
  const ik6r::Joints<double> generated = ik6r::paper::randomJoints(rng);
  ik6r::Joints<Scalar> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = static_cast<Scalar>(generated[i]);
  ik6r::Options<Scalar> options = ik6r::paper::protocolOptions<Scalar>(ik6r::Variant::explicit_2);
#ifdef IK6R_PROBE_SP_FPU
  options.sp_fpu = true;  // double through the single-precision-FPU path (ik6r/sp_fpu.hpp)
#endif
  const ik6r::Pose<Scalar> pose = ik6r::forward(arm, q);
  g_sink = ik6r::inverse(arm, pose, q, options).validCount();
  g_sink = ik6r::nearest(arm, pose, q, options).index;
  return 0;
}
