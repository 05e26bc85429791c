#include "ik6r/server/api.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ik6r/server/pose_convert.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

const ArmDescription& paper() {
  static const ArmDescription a = paperArmDescription();
  return a;
}

// The field an ApiError names for `text` parsed as a pose / joint state.
std::string poseError(const std::string& text) {
  try {
    parsePose(Json::parse(text), "pose");
  } catch (const ApiError& e) {
    return e.field() + ": " + e.what();
  }
  return "";
}
std::string jointsError(const std::string& text) {
  try {
    parseJointState(Json::parse(text), "joint_state", paper());
  } catch (const ApiError& e) {
    return e.field() + ": " + e.what();
  }
  return "";
}
std::string requestError(const std::string& text) {
  try {
    parseRequest(text);
  } catch (const ApiError& e) {
    return e.field() + ": " + e.what();
  }
  return "";
}

constexpr const char* kPosition = R"("position":{"x":0.6,"y":0.1,"z":0.4})";

TEST(ParseRequest, RefusesWhatIsNotAFiniteJsonObject) {
  EXPECT_NE(requestError(R"({"a": NaN})").find("body: invalid JSON"), std::string::npos);
  EXPECT_NE(requestError(R"({"a": Infinity})").find("body"), std::string::npos);
  EXPECT_NE(requestError(R"({"a": 1e400})").find("body: number out of range"), std::string::npos);
  EXPECT_NE(requestError("[1,2]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(requestError("").find("body"), std::string::npos);
  EXPECT_EQ(requestError(R"({"s": "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["})"), "");  // brackets in strings do not count
  std::string deep(100000, '[');
  EXPECT_NE(requestError("{\"a\":" + deep).find("nested deeper"), std::string::npos);
}

TEST(ParsePose, AcceptsEachOrientationForm) {
  const Pose<double> q = parsePose(Json::parse(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}})"), "pose");
  const Pose<double> r = parsePose(Json::parse(std::string("{") + kPosition + R"(,"rpy":{"roll":0,"pitch":1.5707963267948966,"yaw":0}})"), "pose");
  const Pose<double> m = parsePose(Json::parse(std::string("{") + kPosition + R"(,"matrix":[[0,0,1],[0,1,0],[-1,0,0]]})"), "pose");
  EXPECT_DOUBLE_EQ(q.p.x, 0.6);
  EXPECT_LT(poseError(q, r).rotation, 1e-6);
  EXPECT_LT(poseError(q, m).rotation, 1e-6);
}

TEST(ParsePose, NamesTheFieldOfEveryMistake) {
  EXPECT_EQ(poseError(R"({"orientation":{"x":0,"y":0,"z":0,"w":1}})"), "pose.position: missing");
  EXPECT_EQ(poseError(std::string("{") + kPosition + "}").substr(0, 16), "pose.orientation");
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0,"z":0,"w":2}})").find("pose.orientation: "), std::string::npos);
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0,"z":0}})").find("pose.orientation.w"), std::string::npos);
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0,"z":0,"w":"1"}})").find("must be a number"), std::string::npos);
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0,"z":0,"w":1},"rpy":{"roll":0,"pitch":0,"yaw":0}})").find("exactly one"), std::string::npos);
  // A mirror (det -1) and a non-orthonormal matrix.
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"matrix":[[1,0,0],[0,1,0],[0,0,-1]]})").find("pose.matrix: "), std::string::npos);
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"matrix":[[2,0,0],[0,2,0],[0,0,2]]})").find("pose.matrix: "), std::string::npos);
  EXPECT_NE(poseError(std::string("{") + kPosition + R"(,"matrix":[[1,0,0],[0,1,0]]})").find("pose.matrix"), std::string::npos);
  EXPECT_NE(poseError(R"({"position":{"x":1e300,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}})").find("outside any workspace"), std::string::npos);
  EXPECT_NE(poseError(R"({"position":[0,0,0],"orientation":{"x":0,"y":0,"z":0,"w":1}})").find("pose.position: must be an object"), std::string::npos);
}

