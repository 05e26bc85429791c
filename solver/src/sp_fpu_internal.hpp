#pragma once
// Between inverse.cpp and sp_fpu.cpp: both write inverse()'s 8 slots in place, every field, so
// that neither path holds a second Solutions (656 bytes for double) on a microcontroller's stack.
#include "ik6r/inverse.hpp"

namespace ik6r::detail {

// inverse<double>'s and nearest<double>'s own paths (inverse.cpp); they ignore Options::sp_fpu.
void inversePortable(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                     const Options<double>& options, Solutions<double>& out) noexcept;
Nearest<double> nearestPortable(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                                const Options<double>& options) noexcept;
// The single-precision-FPU path (sp_fpu.cpp), which hands the configurations it leaves to the one above.
void inverseSpFpuInto(const BasicArm<double>& arm, const Pose<double>& pose, const Joints<double>& current,
                      const Options<double>& options, Solutions<double>& out) noexcept;

}  // namespace ik6r::detail
