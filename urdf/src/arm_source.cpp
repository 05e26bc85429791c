#include <string>

#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::urdf {

namespace {
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

RobotModel loadRobotModel(const std::string& path_or_preset, const ChainEnds& ends) {
  if (endsWith(path_or_preset, ".urdf") || endsWith(path_or_preset, ".URDF")) return loadUrdfModelFile(path_or_preset, ends);
  return {loadArmDescription(path_or_preset), {}};
}

ArmDescription loadArm(const std::string& path_or_preset, const ChainEnds& ends) { return loadRobotModel(path_or_preset, ends).arm; }

}  // namespace ik6r::urdf
