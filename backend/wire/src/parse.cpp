// The parsers of the request shapes: Pose (quaternion, RPY or matrix), JointState, IK options,
// the /ik body; and the one IK solve every route shares.
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/wire/pose_forms.hpp"
#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;
namespace {

Mat3<double> parseMatrix(const Json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw ApiError(field, "must be an array of 3 rows");
  Mat3<double> R{};
  for (std::size_t r = 0; r < 3; ++r) {
    const std::string rf = field + "[" + std::to_string(r) + "]";
    if (!j[r].is_array() || j[r].size() != 3) throw ApiError(rf, "must be an array of 3 numbers");
    for (std::size_t c = 0; c < 3; ++c) R.m[r][c] = number(j[r][c], rf + "[" + std::to_string(c) + "]");
  }
  return R;
}

}  // namespace

Pose<double> parsePose(const Json& j, const std::string& field) {
  requireObject(j, field);
  allowOnly(j, field, {"position", "orientation", "rpy", "matrix"});
  PoseForms forms;
  const Json& p = member(j, "position", field);
  const std::string pf = field + ".position";
  requireXyz(p, pf);
  forms.position = {numberMember(p, "x", pf), numberMember(p, "y", pf), numberMember(p, "z", pf)};
  if (const auto o = j.find("orientation"); o != j.end()) {
    const std::string of = field + ".orientation";
    requireObject(*o, of);
    allowOnly(*o, of, {"x", "y", "z", "w"});
    forms.quaternion = Quaternion{numberMember(*o, "x", of), numberMember(*o, "y", of), numberMember(*o, "z", of),
                                  numberMember(*o, "w", of)};
  }
  if (const auto r = j.find("rpy"); r != j.end()) {
    const std::string rf = field + ".rpy";
    requireObject(*r, rf);
    allowOnly(*r, rf, {"roll", "pitch", "yaw"});
    forms.rpy = Rpy{numberMember(*r, "roll", rf), numberMember(*r, "pitch", rf), numberMember(*r, "yaw", rf)};
  }
  if (const auto m = j.find("matrix"); m != j.end()) forms.matrix = parseMatrix(*m, field + ".matrix");
  PoseResult r = poseFromForms(forms, kWirePoseFormNames);
  if (!r.ok()) {
    switch (r.input) {
      case PoseInput::pose: throw ApiError(field, r.message);
      case PoseInput::position: throw ApiError(pf, r.message);
      case PoseInput::quaternion: throw ApiError(field + ".orientation", r.message);
      case PoseInput::rpy: throw ApiError(field + ".rpy", r.message);
      case PoseInput::matrix: throw ApiError(field + ".matrix", r.message);
    }
  }
  return r.pose;
}

Joints<double> parseJointState(const Json& j, const std::string& field, const ArmDescription& arm) {
  requireObject(j, field);
  allowOnly(j, field, {"position", "name", "header", "velocity", "effort"});
  const Json& pos = member(j, "position", field);
  const std::string pf = field + ".position";
  if (!pos.is_array()) throw ApiError(pf, std::string("must be an array, not ") + pos.type_name());
  if (pos.size() != 6) throw ApiError(pf, "must have 6 values, not " + std::to_string(pos.size()));
  Joints<double> given{};
  for (std::size_t i = 0; i < 6; ++i) {
    given[i] = number(pos[i], pf + "[" + std::to_string(i) + "]");
    if (std::fabs(given[i]) > kMaxJointMagnitude)
      throw ApiError(pf + "[" + std::to_string(i) + "]", "joint value " + fmt(given[i]) + " rad is not plausible");
  }
  const auto names = j.find("name");
  if (names == j.end() || names->is_null()) return given;
  const std::string nf = field + ".name";
  if (!names->is_array() || names->size() != 6) throw ApiError(nf, "must be an array of the arm's 6 joint names");
  Joints<double> q{};
  std::array<bool, 6> seen{};
  for (std::size_t i = 0; i < 6; ++i) {
    const Json& n = (*names)[i];
    if (!n.is_string()) throw ApiError(nf + "[" + std::to_string(i) + "]", "must be a string");
    const auto& s = n.get_ref<const std::string&>();
    const auto it = std::find(arm.joint_names.begin(), arm.joint_names.end(), s);
    if (it == arm.joint_names.end()) throw ApiError(nf + "[" + std::to_string(i) + "]", "unknown joint \"" + s + "\"");
    const auto k = static_cast<std::size_t>(it - arm.joint_names.begin());
    if (seen[k]) throw ApiError(nf + "[" + std::to_string(i) + "]", "joint \"" + s + "\" given twice");
    seen[k] = true;
    q[k] = given[i];
  }
  return q;
}

Options<double> parseIkOptions(const Json* j, const std::string& field) {
  Options<double> o;
  if (j == nullptr || j->is_null()) return o;
  requireObject(*j, field);
  allowOnly(*j, field, {"variant", "check_limits"});
  if (const auto v = j->find("variant"); v != j->end()) {
    if (!v->is_string()) throw ApiError(field + ".variant", "must be a string");
    const auto& s = v->get_ref<const std::string&>();
    bool found = false;
    for (const Variant c : kVariants)
      if (s == to_string(c)) {
        o.variant = c;
        found = true;
      }
    if (!found) throw ApiError(field + ".variant", "unknown variant \"" + s + "\" (implicit-1..3, explicit-1..3)");
  }
  if (const auto v = j->find("check_limits"); v != j->end()) {
    if (!v->is_boolean()) throw ApiError(field + ".check_limits", "must be true or false");
    o.check_limits = v->get<bool>();
  }
  return o;
}

IkRequest parseIkRequest(const Json& body, const ArmDescription& arm) {
  allowOnly(body, "", {"pose", "seed", "options"});
  IkRequest r;
  const auto p = body.find("pose");
  if (p == body.end() || p->is_null()) throw ApiError("pose", "missing");
  r.pose = parsePose(*p, "pose");
  if (const auto s = body.find("seed"); s != body.end() && !s->is_null()) r.seed = parseJointState(*s, "seed", arm);
  const auto o = body.find("options");
  r.options = parseIkOptions(o == body.end() ? nullptr : &*o, "options");
  return r;
}

IkAnswer solveIk(const ArmDescription& arm, const Pose<double>& pose, const Joints<double>& seed,
                 const Options<double>& options) noexcept {
  IkAnswer a;
  a.seed = seed;
  a.solutions = inverse(arm.arm, pose, seed, options);
  // The solver's pick (paper section 6.2) from the slots just solved: one solve, and the best
  // index is a slot of this reply by construction.
  a.best = nearest(a.solutions, seed, options);
  return a;
}

bool usable(const IkAnswer& answer) noexcept {
  return answer.best.index >= 0 && answer.best.status == Status::ok && finiteJoints(answer.best.solution.q);
}

}  // namespace ik6r::server
