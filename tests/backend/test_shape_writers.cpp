#include "ik6r/wire/shape_writers.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "ik6r/forward.hpp"
#include "ik6r/wire/api.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

constexpr Joints<double> kQ{0.2, 1.3, 1.7, 0.4, 0.6, -0.3};

// The streamed text of one writer call, parsed, and the tree of the same call.
template <class F> std::pair<Json, Json> bothSinks(F&& write) {
  JsonWriter text;
  write(text);
  return {Json::parse(text.str()), treeOf(write)};
}

TEST(JsonWriter, NumbersRoundTripAndTextIsEscaped) {
  JsonWriter w;
  const double third = 1.0 / 3.0, tiny = 5e-324;
  w.beginObject().key("a").value(third).key("b").value(tiny).key("c").value(2.0).key("d").value(-7);
  w.key("e\"").value(std::string_view("tab\there \"q\" \\ \x01")).key("f").beginArray().value(true).null().endArray();
  w.key("g").beginObject().endObject().endObject();
  const Json j = Json::parse(w.str());
  EXPECT_EQ(j["a"].get<double>(), third);  // exactly: the shortest round-trip form
  EXPECT_EQ(j["b"].get<double>(), tiny);
  EXPECT_TRUE(j["c"].is_number_float());  // "2.0", as nlohmann writes it
  EXPECT_NE(w.str().find("\"c\":2.0"), std::string::npos);
  EXPECT_EQ(j["d"], -7);
  EXPECT_EQ(j["e\""], "tab\there \"q\" \\ \x01");
  EXPECT_EQ(j["f"], (Json{true, nullptr}));
  EXPECT_EQ(j["g"], Json::object());
}

TEST(JsonWriter, ANonFiniteNumberMarksTheText) {
  JsonWriter w;
  w.beginArray().value(1.5);
  EXPECT_TRUE(w.allFinite());
  w.value(std::numeric_limits<double>::quiet_NaN()).value(2.0);
  EXPECT_FALSE(w.allFinite());  // and stays so
  w.value(-std::numeric_limits<double>::infinity()).endArray();
  EXPECT_FALSE(w.allFinite());
  EXPECT_EQ(w.str(), "[1.5,null,2.0,null]");  // still JSON, never "nan" or "inf"
}

TEST(JsonTreeWriter, BuildsNestedValuesAndKeepsANonFiniteNumberForAllFinite) {
  JsonTreeWriter t;
  t.beginObject().key("list").beginArray().beginObject().key("x").value(1.5).endObject().value("s").endArray();
  t.key("bad").value(std::nan("")).endObject();
  const Json j = t.take();
  EXPECT_EQ(j["list"][0]["x"], 1.5);
  EXPECT_EQ(j["list"][1], "s");
  EXPECT_FALSE(allFinite(j));
}

TEST(ShapeWriters, BothSinksWriteTheSameValue) {
  const ArmDescription arm = paperArmDescription();
  const Pose<double> pose = forward(arm.arm, kQ);
  const IkAnswer a = solveIk(arm, pose, kQ, {});
  const auto same = [](const std::pair<Json, Json>& p) { EXPECT_EQ(p.first, p.second) << p.first << "\n" << p.second; };
  same(bothSinks([&](auto& w) { writePose(w, pose); }));
  same(bothSinks([&](auto& w) { writeRpy(w, pose); }));
  same(bothSinks([&](auto& w) { writeJointState(w, arm, kQ); }));
  same(bothSinks([&](auto& w) { writeErrorCode(w, kSuccess.val, kSuccess.name, ""); }));
  same(bothSinks([&](auto& w) { writeWarning(w, "JOINT_LIMIT", "joint2 outside its limits", std::nullopt, 2); }));
  same(bothSinks([&](auto& w) { writeWorkspace(w, -0.25); }));
  EXPECT_EQ(treeOf([&](auto& w) { writeWorkspace(w, -0.25); }), (Json{{"reachable", false}, {"margin", -0.25}}));
  EXPECT_EQ(treeOf([&](auto& w) { writeWorkspace(w, std::nan("")); }), (Json{{"reachable", true}, {"margin", 0.0}}));
  for (int i = 0; i < 8; ++i) {
    same(bothSinks([&](auto& w) { writeBranch(w, i); }));
    same(bothSinks([&](auto& w) { writeSolution(w, arm, a.solutions.slot[std::size_t(i)], i, kQ); }));
  }
}

