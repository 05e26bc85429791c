// All 8 inverse kinematics solutions of one pose, in the solver's fixed branch order, and the
// one nearest to the current joints.
//
//   all_solutions                         paper arm, the pose of the joints 0 1.2 1.5 0 0.4 0
//   all_solutions ARM                     a preset (paper, kuka-kr6-r700, abb-irb2400) or a JSON file
//   all_solutions ARM q1 q2 q3 q4 q5 q6   the pose of these joints (rad)
//
// Links ik6r::solver and ik6r::arm_description (the JSON arm files).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "ik6r/arm_description.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/slot_names.hpp"

namespace {

bool parseAngle(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out);
}

std::string flagText(std::uint16_t flags) {
  std::string out;
  for (const ik6r::SlotFlagName& n : ik6r::kSlotFlagNames)
    if (flags & n.flag) out += (out.empty() ? "" : ",") + std::string(n.name);
  return out.empty() ? "-" : out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 1 && argc != 2 && argc != 8) {
    std::fprintf(stderr, "usage: all_solutions [ARM [q1 q2 q3 q4 q5 q6]]\n");
    return 2;
  }
  ik6r::ArmDescription description;
  try {
    description = ik6r::loadArmDescription(argc >= 2 ? argv[1] : "paper");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "all_solutions: %s\n", e.what());
    return 2;
  }
  const ik6r::Arm& arm = description.arm;

  // The pose to solve is the FK of some joints, so one of the 8 slots must give them back.
  ik6r::Joints<double> q_true{0.0, 1.2, 1.5, 0.0, 0.4, 0.0};
  if (argc == 2) {
    for (std::size_t i = 0; i < 6; ++i) q_true[i] = arm.continuous[i] ? 0.3 : 0.5 * (arm.lower[i] + arm.upper[i]) + 0.3;
  }
  for (int i = 2; i < argc; ++i) {
    if (!parseAngle(argv[i], q_true[static_cast<std::size_t>(i - 2)])) {
      std::fprintf(stderr, "all_solutions: joint %d: '%s' is not a finite number\n", i - 1, argv[i]);
      return 2;
    }
  }
  const ik6r::Pose<double> pose = ik6r::forward(arm, q_true);
  std::printf("arm %s, pose p = (%.4f, %.4f, %.4f) m\n", description.name.c_str(), pose.p.x, pose.p.y, pose.p.z);

  const ik6r::Joints<double> current{};  // where the arm is now: chooses the turn of joint 6
  const ik6r::Solutions<double> all = ik6r::inverse(arm, pose, current);
  std::printf("status %s, %d valid slots, workspace margin %.4f m\n", ik6r::to_string(all.status), all.validCount(),
              all.workspace_margin);
  std::printf("slot shoulder elbow wrist   status       q1..q6 (rad)                                  flags\n");
  double worst_residual = 0;
  for (int i = 0; i < 8; ++i) {
    const ik6r::Slot<double>& s = all.slot[static_cast<std::size_t>(i)];
    std::printf("%4d %-8s %-5s %-7s %-12s %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f  %s\n", i,
                ik6r::branchName(i, ik6r::BranchPart::shoulder), ik6r::branchName(i, ik6r::BranchPart::elbow),
                ik6r::branchName(i, ik6r::BranchPart::wrist), ik6r::to_string(s.status), s.q[0], s.q[1], s.q[2], s.q[3],
                s.q[4], s.q[5], flagText(s.flags).c_str());
    if (s.status == ik6r::Status::ok || s.status == ik6r::Status::joint_limit) {
      const ik6r::PoseError<double> e = ik6r::poseError(pose, ik6r::forward(arm, s.q));
      worst_residual = std::fmax(worst_residual, std::fmax(e.position, e.rotation));
    }
  }

  const ik6r::Nearest<double> best = ik6r::nearest(arm, pose, q_true);
  std::printf("nearest to the generating joints: slot %d (%s), joint distance %.3g rad\n", best.index,
              ik6r::to_string(best.status), ik6r::jointDistance(best.solution.q, q_true));
  std::printf("worst FK residual of the exact slots: %.3g\n", worst_residual);

  // What this example promises: every exact slot reproduces the pose, and the nearest
  // solution to the generating joints is those joints.
  if (all.validCount() == 0 || !(worst_residual < 1e-9) || !best.solution.valid() ||
      !(ik6r::jointDistance(best.solution.q, q_true) < 1e-9)) {
    std::fprintf(stderr, "all_solutions: the solutions do not reproduce the pose\n");
    return 1;
  }
  return 0;
}
