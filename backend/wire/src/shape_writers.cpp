#include "ik6r/wire/shape_writers.hpp"

#include <cmath>
#include <string>

#include "ik6r/slot_names.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "readers.hpp"

namespace ik6r::server {
using namespace wire_detail;

template <class W> void writePose(W& w, const Pose<double>& pose) {
  const Quaternion q = toQuaternion(pose.R);
  w.beginObject().key("position").beginObject().key("x").value(pose.p.x).key("y").value(pose.p.y).key("z").value(pose.p.z);
  w.endObject().key("orientation").beginObject().key("x").value(q.x).key("y").value(q.y).key("z").value(q.z).key("w").value(q.w);
  w.endObject().endObject();
}

template <class W> void writeRpy(W& w, const Pose<double>& pose) {
  const Rpy r = toRpy(pose.R);
  w.beginObject().key("roll").value(r.roll).key("pitch").value(r.pitch).key("yaw").value(r.yaw).endObject();
}

template <class W> void writeJointState(W& w, const ArmDescription& arm, const Joints<double>& q) {
  w.beginObject().key("name").beginArray();
  for (const auto& n : arm.joint_names) w.value(std::string_view(n));
  w.endArray().key("position").beginArray();
  for (const double v : q) w.value(v);
  w.endArray().endObject();
}

template <class W> void writeBranch(W& w, int index) {
  w.beginObject().key("shoulder").value(branchName(index, BranchPart::shoulder));
  w.key("elbow").value(branchName(index, BranchPart::elbow)).key("wrist").value(branchName(index, BranchPart::wrist));
  w.endObject();
}

template <class W> void writeSingularity(W& w, const SingularityDistance<double>& d) {
  w.beginObject().key("shoulder").value(d.shoulder).key("elbow").value(d.elbow).key("wrist").value(d.wrist).endObject();
}

template <class W> void writeErrorCode(W& w, int val, const char* name, std::string_view message) {
  w.beginObject().key("val").value(val).key("name").value(name).key("message").value(message).endObject();
}

template <class W>
void writeWarning(W& w, std::string_view code, std::string_view message, std::optional<double> value,
                  std::optional<int> joint) {
  w.beginObject().key("code").value(code).key("message").value(message).key("value");
  if (value && std::isfinite(*value)) w.value(*value);
  else w.null();
  w.key("joint");
  if (joint) w.value(*joint);
  else w.null();
  w.endObject();
}

template <class W> void writeSingularityWarnings(W& w, const Slot<double>& s, std::string_view prefix) {
  const std::string p(prefix);
  if (s.flags & kNearShoulderSingularity)
    writeWarning(w, "NEAR_SHOULDER_SINGULARITY", p + "wrist point " + fmt(s.distance.shoulder) + " m from axis 1",
                 s.distance.shoulder);
  if (s.flags & kNearElbowSingularity)
    writeWarning(w, "NEAR_ELBOW_SINGULARITY", p + "arm " + fmt(s.distance.elbow) + " m from stretched or folded",
                 s.distance.elbow);
  if (s.flags & kNearWristSingularity)
    writeWarning(w, "NEAR_WRIST_SINGULARITY", p + "|sin phi5| = " + fmt(s.distance.wrist), s.distance.wrist);
}

template <class W> void writeWorkspace(W& w, double margin) {
  if (!std::isfinite(margin)) margin = 0.0;
  w.beginObject().key("reachable").value(margin >= 0).key("margin").value(margin).endObject();
}

template <class W>
void writeSolution(W& w, const ArmDescription& arm, const Slot<double>& s, int index, const Joints<double>& seed) {
  const bool finite = finiteJoints(s.q);
  w.beginObject().key("index").value(index).key("branch");
  writeBranch(w, index);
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
  writeJointState(w, arm, finite ? s.q : seed);
  w.key("distance_from_seed").value(finite ? jointDistance(s.q, seed) : 0.0);
  SingularityDistance<double> d = s.distance;
  if (!std::isfinite(d.shoulder) || !std::isfinite(d.elbow) || !std::isfinite(d.wrist)) d = {};
  w.key("singularity");
  writeSingularity(w, d);
  w.endObject();
}

#define IK6R_SHAPE_WRITERS(W)                                                                                   \
  template void writePose(W&, const Pose<double>&);                                                           \
  template void writeRpy(W&, const Pose<double>&);                                                            \
  template void writeJointState(W&, const ArmDescription&, const Joints<double>&);                            \
  template void writeBranch(W&, int);                                                                         \
  template void writeSingularity(W&, const SingularityDistance<double>&);                                     \
  template void writeErrorCode(W&, int, const char*, std::string_view);                                       \
  template void writeWarning(W&, std::string_view, std::string_view, std::optional<double>, std::optional<int>); \
  template void writeSingularityWarnings(W&, const Slot<double>&, std::string_view);                          \
  template void writeWorkspace(W&, double);                                                                   \
  template void writeSolution(W&, const ArmDescription&, const Slot<double>&, int, const Joints<double>&);
IK6R_SHAPE_WRITERS(JsonWriter)
IK6R_SHAPE_WRITERS(JsonTreeWriter)
#undef IK6R_SHAPE_WRITERS

}  // namespace ik6r::server
