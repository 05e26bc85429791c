#pragma once
// Double precision for a CPU whose FPU has single precision only (the paper's board: a
// Cortex-M7 with fpv5-sp-d16). There every double operation is a libgcc call (an add about 74
// instructions with its call, a multiply 54, a comparison 46) and the C library's double atan2,
// sqrt and division cost about 2,960, 830 and 580; the plain double solve (inverse<double>)
// spends most of its ~116,000 instructions (explicit-2, all 8) in those three and in comparisons.
//
// inverseSpFpu is inverse<double> with the same equations (explicit or implicit 3R6, the
// variant's phi4..phi6, the same grouping of every sum and product) and the same decisions, with
//   - atan2, sqrt and 1/x from the fixed-point kernels of solver/src/soft_double.hpp (351, 181
//     and 98 instructions on the M7), faithful to 1 ulp where the library is correctly rounded
//     or nearly so;
//   - comparisons on the doubles' bits (a few instructions), and the decisions that need no
//     double (which turn of 2 pi a joint takes, whether it is inside its limits, the rotation
//     check) taken in single precision on the double values: within a margin of a bound (1e-4
//     rad; 5e-7 for the rotation check) the double test decides, exactly as inverse<double>;
//   - refused poses and seeds, and the rare pose inverse.cpp's settleCombined adjusts (a
//     stretched or folded elbow whose wrist is singular but for the elbow's rounding), handed
//     to inverse<double> itself. Held shoulders and wrists (section 6.4) are solved here, with
//     the library's cos and sin of the current joint as inverse<double> takes them.
// nearestSpFpu runs section 6.2's search as nearest<double> does (shoulder by joint 1, elbow by
// joints 2-3, wrist by status and joints 4-6, the first exact slot ending it) on these slots.
//
// So the slots are inverse<double>'s up to rounding: equal status, flags and limit masks, joint
// values within a few ulps (more where the pose's conditioning multiplies rounding, as near the
// wrist singularity for phi4 and phi6), and nearest picks the same slot. A joint within
// rounding of a turn boundary may come out on the other side (both are the same joint angle).
// Reached through inverse() and nearest() with Options<double>::sp_fpu, on any host.
// tests/solver/test_sp_fpu.cpp holds it to all of this; firmware/README.md has the costs.
#include "ik6r/inverse.hpp"

namespace ik6r {

Solutions<double> inverseSpFpu(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                               const Options<double>& options = {}) noexcept;

Nearest<double> nearestSpFpu(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                             const Options<double>& options = {}) noexcept;

}  // namespace ik6r