TEST(ShapeWriters, PoseAndJointStateAreTheWireShapes) {
  const ArmDescription arm = paperArmDescription();
  const Pose<double> pose = forward(arm.arm, kQ);
  const Json p = poseJson(pose);
  const server::Quaternion q = toQuaternion(pose.R);
  EXPECT_EQ(p, (Json{{"position", {{"x", pose.p.x}, {"y", pose.p.y}, {"z", pose.p.z}}},
                     {"orientation", {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}}}));
  EXPECT_EQ(jointStateJson(arm, kQ), (Json{{"name", arm.joint_names}, {"position", kQ}}));
  EXPECT_EQ(errorCodeJson(kNoIkSolution, "m"), (Json{{"val", -31}, {"name", "NO_IK_SOLUTION"}, {"message", "m"}}));
  // A value that is not finite is written as null, not dropped.
  EXPECT_EQ(warningJson("X", "m", std::nan("")), (Json{{"code", "X"}, {"message", "m"}, {"value", nullptr}, {"joint", nullptr}}));
}

TEST(ShapeWriters, ASolutionWithANonFiniteJointIsUnreachableWithTheSeed) {
  const ArmDescription arm = paperArmDescription();
  const IkAnswer a = solveIk(arm, forward(arm.arm, kQ), kQ, {});
  const int best = a.best.index;
  ASSERT_GE(best, 0);
  const Json good = treeOf([&](auto& w) { writeSolution(w, arm, a.solutions.slot[std::size_t(best)], best, kQ); });
  EXPECT_TRUE(good["valid"]);
  EXPECT_EQ(good["status"], "ok");
  EXPECT_TRUE(good["reasons"].empty());
  EXPECT_NEAR(good["distance_from_seed"].get<double>(), 0.0, 1e-9);
  Slot<double> broken = a.solutions.slot[std::size_t(best)];
  broken.q[2] = std::numeric_limits<double>::infinity();
  broken.distance.wrist = std::nan("");
  JsonWriter w;  // the streamed writer would mark a non-finite number: none is written
  writeSolution(w, arm, broken, best, kQ);
  EXPECT_TRUE(w.allFinite());
  const Json j = Json::parse(w.str());
  EXPECT_FALSE(j["valid"]);
  EXPECT_EQ(j["status"], "unreachable");
  EXPECT_EQ(j["reasons"], (Json{"NON_FINITE_RESULT"}));
  EXPECT_EQ(j["joint_state"]["position"], Json(kQ));
  EXPECT_EQ(j["distance_from_seed"], 0.0);
  EXPECT_EQ(j["singularity"], (Json{{"shoulder", 0.0}, {"elbow", 0.0}, {"wrist", 0.0}}));
}

TEST(ShapeWriters, SingularityWarningsCarryThePrefix) {
  const ArmDescription arm = paperArmDescription();
  const Json w = measuredArmWarnings(arm, {0, 1.2, 1.5, 0, 0, 0});  // q5 = 0
  ASSERT_FALSE(w.empty());
  for (const Json& x : w) EXPECT_EQ(x["message"].get<std::string>().rfind("measured arm: ", 0), 0u) << x;
  const Json fk = fkReplyJson(arm, {0, 1.2, 1.5, 0, 0, 0});
  ASSERT_EQ(fk["warnings"].size(), w.size());
  EXPECT_EQ("measured arm: " + fk["warnings"][0]["message"].get<std::string>(), w[0]["message"]);
}

}  // namespace
