#include "ik6r/paper/floor.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ik6r {
namespace {

// The same poses solved in a wider type: what is left is the pose's own rounding in S, so the
// floor of float poses sits at float's rounding and the floor of double poses at double's.
TEST(PaperFloor, IsTheRoundingOfTheNarrowType) {
  const Arm arm = paperArm<double>();
  std::vector<double> buffer(500);
  const paper::Floor f = paper::roundingFloor<float, double>(arm, buffer.size(), 3, true, buffer.data());
  EXPECT_EQ(f.samples, 500u);
  EXPECT_GT(f.mean_error, 1e-8);
  EXPECT_LT(f.mean_error, 1e-5);
  const paper::Floor d = paper::roundingFloor<double, long double>(arm, buffer.size(), 3, true, buffer.data());
  EXPECT_GT(d.mean_error, 1e-17);
  EXPECT_LT(d.mean_error, 1e-13);
  EXPECT_LE(d.percentile[3], d.percentile[6]);
  EXPECT_LE(d.percentile[6], d.percentile[7]);
}

TEST(PaperFloor, LineNamesBothTypesAndTheFigures) {
  paper::Floor f;
  f.samples = 100;
  f.mean_error = 1.5e-15;
  f.percentile[3] = 2e-16;
  f.percentile[6] = 3e-14;
  f.percentile[7] = 4e-12;
  char buf[512];
  const int n = paper::formatFloor(buf, sizeof buf, "double", "long-double", f);
  ASSERT_GT(n, 0);
  ASSERT_LT(static_cast<std::size_t>(n), sizeof buf);
  EXPECT_EQ(std::string(buf).rfind("FLOOR scalar=double solved_in=long-double variant=explicit-2 samples=100 "
                                   "mean=1.500e-15 p50=2.000e-16 p99=3.000e-14 p100=4.000e-12 ",
                                   0),
            0u);
}

}  // namespace
}  // namespace ik6r
