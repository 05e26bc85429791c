#pragma once
// The solver's tolerances for each scalar type, one owner for each: float's rounding is about
// 1e-7 where double's is about 1e-16, so float's are wider. Options<S> (inverse.hpp) takes its
// default thresholds from here, and the solver its checks of poses and joint limits.
namespace ik6r {

template <class S>
struct Tolerance;  // float, double and long double

template <>
struct Tolerance<double> {
  // Options<S>' defaults: they keep every returned slot within 1e-9 of the pose.
  static constexpr double shoulder_threshold = 1e-10;  // m; below it phi1 := current phi1
  static constexpr double wrist_threshold = 1e-10;     // |sin phi5|; below it phi4 := current (eq. 59)
  static constexpr double reach = 1e-12;               // m; stretched/folded within this is exact
  // max |R^T R - I| of a pose the solver takes: the server hands it rotations to rounding
  // (backend/wire projects what it is given), so this only rejects garbage.
  static constexpr double rotation = 1e-6;
  static constexpr double limit = 1e-9;  // rad; a joint this far past a limit still counts as inside
};

template <>
struct Tolerance<float> {
  static constexpr float shoulder_threshold = 1e-6f;
  static constexpr float wrist_threshold = 1e-6f;
  static constexpr float reach = 1e-6f;
  static constexpr float rotation = 1e-3f;
  static constexpr float limit = 1e-5f;
};

// x87 extended precision, in which the paper's accuracy floor solves double poses
// (solver/paper, ik6r/paper/floor.hpp): double's thresholds, and checks for double poses.
template <>
struct Tolerance<long double> {
  static constexpr long double shoulder_threshold = Tolerance<double>::shoulder_threshold;
  static constexpr long double wrist_threshold = Tolerance<double>::wrist_threshold;
  static constexpr long double reach = Tolerance<double>::reach;
  static constexpr long double rotation = 1e-6L;
  static constexpr long double limit = 1e-12L;
};

}  // namespace ik6r
