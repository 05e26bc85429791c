#include "ik6r/wire/api.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "ik6r/wire/pose_convert.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

const ArmDescription& paper() {
  static const ArmDescription a = paperArmDescription();
  return a;
}

// "field: message" of the ApiError a parser returned, or "" for a value.
template <class T> std::string errorOf(const Parsed<T>& r) { return r ? "" : r.error().field + ": " + r.error().message; }

// The field an ApiError names for `text` parsed as a pose / joint state.
std::string poseError(const std::string& text) { return errorOf(parsePose(Json::parse(text), "pose")); }
std::string jointsError(const std::string& text) {
  return errorOf(parseJointState(Json::parse(text), "joint_state", paper()));
}
std::string requestError(const std::string& text) { return errorOf(parseRequest(text)); }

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

// A 2-byte text ("\xc3\xa9", é, valid UTF-8) once ended the server: nlohmann's syntax error
// quoted the one byte it had read (\xc3 alone), and serialising the error reply threw.
TEST(ParseRequest, ErrorsAboutClientBytesAlwaysSerialise) {
  for (const std::string& text : {std::string("\xc3\xa9"), std::string("{\"a\":\"\xff\"}"), std::string("\xe9"),
                                 std::string("{\"\xc3\xa9\": tru\xc3"), std::string("{\"a\": \"\xed\xa0\x80\"}")}) {
    const Parsed<Json> r = parseRequest(text);
    ASSERT_FALSE(r) << "accepted " << printable(text);
    const ApiError& e = r.error();
    EXPECT_EQ(e.field, "body");
    EXPECT_EQ(firstInvalidUtf8(e.message), std::string_view::npos) << printable(e.message);
    Json reply = errorJson(e);
    EXPECT_NO_THROW(reply.dump()) << printable(e.message);
  }
  EXPECT_NE(requestError("{\"a\":\"\xff\"}").find("not UTF-8: byte 6 (\\xff)"), std::string::npos);
  EXPECT_EQ(requestError("{\"name\":\"\xc3\xa9\xe2\x82\xac\xf0\x9f\xa4\x96\"}"), "");  // é, €, an emoji
}

TEST(Utf8, FindsTheFirstBadByte) {
  EXPECT_EQ(firstInvalidUtf8(""), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("plain \xc3\xa9 \xe2\x82\xac \xf4\x8f\xbf\xbf"), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("ab\xc3"), 2u);              // truncated
  EXPECT_EQ(firstInvalidUtf8("\xc0\xaf"), 0u);            // overlong
  EXPECT_EQ(firstInvalidUtf8("x\xed\xa0\x80"), 1u);       // a surrogate
  EXPECT_EQ(firstInvalidUtf8("\xf4\x90\x80\x80"), 0u);    // above U+10FFFF
  EXPECT_EQ(firstInvalidUtf8("a\x80"), 1u);               // a continuation byte alone
  EXPECT_EQ(printable("a\xc3\n\"b"), "a\\xc3\\x0a\"b");
  // toWire never throws: a reply that still holds such bytes gets U+FFFD.
  EXPECT_EQ(toWire(Json("\xc3")), "\"\xef\xbf\xbd\"");
}

// Integers are range-checked, never wrapped: 4294967299 read as an int was 3 (branch 3), and an
// INT64_MAX seq poisoned the session's later targets.
TEST(ParseInteger, RefusesWhatItWouldWrapOrTruncate) {
  auto error = [](const char* text, std::int64_t lo, std::int64_t hi) {
    return errorOf(parseInteger(Json::parse(text), "branch", lo, hi));
  };
  EXPECT_EQ(parseInteger(Json::parse("7"), "branch", 0, 7).value(), 7);
  EXPECT_EQ(parseInteger(Json::parse("-3"), "x", -5, 5).value(), -3);
  EXPECT_EQ(error("4294967299", 0, 7), "branch: 4294967299 is outside an integer 0..7");
  EXPECT_EQ(error("18446744073709551615", 0, 7), "branch: 18446744073709551615 is outside an integer 0..7");
  EXPECT_EQ(error("-1", 0, 7), "branch: -1 is outside an integer 0..7");
  EXPECT_EQ(error("2.5", 0, 7), "branch: must be an integer 0..7, not a fraction");
  EXPECT_EQ(error("\"3\"", 0, 7), "branch: must be an integer 0..7, not string");
  EXPECT_EQ(parseInteger(Json::parse("9007199254740991"), "seq", 0, kMaxSeq).value(), kMaxSeq);
  EXPECT_NE(error("9223372036854775807", 0, kMaxSeq), "");
}

