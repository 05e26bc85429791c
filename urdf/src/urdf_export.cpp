// The paper's frames (arm.hpp) written as a URDF chain: each joint's origin is the fixed part of
// its paper transform with the joint's offset folded in as a rotation about its own axis, and the
// axis carries the joint's direction. So the URDF's q is the arm's q and its FK the solver's.
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ik6r/urdf/urdf_arm.hpp"
#include "urdf_frames.hpp"

namespace ik6r::urdf {
namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v == 0 ? 0.0 : v);  // no "-0"
  return b;
}

std::string triple(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }

std::string xmlEscaped(const std::string& s) {
  std::string r;
  for (char c : s) {
    switch (c) {
      case '&': r += "&amp;"; break;
      case '<': r += "&lt;"; break;
      case '>': r += "&gt;"; break;
      case '"': r += "&quot;"; break;
      default: r += c;
    }
  }
  return r;
}

// A comment may not hold "--".
std::string commentText(const std::string& s) {
  std::string r = xmlEscaped(s);
  for (std::size_t i = r.find("--"); i != std::string::npos; i = r.find("--", i)) r.replace(i, 2, "- -");
  return r;
}

}  // namespace

std::string exportUrdf(const ArmDescription& d) {
  const Arm& a = d.arm;
  std::array<std::string, 6> names;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < 6; ++i) {
    names[i] = d.joint_names[i].empty() || seen.count(d.joint_names[i]) ? "joint_" + std::to_string(i + 1) : d.joint_names[i];
    seen.insert(names[i]);
  }
  struct Row {
    Vec3<double> xyz, rpy, axis;
  };
  // Joints 3 and 5 turn about -y in the paper's frames (arm.hpp): their offsets are rotations
  // about -y, and their axes point along -y times the direction.
  const std::array<Row, 6> rows{{
      {{0, 0, a.d1}, {0, 0, a.offset[0]}, {0, 0, a.direction[0]}},
      {{a.a1, 0, 0}, {0, a.offset[1], 0}, {0, a.direction[1], 0}},
      {{-a.a2, 0, 0}, {0, -a.offset[2], 0}, {0, -a.direction[2], 0}},
      {{0, 0, a.a3}, {a.offset[3], 0, 0}, {a.direction[3], 0, 0}},
      {{a.d4, 0, 0}, {0, -a.offset[4], 0}, {0, -a.direction[4], 0}},
      {{a.d6, 0, 0}, {a.offset[5], 0, 0}, {a.direction[5], 0, 0}},
  }};
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n"
    << "<!-- " << commentText(d.title.empty() ? d.name : d.title)
    << ": written by ik6r (the solver's frames; no meshes, efforts unknown) -->\n"
    << "<robot name=\"" << xmlEscaped(d.name.empty() ? "arm" : d.name) << "\">\n"
    << "  <link name=\"base_link\"/>\n";
  for (std::size_t i = 0; i < 6; ++i) x << "  <link name=\"link_" << i + 1 << "\"/>\n";
  x << "  <link name=\"tool0\"/>\n";
  for (std::size_t i = 0; i < 6; ++i) {
    const Row& r = rows[i];
    const std::string parent = i == 0 ? "base_link" : "link_" + std::to_string(i);
    x << "  <joint name=\"" << xmlEscaped(names[i]) << "\" type=\"" << (a.continuous[i] ? "continuous" : "revolute") << "\">\n"
      << "    <parent link=\"" << parent << "\"/>\n"
      << "    <child link=\"link_" << i + 1 << "\"/>\n"
      << "    <origin xyz=\"" << triple(r.xyz.x, r.xyz.y, r.xyz.z) << "\" rpy=\"" << triple(r.rpy.x, r.rpy.y, r.rpy.z) << "\"/>\n"
      << "    <axis xyz=\"" << triple(r.axis.x, r.axis.y, r.axis.z) << "\"/>\n"
      << "    <limit";
    if (!a.continuous[i]) x << " lower=\"" << num(a.lower[i]) << "\" upper=\"" << num(a.upper[i]) << "\"";
    x << " effort=\"0\" velocity=\"" << num(d.max_velocity[i]) << "\"/>\n"
      << "  </joint>\n";
  }
  const Rpy<double> tool_rpy = rpyOf(a.tool.R);  // URDF's rpy is REP 103's
  x << "  <joint name=\"flange-tool0\" type=\"fixed\">\n"
    << "    <parent link=\"link_6\"/>\n"
    << "    <child link=\"tool0\"/>\n"
    << "    <origin xyz=\"" << triple(a.tool.p.x, a.tool.p.y, a.tool.p.z) << "\" rpy=\""
    << triple(tool_rpy.roll, tool_rpy.pitch, tool_rpy.yaw) << "\"/>\n"
    << "  </joint>\n"
    << "</robot>\n";
  return x.str();
}

}  // namespace ik6r::urdf
