#include "ik6r/wire/pose_forms.hpp"

#include <charconv>
#include <cmath>

namespace ik6r::server {
namespace {

// The shortest text that reads back as v, with ".0" on an integral value: the numbers of the
// wire's JSON messages (nlohmann writes them so), here without JSON.
std::string numberText(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

PoseResult problem(PoseInput input, std::string message) {
  PoseResult r;
  r.input = input;
  r.message = std::move(message);
  return r;
}

}  // namespace

PoseResult poseFromForms(const PoseForms& f, const PoseFormNames& names) {
  for (const double v : {f.position.x, f.position.y, f.position.z})
    if (!std::isfinite(v)) return problem(PoseInput::position, "coordinates must be finite numbers");
  for (const double v : {f.position.x, f.position.y, f.position.z})
    if (std::fabs(v) > kMaxPositionMagnitude)
      return problem(PoseInput::position, "coordinate " + numberText(v) + " m is outside any workspace (limit " +
                                              numberText(kMaxPositionMagnitude) + " m)");
  const int forms = int(f.quaternion.has_value()) + int(f.rpy.has_value()) + int(f.matrix.has_value());
  if (forms == 0)
    return problem(PoseInput::quaternion,
                   "missing (or give " + std::string(names.rpy) + " or " + std::string(names.matrix) + ")");
  if (forms > 1)
    return problem(PoseInput::pose, "give exactly one of " + std::string(names.quaternion) + ", " +
                                        std::string(names.rpy) + ", " + std::string(names.matrix));
  PoseResult r;
  r.pose.p = f.position;
  if (f.quaternion) {
    if (PoseCheck c = checkQuaternion(*f.quaternion); !c.ok()) return problem(c.input, std::move(c.message));
    r.pose.R = toRotation(*f.quaternion);
  } else if (f.rpy) {
    if (!std::isfinite(f.rpy->roll) || !std::isfinite(f.rpy->pitch) || !std::isfinite(f.rpy->yaw))
      return problem(PoseInput::rpy, "roll, pitch and yaw must be finite numbers");
    r.pose.R = toRotation(*f.rpy);
  } else {
    if (PoseCheck c = checkRotation(*f.matrix); !c.ok()) return problem(c.input, std::move(c.message));
    r.pose.R = nearestRotation(*f.matrix);
  }
  return r;
}

}  // namespace ik6r::server