TEST(ParseRequest, RefusesAKeyGivenTwice) {
  EXPECT_EQ(requestError(R"({"op":"target","live":false,"live":true})"), "live: key given twice in one object");
  EXPECT_EQ(requestError(R"({"pose":{"position":{"x":1,"x":2}}})"), "x: key given twice in one object");
  // The same key in two different objects is fine.
  EXPECT_EQ(requestError(R"({"a":{"x":1},"b":{"x":2},"c":[{"x":1},{"x":1}]})"), "");
  // The first key given twice is named; a syntax error or an overflow anywhere comes first.
  EXPECT_EQ(requestError(R"({"a":{"b":1,"b":2},"c":1,"c":2})"), "b: key given twice in one object");
  EXPECT_EQ(requestError(R"({"a":1,"a":2,)").substr(0, 19), "body: invalid JSON:");
  EXPECT_EQ(requestError(R"({"a":1,"a":2,"b":1e999})").substr(0, 26), "body: number out of range:");
  // And the tree is the one Json::parse builds.
  const std::string text = R"({"a":[1,-2,3.5,"s",null,true,{"b":[[],{}]}],"c":{"d":18446744073709551615}})";
  EXPECT_EQ(parseRequest(text).value(), Json::parse(text));
}

TEST(ParsePose, AcceptsEachOrientationForm) {
  const Pose<double> q = parsePose(Json::parse(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0.7071068,"z":0,"w":0.7071068}})"), "pose").value();
  const Pose<double> r = parsePose(Json::parse(std::string("{") + kPosition + R"(,"rpy":{"roll":0,"pitch":1.5707963267948966,"yaw":0}})"), "pose").value();
  const Pose<double> m = parsePose(Json::parse(std::string("{") + kPosition + R"(,"matrix":[[0,0,1],[0,1,0],[-1,0,0]]})"), "pose").value();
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
      Json::parse(R"({"name":["joint6","joint5","joint4","joint3","joint2","joint1"],"position":[6,5,4,3,2,1]})"), "js", paper()).value();
  EXPECT_EQ(q, (Joints<double>{1, 2, 3, 4, 5, 6}));
}

