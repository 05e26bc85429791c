// The reachability map (ik6r/reachability.hpp): its manipulability is the geometric Jacobian's
// |det J|, its orientations are rotations spread over SO(3), and each voxel is what the single
// call says about each of its poses; any thread count gives the same map.
#include "ik6r/reachability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ik6r/batch_pool.hpp"
#include "ik6r/jacobian.hpp"
#include "solver_test_util.hpp"

namespace ik6r {
namespace {

// |det J| of the geometric Jacobian (ik6r/jacobian.hpp), by Gaussian elimination with partial
// pivoting.
double detJacobian(const Arm& arm, const Joints<double>& q) {
  Jacobian<double> jac = jacobian(arm, q);
  auto& J = jac.m;
  double det = 1;
  for (int c = 0; c < 6; ++c) {
    int p = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::fabs(J[r][c]) > std::fabs(J[p][c])) p = r;
    if (J[p][c] == 0) return 0;
    if (p != c) {
      for (int k = 0; k < 6; ++k) std::swap(J[p][k], J[c][k]);
      det = -det;
    }
    det *= J[c][c];
    for (int r = c + 1; r < 6; ++r) {
      const double f_ = J[r][c] / J[c][c];
      for (int k = c; k < 6; ++k) J[r][k] -= f_ * J[c][k];
    }
  }
  return std::fabs(det);
}

TEST(Reachability, ManipulabilityIsTheJacobiansDeterminant) {
  for (int a = 0; a < 3; ++a) {
    Arm arm = test::preset(a);
    if (a == 0) arm.tool.p = {0.0, 0.02, 0.1};  // the point J is taken at does not matter
    paper::Rng rng(4);
    for (int i = 0; i < 2000; ++i) {
      const Joints<double> q = paper::randomJoints(rng);
      const double want = detJacobian(arm, q);
      EXPECT_NEAR(manipulability(arm, q), want, 1e-12 + 1e-9 * want) << test::presetLabel(a) << " sample " << i;
    }
  }
}

TEST(Reachability, OrientationsAreRotationsSpreadOverSO3) {
  const std::vector<Mat3<double>> r = uniformOrientations(2000);
  ASSERT_EQ(r.size(), 2000u);
  double mean[3][3] = {};
  for (const Mat3<double>& m : r) {
    EXPECT_TRUE(isRotation(m, 1e-12));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mean[i][j] += m.m[i][j] / 2000.0;
  }
  // Uniform rotations average to zero, entry by entry.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_LT(std::fabs(mean[i][j]), 0.02) << i << j;
  // The same set every time (a documented, fixed set).
  const std::vector<Mat3<double>> again = uniformOrientations(2000);
  for (std::size_t k = 0; k < r.size(); ++k) EXPECT_EQ(std::memcmp(&r[k], &again[k], sizeof r[k]), 0);
}

TEST(Reachability, EachVoxelIsWhatTheSingleCallSays) {
  const Arm arm = paperArm<double>();
  ReachabilityOptions o;
  o.voxel = 0.2;
  o.orientations = 24;
  BatchPool pool(2);
  const ReachabilityMap map = reachabilityMap(arm, o, pool);
  ASSERT_EQ(map.size(), static_cast<std::size_t>(map.nx * map.ny * map.nz));
  const std::vector<Mat3<double>> rot = uniformOrientations(o.orientations);
  std::size_t reachable = 0;
  for (std::size_t v = 0; v < map.size(); ++v) {
    int exact = 0;
    double best = 0;
    for (const Mat3<double>& R : rot) {
      Pose<double> pose;
      pose.R = R;
      pose.p = map.centre(v);
      const Solutions<double> all = inverse(arm, pose, Joints<double>{});
      if (all.status != Status::ok) continue;
      ++exact;
      for (const Slot<double>& s : all.slot)
        if (s.status == Status::ok) best = std::max(best, manipulability(arm, s.q));
    }
    ASSERT_EQ(map.fraction[v], static_cast<float>(exact / static_cast<double>(o.orientations))) << "voxel " << v;
    ASSERT_NEAR(map.manipulability[v], best, 1e-6 * best + 1e-9) << "voxel " << v;
    reachable += exact > 0;
  }
  EXPECT_GT(reachable, map.size() / 10);
  EXPECT_LT(map.solved, map.size() * static_cast<std::size_t>(o.orientations));  // the out-of-reach were left out
}

TEST(Reachability, AnyThreadCountGivesTheSameMap) {
  const Arm arm = kukaKr6R700<double>();
  ReachabilityOptions o;
  o.voxel = 0.15;
  o.orientations = 30;
  BatchPool one(1), three(3);
  const ReachabilityMap a = reachabilityMap(arm, o, one), b = reachabilityMap(arm, o, three);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.fraction, b.fraction);
  EXPECT_EQ(a.manipulability, b.manipulability);
  EXPECT_EQ(a.solved, b.solved);
}

}  // namespace
}  // namespace ik6r
