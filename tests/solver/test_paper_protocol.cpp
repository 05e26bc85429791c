#include "ik6r/paper/protocol.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace ik6r {
namespace {

TEST(PaperProtocol, RngIsDeterministicAndUniform) {
  paper::Rng a(1), b(1), c(2);
  EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(a.next(), c.next());
  paper::Rng r(7);
  double sum = 0, lo = 1e9, hi = -1e9;
  for (int i = 0; i < 100000; ++i) {
    const double v = r.uniform(-kPi<double>, kPi<double>);
    sum += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_NEAR(sum / 100000, 0.0, 0.03);
  EXPECT_GE(lo, -kPi<double>);
  EXPECT_LT(hi, kPi<double>);
  EXPECT_LT(lo, -3.1);
  EXPECT_GT(hi, 3.1);
}

TEST(PaperProtocol, PercentilesInterpolateLikePrctile) {
  std::vector<double> v{5, 1, 4, 2, 3};
  double p[8];
  paper::percentiles(v.data(), v.size(), p);
  EXPECT_DOUBLE_EQ(p[0], 1.0);  // 0th
  EXPECT_DOUBLE_EQ(p[1], 1.2);  // 5th: position 0.2
  EXPECT_DOUBLE_EQ(p[3], 3.0);  // median
  EXPECT_DOUBLE_EQ(p[7], 5.0);  // max
}

TEST(PaperProtocol, EvaluateFindsTheGeneratingJoints) {
  const Arm arm = paperArm<double>();
  paper::Rng rng(1);
  const Options<double> o = paper::protocolOptions<double>(Variant::explicit_2);
  for (int i = 0; i < 1000; ++i) {
    const paper::Sample<double> s = paper::evaluate(arm, paper::randomJoints(rng), o);
    EXPECT_TRUE(s.solved);
    EXPECT_TRUE(s.finite);
    EXPECT_LT(s.max_error, 1e-8);
    EXPECT_LT(s.position_residual, 1e-12);
    EXPECT_LT(s.rotation_residual, 1e-12);
  }
}

TEST(PaperProtocol, ResultLineCarriesEveryFigure) {
  double pct[8] = {0, 1e-16, 2e-16, 3e-16, 4e-16, 5e-16, 6e-16, 7e-16};
  char buf[2048];
  const int n = paper::formatVariant(buf, sizeof buf, "double", Variant::explicit_2, pct, 3e-15, 1e-15, 2e-15, 100, 0, 0,
                                     42.0, "ns");
  ASSERT_GT(n, 0);
  ASSERT_LT(static_cast<std::size_t>(n), sizeof buf);
  const std::string s(buf);
  EXPECT_NE(s.find("RESULT scalar=double variant=explicit-2 samples=100 mean="), std::string::npos);
  // %.17g round-trips a double exactly, so host and target tables compare bit for bit.
  auto field = [&](const char* key) { return std::strtod(s.c_str() + s.find(key) + std::strlen(key), nullptr); };
  EXPECT_EQ(field(" mean="), 3e-15);
  EXPECT_EQ(field(" p99="), 6e-16);
  EXPECT_EQ(field(" rot="), 2e-15);
  EXPECT_NE(s.find("paper PC"), std::string::npos);
}

}  // namespace
}  // namespace ik6r