// Fault matrix V6: an unknown key at any depth is named, with what the object takes.
TEST(AllowOnly, NamesTheUnknownKeyAtAnyDepth) {
  const std::string q = R"("orientation":{"x":0,"y":0,"z":0,"w":1})";
  EXPECT_EQ(poseError(std::string("{") + kPosition + "," + q + R"(,"frame":"tool"})"),
            "pose.frame: unknown field; known here: position, orientation, rpy, matrix");
  EXPECT_EQ(poseError(R"({"position":{"x":0.6,"y":0.1,"z":0.4,"w":1},)" + q + "}"), "pose.position.w: unknown field; known here: x, y, z");
  EXPECT_EQ(poseError(std::string("{") + kPosition + R"(,"orientation":{"x":0,"y":0,"z":0,"w":1,"W":1}})").substr(0, 20), "pose.orientation.W: ");
  EXPECT_EQ(poseError(std::string("{") + kPosition + R"(,"rpy":{"roll":0,"pitch":0,"yaw":0,"yaw_deg":90}})").substr(0, 18), "pose.rpy.yaw_deg: ");
  EXPECT_EQ(jointsError(R"({"position":[0,1,1,0,0,0],"positon":[0,0,0,0,0,0]})").substr(0, 22), "joint_state.positon: u");
  // sensor_msgs/JointState's other members are taken (and ignored).
  EXPECT_EQ(jointsError(R"({"header":{"frame_id":""},"name":null,"position":[0,1,1,0,0,0],"velocity":[],"effort":[]})"), "");
  const Json o = Json::parse(R"({"variant":"explicit-2","check_limit":false})");
  const Parsed<Options<double>> misspelt = parseIkOptions(&o, "options");
  ASSERT_FALSE(misspelt) << "a misspelt option was taken";
  EXPECT_EQ(misspelt.error().field, "options.check_limit");
  EXPECT_EQ(errorOf(allowOnly(Json::parse(R"({"a":1})"), "", {})), "a: unknown field (this object takes none)");
  EXPECT_TRUE(allowOnly(Json::parse(R"({"a":1,"b":2})"), "", {"b", "a"}));
  // An empty name is still named (as JSON spells it), at the top and below it.
  for (const auto& [field, named] : {std::pair<std::string, std::string>{"", "\"\""}, {"pose", "pose.\"\""}}) {
    const Parsed<void> r = allowOnly(Json::parse(R"({"":true})"), field, {"position"});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field, named);
  }
}

TEST(ParseIkOptions, KnowsTheVariants) {
  const Json o = Json::parse(R"({"variant":"implicit-3","check_limits":false})");
  const Options<double> parsed = parseIkOptions(&o, "options").value();
  EXPECT_EQ(parsed.variant, Variant::implicit_3);
  EXPECT_FALSE(parsed.check_limits);
  const Json bad = Json::parse(R"({"variant":"fast"})");
  EXPECT_EQ(errorOf(parseIkOptions(&bad, "options")), "options.variant: unknown variant \"fast\" (implicit-1..3, explicit-1..3)");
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
    EXPECT_TRUE(allFinite(j));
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
  const Pose<double> back = parsePose(j["pose"], "pose").value();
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
    const JointFrames<double> frames = forwardFrames(d.arm, q);
    Pose<double> f;
    for (std::size_t i = 0; i < 6; ++i) {
      const Json& link = robot["chain"][i];
      Pose<double> step;
      step.p = {link["origin"][0], link["origin"][1], link["origin"][2]};
      step.R = axisRotation(link["axis"], link["direction"].get<double>() * q[i] + link["offset"].get<double>());
      f = f * step;
      if (i < 5) {  // each frame is forwardFrames' (the URDF's meshes ride on them); frame 6 carries the tool
        EXPECT_LT(poseError(f, frames.frame[i + 1]).position, 1e-12) << preset << " frame " << i + 1;
        EXPECT_LT(poseError(f, frames.frame[i + 1]).rotation, 1e-12) << preset << " frame " << i + 1;
      }
    }
    f = f * parsePose(robot["tool"], "tool").value();
    const PoseError<double> e = poseError(f, forward(d.arm, q));
    EXPECT_LT(e.position, 1e-9) << preset;
    EXPECT_LT(e.rotation, 1e-9) << preset;
  }
}

TEST(AllFinite, CatchesNaNBeforeItBecomesNull) {
  Json j = {{"a", {1.0, std::nan("")}}};
  EXPECT_FALSE(allFinite(j));
  EXPECT_FALSE(allFinite(Json{{"b", {{"c", -std::numeric_limits<double>::infinity()}}}}));
  EXPECT_TRUE(allFinite(Json{{"a", 1.0}, {"s", "NaN"}, {"n", nullptr}}));
  EXPECT_EQ(nonFiniteReply().field, "reply");
  EXPECT_EQ(nonFiniteReply().message, "non-finite number in a reply");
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
    const Json parsed = Json::parse(ikReplyText(paper(), a, extra).value());
    EXPECT_EQ(parsed["op"], "ik");
    EXPECT_EQ(parsed["id"], "x\"y");
    EXPECT_EQ(parsed["seq"], 7);
    for (std::size_t s = 0; s < 8; ++s)
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(parsed["solutions"][s]["joint_state"]["position"][i].get<double>(), a.solutions.slot[s].q[i]);
    // The tree (ikReplyJson) is the same reply, and serialises to the same bytes.
    const Json tree = ikReplyJson(paper(), a);
    EXPECT_EQ(Json::parse(ikReplyText(paper(), a).value()), tree);
    EXPECT_EQ(toWire(Json::parse(ikReplyText(paper(), a).value())), toWire(tree));
  }
}

