// The host's 4-lane path (solver/src/inverse_lanes.hpp) against the portable one: the same
// slots, field by field, and the same nearest solution, on every preset, inside and outside
// the workspace, with and without limits, for float and double.
#include "../../solver/src/inverse_lanes.hpp"

#include <gtest/gtest.h>

#include "solver_test_util.hpp"

namespace ik6r {
namespace {

template <class S>
void expectSameSlot(const Slot<S>& a, const Slot<S>& b, int n, int k) {
  for (std::size_t j = 0; j < 6; ++j) ASSERT_EQ(a.q[j], b.q[j]) << "sample " << n << " slot " << k << " joint " << j + 1;
  ASSERT_EQ(a.status, b.status) << "sample " << n << " slot " << k;
  ASSERT_EQ(a.flags, b.flags) << "sample " << n << " slot " << k;
  ASSERT_EQ(a.limit_mask, b.limit_mask) << "sample " << n << " slot " << k;
  ASSERT_EQ(a.distance.shoulder, b.distance.shoulder);
  ASSERT_EQ(a.distance.elbow, b.distance.elbow);
  ASSERT_EQ(a.distance.wrist, b.distance.wrist);
}

struct Case {
  bool limits;
  int seed_mode;  // 0: generating joints, 1: random joints, 2: joint 6 two turns away
  double scale;   // of the position: 1 inside, 1.3 mostly stretched, 0.2 mostly folded
};

template <class S>
void compareOn(const BasicArm<S>& arm, const Case& c, int samples) {
  Options<S> lanes, portable;
  lanes.check_limits = portable.check_limits = c.limits;
  portable.simd = false;
  paper::Rng rng(11);
  for (int n = 0; n < samples; ++n) {
    Joints<S> q{}, seed{};
    const Joints<double> qd = paper::randomJoints(rng), sd = paper::randomJoints(rng);
    for (std::size_t i = 0; i < 6; ++i) {
      q[i] = static_cast<S>(qd[i]);
      seed[i] = c.seed_mode == 1 ? static_cast<S>(sd[i]) : q[i];
    }
    if (c.seed_mode == 2) seed[5] += S(4 * kPi<double> + 0.3);
    Pose<S> pose = forward(arm, q);
    pose.p = static_cast<S>(c.scale) * pose.p;
    const Solutions<S> a = inverse(arm, pose, seed, lanes), b = inverse(arm, pose, seed, portable);
    ASSERT_EQ(a.status, b.status) << "sample " << n;
    ASSERT_EQ(a.workspace_margin, b.workspace_margin) << "sample " << n;
    for (int k = 0; k < 8; ++k) expectSameSlot(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], n, k);
    const Nearest<S> na = nearest(arm, pose, seed, lanes), nb = nearest(arm, pose, seed, portable);
    ASSERT_EQ(na.index, nb.index) << "sample " << n;
    ASSERT_EQ(na.status, nb.status) << "sample " << n;
    expectSameSlot(na.solution, nb.solution, n, na.index);
  }
}

const Case kCases[] = {{false, 0, 1.0}, {true, 0, 1.0}, {true, 1, 1.0}, {true, 2, 1.0},
                       {false, 2, 1.0}, {true, 1, 1.3}, {true, 1, 0.2}, {false, 0, 0.2}};

class LanesMatchPortable : public ::testing::TestWithParam<int> {};

TEST_P(LanesMatchPortable, Double) {
  const Arm arm = test::preset(GetParam());
  for (const Case& c : kCases) compareOn(arm, c, static_cast<int>(test::sampleCount() / 10));
}

TEST_P(LanesMatchPortable, Float) {
  const BasicArm<float> arm = test::preset(GetParam()).cast<float>();
  for (const Case& c : kCases) compareOn(arm, c, static_cast<int>(test::sampleCount() / 10));
}

INSTANTIATE_TEST_SUITE_P(Presets, LanesMatchPortable, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) { return test::presetTestName(i.param); });

// Near each singularity the lanes either answer exactly as the portable path does or leave
// the pose to it; either way the caller sees the same slots.
TEST(LanesMatchPortable, NearSingularities) {
  const Arm arm = paperArm<double>();
  Options<double> portable;
  portable.simd = false;
  const Joints<double> wrist{0.3, 1.2, 1.9, 0.5, 0.0, -0.7}, stretched{0.3, 1.2, 0.0, 0.5, 0.6, -0.7};
  for (double off : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 2e-3}) {
    for (Joints<double> q : {wrist, stretched}) {
      q[q == wrist ? 4 : 2] += off;
      const Pose<double> pose = forward(arm, q);
      const Solutions<double> a = inverse(arm, pose, q), b = inverse(arm, pose, q, portable);
      for (int k = 0; k < 8; ++k) expectSameSlot(a.slot[static_cast<std::size_t>(k)], b.slot[static_cast<std::size_t>(k)], 0, k);
    }
  }
}

#ifdef IK6R_SOLVER_LANES
// The lanes take a regular pose and leave the held singularities (shoulder on axis 1, wrist
// with phi5 = 0) and the other variants to the portable path.
TEST(Lanes, TakeRegularPosesAndLeaveHeldSingularities) {
  const Arm arm = paperArm<double>();
  const Options<double> opt;
  auto taken = [&](const Joints<double>& q, const Options<double>& o) {
    detail::Goal<double> g;
    EXPECT_TRUE(detail::prepareGoal(arm, forward(arm, q), g));
    Solutions<double> out;
    return detail::inverseLanes(arm, g, q, o, out);
  };
  EXPECT_TRUE(taken({0.3, 1.2, 1.9, 0.5, 0.6, -0.7}, opt));
  EXPECT_FALSE(taken({0.3, 1.2, 1.9, 0.5, 0.0, -0.7}, opt));  // wrist singular
  Options<double> implicit = opt;
  implicit.variant = Variant::implicit_2;
  EXPECT_FALSE(taken({0.3, 1.2, 1.9, 0.5, 0.6, -0.7}, implicit));
  // The same pose moved so that its wrist point lies on axis 1.
  Pose<double> on_axis = forward(arm, Joints<double>{0.3, 1.2, 1.9, 0.5, 0.6, -0.7});
  detail::Goal<double> g;
  ASSERT_TRUE(detail::prepareGoal(arm, on_axis, g));
  on_axis.p = on_axis.p - Vec3<double>{g.p05.x, g.p05.y, 0.0};
  ASSERT_TRUE(detail::prepareGoal(arm, on_axis, g));
  Solutions<double> out;
  EXPECT_LE(g.shoulder_distance, opt.shoulder_threshold);
  EXPECT_FALSE(detail::inverseLanes(arm, g, Joints<double>{}, opt, out));
}
#endif

}  // namespace
}  // namespace ik6r
