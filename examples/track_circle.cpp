// Tracking a path with nearest(): the tool centre follows a circle while the tool turns one
// and a half times about its own axis. Each step asks for the solution nearest to the
// previous one, as a controller does every cycle. Two things to see in the output:
//   - the branch (slot index) never changes: nearest() keeps the arm in its configuration;
//   - joint 6 (continuous on the paper arm) is unwrapped around its current value, so it runs
//     smoothly past pi to about 3 pi instead of jumping back by 2 pi.
//
//   track_circle [STEPS]      (default 720 steps, every 60th printed)
//
// Links ik6r::solver only.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"

int main(int argc, char** argv) {
  long steps = 720;
  if (argc == 2) {
    char* end = nullptr;
    steps = std::strtol(argv[1], &end, 10);
    if (end == argv[1] || *end != '\0' || steps < 360 || steps > 1000000) {
      std::fprintf(stderr, "track_circle: STEPS must be an integer in 360..1000000\n");
      return 2;
    }
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: track_circle [STEPS]\n");
    return 2;
  }

  const ik6r::Arm arm = ik6r::paperArm();
  const double pi = ik6r::kPi<double>;
  // Start from a comfortable pose; the circle (radius 0.08 m) lies in the plane of the tool's
  // y and z axes around the start point, so the tool axis stays fixed in direction.
  ik6r::Joints<double> q{0.2, 1.2, 1.5, 0.3, 0.5, 0.0};
  const ik6r::Pose<double> start = ik6r::forward(arm, q);
  const ik6r::Vec3<double> u = start.R.col(1), v = start.R.col(2);
  const double radius = 0.08, turns_of_tool = 1.5;
  const ik6r::Vec3<double> centre = start.p - radius * u;

  const ik6r::Nearest<double> first = ik6r::nearest(arm, start, q);
  const int branch = first.index;
  std::printf("start in slot %d\n step  angle(deg)  slot   q1..q6 (rad)\n", branch);

  double max_step = 0, worst_residual = 0;
  bool branch_kept = true;
  const double q6_start = q[5];
  for (long k = 0; k <= steps; ++k) {
    const double t = 2 * pi * double(k) / double(steps);
    ik6r::Pose<double> target;
    target.p = centre + radius * std::cos(t) * u + radius * std::sin(t) * v;
    target.R = start.R * ik6r::rotX(turns_of_tool * t);  // about the tool axis (flange x)

    const ik6r::Nearest<double> next = ik6r::nearest(arm, target, q);
    if (!next.solution.valid()) {
      std::fprintf(stderr, "track_circle: step %ld: %s\n", k, ik6r::to_string(next.status));
      return 1;
    }
    for (int j = 0; j < 6; ++j) max_step = std::fmax(max_step, std::fabs(next.solution.q[j] - q[j]));
    const ik6r::PoseError<double> e = ik6r::poseError(target, ik6r::forward(arm, next.solution.q));
    worst_residual = std::fmax(worst_residual, std::fmax(e.position, e.rotation));
    branch_kept = branch_kept && next.index == branch;
    q = next.solution.q;
    if (k % (steps / 12) == 0 || k == steps)
      std::printf("%5ld %11.1f %5d  %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f\n", k, t * 180 / pi, next.index, q[0], q[1],
                  q[2], q[3], q[4], q[5]);
  }
  const double q6_travel = q[5] - q6_start;
  std::printf("branch kept: %s; largest joint step %.4f rad; joint 6 travelled %.4f rad (%.2f turns); "
              "worst FK residual %.3g\n",
              branch_kept ? "yes" : "no", max_step, q6_travel, q6_travel / (2 * pi), worst_residual);

  // The promises above, checked: same branch, no jump, joint 6 unwrapped (1.5 turns of the
  // tool, give or take what the wrist contributes), every step on the path.
  const bool unwrapped = std::fabs(std::fabs(q6_travel) - turns_of_tool * 2 * pi) < 0.5;
  if (!branch_kept || !(max_step < 0.2) || !unwrapped || !(worst_residual < 1e-9)) {
    std::fprintf(stderr, "track_circle: the path was not tracked continuously\n");
    return 1;
  }
  return 0;
}