TEST(IkReplyText, RefusesNonFiniteExtras) {
  const IkAnswer a = solveIk(paper(), forward(paper().arm, Joints<double>{0, 1.2, 1.5, 0, 0.4, 0}), {}, {});
  EXPECT_FALSE(ikReplyText(paper(), a, Json{{"solve_us", std::nan("")}}));
  EXPECT_FALSE(ikReplyText(paper(), a, Json{{"extra", {{"deep", {1.0, std::numeric_limits<double>::infinity()}}}}}));
  EXPECT_TRUE(ikReplyText(paper(), a, Json{{"solve_us", 12.5}}));
}

}  // namespace

namespace {

// The field (and message) an ApiError names for a jog message.
std::string jogError(const std::string& text) { return errorOf(parseJog(Json::parse(text), paper())); }
std::string jogField(const std::string& text) {
  const std::string e = jogError(text);
  return e.substr(0, e.find(':'));
}

// The mock board's start pose for the paper arm (0, 90, 90, 0, 45, 0 degrees).
const Joints<double> kMid{0, 1.5707963267948966, 1.5707963267948966, 0, 0.7853981633974483, 0};

Mat3<double> rotZ(double a) { return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}}; }
Mat3<double> rotX(double a) { return {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}}; }

TEST(ParseJog, NamesTheFieldOfEveryMistake) {
  EXPECT_EQ(jogError(R"({"joint_delta":{"position":[0.01,0,0,0,0,0]}})"), "");
  EXPECT_EQ(jogError(R"({"cartesian":{"linear":{"x":0.01,"y":0,"z":0}},"frame":"tool"})"), "");
  EXPECT_EQ(jogError(R"({"cartesian":{"angular":{"x":0,"y":0,"z":-0.05}},"frame":"base"})"), "");
  EXPECT_NE(jogError(R"({"joint_delta":{"position":[0,0,0,0,0,0]},"cartesian":{"linear":{"x":0,"y":0,"z":0}}})")
                .find("cartesian: give exactly one of joint_delta and cartesian"), std::string::npos);
  EXPECT_EQ(jogField(R"({"op":"jog"})"), "joint_delta");
  EXPECT_EQ(jogField(R"({"joint_delta":{"position":[0,0,0]}})"), "joint_delta.position");
  EXPECT_EQ(jogField(R"({"joint_delta":{"position":[0,"0.01",0,0,0,0]}})"), "joint_delta.position[1]");
  EXPECT_EQ(jogField(R"({"joint_delta":[0,0,0,0,0,0]})"), "joint_delta");
  EXPECT_NE(jogError(R"({"joint_delta":{"position":[0,0,0.06,0,0,0]}})").find("joint_delta.position[2]: step 0.06 rad is over the jog limit"),
            std::string::npos);
  EXPECT_EQ(jogField(R"({"joint_delta":{"position":[0,0,0,0,0,-0.051]}})"), "joint_delta.position[5]");
  // Named in another order: the field names the value as the client sent it.
  EXPECT_EQ(jogField(R"({"joint_delta":{"name":["joint6","joint5","joint4","joint3","joint2","joint1"],"position":[0.2,0,0,0,0,0]}})"),
            "joint_delta.position[0]");
  EXPECT_EQ(jogField(R"({"joint_delta":{"position":[0,0,0,0,0,0]},"frame":"tool"})"), "frame");
  EXPECT_EQ(jogField(R"({"cartesian":[0,0,0]})"), "cartesian");
  EXPECT_EQ(jogField(R"({"cartesian":{}})"), "cartesian.linear");
  EXPECT_EQ(jogField(R"({"cartesian":{"linear":{"x":0,"y":0}}})"), "cartesian.linear.z");
  EXPECT_EQ(jogField(R"({"cartesian":{"angular":{"x":0,"y":null,"z":0}}})"), "cartesian.angular.y");
  EXPECT_NE(jogError(R"({"cartesian":{"linear":{"x":0.008,"y":0.008,"z":0}}})").find("cartesian.linear: step of"), std::string::npos);
  EXPECT_EQ(jogField(R"({"cartesian":{"angular":{"x":0,"y":0.06,"z":0}}})"), "cartesian.angular");
  EXPECT_EQ(jogField(R"({"cartesian":{"linear":{"x":0,"y":0,"z":0}},"frame":"world"})"), "frame");
  EXPECT_EQ(jogField(R"({"cartesian":{"linear":{"x":0,"y":0,"z":0}},"frame":1})"), "frame");
  EXPECT_EQ(jogField(R"({"cartesian":{"linear":{"x":0,"y":0,"z":0},"speed":1}})"), "cartesian.speed");
  EXPECT_EQ(jogField(R"({"cartesian":{"angular":{"x":0,"y":0,"z":0,"w":1}}})"), "cartesian.angular.w");
}

