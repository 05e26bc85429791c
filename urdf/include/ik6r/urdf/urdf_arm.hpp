#pragma once
// An arm of the solver's class read from, and written as, a URDF: the configuration edge
// between the robot descriptions ROS tools share and the paper's parameters (arm.hpp).
// Like parseArmDescription, it allocates and throws (std::runtime_error, a message that names
// the joint or the element at fault); nothing here runs in the motion path.
#include <string>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/pose.hpp"

namespace ik6r::urdf {

struct ChainEnds {
  std::string base;  // empty: the URDF's root link
  std::string tip;   // empty: "tool0" if the file has one, else the chain's only leaf
};

// A mesh the URDF draws on one of its links, placed on the solver's frame that link moves with:
// frame 0 the base, 1..5 the frames after joints 1..5, 6 the flange (forwardFrames'
// JointFrames), so that the link's visual sits at frames[frame] * pose for any q.
struct MeshVisual {
  int frame = 0;
  Pose<double> pose;            // the visual's origin in that frame
  std::string uri;              // as the file names it: package://pkg/path, file://, or relative
  Vec3<double> scale{1, 1, 1};
};

// The arm and the meshes of its chain's links (empty for presets and arm JSON files).
struct RobotModel {
  ArmDescription arm;
  std::vector<MeshVisual> meshes;
};

// The chain base -> tip as an arm of the solver's class: six revolute (or continuous) joints,
// fixed joints folded in, axes either way round. Derives the paper's d1..d6 with a direction
// and an offset per joint, the joint limits, the tool pose (the tip in the paper's frame 6),
// and teleop speed limits (the URDF's velocity, capped at paperArmDescription()'s). A chain
// outside the class is refused naming the first joint that breaks it and why. Every import is
// verified: the solver's forward kinematics must equal the URDF chain's own, computed from its
// frames, at 1,000 joint vectors within the limits, to 1e-12 m and 1e-12 rad.
ArmDescription importUrdf(const std::string& xml, const ChainEnds& ends = {});
RobotModel importUrdfModel(const std::string& xml, const ChainEnds& ends = {});
ArmDescription loadUrdfFile(const std::string& path, const ChainEnds& ends = {});
RobotModel loadUrdfModelFile(const std::string& path, const ChainEnds& ends = {});

// A URDF for any arm of the class (a preset included) that importUrdf reads back to the same
// parameters: links base_link, link_1 .. link_6, tool0; the joints carry the arm's joint names.
std::string exportUrdf(const ArmDescription& arm);

// What every --arm takes: a preset name, an arm JSON file or a .urdf file.
ArmDescription loadArm(const std::string& path_or_preset, const ChainEnds& ends = {});
RobotModel loadRobotModel(const std::string& path_or_preset, const ChainEnds& ends = {});

// The meshes a server can serve from `mesh_root`, their uri turned into the URL "/meshes/REL":
// package://P/X and a relative X are mesh_root/P/X and mesh_root/X; file:// only inside
// mesh_root. The others (and all of them without a mesh root) go to `skipped`, each as a line.
std::vector<MeshVisual> servedMeshes(const std::vector<MeshVisual>& meshes, const std::string& mesh_root,
                                     std::vector<std::string>& skipped);

}  // namespace ik6r::urdf
