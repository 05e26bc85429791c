// The real ik6r-server process over real HTTP: its /ik and /fk answers equal the solver's.
#include <httplib.h>

#include <random>

#include <gtest/gtest.h>

#include "ik6r/wire/api.hpp"
#include "ik6r/server/child_process.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

class ServerProcess : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string line;
    server_ = new ChildProcess(ChildProcess::start({IK6R_SERVER_PATH, "--serial", "none", "--port", "0"},
                                                   std::chrono::seconds(60), line));
    const auto colon = line.rfind(':');
    ASSERT_NE(colon, std::string::npos) << line;
    port_ = std::stoi(line.substr(colon + 1));
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static Json post(httplib::Client& c, const char* path, const Json& body, int expect = 200) {
    auto res = c.Post(path, body.dump(), "application/json");
    EXPECT_TRUE(res) << "no reply from " << path;
    if (!res) return {};
    EXPECT_EQ(res->status, expect) << res->body;
    return Json::parse(res->body);
  }
  static ChildProcess* server_;
  static int port_;
};
ChildProcess* ServerProcess::server_ = nullptr;
int ServerProcess::port_ = 0;

TEST_F(ServerProcess, IkAndFkEqualTheSolver) {
  httplib::Client c("127.0.0.1", port_);
  c.set_read_timeout(30, 0);
  const ArmDescription arm = paperArmDescription();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    Joints<double> q{};
    for (std::size_t i = 0; i < 6; ++i) q[i] = arm.arm.lower[i] + u(rng) * (arm.arm.upper[i] - arm.arm.lower[i]);
    const Json fk = post(c, n % 2 ? "/fk" : "/api/v1/fk", {{"joint_state", {{"position", q}}}});
    const Pose<double> expected = forward(arm.arm, q);
    const Pose<double> got = parsePose(fk["pose"], "pose").value();
    EXPECT_LT(poseError(got, expected).position, 1e-12);
    EXPECT_LT(poseError(got, expected).rotation, 1e-9);

    Joints<double> seed{};
    for (std::size_t i = 0; i < 6; ++i) seed[i] = arm.arm.lower[i] + u(rng) * (arm.arm.upper[i] - arm.arm.lower[i]);
    // The pose goes over the wire as a matrix so both sides solve the very same rotation.
    Json matrix = Json::array();
    for (int r = 0; r < 3; ++r) matrix.push_back({expected.R.m[r][0], expected.R.m[r][1], expected.R.m[r][2]});
    const Json pose = {{"position", {{"x", expected.p.x}, {"y", expected.p.y}, {"z", expected.p.z}}}, {"matrix", matrix}};
    const Json ik = post(c, n % 2 ? "/ik" : "/api/v1/ik", {{"pose", pose}, {"seed", {{"position", seed}}}});
    const Solutions<double> sol = inverse(arm.arm, expected, seed, Options<double>{});
    const Nearest<double> best = nearest(arm.arm, expected, seed, Options<double>{});
    ASSERT_EQ(ik["solutions"].size(), 8u);
    EXPECT_EQ(ik["best_index"].get<int>(), best.index);
    EXPECT_EQ(ik["error_code"]["name"], best.status == Status::ok ? "SUCCESS" : "NO_IK_SOLUTION");
    for (std::size_t s = 0; s < 8; ++s) {
      EXPECT_EQ(ik["solutions"][s]["status"], to_string(sol.slot[s].status));
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(ik["solutions"][s]["joint_state"]["position"][i].get<double>(), sol.slot[s].q[i]) << "slot " << s;
    }
  }
}

TEST_F(ServerProcess, VariantsAreHonoured) {
  httplib::Client c("127.0.0.1", port_);
  const ArmDescription arm = paperArmDescription();
  const Joints<double> q{0.2, 1.0, 1.4, 0.3, 0.5, -0.2};
  const Pose<double> p = forward(arm.arm, q);
  Json matrix = Json::array();
  for (int r = 0; r < 3; ++r) matrix.push_back({p.R.m[r][0], p.R.m[r][1], p.R.m[r][2]});
  const Json pose = {{"position", {{"x", p.p.x}, {"y", p.p.y}, {"z", p.p.z}}}, {"matrix", matrix}};
  for (const Variant v : {Variant::implicit_1, Variant::explicit_3}) {
    Options<double> o;
    o.variant = v;
    const Json ik = post(c, "/api/v1/ik", {{"pose", pose}, {"options", {{"variant", to_string(v)}}}});
    const Solutions<double> sol = inverse(arm.arm, p, Joints<double>{}, o);
    for (std::size_t s = 0; s < 8; ++s)
      for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(ik["solutions"][s]["joint_state"]["position"][i].get<double>(), sol.slot[s].q[i]);
  }
}

}  // namespace