TEST(ParseJog, ReadsBothForms) {
  const JogRequest j = parseJog(
      Json::parse(R"({"joint_delta":{"name":["joint6","joint5","joint4","joint3","joint2","joint1"],"position":[0.05,0,0,0,0,-0.01]}})"), paper()).value();
  EXPECT_FALSE(j.cartesian);
  EXPECT_EQ(j.joint_delta, (Joints<double>{-0.01, 0, 0, 0, 0, 0.05}));
  const JogRequest c = parseJog(Json::parse(R"({"cartesian":{"linear":{"x":0.001,"y":-0.002,"z":0.003},"angular":{"x":0.01,"y":0,"z":0}},"frame":"tool"})"), paper()).value();
  EXPECT_TRUE(c.cartesian);
  EXPECT_EQ(c.frame, JogFrame::tool);
  EXPECT_DOUBLE_EQ(c.linear.y, -0.002);
  EXPECT_DOUBLE_EQ(c.angular.x, 0.01);
  EXPECT_EQ(parseJog(Json::parse(R"({"cartesian":{"linear":{"x":0,"y":0,"z":0}}})"), paper())->frame, JogFrame::base);
}

TEST(ApplyJog, JointFormAddsTheDelta) {
  JogRequest j;
  j.joint_delta = {0.05, -0.01, 0, 0, 0, 0.02};
  const JogResult r = applyJog(paper(), j, kMid);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.branch, -1);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(r.q[i], kMid[i] + j.joint_delta[i]);
  EXPECT_LT(poseError(r.pose, forward(paper().arm, r.q)).position, 1e-15);
}

