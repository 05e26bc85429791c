// The parsers of the request shapes: Pose (quaternion, RPY or matrix), JointState, IK options,
// the /ik body; and the one IK solve every route shares.
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "ik6r/wire/pose_forms.hpp"
#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;
namespace {

constexpr std::array<std::string_view, 4> kQuaternionKeys{"x", "y", "z", "w"};
constexpr std::array<std::string_view, 3> kRpyKeys{"roll", "pitch", "yaw"};

Parsed<Mat3<double>> parseMatrix(const Json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) return ApiError{field, "must be an array of 3 rows"};
  Mat3<double> R{};
  for (std::size_t r = 0; r < 3; ++r) {
    const std::string rf = field + "[" + std::to_string(r) + "]";
    if (!j[r].is_array() || j[r].size() != 3) return ApiError{rf, "must be an array of 3 numbers"};
    for (std::size_t c = 0; c < 3; ++c) {
      const Parsed<double> v = number(j[r][c], rf + "[" + std::to_string(c) + "]");
      if (!v) return v.error();
      R.m[r][c] = *v;
    }
  }
  return R;
}

// The field a failed poseFromForms names.
std::string poseInputField(PoseInput input, const std::string& field) {
  switch (input) {
    case PoseInput::pose: break;
    case PoseInput::position: return field + ".position";
    case PoseInput::quaternion: return field + ".orientation";
    case PoseInput::rpy: return field + ".rpy";
    case PoseInput::matrix: return field + ".matrix";
  }
  return field;
}

}  // namespace

Parsed<Pose<double>> parsePose(const Json& j, const std::string& field) {
  if (const Parsed<void> object = requireObject(j, field); !object) return object.error();
  if (const Parsed<void> known = allowOnly(j, field, {"position", "orientation", "rpy", "matrix"}); !known)
    return known.error();
  PoseForms forms;
  const Parsed<const Json*> p = member(j, "position", field);
  if (!p) return p.error();
  const Parsed<Vec3<double>> position = xyzObject(**p, field + ".position");
  if (!position) return position.error();
  forms.position = *position;
  if (const auto o = j.find("orientation"); o != j.end()) {
    const Parsed<std::array<double, 4>> q = numberObject(*o, field + ".orientation", kQuaternionKeys);
    if (!q) return q.error();
    forms.quaternion = Quaternion{(*q)[0], (*q)[1], (*q)[2], (*q)[3]};
  }
  if (const auto r = j.find("rpy"); r != j.end()) {
    const Parsed<std::array<double, 3>> rpy = numberObject(*r, field + ".rpy", kRpyKeys);
    if (!rpy) return rpy.error();
    forms.rpy = Rpy{(*rpy)[0], (*rpy)[1], (*rpy)[2]};
  }
  if (const auto m = j.find("matrix"); m != j.end()) {
    const Parsed<Mat3<double>> matrix = parseMatrix(*m, field + ".matrix");
    if (!matrix) return matrix.error();
    forms.matrix = *matrix;
  }
  PoseResult r = poseFromForms(forms, kWirePoseFormNames);
  if (!r.ok()) return ApiError{poseInputField(r.input, field), r.message};
  return r.pose;
}

Parsed<Joints<double>> parseJointState(const Json& j, const std::string& field, const ArmDescription& arm) {
  if (const Parsed<void> object = requireObject(j, field); !object) return object.error();
  if (const Parsed<void> known = allowOnly(j, field, {"position", "name", "header", "velocity", "effort"}); !known)
    return known.error();
  const Parsed<const Json*> position = member(j, "position", field);
  if (!position) return position.error();
  const Json& pos = **position;
  const std::string pf = field + ".position";
  if (!pos.is_array()) return ApiError{pf, std::string("must be an array, not ") + pos.type_name()};
  if (pos.size() != 6) return ApiError{pf, "must have 6 values, not " + std::to_string(pos.size())};
  Joints<double> given{};
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string vf = pf + "[" + std::to_string(i) + "]";
    const Parsed<double> v = number(pos[i], vf);
    if (!v) return v.error();
    if (std::fabs(*v) > kMaxJointMagnitude) return ApiError{vf, "joint value " + fmt(*v) + " rad is not plausible"};
    given[i] = *v;
  }
  const auto names = j.find("name");
  if (names == j.end() || names->is_null()) return given;
  const std::string nf = field + ".name";
  if (!names->is_array() || names->size() != 6) return ApiError{nf, "must be an array of the arm's 6 joint names"};
  Joints<double> q{};
  std::array<bool, 6> seen{};
  for (std::size_t i = 0; i < 6; ++i) {
    const Json& n = (*names)[i];
    const std::string ef = nf + "[" + std::to_string(i) + "]";
    if (!n.is_string()) return ApiError{ef, "must be a string"};
    const auto& s = n.get_ref<const std::string&>();
    const auto it = std::find(arm.joint_names.begin(), arm.joint_names.end(), s);
    if (it == arm.joint_names.end()) return ApiError{ef, "unknown joint \"" + s + "\""};
    const auto k = static_cast<std::size_t>(it - arm.joint_names.begin());
    if (seen[k]) return ApiError{ef, "joint \"" + s + "\" given twice"};
    seen[k] = true;
    q[k] = given[i];
  }
  return q;
}

Parsed<Options<double>> parseIkOptions(const Json* j, const std::string& field) {
  Options<double> o;
  if (j == nullptr || j->is_null()) return o;
  if (const Parsed<void> object = requireObject(*j, field); !object) return object.error();
  if (const Parsed<void> known = allowOnly(*j, field, {"variant", "check_limits"}); !known) return known.error();
  if (const auto v = j->find("variant"); v != j->end()) {
    if (!v->is_string()) return ApiError{field + ".variant", "must be a string"};
    const auto& s = v->get_ref<const std::string&>();
    bool found = false;
    for (const Variant c : kVariants)
      if (s == to_string(c)) {
        o.variant = c;
        found = true;
      }
    if (!found) return ApiError{field + ".variant", "unknown variant \"" + s + "\" (implicit-1..3, explicit-1..3)"};
  }
  if (const auto v = j->find("check_limits"); v != j->end()) {
    if (!v->is_boolean()) return ApiError{field + ".check_limits", "must be true or false"};
    o.check_limits = v->get<bool>();
  }
  return o;
}

Parsed<IkRequest> parseIkRequest(const Json& body, const ArmDescription& arm) {
  if (const Parsed<void> known = allowOnly(body, "", {"pose", "seed", "options"}); !known) return known.error();
  IkRequest r;
  const auto p = body.find("pose");
  if (p == body.end() || p->is_null()) return ApiError{"pose", "missing"};
  const Parsed<Pose<double>> pose = parsePose(*p, "pose");
  if (!pose) return pose.error();
  r.pose = *pose;
  if (const auto s = body.find("seed"); s != body.end() && !s->is_null()) {
    const Parsed<Joints<double>> seed = parseJointState(*s, "seed", arm);
    if (!seed) return seed.error();
    r.seed = *seed;
  }
  const auto o = body.find("options");
  const Parsed<Options<double>> options = parseIkOptions(o == body.end() ? nullptr : &*o, "options");
  if (!options) return options.error();
  r.options = *options;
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
