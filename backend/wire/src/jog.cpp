// The WebSocket `jog` op's message and its increment (joint or Cartesian, base or tool frame).
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;

namespace {

// cartesian.linear or .angular: an {x, y, z} no longer than `limit` ("step of 0.02 m is over...").
Parsed<Vec3<double>> jogVector(const Json& cart, const char* key, const std::string& field, double limit,
                               const char* what, const char* unit) {
  const Parsed<Vec3<double>> r = xyzObject(cart[key], field);
  if (!r) return r.error();
  const double n = std::sqrt(dot(*r, *r));
  if (n > limit)
    return ApiError{field, std::string(what) + " of " + fmt(n) + " " + unit + " is over the jog limit of " + fmt(limit) +
                               " " + unit + " per message"};
  return r;
}

// Rodrigues: the rotation by |w| about w / |w| (a series for tiny angles, exact to rounding).
Mat3<double> rotationVector(const Vec3<double>& w) noexcept {
  const double t2 = dot(w, w), t = std::sqrt(t2);
  const double a = t < 1e-4 ? 1.0 - t2 / 6.0 : std::sin(t) / t;
  const double b = t < 1e-4 ? 0.5 - t2 / 24.0 : (1.0 - std::cos(t)) / t2;
  const Mat3<double> K{{{0, -w.z, w.y}, {w.z, 0, -w.x}, {-w.y, w.x, 0}}};
  const Mat3<double> K2 = K * K;
  Mat3<double> R = Mat3<double>::identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R.m[i][j] += a * K.m[i][j] + b * K2.m[i][j];
  return R;
}

}  // namespace

Parsed<JogRequest> parseJog(const Json& msg, const ArmDescription& arm) {
  JogRequest jog;
  const auto jd = msg.find("joint_delta"), cart = msg.find("cartesian"), frame = msg.find("frame");
  const bool has_joint = jd != msg.end() && !jd->is_null(), has_cart = cart != msg.end() && !cart->is_null();
  if (has_joint && has_cart) return ApiError{"cartesian", "give exactly one of joint_delta and cartesian, not both"};
  if (!has_joint && !has_cart) return ApiError{"joint_delta", "missing (or give cartesian)"};
  const bool has_frame = frame != msg.end() && !frame->is_null();
  if (has_joint) {
    if (has_frame) return ApiError{"frame", "only with cartesian (a joint_delta has no frame)"};
    const Parsed<Joints<double>> delta = parseJointState(*jd, "joint_delta", arm);
    if (!delta) return delta.error();
    jog.joint_delta = *delta;
    // Checked in the order given, so that the field names the value the client sent.
    const Json& pos = (*jd)["position"];
    for (std::size_t i = 0; i < 6; ++i) {
      const double d = pos[i].get<double>();
      if (std::fabs(d) > kJogMaxJointStep)
        return ApiError{"joint_delta.position[" + std::to_string(i) + "]",
                        "step " + fmt(d) + " rad is over the jog limit of " + fmt(kJogMaxJointStep) + " rad per message"};
    }
    return jog;
  }
  jog.cartesian = true;
  if (const Parsed<void> object = requireObject(*cart, "cartesian"); !object) return object.error();
  if (const Parsed<void> known = allowOnly(*cart, "cartesian", {"linear", "angular"}); !known) return known.error();
  const bool has_linear = cart->contains("linear") && !(*cart)["linear"].is_null();
  const bool has_angular = cart->contains("angular") && !(*cart)["angular"].is_null();
  if (!has_linear && !has_angular) return ApiError{"cartesian.linear", "missing (give linear, angular or both)"};
  if (has_linear) {
    const Parsed<Vec3<double>> linear = jogVector(*cart, "linear", "cartesian.linear", kJogMaxLinear, "step", "m");
    if (!linear) return linear.error();
    jog.linear = *linear;
  }
  if (has_angular) {
    const Parsed<Vec3<double>> angular = jogVector(*cart, "angular", "cartesian.angular", kJogMaxAngular, "turn", "rad");
    if (!angular) return angular.error();
    jog.angular = *angular;
  }
  if (has_frame) {
    if (!frame->is_string()) return ApiError{"frame", "must be \"base\" or \"tool\""};
    const auto& f = frame->get_ref<const std::string&>();
    if (f == "tool") jog.frame = JogFrame::tool;
    else if (f != "base") return ApiError{"frame", "must be \"base\" or \"tool\", not \"" + f + "\""};
  }
  return jog;
}

JogResult applyJog(const ArmDescription& arm, const JogRequest& jog, const Joints<double>& commanded,
                   const JogAnchor* anchor) {
  JogResult r;
  if (!jog.cartesian) {
    for (std::size_t i = 0; i < 6; ++i) r.q[i] = commanded[i] + jog.joint_delta[i];
    r.pose = forward(arm.arm, r.q);
    return r;
  }
  const Pose<double> base = anchor ? anchor->pose : forward(arm.arm, commanded);
  const Mat3<double> turn = rotationVector(jog.angular);
  if (jog.frame == JogFrame::tool) {
    r.pose.p = base.p + base.R * jog.linear;
    r.pose.R = base.R * turn;
  } else {
    r.pose.p = base.p + jog.linear;
    r.pose.R = turn * base.R;
  }
  if (anchor) {
    const PoseError<double> lead = poseError(forward(arm.arm, commanded), r.pose);
    if (!(lead.position <= kJogMaxLeadLinear && lead.rotation <= kJogMaxLeadAngular)) {
      r.pose = anchor->pose;
      r.q = anchor->q;
      r.branch = anchor->branch;
      r.saturated = true;
      return r;
    }
  }
  const Joints<double>& seed = anchor ? anchor->q : commanded;
  const IkAnswer answer = solveIk(arm, r.pose, seed, Options<double>{});
  r.ok = usable(answer);
  r.branch = r.ok ? answer.best.index : -1;
  r.q = r.ok ? answer.best.solution.q : seed;
  if (!r.ok)
    r.message = std::string("no valid IK solution for the jogged pose (best slot: ") +
                (answer.best.index >= 0 ? to_string(answer.best.status) : "none") + ")";
  return r;
}

}  // namespace ik6r::server