TEST(ParseJointState, ChecksCountNamesAndValues) {
  EXPECT_EQ(jointsError(R"({"position":[0,1,1,0,0,0]})"), "");
  EXPECT_NE(jointsError(R"({"position":[0,1,1,0,0]})").find("joint_state.position: must have 6 values"), std::string::npos);
  EXPECT_NE(jointsError(R"({"position":[0,1,1,0,0,null]})").find("joint_state.position[5]"), std::string::npos);
  EXPECT_NE(jointsError(R"({"position":[0,1,1,0,0,1e308]})").find("not plausible"), std::string::npos);
  EXPECT_NE(jointsError(R"({"name":["a","b","c","d","e","f"],"position":[0,1,1,0,0,0]})").find("unknown joint"), std::string::npos);
  EXPECT_NE(jointsError(R"({"name":["joint1","joint1","joint3","joint4","joint5","joint6"],"position":[0,1,1,0,0,0]})").find("given twice"), std::string::npos);
  // Names in another order reorder the values.
  const Joints<double> q = parseJointState(
      Json::parse(R"({"name":["joint6","joint5","joint4","joint3","joint2","joint1"],"position":[6,5,4,3,2,1]})"), "js", paper());
  EXPECT_EQ(q, (Joints<double>{1, 2, 3, 4, 5, 6}));
}

TEST(ParseIkOptions, KnowsTheVariants) {
  const Json o = Json::parse(R"({"variant":"implicit-3","check_limits":false})");
  const Options<double> parsed = parseIkOptions(&o, "options");
  EXPECT_EQ(parsed.variant, Variant::implicit_3);
  EXPECT_FALSE(parsed.check_limits);
  const Json bad = Json::parse(R"({"variant":"fast"})");
  EXPECT_THROW(parseIkOptions(&bad, "options"), ApiError);
}

TEST(IkReply, MatchesTheSolverSlotForSlot) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Arm& arm = paper().arm;
  for (int n = 0; n < 200; ++n) {
    Joints<double> q{};
    for (std::size_t i = 0; i < 6; ++i) q[i] = arm.lower[i] + u(rng) * (arm.upper[i] - arm.lower[i]);
    const Pose<double> pose = forward(arm, q);
    const Joints<double> seed{};
    const IkAnswer a = solveIk(paper(), pose, seed, {});
    const Solutions<double> expected = inverse(arm, pose, seed, Options<double>{});
    const Nearest<double> best = nearest(arm, pose, seed, Options<double>{});
    const Json j = ikReplyJson(paper(), a);
    ASSERT_EQ(j["solutions"].size(), 8u);
    EXPECT_EQ(j["best_index"].get<int>(), best.index);
    for (std::size_t s = 0; s < 8; ++s) {
      const Json& slot = j["solutions"][s];
      EXPECT_EQ(slot["index"].get<std::size_t>(), s);
      EXPECT_EQ(slot["status"].get<std::string>(), to_string(expected.slot[s].status));
      EXPECT_EQ(slot["valid"].get<bool>(), expected.slot[s].valid());
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(slot["joint_state"]["position"][i].get<double>(), expected.slot[s].q[i]);
    }
    EXPECT_NO_THROW(requireFinite(j));
  }
}

TEST(IkReply, BranchNamesFollowTheSlotOrder) {
  const IkAnswer a = solveIk(paper(), forward(paper().arm, Joints<double>{0, 1.2, 1.5, 0, 0.4, 0}), {}, {});
  const Json j = ikReplyJson(paper(), a);
  EXPECT_EQ(j["solutions"][0]["branch"], Json::parse(R"({"shoulder":"front","elbow":"up","wrist":"noflip"})"));
  EXPECT_EQ(j["solutions"][7]["branch"], Json::parse(R"({"shoulder":"back","elbow":"down","wrist":"flip"})"));
  EXPECT_EQ(j["solutions"][5]["branch"], Json::parse(R"({"shoulder":"back","elbow":"up","wrist":"flip"})"));
}

