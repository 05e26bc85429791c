// The replies: the /ik reply (streamed, the hot path), /fk, warnings of the measured arm, limits,
// the robot description; built from the shapes' writers (shape_writers.hpp).
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/forward.hpp"
#include "ik6r/slot_names.hpp"
#include "ik6r/wire/shape_writers.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;

Json poseJson(const Pose<double>& pose) {
  return treeOf([&](auto& w) { writePose(w, pose); });
}

Json rpyJson(const Pose<double>& pose) {
  return treeOf([&](auto& w) { writeRpy(w, pose); });
}

Json jointStateJson(const ArmDescription& arm, const Joints<double>& q) {
  return treeOf([&](auto& w) { writeJointState(w, arm, q); });
}

namespace {

// The /ik reply's members, inside an object the caller opened (and closes, after any members
// of its own), on either sink: the streamed text and the tree are one writer.
template <class W> void writeIkReplyMembers(W& w, const ArmDescription& arm, const IkAnswer& a) {
  const bool ok = usable(a);
  const bool has_best = a.best.index >= 0 && finiteJoints(a.best.solution.q);
  w.key("error_code");
  if (ok) writeErrorCode(w, kSuccess.val, kSuccess.name, "");
  else
    writeErrorCode(w, kNoIkSolution.val, kNoIkSolution.name,
                   std::string("best slot: ") + (has_best ? to_string(a.best.status) : "none"));
  w.key("best_index").value(has_best ? a.best.index : -1).key("solutions").beginArray();
  for (int i = 0; i < 8; ++i) writeSolution(w, arm, a.solutions.slot[static_cast<std::size_t>(i)], i, a.seed);
  w.endArray().key("warnings").beginArray();
  const double margin = std::isfinite(a.solutions.workspace_margin) ? a.solutions.workspace_margin : 0.0;
  const bool reachable = margin >= 0;
  if (has_best) writeSingularityWarnings(w, a.best.solution);
  if (!reachable)
    writeWarning(w, "OUTSIDE_WORKSPACE", "pose is " + fmt(-margin) + " m outside the workspace", margin);
  if (has_best)
    for (int i = 0; i < 6; ++i)
      if (a.best.solution.limit_mask & (1u << i))
        writeWarning(w, "JOINT_LIMIT", arm.joint_names[static_cast<std::size_t>(i)] + " outside its limits", std::nullopt,
                     i + 1);
  w.endArray().key("workspace");
  writeWorkspace(w, margin);
  if (!reachable && has_best) {
    w.key("approximate_pose");
    writePose(w, forward(arm.arm, a.best.solution.q));
  }
}

}  // namespace

std::optional<std::string> ikReplyText(const ArmDescription& arm, const IkAnswer& a, const Json& extra) {
  JsonWriter w;
  w.beginObject();
  writeIkReplyMembers(w, arm, a);
  if (extra.is_object())
    for (const auto& [k, v] : extra.items()) {
      if (!allFinite(v)) return std::nullopt;
      w.key(k).raw(toWire(v));
    }
  w.endObject();
  if (!w.allFinite()) return std::nullopt;
  return w.take();
}

Json ikReplyJson(const ArmDescription& arm, const IkAnswer& a) {
  return treeOf([&](auto& w) {
    w.beginObject();
    writeIkReplyMembers(w, arm, a);
    w.endObject();
  });
}

Json measuredArmWarnings(const ArmDescription& arm, const Joints<double>& measured) {
  return treeOf([&](auto& w) {
    w.beginArray();
    writeSingularityWarnings(w, slotOf(arm.arm, measured), "measured arm: ");
    w.endArray();
  });
}

Json fkReplyJson(const ArmDescription& arm, const Joints<double>& q) {
  const Pose<double> pose = forward(arm.arm, q);
  const JointFrames<double> frames = forwardFrames(arm.arm, q);
  Json frames_json = Json::array();
  for (const auto& f : frames.frame) frames_json.push_back(poseJson(f));
  // The singularity distances belong to the IK slot that reproduces q.
  const Slot<double> slot = slotOf(arm.arm, q);
  const Manipulability m = manipulability(arm.arm, q);
  Json warnings = treeOf([&](auto& w) {
    w.beginArray();
    writeSingularityWarnings(w, slot);
    w.endArray();
  });
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!arm.arm.continuous[k] && (q[k] < arm.arm.lower[k] || q[k] > arm.arm.upper[k]))
      warnings.push_back(warningJson("JOINT_LIMIT", arm.joint_names[k] + " outside its limits", std::nullopt, i + 1));
  }
  return {{"error_code", errorCodeJson(kSuccess)},
          {"pose", poseJson(pose)},
          {"rpy", rpyJson(pose)},
          {"frames", std::move(frames_json)},
          {"singularity", treeOf([&](auto& w) { writeSingularity(w, slot.distance); })},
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
  // The paper's frame chain, as forward.hpp owns it: the page draws from it.
  const std::array<Vec3<double>, 6> origins = jointOrigins(a);
  Json chain = Json::array();
  for (std::size_t i = 0; i < 6; ++i) {
    double axis[3] = {0, 0, 0};
    axis[kJointAxes[i].column] = kJointAxes[i].sign;
    chain.push_back({{"joint", arm.joint_names[i]},
                     {"origin", {origins[i].x, origins[i].y, origins[i].z}},
                     {"axis", {axis[0], axis[1], axis[2]}},
                     {"direction", a.direction[i]},
                     {"offset", a.offset[i]}});
  }
  // The 8 slots' branches in the words of every reply (slot_names.hpp): the page labels its
  // table from these before the first IK reply.
  Json slots = Json::array();
  for (int i = 0; i < 8; ++i) slots.push_back({{"index", i}, {"branch", treeOf([&](auto& w) { writeBranch(w, i); })}});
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
