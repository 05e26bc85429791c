#include "ik6r/status.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace ik6r {
namespace {

TEST(Status, EveryValueHasADistinctName) {
  std::set<std::string> names;
  for (Status s : {Status::ok, Status::approximate, Status::joint_limit, Status::unreachable, Status::singular,
                   Status::invalid_pose, Status::invalid_seed})
    names.insert(to_string(s));
  EXPECT_EQ(names.size(), 7u);
  EXPECT_STREQ(to_string(Status::ok), "ok");
  EXPECT_EQ(names.count("unknown"), 0u);
}

}  // namespace
}  // namespace ik6r