TEST(IkReply, OutsideTheWorkspaceIsAnAnswerWithAnApproximation) {
  Pose<double> far;
  far.p = {3.0, 0.0, 0.5};
  const Json j = ikReplyJson(paper(), solveIk(paper(), far, {}, {}));
  EXPECT_EQ(j["error_code"]["name"], "NO_IK_SOLUTION");
  EXPECT_FALSE(j["workspace"]["reachable"].get<bool>());
  EXPECT_LT(j["workspace"]["margin"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("approximate_pose"));
  bool outside = false;
  for (const auto& w : j["warnings"]) outside = outside || w["code"] == "OUTSIDE_WORKSPACE";
  EXPECT_TRUE(outside);
}

TEST(FkReply, PoseFramesAndDistances) {
  const Joints<double> q{0.1, 1.2, 1.5, 0.2, 0.4, -0.3};
  const Json j = fkReplyJson(paper(), q);
  const Pose<double> p = forward(paper().arm, q);
  EXPECT_DOUBLE_EQ(j["pose"]["position"]["x"].get<double>(), p.p.x);
  EXPECT_EQ(j["frames"].size(), 7u);
  EXPECT_GT(j["manipulability"].get<double>(), 0.0);
  EXPECT_NEAR(j["singularity"]["wrist"].get<double>(), std::fabs(std::sin(paper().arm.toModel(4, q[4]))), 1e-9);
  const Pose<double> back = parsePose(j["pose"], "pose");
  EXPECT_LT(poseError(back, p).rotation, 1e-12);
}

Mat3<double> axisRotation(const Json& axis, double angle) {
  const double x = axis[0], y = axis[1], z = axis[2];
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return Mat3<double>{{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
                       {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
                       {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}

TEST(RobotJson, TheChainReproducesForwardKinematics) {
  for (const char* preset : {"paper", "kuka-kr6-r700", "abb-irb2400"}) {
    const ArmDescription d = presetArmDescription(preset);
    const Json robot = robotJson(d);
    ASSERT_EQ(robot["chain"].size(), 6u);
    const Joints<double> q{0.3, -0.2, 0.4, 0.5, -0.6, 0.7};
    Pose<double> f;
    for (std::size_t i = 0; i < 6; ++i) {
      const Json& link = robot["chain"][i];
      Pose<double> step;
      step.p = {link["origin"][0], link["origin"][1], link["origin"][2]};
      step.R = axisRotation(link["axis"], link["direction"].get<double>() * q[i] + link["offset"].get<double>());
      f = f * step;
    }
    f = f * parsePose(robot["tool"], "tool");
    const PoseError<double> e = poseError(f, forward(d.arm, q));
    EXPECT_LT(e.position, 1e-9) << preset;
    EXPECT_LT(e.rotation, 1e-9) << preset;
  }
}

TEST(RequireFinite, CatchesNaNBeforeItBecomesNull) {
  Json j = {{"a", {1.0, std::nan("")}}};
  EXPECT_THROW(requireFinite(j), std::logic_error);
  EXPECT_NO_THROW(requireFinite(Json{{"a", 1.0}}));
}

}  // namespace

namespace {

TEST(IkReplyText, ParsesToTheSameValuesAsTheTreeAndRoundTripsDoubles) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    Pose<double> pose = forward(paper().arm, Joints<double>{u(rng), 1 + u(rng), 1.5 + u(rng), u(rng), u(rng), u(rng)});
    if (n % 10 == 0) pose.p = {2.0 + u(rng), u(rng), u(rng)};  // outside: approximate_pose, warnings
    const IkAnswer a = solveIk(paper(), pose, Joints<double>{0, 1.2, 1.5, 0, 0.4, 0}, {});
    const Json extra = {{"op", "ik"}, {"id", "x\"y"}, {"seq", 7}};
    const Json parsed = Json::parse(ikReplyText(paper(), a, extra));
    EXPECT_EQ(parsed["op"], "ik");
    EXPECT_EQ(parsed["id"], "x\"y");
    EXPECT_EQ(parsed["seq"], 7);
    for (std::size_t s = 0; s < 8; ++s)
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(parsed["solutions"][s]["joint_state"]["position"][i].get<double>(), a.solutions.slot[s].q[i]);
  }
}

TEST(IkReplyText, RefusesNonFiniteExtras) {
  const IkAnswer a = solveIk(paper(), forward(paper().arm, Joints<double>{0, 1.2, 1.5, 0, 0.4, 0}), {}, {});
  EXPECT_THROW(ikReplyText(paper(), a, Json{{"solve_us", std::nan("")}}), std::logic_error);
}

}  // namespace
