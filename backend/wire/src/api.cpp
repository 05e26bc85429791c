#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/wire/json_writer.hpp"
#include "ik6r/wire/pose_convert.hpp"

namespace ik6r::server {
namespace {

// Depth of [ and { outside strings: a linear scan that refuses deep input before nlohmann
// builds (and allocates) the tree.
int maxNesting(std::string_view text) noexcept {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

const Json& member(const Json& obj, const char* key, const std::string& field) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw ApiError(field + "." + key, "missing");
  return *it;
}

void requireObject(const Json& j, const std::string& field) {
  if (!j.is_object()) throw ApiError(field, std::string("must be an object, not ") + j.type_name());
}

// An {x, y, z} object (a position or a jog vector).
void requireXyz(const Json& j, const std::string& field) {
  requireObject(j, field);
  allowOnly(j, field, {"x", "y", "z"});
}

double number(const Json& j, const std::string& field) {
  if (!j.is_number()) throw ApiError(field, std::string("must be a number, not ") + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw ApiError(field, "must be finite");
  return v;
}

double numberMember(const Json& obj, const char* key, const std::string& field) {
  return number(member(obj, key, field), field + "." + key);
}

std::string fmt(double v) {
  Json j = v;
  return j.dump();
}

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

const char* const kShoulder[2] = {"front", "back"};
const char* const kElbow[2] = {"up", "down"};
const char* const kWrist[2] = {"noflip", "flip"};

struct FlagName {
  std::uint16_t bit;
  const char* name;
};
constexpr FlagName kFlagNames[] = {
    {kNearShoulderSingularity, "near_shoulder_singularity"},
    {kNearElbowSingularity, "near_elbow_singularity"},
    {kNearWristSingularity, "near_wrist_singularity"},
    {kShoulderSingular, "shoulder_singular"},
    {kElbowSingular, "elbow_singular"},
    {kWristSingular, "wrist_singular"},
    {kApproximate, "approximate"},
    {kOutsideFoldLimit, "outside_fold_limit"},
};

bool finiteJoints(const Joints<double>& q) noexcept {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

Json singularityJson(const SingularityDistance<double>& d) {
  return {{"shoulder", d.shoulder}, {"elbow", d.elbow}, {"wrist", d.wrist}};
}

Json singularityWarnings(const Slot<double>& s) {
  Json w = Json::array();
  if (s.flags & kNearShoulderSingularity)
    w.push_back(warningJson("NEAR_SHOULDER_SINGULARITY", "wrist point " + fmt(s.distance.shoulder) +
                                                             " m from axis 1", s.distance.shoulder));
  if (s.flags & kNearElbowSingularity)
    w.push_back(warningJson("NEAR_ELBOW_SINGULARITY", "arm " + fmt(s.distance.elbow) +
                                                          " m from stretched or folded", s.distance.elbow));
  if (s.flags & kNearWristSingularity)
    w.push_back(warningJson("NEAR_WRIST_SINGULARITY", "|sin phi5| = " + fmt(s.distance.wrist), s.distance.wrist));
  return w;
}

}  // namespace

void allowOnly(const Json& obj, const std::string& field, std::initializer_list<std::string_view> known) {
  for (const auto& item : obj.items()) {
    const std::string& key = item.key();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (const std::string_view k : known) list.append(list.empty() ? "" : ", ").append(k);
    throw ApiError(field.empty() ? key : field + "." + key,
                   list.empty() ? "unknown field (this object takes none)" : "unknown field; known here: " + list);
  }
}

Json errorJson(const std::string& field, const std::string& message) {
  return {{"error", {{"field", field}, {"message", message}}}};
}

Json errorCodeJson(ErrorCode code, const std::string& message) {
  return {{"val", code.val}, {"name", code.name}, {"message", message}};
}

Json warningJson(const std::string& code, const std::string& message, std::optional<double> value,
                 std::optional<int> joint) {
  Json w = {{"code", code}, {"message", message}, {"value", nullptr}, {"joint", nullptr}};
  if (value && std::isfinite(*value)) w["value"] = *value;
  if (joint) w["joint"] = *joint;
  return w;
}

std::size_t firstInvalidUtf8(std::string_view text) noexcept {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte (RFC 3629 section 4)
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) len = 3;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) len = 3;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    else return i;
    if (i + len > n) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    i += len;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view text) {
  static const char* const hex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(ch);
    } else {
      out.append("\\x");
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

std::string toWire(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

Json parseRequest(std::string_view text) {
  if (const std::size_t bad = firstInvalidUtf8(text); bad != std::string_view::npos)
    throw ApiError("body", "not UTF-8: byte " + std::to_string(bad) + " (" + printable(text.substr(bad, 1)) +
                               ") breaks the encoding");
  if (maxNesting(text) > kMaxJsonDepth)
    throw ApiError("body", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  // nlohmann keeps the last of two equal keys without a word; a client that sends
  // {"live": false, ..., "live": true} must hear that, not get either value silently. The
  // callback sees each key as it is read; one set of keys per open object.
  std::vector<std::vector<std::string>> open_objects;
  std::string duplicate;
  const Json::parser_callback_t no_duplicates = [&](int, Json::parse_event_t event, Json& parsed) {
    if (!duplicate.empty()) return false;
    switch (event) {
      case Json::parse_event_t::object_start: open_objects.emplace_back(); break;
      case Json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Json::parse_event_t::key: {
        if (open_objects.empty() || !parsed.is_string()) break;
        auto& keys = open_objects.back();
        const auto& k = parsed.get_ref<const std::string&>();
        if (std::find(keys.begin(), keys.end(), k) != keys.end()) duplicate = k;
        else keys.push_back(k);
        break;
      }
      default: break;
    }
    return true;
  };
  Json j;
  try {
    j = Json::parse(text.begin(), text.end(), no_duplicates);
  } catch (const Json::out_of_range& e) {
    throw ApiError("body", "number out of range: " + printable(e.what()));
  } catch (const Json::exception& e) {
    throw ApiError("body", "invalid JSON: " + printable(e.what()));
  }
  if (!duplicate.empty()) throw ApiError(duplicate, "key given twice in one object");
  if (!j.is_object()) throw ApiError("body", std::string("must be a JSON object, not ") + j.type_name());
  return j;
}

std::int64_t parseInteger(const Json& j, const std::string& field, std::int64_t lo, std::int64_t hi) {
  const std::string range = "an integer " + std::to_string(lo) + ".." + std::to_string(hi);
  if (!j.is_number_integer()) throw ApiError(field, "must be " + range + ", not " + (j.is_number() ? "a fraction" : j.type_name()));
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) throw ApiError(field, std::to_string(u) + " is outside " + range);
    return static_cast<std::int64_t>(u);
  }
  const std::int64_t v = j.get<std::int64_t>();
  if (v < lo || v > hi) throw ApiError(field, std::to_string(v) + " is outside " + range);
  return v;
}

Pose<double> parsePose(const Json& j, const std::string& field) {
  requireObject(j, field);
  allowOnly(j, field, {"position", "orientation", "rpy", "matrix"});
  Pose<double> pose;
  const Json& p = member(j, "position", field);
  const std::string pf = field + ".position";
  requireXyz(p, pf);
  pose.p = {numberMember(p, "x", pf), numberMember(p, "y", pf), numberMember(p, "z", pf)};
  for (const double v : {pose.p.x, pose.p.y, pose.p.z})
    if (std::fabs(v) > kMaxPositionMagnitude)
      throw ApiError(pf, "coordinate " + fmt(v) + " m is outside any workspace (limit " +
                             fmt(kMaxPositionMagnitude) + " m)");

  const bool has_q = j.contains("orientation"), has_rpy = j.contains("rpy"), has_m = j.contains("matrix");
  const int forms = int(has_q) + int(has_rpy) + int(has_m);
  if (forms == 0) throw ApiError(field + ".orientation", "missing (or give rpy or matrix)");
  if (forms > 1) throw ApiError(field, "give exactly one of orientation, rpy, matrix");
  if (has_q) {
    const std::string of = field + ".orientation";
    const Json& o = j["orientation"];
    requireObject(o, of);
    allowOnly(o, of, {"x", "y", "z", "w"});
    const Quaternion q{numberMember(o, "x", of), numberMember(o, "y", of), numberMember(o, "z", of),
                       numberMember(o, "w", of)};
    const std::string problem = checkQuaternion(q);
    if (!problem.empty()) throw ApiError(of, problem);
    pose.R = toRotation(q);
  } else if (has_rpy) {
    const std::string rf = field + ".rpy";
    const Json& r = j["rpy"];
    requireObject(r, rf);
    allowOnly(r, rf, {"roll", "pitch", "yaw"});
    pose.R = toRotation(Rpy{numberMember(r, "roll", rf), numberMember(r, "pitch", rf), numberMember(r, "yaw", rf)});
  } else {
    const std::string mf = field + ".matrix";
    const Mat3<double> R = parseMatrix(j["matrix"], mf);
    const std::string problem = checkRotation(R);
    if (!problem.empty()) throw ApiError(mf, problem);
    pose.R = nearestRotation(R);
  }
  return pose;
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
    for (const Variant c : {Variant::implicit_1, Variant::implicit_2, Variant::implicit_3, Variant::explicit_1,
                            Variant::explicit_2, Variant::explicit_3})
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

namespace {

// cartesian.linear or .angular: an {x, y, z} no longer than `limit` ("step of 0.02 m is over...").
Vec3<double> jogVector(const Json& cart, const char* key, const std::string& field, double limit, const char* what,
                       const char* unit) {
  const Json& v = cart[key];
  requireXyz(v, field);
  const Vec3<double> r{numberMember(v, "x", field), numberMember(v, "y", field), numberMember(v, "z", field)};
  const double n = std::sqrt(dot(r, r));
  if (n > limit)
    throw ApiError(field, std::string(what) + " of " + fmt(n) + " " + unit + " is over the jog limit of " + fmt(limit) + " " +
                              unit + " per message");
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

JogRequest parseJog(const Json& msg, const ArmDescription& arm) {
  JogRequest jog;
  const auto jd = msg.find("joint_delta"), cart = msg.find("cartesian"), frame = msg.find("frame");
  const bool has_joint = jd != msg.end() && !jd->is_null(), has_cart = cart != msg.end() && !cart->is_null();
  if (has_joint && has_cart) throw ApiError("cartesian", "give exactly one of joint_delta and cartesian, not both");
  if (!has_joint && !has_cart) throw ApiError("joint_delta", "missing (or give cartesian)");
  const bool has_frame = frame != msg.end() && !frame->is_null();
  if (has_joint) {
    if (has_frame) throw ApiError("frame", "only with cartesian (a joint_delta has no frame)");
    jog.joint_delta = parseJointState(*jd, "joint_delta", arm);
    // Checked in the order given, so that the field names the value the client sent.
    const Json& pos = (*jd)["position"];
    for (std::size_t i = 0; i < 6; ++i) {
      const double d = pos[i].get<double>();
      if (std::fabs(d) > kJogMaxJointStep)
        throw ApiError("joint_delta.position[" + std::to_string(i) + "]",
                       "step " + fmt(d) + " rad is over the jog limit of " + fmt(kJogMaxJointStep) + " rad per message");
    }
    return jog;
  }
  jog.cartesian = true;
  requireObject(*cart, "cartesian");
  allowOnly(*cart, "cartesian", {"linear", "angular"});
  const bool has_linear = cart->contains("linear") && !(*cart)["linear"].is_null();
  const bool has_angular = cart->contains("angular") && !(*cart)["angular"].is_null();
  if (!has_linear && !has_angular) throw ApiError("cartesian.linear", "missing (give linear, angular or both)");
  if (has_linear) jog.linear = jogVector(*cart, "linear", "cartesian.linear", kJogMaxLinear, "step", "m");
  if (has_angular) jog.angular = jogVector(*cart, "angular", "cartesian.angular", kJogMaxAngular, "turn", "rad");
  if (has_frame) {
    if (!frame->is_string()) throw ApiError("frame", "must be \"base\" or \"tool\"");
    const auto& f = frame->get_ref<const std::string&>();
    if (f == "tool") jog.frame = JogFrame::tool;
    else if (f != "base") throw ApiError("frame", "must be \"base\" or \"tool\", not \"" + f + "\"");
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

Json poseJson(const Pose<double>& pose) {
  const Quaternion q = toQuaternion(pose.R);
  return {{"position", {{"x", pose.p.x}, {"y", pose.p.y}, {"z", pose.p.z}}},
          {"orientation", {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}}};
}

Json rpyJson(const Pose<double>& pose) {
  const Rpy r = toRpy(pose.R);
  return {{"roll", r.roll}, {"pitch", r.pitch}, {"yaw", r.yaw}};
}

Json jointStateJson(const ArmDescription& arm, const Joints<double>& q) {
  return {{"name", arm.joint_names}, {"position", q}};
}

namespace {

void writeJoints(JsonWriter& w, const ArmDescription& arm, const Joints<double>& q) {
  w.beginObject().key("name").beginArray();
  for (const auto& n : arm.joint_names) w.value(n);
  w.endArray().key("position").beginArray();
  for (const double v : q) w.value(v);
  w.endArray().endObject();
}

void writeWarning(JsonWriter& w, const char* code, const std::string& message, std::optional<double> value,
                  std::optional<int> joint) {
  w.beginObject().key("code").value(code).key("message").value(message).key("value");
  if (value && std::isfinite(*value)) w.value(*value);
  else w.null();
  w.key("joint");
  if (joint) w.value(*joint);
  else w.null();
  w.endObject();
}

void writePose(JsonWriter& w, const Pose<double>& pose) {
  const Quaternion q = toQuaternion(pose.R);
  w.beginObject().key("position").beginObject().key("x").value(pose.p.x).key("y").value(pose.p.y).key("z").value(pose.p.z);
  w.endObject().key("orientation").beginObject().key("x").value(q.x).key("y").value(q.y).key("z").value(q.z).key("w").value(q.w);
  w.endObject().endObject();
}

}  // namespace

std::string ikReplyText(const ArmDescription& arm, const IkAnswer& a, const Json& extra) {
  JsonWriter w;
  const bool ok = usable(a);
  const bool has_best = a.best.index >= 0 && finiteJoints(a.best.solution.q);
  w.beginObject().key("error_code").beginObject();
  if (ok) {
    w.key("val").value(kSuccess.val).key("name").value(kSuccess.name).key("message").value("");
  } else {
    w.key("val").value(kNoIkSolution.val).key("name").value(kNoIkSolution.name);
    w.key("message").value(std::string("best slot: ") + (has_best ? to_string(a.best.status) : "none"));
  }
  w.endObject().key("best_index").value(has_best ? a.best.index : -1).key("solutions").beginArray();
  for (int i = 0; i < 8; ++i) {
    const Slot<double>& s = a.solutions.slot[static_cast<std::size_t>(i)];
    const bool finite = finiteJoints(s.q);
    w.beginObject().key("index").value(i).key("branch").beginObject();
    w.key("shoulder").value(kShoulder[slotShoulder(i)]).key("elbow").value(kElbow[slotElbow(i)]);
    w.key("wrist").value(kWrist[slotWrist(i)]).endObject();
    w.key("valid").value(finite && s.valid()).key("status").value(finite ? to_string(s.status) : "unreachable");
    w.key("reasons").beginArray();
    if (!finite) {
      w.value("NON_FINITE_RESULT");
    } else {
      switch (s.status) {
        case Status::ok: break;
        case Status::approximate: w.value("APPROXIMATE"); break;
        case Status::joint_limit:
          for (int j = 0; j < 6; ++j)
            if (s.limit_mask & (1u << j)) w.value("JOINT_LIMIT:j" + std::to_string(j + 1));
          break;
        case Status::unreachable: w.value("UNREACHABLE"); break;
        case Status::singular: w.value("SINGULAR"); break;
        case Status::invalid_pose: w.value("INVALID_POSE"); break;
        case Status::invalid_seed: w.value("INVALID_SEED"); break;
      }
      if (s.flags & kOutsideFoldLimit) w.value("FOLD_LIMIT");
    }
    w.endArray().key("flags").beginArray();
    for (const auto& f : kFlagNames)
      if (s.flags & f.bit) w.value(f.name);
    w.endArray().key("joint_state");
    // A non-finite slot reports the seed so that no null reaches the client (protocol.md: the
    // joint_state is always present).
    writeJoints(w, arm, finite ? s.q : a.seed);
    w.key("distance_from_seed").value(finite ? jointDistance(s.q, a.seed) : 0.0);
    SingularityDistance<double> d = s.distance;
    if (!std::isfinite(d.shoulder) || !std::isfinite(d.elbow) || !std::isfinite(d.wrist)) d = {};
    w.key("singularity").beginObject().key("shoulder").value(d.shoulder).key("elbow").value(d.elbow);
    w.key("wrist").value(d.wrist).endObject().endObject();
  }
  w.endArray().key("warnings").beginArray();
  const double margin = std::isfinite(a.solutions.workspace_margin) ? a.solutions.workspace_margin : 0.0;
  const bool reachable = margin >= 0;
  if (has_best) {
    const Slot<double>& s = a.best.solution;
    if (s.flags & kNearShoulderSingularity)
      writeWarning(w, "NEAR_SHOULDER_SINGULARITY", "wrist point " + fmt(s.distance.shoulder) + " m from axis 1",
                   s.distance.shoulder, std::nullopt);
    if (s.flags & kNearElbowSingularity)
      writeWarning(w, "NEAR_ELBOW_SINGULARITY", "arm " + fmt(s.distance.elbow) + " m from stretched or folded",
                   s.distance.elbow, std::nullopt);
    if (s.flags & kNearWristSingularity)
      writeWarning(w, "NEAR_WRIST_SINGULARITY", "|sin phi5| = " + fmt(s.distance.wrist), s.distance.wrist, std::nullopt);
  }
  if (!reachable)
    writeWarning(w, "OUTSIDE_WORKSPACE", "pose is " + fmt(-margin) + " m outside the workspace", margin, std::nullopt);
  if (has_best)
    for (int i = 0; i < 6; ++i)
      if (a.best.solution.limit_mask & (1u << i))
        writeWarning(w, "JOINT_LIMIT", arm.joint_names[static_cast<std::size_t>(i)] + " outside its limits", std::nullopt,
                     i + 1);
  w.endArray().key("workspace").beginObject().key("reachable").value(reachable).key("margin").value(margin).endObject();
  if (!reachable && has_best) {
    w.key("approximate_pose");
    writePose(w, forward(arm.arm, a.best.solution.q));
  }
  if (extra.is_object())
    for (const auto& [k, v] : extra.items()) {
      requireFinite(v);
      w.key(k).raw(toWire(v));
    }
  w.endObject();
  return w.take();
}

Json ikReplyJson(const ArmDescription& arm, const IkAnswer& a) { return Json::parse(ikReplyText(arm, a)); }

Json measuredArmWarnings(const ArmDescription& arm, const Joints<double>& measured) {
  Json w = singularityWarnings(slotOf(arm.arm, measured));
  for (auto& item : w) item["message"] = "measured arm: " + item["message"].get<std::string>();
  return w;
}

Json fkReplyJson(const ArmDescription& arm, const Joints<double>& q) {
  const Pose<double> pose = forward(arm.arm, q);
  const JointFrames<double> frames = forwardFrames(arm.arm, q);
  Json frames_json = Json::array();
  for (const auto& f : frames.frame) frames_json.push_back(poseJson(f));
  // The singularity distances belong to the IK slot that reproduces q.
  const Slot<double> slot = slotOf(arm.arm, q);
  const Manipulability m = manipulability(arm.arm, q);
  Json warnings = singularityWarnings(slot);
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!arm.arm.continuous[k] && (q[k] < arm.arm.lower[k] || q[k] > arm.arm.upper[k]))
      warnings.push_back(warningJson("JOINT_LIMIT", arm.joint_names[k] + " outside its limits", std::nullopt, i + 1));
  }
  return {{"error_code", errorCodeJson(kSuccess)},
          {"pose", poseJson(pose)},
          {"rpy", rpyJson(pose)},
          {"frames", std::move(frames_json)},
          {"singularity", singularityJson(slot.distance)},
          {"manipulability", std::isfinite(m.yoshikawa) ? m.yoshikawa : 0.0},
          {"warnings", std::move(warnings)}};
}

Json limitsJson(const ArmDescription& arm) {
  return {{"lower", arm.arm.lower},
          {"upper", arm.arm.upper},
          {"continuous", arm.arm.continuous},
          {"max_velocity", arm.max_velocity},
          {"max_acceleration", arm.max_acceleration}};
}

Json robotJson(const ArmDescription& arm) {
  const Arm& a = arm.arm;
  // The paper's frame chain (arm.hpp): frame_i = frame_{i-1} * Trans(origin_i) * Rot(axis_i, phi_i),
  // phi_i = direction_i * q_i + offset_i; the flange is frame_6 * tool.
  const double origins[6][3] = {{0, 0, a.d1}, {a.a1, 0, 0}, {-a.a2, 0, 0}, {a.d4, 0, a.a3}, {0, 0, 0}, {a.d6, 0, 0}};
  const double axes[6][3] = {{0, 0, 1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {0, -1, 0}, {1, 0, 0}};
  Json chain = Json::array();
  for (std::size_t i = 0; i < 6; ++i)
    chain.push_back({{"joint", arm.joint_names[i]},
                     {"origin", {origins[i][0], origins[i][1], origins[i][2]}},
                     {"axis", {axes[i][0], axes[i][1], axes[i][2]}},
                     {"direction", a.direction[i]},
                     {"offset", a.offset[i]}});
  Json motors = Json::array();
  for (const auto& m : arm.motors)
    motors.push_back({{"id", m.id}, {"model", m.model}, {"direction", m.direction}, {"zero_offset", m.zero_offset}});
  Joints<double> home{};
  for (std::size_t i = 0; i < 6; ++i) home[i] = a.continuous[i] ? 0.0 : std::clamp(0.0, a.lower[i], a.upper[i]);
  const double tool_reach = std::sqrt(dot(a.tool.p, a.tool.p));
  const double reach_max = std::fabs(a.a1) + std::fabs(a.a2) + std::hypot(a.a3, a.d4) + std::fabs(a.d6) + tool_reach;
  return {{"name", arm.name},
          {"title", arm.title},
          {"joint_names", arm.joint_names},
          {"geometry", {{"d1", a.d1}, {"a1", a.a1}, {"a2", a.a2}, {"a3", a.a3}, {"d4", a.d4}, {"d6", a.d6}}},
          {"direction", a.direction},
          {"offset", a.offset},
          {"tool", poseJson(a.tool)},
          {"chain", std::move(chain)},
          {"limits", limitsJson(arm)},
          {"motors", std::move(motors)},
          {"home", jointStateJson(arm, home)},
          {"workspace", {{"reach_min", 0.0}, {"reach_max", reach_max}, {"center", {{"x", 0.0}, {"y", 0.0}, {"z", a.d1}}}}}};
}

void requireFinite(const Json& j) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) throw std::logic_error("non-finite number in a reply");
  } else if (j.is_structured()) {
    for (const auto& v : j) requireFinite(v);
  }
}

}  // namespace ik6r::server
