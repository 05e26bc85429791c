// The reply writers: Pose, JointState, the /ik reply (streamed, the hot path), /fk, warnings of
// the measured arm, limits, the robot description.
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/slot_names.hpp"
#include "ik6r/wire/json_writer.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;
namespace {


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
    w.key("shoulder").value(branchName(i, BranchPart::shoulder)).key("elbow").value(branchName(i, BranchPart::elbow));
    w.key("wrist").value(branchName(i, BranchPart::wrist)).endObject();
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
    for (const SlotFlagName& f : kSlotFlagNames)
      if (s.flags & f.flag) w.value(f.name);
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
  // The paper's frame chain (arm.hpp) as forwardFrames builds its JointFrames, frame 4 where the
  // forearm leaves the a3 offset: frame_i = frame_{i-1} * Trans(origin_i) * Rot(axis_i, phi_i),
  // phi_i = direction_i * q_i + offset_i; the flange is frame_6 * tool. The page draws from it.
  const double origins[6][3] = {{0, 0, a.d1}, {a.a1, 0, 0}, {-a.a2, 0, 0}, {0, 0, a.a3}, {a.d4, 0, 0}, {a.d6, 0, 0}};
  const double axes[6][3] = {{0, 0, 1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {0, -1, 0}, {1, 0, 0}};
  Json chain = Json::array();
  for (std::size_t i = 0; i < 6; ++i)
    chain.push_back({{"joint", arm.joint_names[i]},
                     {"origin", {origins[i][0], origins[i][1], origins[i][2]}},
                     {"axis", {axes[i][0], axes[i][1], axes[i][2]}},
                     {"direction", a.direction[i]},
                     {"offset", a.offset[i]}});
  // The 8 slots' branches in the words of every reply (slot_names.hpp): the page labels its
  // table from these before the first IK reply.
  Json slots = Json::array();
  for (int i = 0; i < 8; ++i)
    slots.push_back({{"index", i},
                     {"branch", {{"shoulder", branchName(i, BranchPart::shoulder)},
                                 {"elbow", branchName(i, BranchPart::elbow)},
                                 {"wrist", branchName(i, BranchPart::wrist)}}}});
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
          {"slots", std::move(slots)},
          {"limits", limitsJson(arm)},
          {"motors", std::move(motors)},
          {"home", jointStateJson(arm, home)},
          {"workspace", {{"reach_min", 0.0}, {"reach_max", reach_max}, {"center", {{"x", 0.0}, {"y", 0.0}, {"z", a.d1}}}}}};
}

}  // namespace ik6r::server
