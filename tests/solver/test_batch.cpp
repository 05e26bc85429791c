// The batch API (ik6r/batch.hpp) against the single call: every path this machine can run
// (portable, AVX2, AVX-512) gives inverse()'s and nearest()'s results to the last bit (bit
// patterns, not values: -0 and +0 differ here), on the paper's data set, on every preset,
// inside and outside the workspace, with and without limits, with seeds near and far, for
// float and double; and the poses the lanes leave to the single call (held singularities,
// invalid poses and seeds, other variants) still come back as the single call's.
#include "ik6r/batch.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include "solver_test_util.hpp"

namespace ik6r {
namespace {

template <class S>
bool sameBits(S a, S b) {
  return std::memcmp(&a, &b, sizeof(S)) == 0;
}

template <class S>
::testing::AssertionResult sameSlot(const Slot<S>& a, const Slot<S>& b) {
  for (std::size_t j = 0; j < 6; ++j)
    if (!sameBits(a.q[j], b.q[j]))
      return ::testing::AssertionFailure() << "joint " << j + 1 << ": " << a.q[j] << " vs " << b.q[j];
  if (a.status != b.status) return ::testing::AssertionFailure() << "status " << to_string(a.status) << " vs " << to_string(b.status);
  if (a.flags != b.flags) return ::testing::AssertionFailure() << "flags " << a.flags << " vs " << b.flags;
  if (a.limit_mask != b.limit_mask) return ::testing::AssertionFailure() << "limit_mask " << int(a.limit_mask) << " vs " << int(b.limit_mask);
  if (!sameBits(a.distance.shoulder, b.distance.shoulder) || !sameBits(a.distance.elbow, b.distance.elbow) ||
      !sameBits(a.distance.wrist, b.distance.wrist))
    return ::testing::AssertionFailure() << "distance";
  return ::testing::AssertionSuccess();
}

template <class S>
::testing::AssertionResult sameSolutions(const Solutions<S>& a, const Solutions<S>& b) {
  if (a.status != b.status) return ::testing::AssertionFailure() << "status " << to_string(a.status) << " vs " << to_string(b.status);
  if (!sameBits(a.workspace_margin, b.workspace_margin)) return ::testing::AssertionFailure() << "workspace_margin";
  for (std::size_t k = 0; k < 8; ++k) {
    const auto r = sameSlot(a.slot[k], b.slot[k]);
    if (!r) return ::testing::AssertionFailure() << "slot " << k << ": " << r.message();
  }
  return ::testing::AssertionSuccess();
}

template <class S>
::testing::AssertionResult sameNearest(const Nearest<S>& a, const Nearest<S>& b) {
  if (a.index != b.index) return ::testing::AssertionFailure() << "index " << a.index << " vs " << b.index;
  if (a.status != b.status) return ::testing::AssertionFailure() << "status " << to_string(a.status) << " vs " << to_string(b.status);
  return sameSlot(a.solution, b.solution);
}

const BatchPath kPaths[] = {BatchPath::portable, BatchPath::avx2, BatchPath::avx512, BatchPath::automatic};

// Every path and sink on the same inputs against the single call, pose by pose.
template <class S>
void expectBatchIsSingle(const BasicArm<S>& arm, const std::vector<Pose<S>>& poses, const std::vector<Joints<S>>& seeds,
                         const Options<S>& opt, const char* what) {
  const std::size_t n = poses.size();
  std::vector<Solutions<S>> single(n, Solutions<S>{});
  std::vector<Nearest<S>> single_near(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<S> seed = seeds.empty() ? Joints<S>{} : seeds[i];
    single[i] = inverse(arm, poses[i], seed, opt);
    single_near[i] = nearest(arm, poses[i], seed, opt);
  }
  const Joints<S>* seed_ptr = seeds.empty() ? nullptr : seeds.data();
  for (BatchPath path : kPaths) {
    if (!batchPathAvailable(path)) continue;
    SCOPED_TRACE(std::string(what) + ", path " + to_string(path));
    std::vector<Solutions<S>> all(n, Solutions<S>{});
    inverseBatch(arm, poses.data(), seed_ptr, n, all.data(), opt, path);
    std::vector<S> q(48 * n, S(-7));
    std::vector<Status> status(8 * n, Status::invalid_seed);
    inverseBatch(arm, poses.data(), seed_ptr, n, SlotArrays<S>{q.data(), status.data()}, opt, path);
    std::vector<Nearest<S>> near(n);
    nearestBatch(arm, poses.data(), seed_ptr, n, near.data(), opt, path);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(sameSolutions(all[i], single[i])) << "pose " << i;
      for (std::size_t k = 0; k < 8; ++k) {
        ASSERT_EQ(status[8 * i + k], single[i].slot[k].status) << "pose " << i << " slot " << k;
        for (std::size_t j = 0; j < 6; ++j)
          ASSERT_TRUE(sameBits(q[(8 * i + k) * 6 + j], single[i].slot[k].q[j])) << "pose " << i << " slot " << k << " joint " << j;
      }
      ASSERT_TRUE(sameNearest(near[i], single_near[i])) << "pose " << i;
    }
  }
}

enum class SeedMode { generating, random, far_turns, none };

struct Case {
  bool limits;
  SeedMode seeds;
  double scale;  // of the position: 1 inside, 1.3 mostly stretched, 0.2 mostly folded
};

template <class S>
void runCase(const BasicArm<S>& arm, const Case& c, std::size_t n, bool within_limits, Options<S> opt) {
  opt.check_limits = c.limits;
  paper::Rng rng(2024);
  std::vector<Pose<S>> poses;
  std::vector<Joints<S>> seeds;
  for (std::size_t i = 0; i < n; ++i) {
    Joints<S> q{};
    if (within_limits) {
      q = test::randomWithinLimits(arm, rng);
    } else {
      const Joints<double> qd = paper::randomJoints(rng);
      for (std::size_t k = 0; k < 6; ++k) q[k] = static_cast<S>(qd[k]);
    }
    Pose<S> pose = forward(arm, q);
    pose.p = static_cast<S>(c.scale) * pose.p;
    poses.push_back(pose);
    Joints<S> seed = q;
    if (c.seeds == SeedMode::random) {
      const Joints<double> sd = paper::randomJoints(rng);
      for (std::size_t k = 0; k < 6; ++k) seed[k] = static_cast<S>(sd[k]);
    }
    if (c.seeds == SeedMode::far_turns) seed[5] += S(4 * kPi<double> + 0.3);
    if (c.seeds != SeedMode::none) seeds.push_back(seed);
  }
  const std::string what = std::string(c.limits ? "limits" : "no limits") + ", seeds " +
                           std::to_string(static_cast<int>(c.seeds)) + ", scale " + std::to_string(c.scale);
  expectBatchIsSingle(arm, poses, seeds, opt, what.c_str());
}

const Case kCases[] = {{false, SeedMode::generating, 1.0}, {true, SeedMode::generating, 1.0}, {true, SeedMode::random, 1.0},
                       {true, SeedMode::far_turns, 1.0},   {false, SeedMode::far_turns, 1.0}, {true, SeedMode::random, 1.3},
                       {true, SeedMode::random, 0.2},      {false, SeedMode::generating, 0.2}, {true, SeedMode::none, 1.0}};

// The paper's data set (section 6.1: joints uniform in [-pi, pi], seeded generator, FK), with
// its protocol's options and with the server's.
TEST(BatchIsSingle, PaperDataSetDouble) {
  const Arm arm = paperArm<double>();
  const std::size_t n = test::sampleCount();
  expectBatchIsSingle(arm, [&] {
    paper::Rng rng(1);
    std::vector<Pose<double>> p;
    for (std::size_t i = 0; i < n; ++i) p.push_back(forward(arm, paper::randomJoints(rng)));
    return p;
  }(), [&] {
    paper::Rng rng(1);
    std::vector<Joints<double>> s;
    for (std::size_t i = 0; i < n; ++i) s.push_back(paper::randomJoints(rng));
    return s;
  }(), paper::protocolOptions<double>(Variant::explicit_2), "paper protocol");
  runCase(arm, {true, SeedMode::generating, 1.0}, n, false, Options<double>{});
}

TEST(BatchIsSingle, PaperDataSetFloat) {
  const BasicArm<float> arm = paperArm<float>();
  runCase(arm, {false, SeedMode::generating, 1.0}, test::sampleCount(), false, paper::protocolOptions<float>(Variant::explicit_2));
  runCase(arm, {true, SeedMode::generating, 1.0}, test::sampleCount(), false, Options<float>{});
}

class BatchPresets : public ::testing::TestWithParam<int> {};

TEST_P(BatchPresets, Double) {
  const Arm arm = test::preset(GetParam());
  for (const Case& c : kCases) {
    runCase(arm, c, test::sampleCount() / 20, false, Options<double>{});
    runCase(arm, c, test::sampleCount() / 20, true, Options<double>{});
  }
}

TEST_P(BatchPresets, Float) {
  const BasicArm<float> arm = test::preset(GetParam()).cast<float>();
  for (const Case& c : kCases) {
    runCase(arm, c, test::sampleCount() / 20, false, Options<float>{});
    runCase(arm, c, test::sampleCount() / 20, true, Options<float>{});
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, BatchPresets, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) { return test::presetTestName(i.param); });

// Options the lanes must honour: no fold limit (the triangle), no approximation, no robust
// wrist, and the other variants (which go through the single call).
TEST(BatchIsSingle, Options) {
  const Arm arm = paperArm<double>();
  const std::size_t n = test::sampleCount() / 50;
  Options<double> o;
  o.fold_limit = false;
  runCase(arm, {true, SeedMode::random, 0.2}, n, false, o);
  o = Options<double>{};
  o.approximate = false;
  runCase(arm, {true, SeedMode::random, 1.3}, n, false, o);
  o = Options<double>{};
  o.robust_wrist = false;
  runCase(arm, {false, SeedMode::generating, 1.0}, n, false, o);
  for (Variant v : paper::kVariants) {
    o = Options<double>{};
    o.variant = v;
    runCase(arm, {true, SeedMode::random, 1.0}, n / 4, false, o);
  }
  o = Options<double>{};
  o.simd = false;
  runCase(arm, {true, SeedMode::random, 1.0}, n / 4, false, o);
}

// An arm with a tool (the flange is not frame 6) and joints that turn the other way.
TEST(BatchIsSingle, ToolAndDirections) {
  Arm arm = paperArm<double>();
  arm.tool.p = {0.01, -0.02, 0.12};
  arm.tool.R = rotX(0.3) * rotZ(-0.7);
  arm.direction = {1, -1, 1, -1, 1, -1};
  arm.offset = {0.1, -0.2, 0.3, 0.0, 0.05, 1.0};
  runCase(arm, {true, SeedMode::random, 1.0}, test::sampleCount() / 20, false, Options<double>{});
  runCase(arm, {false, SeedMode::far_turns, 1.0}, test::sampleCount() / 20, false, Options<double>{});
}

// Poses the lanes leave to the single call, mixed among regular ones so that every block has
// both, at every position within a block and with every count left over at the end.
template <class S>
void oddPoses() {
  const BasicArm<S> arm = paperArm<double>().cast<S>();
  paper::Rng rng(5);
  std::vector<Pose<S>> poses;
  std::vector<Joints<S>> seeds;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  for (int i = 0; i < 300; ++i) {
    Joints<S> q = test::randomWithinLimits(arm, rng);
    Joints<S> seed = q;
    switch (i % 9) {
      case 1: q[4] = S(0); break;                     // wrist singular (phi4 held)
      case 2:  // elbow stretched, every other one with the wrist singular too (settleCombined)
        q[2] = kPi<S> - std::atan2(arm.a3, arm.d4);
        if (i % 2) q[4] = S(0);
        break;
      case 3: seed[2] = nan; break;                   // invalid seed
      case 4: seed[0] = inf; break;
      case 7: q[4] = S(1e-7); break;                  // near the wrist singularity
      default: break;
    }
    Pose<S> pose = forward(arm, q);
    if (i % 9 == 5) pose.R.m[0][1] = nan;             // invalid pose
    if (i % 9 == 6) pose.R.m[0][0] = S(2);            // not a rotation
    if (i % 9 == 8) {                                  // wrist point on axis 1: phi1 held
      const Vec3<S> w = wristPoint(arm, pose);
      pose.p = pose.p - Vec3<S>{w.x, w.y, S(0)};
    }
    if (i % 31 == 30) pose.p.x = S(2e6);               // too far
    poses.push_back(pose);
    seeds.push_back(seed);
  }
  for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(7), std::size_t(17), std::size_t(300)}) {
    const std::vector<Pose<S>> p(poses.begin(), poses.begin() + static_cast<std::ptrdiff_t>(n));
    const std::vector<Joints<S>> s(seeds.begin(), seeds.begin() + static_cast<std::ptrdiff_t>(n));
    for (bool limits : {false, true}) {
      Options<S> o;
      o.check_limits = limits;
      expectBatchIsSingle(arm, p, s, o, ("odd poses, n " + std::to_string(n)).c_str());
    }
  }
}
TEST(BatchIsSingle, PosesLeftToTheSingleCallDouble) { oddPoses<double>(); }
TEST(BatchIsSingle, PosesLeftToTheSingleCallFloat) { oddPoses<float>(); }

// More than one chunk (256 poses), not a multiple of any lane count.
TEST(BatchIsSingle, ManyChunks) {
  const Arm arm = paperArm<double>();
  runCase(arm, {true, SeedMode::random, 1.0}, 256 * 5 + 13, false, Options<double>{});
}

TEST(BatchPath, AutomaticIsTheBestAvailable) {
  const BatchPath p = batchPath();
  EXPECT_TRUE(batchPathAvailable(p));
  EXPECT_TRUE(batchPathAvailable(BatchPath::portable));
  EXPECT_NE(p, BatchPath::automatic);
  if (batchPathAvailable(BatchPath::avx512)) {
    EXPECT_EQ(p, BatchPath::avx512);
  } else if (batchPathAvailable(BatchPath::avx2)) {
    EXPECT_EQ(p, BatchPath::avx2);
  }
  std::printf("batch path here: %s (avx2 %s, avx512 %s)\n", to_string(p), batchPathAvailable(BatchPath::avx2) ? "yes" : "no",
              batchPathAvailable(BatchPath::avx512) ? "yes" : "no");
}

}  // namespace
}  // namespace ik6r
