// Forward kinematics: the flange pose of the paper's arm for six joint values.
//
//   forward_kinematics                 the joints 0 1.2 1.5 0 0.4 0 (rad)
//   forward_kinematics q1 q2 q3 q4 q5 q6
//
// Links ik6r::solver only. The pose is the paper's 0T6 (eq. 1): rotation R and position p,
// in metres; the wrist point is where the three wrist axes meet.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ik6r/forward.hpp"

namespace {

bool parseAngle(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out);
}

}  // namespace

int main(int argc, char** argv) {
  ik6r::Joints<double> q{0.0, 1.2, 1.5, 0.0, 0.4, 0.0};
  if (argc != 1 && argc != 7) {
    std::fprintf(stderr, "usage: forward_kinematics [q1 q2 q3 q4 q5 q6]   (radians)\n");
    return 2;
  }
  for (int i = 1; i < argc; ++i) {
    if (!parseAngle(argv[i], q[static_cast<std::size_t>(i - 1)])) {
      std::fprintf(stderr, "forward_kinematics: joint %d: '%s' is not a finite number\n", i, argv[i]);
      return 2;
    }
  }

  const ik6r::Arm arm = ik6r::paperArm();
  const ik6r::Pose<double> flange = ik6r::forward(arm, q);
  const ik6r::Vec3<double> wrist = ik6r::wristPoint(arm, flange);

  std::printf("joints (rad):   %.6f %.6f %.6f %.6f %.6f %.6f\n", q[0], q[1], q[2], q[3], q[4], q[5]);
  std::printf("flange p (m):   %.6f %.6f %.6f\n", flange.p.x, flange.p.y, flange.p.z);
  std::printf("flange R:\n");
  for (int r = 0; r < 3; ++r) std::printf("  %9.6f %9.6f %9.6f\n", flange.R(r, 0), flange.R(r, 1), flange.R(r, 2));
  std::printf("wrist point (m): %.6f %.6f %.6f\n", wrist.x, wrist.y, wrist.z);

  // The wrist point is the flange minus d6 along the tool axis (the tool is identity on the
  // paper arm): a check on the numbers above that needs nothing but the geometry.
  const ik6r::Vec3<double> axis = flange.R.col(0);
  const ik6r::Vec3<double> back = flange.p - arm.d6 * axis;
  const double gap = std::sqrt(ik6r::dot(back - wrist, back - wrist));
  if (!(gap < 1e-12)) {
    std::fprintf(stderr, "forward_kinematics: wrist point is %.3g m off the tool axis\n", gap);
    return 1;
  }
  return 0;
}