TEST(ApplyJog, CartesianStepsInTheBaseAndTheToolFrame) {
  const Pose<double> now = forward(paper().arm, kMid);
  const int branch = nearestOf(inverse(paper().arm, now, kMid, Options<double>{}), kMid).index;
  struct Case {
    JogFrame frame;
    Vec3<double> v, w;
    Pose<double> expected;
  };
  const Vec3<double> v{0.004, -0.006, 0.005};
  const std::vector<Case> cases = {
      {JogFrame::base, v, {}, {now.R, now.p + v}},
      {JogFrame::tool, v, {}, {now.R, now.p + now.R * v}},
      {JogFrame::base, {}, {0, 0, 0.03}, {rotZ(0.03) * now.R, now.p}},
      {JogFrame::tool, {}, {0.04, 0, 0}, {now.R * rotX(0.04), now.p}},
  };
  for (const auto& c : cases) {
    JogRequest j;
    j.cartesian = true;
    j.frame = c.frame;
    j.linear = c.v;
    j.angular = c.w;
    const JogResult r = applyJog(paper(), j, kMid);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.branch, branch);  // a small step stays on its branch
    const Pose<double> reached = forward(paper().arm, r.q);
    EXPECT_LT(poseError(reached, c.expected).position, 1e-9);
    EXPECT_LT(poseError(reached, c.expected).rotation, 1e-9);
    double step = 0;
    for (std::size_t i = 0; i < 6; ++i) step = std::max(step, std::fabs(r.q[i] - kMid[i]));
    EXPECT_GT(step, 0.0);
    EXPECT_LT(step, 0.1);
  }
}

TEST(ApplyJog, AnchoredIncrementsAddUpAndTheLeadIsBounded) {
  JogRequest j;
  j.cartesian = true;
  j.frame = JogFrame::tool;
  j.linear = {kJogMaxLinear, 0, 0};
  j.angular = {0, 0, 0.01};
  const Pose<double> start = forward(paper().arm, kMid);
  // The commanded joints stay at kMid (the arm lags): the first increment starts there, the
  // second from the first's pose, the third would lead by three increments.
  const JogResult first = applyJog(paper(), j, kMid);
  ASSERT_TRUE(first.ok);
  const JogAnchor a1{first.pose, first.q, first.branch};
  const JogResult second = applyJog(paper(), j, kMid, &a1);
  ASSERT_TRUE(second.ok);
  EXPECT_FALSE(second.saturated);
  Pose<double> twice = start;
  for (int k = 0; k < 2; ++k) {
    twice.p = twice.p + twice.R * j.linear;
    twice.R = twice.R * rotZ(0.01);
  }
  EXPECT_LT(poseError(forward(paper().arm, second.q), twice).position, 1e-9);
  EXPECT_LT(poseError(forward(paper().arm, second.q), twice).rotation, 1e-9);
  const JogAnchor a2{second.pose, second.q, second.branch};
  const JogResult third = applyJog(paper(), j, kMid, &a2);
  EXPECT_TRUE(third.ok);
  EXPECT_TRUE(third.saturated);
  EXPECT_EQ(third.q, second.q);
  EXPECT_EQ(third.branch, second.branch);
  // Once the arm has caught up, the increment is taken again.
  const JogResult caught_up = applyJog(paper(), j, second.q, &a2);
  EXPECT_FALSE(caught_up.saturated);
  EXPECT_NE(caught_up.q, second.q);
  // The joint form ignores an anchor: always commanded + delta.
  JogRequest jd;
  jd.joint_delta = {0.01, 0, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(applyJog(paper(), jd, kMid, &a2).q[0], kMid[0] + 0.01);
}

TEST(ApplyJog, JoggingOutwardStopsAtTheWorkspaceBoundary) {
  JogRequest j;
  j.cartesian = true;
  j.linear = {kJogMaxLinear, 0, 0};
  Joints<double> q = kMid;
  const double x0 = forward(paper().arm, q).p.x;
  int steps = 0;
  for (; steps < 300; ++steps) {
    const JogResult r = applyJog(paper(), j, q);
    if (!r.ok) {
      EXPECT_NE(r.message.find("no valid IK solution"), std::string::npos);
      EXPECT_EQ(r.q, q);  // nothing new to go to
      EXPECT_EQ(r.branch, -1);
      break;
    }
    for (const double v : r.q) ASSERT_TRUE(std::isfinite(v));
    q = r.q;
  }
  EXPECT_LT(steps, 300) << "never reached the boundary";
  EXPECT_GT(steps, 10);
  EXPECT_NEAR(forward(paper().arm, q).p.x - x0, steps * kJogMaxLinear, 1e-6);
}

}  // namespace
