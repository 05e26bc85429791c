// URDF -> the paper's parameters. The chain is walked at q = 0 to get each joint's axis as a
// line in the base frame; the paper's frames (arm.hpp) are then fitted to those lines one joint
// at a time, and every choice the geometry leaves open (which way an axis points, which of two
// equivalent zero angles) is made the way the presets have it, so that an exported preset
// reads back to the same numbers.
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <console_bridge/console.h>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ik6r/forward.hpp"
#include "ik6r/urdf/urdf_arm.hpp"
#include "urdf_frames.hpp"

namespace ik6r::urdf {
namespace {

// Geometry checks of the class (parallel, perpendicular, intersecting) at this tolerance, in
// metres and in unit-vector components; the FK verification afterwards holds the result to 1e-12.
constexpr double kGeometryTol = 1e-9;
constexpr double kVerifyTol = 1e-12;
constexpr int kVerifySamples = 1000;

[[noreturn]] void fail(const std::string& what, const std::string& why) { throw std::runtime_error(what + ": " + why); }

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string vecText(const Vec3<double>& v) { return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")"; }

double degrees(double rad) { return rad * 180.0 / kPi<double>; }

Vec3<double> unit(const Vec3<double>& v) { return (1.0 / std::sqrt(dot(v, v))) * v; }
double norm(const Vec3<double>& v) { return std::sqrt(dot(v, v)); }

// urdfdom reports parse errors through console_bridge; keep the last one for our message
// instead of letting it print.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) last = text;
  }
  std::string last;
};

::urdf::ModelInterfaceSharedPtr parse(const std::string& xml) {
  CapturedLog log;
  console_bridge::useOutputHandler(&log);
  ::urdf::ModelInterfaceSharedPtr model;
  try {
    model = ::urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    log.last = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) fail("urdf", "not a valid URDF" + (log.last.empty() ? std::string() : " (" + log.last + ")"));
  return model;
}

std::string defaultTip(const ::urdf::ModelInterface& model, const std::string& base) {
  if (model.getLink("tool0")) return "tool0";
  ::urdf::LinkConstSharedPtr link = model.getLink(base);
  while (!link->child_links.empty()) {
    if (link->child_links.size() > 1) {
      std::string names;
      for (const auto& c : link->child_links) names += (names.empty() ? "" : ", ") + c->name;
      fail("urdf", "link '" + link->name + "' branches (" + names + "): name the tip link");
    }
    link = link->child_links.front();
  }
  return link->name;
}

// urdfdom keeps a rotation as a unit quaternion (x, y, z, w).
Pose<double> poseOf(const ::urdf::Pose& o) {
  return {rotationOf(Quaternion<double>{o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w}),
          {o.position.x, o.position.y, o.position.z}};
}

// Each link's visual meshes with the number of movable joints above it (the solver frame it
// moves with) and its pose at q = 0 in the base frame.
struct LinkMeshes {
  int frame;
  Pose<double> link0;
  std::vector<std::pair<Pose<double>, const ::urdf::Mesh*>> meshes;  // visual origin in the link, mesh
};

void addMeshes(const ::urdf::Link& link, int frame, const Pose<double>& link0, std::vector<LinkMeshes>& out) {
  LinkMeshes m{frame, link0, {}};
  std::vector<::urdf::VisualSharedPtr> visuals = link.visual_array;
  if (visuals.empty() && link.visual) visuals.push_back(link.visual);
  for (const auto& v : visuals) {
    if (!v || !v->geometry || v->geometry->type != ::urdf::Geometry::MESH) continue;
    const auto* mesh = static_cast<const ::urdf::Mesh*>(v->geometry.get());
    m.meshes.push_back({poseOf(v->origin), mesh});
  }
  if (!m.meshes.empty()) out.push_back(std::move(m));
}

std::vector<ChainJoint> walk(const ::urdf::ModelInterface& model, const std::string& base, const std::string& tip) {
  if (!model.getLink(base)) fail("urdf", "no link named '" + base + "' (the base)");
  if (!model.getLink(tip)) fail("urdf", "no link named '" + tip + "' (the tip)");
  std::vector<ChainJoint> chain;
  for (::urdf::LinkConstSharedPtr link = model.getLink(tip); link->name != base;) {
    const ::urdf::JointConstSharedPtr& j = link->parent_joint;
    if (!j) fail("urdf", "link '" + tip + "' is not below link '" + base + "'");
    ChainJoint c;
    c.name = j->name;
    c.child = link->name;
    c.origin = poseOf(j->parent_to_joint_origin_transform);
    switch (j->type) {
      case ::urdf::Joint::FIXED: c.movable = false; break;
      case ::urdf::Joint::REVOLUTE:
      case ::urdf::Joint::CONTINUOUS: {
        c.movable = true;
        c.continuous = j->type == ::urdf::Joint::CONTINUOUS;
        c.axis = {j->axis.x, j->axis.y, j->axis.z};
        if (!(norm(c.axis) > 0.5) || !std::isfinite(norm(c.axis))) fail(j->name, "axis " + vecText(c.axis) + " is not a direction");
        c.axis = unit(c.axis);
        if (j->limits) {
          c.lower = j->limits->lower;
          c.upper = j->limits->upper;
          c.velocity = j->limits->velocity;
        }
        if (!c.continuous && !(c.lower < c.upper)) fail(j->name, "limits lower " + fmt(c.lower) + " >= upper " + fmt(c.upper));
        if (!(c.velocity > 0)) fail(j->name, "no velocity limit: the supervisor needs one for each joint");
        break;
      }
      case ::urdf::Joint::PRISMATIC: fail(j->name, "prismatic: the arm's class has six revolute joints");
      case ::urdf::Joint::FLOATING: fail(j->name, "floating: the arm's class has six revolute joints");
      case ::urdf::Joint::PLANAR: fail(j->name, "planar: the arm's class has six revolute joints");
      default: fail(j->name, "joint type unknown");
    }
    chain.insert(chain.begin(), c);
    link = model.getLink(j->parent_link_name);
    if (!link) fail(j->name, "parent link '" + j->parent_link_name + "' is missing");
  }
  int movable = 0;
  for (const auto& c : chain) movable += c.movable ? 1 : 0;
  if (movable != 6)
    fail("urdf", "the chain " + base + " -> " + tip + " has " + std::to_string(movable) + " revolute joints; the arm's class has six");
  return chain;
}

struct Line {
  Vec3<double> u;  // direction, unit
  Vec3<double> p;  // a point
};

// Where the paper's frames sit at q = 0, fitted to the joint lines.
struct Fit {
  Arm arm;
  std::array<std::string, 6> names;
};

Fit fitPaperFrames(const std::vector<ChainJoint>& chain) {
  std::array<Line, 6> L{};
  std::array<std::string, 6> name;
  Pose<double> t{};
  int k = 0;
  for (const auto& c : chain) {
    t = t * c.origin;
    if (!c.movable) continue;
    L[static_cast<std::size_t>(k)] = {unit(t.R * c.axis), t.p};
    name[static_cast<std::size_t>(k)] = c.name;
    ++k;
  }
  const Pose<double> tip0 = t;
  const Vec3<double> z{0, 0, 1};
  Arm a;

  // Joint 1 turns about the base's z axis.
  if (norm(cross(L[0].u, z)) > kGeometryTol)
    fail(name[0], "axis " + vecText(L[0].u) + " in the base frame is not the base's z axis: joint 1 turns about the vertical");
  a.direction[0] = L[0].u.z > 0 ? 1 : -1;
  const double off_axis = std::hypot(L[0].p.x, L[0].p.y);
  if (off_axis > kGeometryTol) fail(name[0], "axis passes " + fmt(off_axis) + " m from the base link's origin: the base frame must lie on it");

  // Joint 2: horizontal (the base is ortho-parallel); its line fixes frame 1.
  if (std::fabs(L[1].u.z) > kGeometryTol)
    fail(name[1], "axis is " + fmt(degrees(std::acos(std::min(1.0, std::fabs(L[1].u.z))))) +
                      " deg from joint 1's, not 90: the base is not ortho-parallel");
  // The spherical wrist: joints 4, 5 and 6 meet in one point.
  if (std::fabs(dot(L[3].u, L[4].u)) > kGeometryTol) fail(name[4], "axis is not perpendicular to " + name[3] + "'s");
  const Vec3<double> w0 = L[3].p - L[4].p;
  const double b = dot(L[3].u, L[4].u), d = dot(L[3].u, w0), e = dot(L[4].u, w0), den = 1 - b * b;
  const Vec3<double> c4 = L[3].p + ((b * e - d) / den) * L[3].u, c5 = L[4].p + ((e - b * d) / den) * L[4].u;
  if (norm(c4 - c5) > kGeometryTol) fail(name[4], "axis misses " + name[3] + "'s by " + fmt(norm(c4 - c5)) + " m: the wrist is not spherical");
  const Vec3<double> W = c4;
  const double miss6 = norm(cross(W - L[5].p, L[5].u));
  if (miss6 > kGeometryTol) fail(name[5], "axis misses the wrist point by " + fmt(miss6) + " m: the wrist is not spherical");
  if (std::fabs(dot(L[5].u, L[4].u)) > kGeometryTol) fail(name[5], "axis is not perpendicular to " + name[4] + "'s");

  Vec3<double> y1 = unit(Vec3<double>{L[1].u.x, L[1].u.y, 0});
  Vec3<double> x1 = cross(y1, z);
  // a1 >= 0 as in the presets (with a1 = 0: the wrist in front, x1 . W >= 0).
  const double a1 = dot(L[1].p, x1);
  if (a1 < -kGeometryTol || (std::fabs(a1) <= kGeometryTol && dot(W, x1) < 0)) { y1 = -1.0 * y1; x1 = -1.0 * x1; }
  a.a1 = dot(L[1].p, x1);
  a.d1 = L[1].p.z;
  a.direction[1] = dot(L[1].u, y1) > 0 ? 1 : -1;
  a.offset[0] = std::atan2(x1.y, x1.x);

  // Joint 3 parallel to joint 2; the arm's plane is the one through joint 1 normal to both.
  if (norm(cross(L[2].u, y1)) > kGeometryTol) fail(name[2], "axis is not parallel to " + name[1] + "'s");
  a.direction[2] = dot(L[2].u, y1) < 0 ? 1 : -1;  // the paper's joint 3 turns about -y
  const auto inPlane = [&](const Vec3<double>& p) { return p - dot(p, y1) * y1; };
  const Vec3<double> P2 = inPlane(L[1].p), P3 = inPlane(L[2].p);
  a.a2 = norm(P3 - P2);
  if (a.a2 <= kGeometryTol) fail(name[2], "axis is " + name[1] + "'s: the arm has no upper arm");
  const Vec3<double> x2 = (-1.0 / a.a2) * (P3 - P2);
  a.offset[1] = std::atan2(-dot(x2, z), dot(x2, x1));
  const Vec3<double> z2 = cross(x2, y1);

  // Joint 4 in the arm's plane, the wrist point too (no lateral offset).
  if (std::fabs(dot(L[3].u, y1)) > kGeometryTol)
    fail(name[3], "axis leaves the arm's plane (" + fmt(degrees(std::asin(std::min(1.0, std::fabs(dot(L[3].u, y1)))))) +
                      " deg): it must be perpendicular to " + name[2] + "'s");
  const double lateral = dot(W, y1);
  if (std::fabs(lateral) > kGeometryTol) fail(name[3], "offset " + fmt(lateral) + " m along y: the wrist is not in the arm's plane");
  Vec3<double> x3 = L[3].u;
  if (dot(W - P3, x3) < -kGeometryTol) x3 = -1.0 * x3;  // d4 >= 0 as in the presets
  a.direction[3] = dot(L[3].u, x3) > 0 ? 1 : -1;
  const Vec3<double> z3 = cross(x3, y1);
  a.d4 = dot(W - P3, x3);
  a.a3 = dot(W - P3, z3);
  a.offset[2] = std::atan2(dot(x3, z2), dot(x3, x2));

  // Joint 5 about -y4: the zero of joint 4 within 90 deg of frame 3's (y4 . y3 >= 0).
  a.direction[4] = dot(L[4].u, y1) <= 0 ? 1 : -1;
  const Vec3<double> y4 = (-a.direction[4]) * L[4].u;
  const Vec3<double> z4 = cross(x3, y4);
  a.offset[3] = std::atan2(dot(y4, z3), dot(y4, y1));

  // Joint 6 about x5: the zero of joint 5 within 90 deg of the forearm (x5 . x4 >= 0).
  a.direction[5] = dot(L[5].u, x3) >= 0 ? 1 : -1;
  const Vec3<double> x5 = a.direction[5] * L[5].u;
  a.offset[4] = std::atan2(dot(x5, z4), dot(x5, x3));
  a.offset[5] = 0;
  const Vec3<double> z5 = cross(x5, y4);
  a.d6 = dot(tip0.p - W, x5);
  Pose<double> frame6;
  frame6.R = fromColumns(x5, y4, z5);
  frame6.p = W + a.d6 * x5;
  a.tool = inverse(frame6) * tip0;
  for (double& o : a.offset) o = wrapToPi(o);
  return {a, name};
}

}  // namespace

RobotModel importUrdfModel(const std::string& xml, const ChainEnds& ends) {
  const ::urdf::ModelInterfaceSharedPtr model = parse(xml);
  if (!model->getRoot()) fail("urdf", "no root link");
  const std::string base = ends.base.empty() ? model->getRoot()->name : ends.base;
  const std::string tip = ends.tip.empty() ? defaultTip(*model, base) : ends.tip;
  const std::vector<ChainJoint> chain = walk(*model, base, tip);
  Fit fit = fitPaperFrames(chain);

  const ArmDescription defaults = paperArmDescription();
  ArmDescription d = defaults;
  d.name = model->getName();
  d.title = model->getName() + " (URDF, " + base + " -> " + tip + ")";
  d.joint_names = fit.names;
  d.arm = fit.arm;
  int k = 0;
  for (const auto& c : chain) {
    if (!c.movable) continue;
    const auto i = static_cast<std::size_t>(k++);
    d.arm.continuous[i] = c.continuous;
    d.arm.lower[i] = c.continuous ? -kPi<double> : c.lower;
    d.arm.upper[i] = c.continuous ? kPi<double> : c.upper;
    d.max_velocity[i] = std::min(c.velocity, defaults.max_velocity[i]);
  }

  // The verification: the solver's FK against the URDF chain's own.
  std::mt19937_64 rng(20261216);
  for (int n = 0; n < kVerifySamples; ++n) {
    Joints<double> q{};
    for (std::size_t i = 0; i < 6; ++i) q[i] = std::uniform_real_distribution<double>(d.arm.lower[i], d.arm.upper[i])(rng);
    const PoseError<double> e = poseError(forward(d.arm, q), chainForward(chain, q));
    if (!(e.position <= kVerifyTol) || !(e.rotation <= kVerifyTol)) {
      std::ostringstream s;
      s.precision(6);
      s << "the derived parameters miss the URDF chain by " << e.position << " m, " << e.rotation << " rad at q = [";
      for (std::size_t i = 0; i < 6; ++i) s << (i ? ", " : "") << q[i];
      s << "]";
      fail("urdf", s.str());
    }
  }

  // The chain's meshes, each on the solver frame its link moves with.
  std::vector<LinkMeshes> links;
  addMeshes(*model->getLink(base), 0, Pose<double>{}, links);
  Pose<double> t{};
  int frame = 0;
  for (const auto& c : chain) {
    t = t * c.origin;
    frame += c.movable ? 1 : 0;
    addMeshes(*model->getLink(c.child), frame, t, links);
  }
  RobotModel model_out{d, {}};
  const JointFrames<double> zero = forwardFrames(d.arm, Joints<double>{});
  for (const LinkMeshes& l : links) {
    const Pose<double> in_frame = inverse(zero.frame[static_cast<std::size_t>(l.frame)]) * l.link0;
    for (const auto& [origin, mesh] : l.meshes)
      model_out.meshes.push_back({l.frame, in_frame * origin, mesh->filename, {mesh->scale.x, mesh->scale.y, mesh->scale.z}});
  }
  return model_out;
}

ArmDescription importUrdf(const std::string& xml, const ChainEnds& ends) { return importUrdfModel(xml, ends).arm; }

RobotModel loadUrdfModelFile(const std::string& path, const ChainEnds& ends) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return importUrdfModel(text.str(), ends);
  } catch (const std::runtime_error& e) {
    fail(path, e.what());
  }
}

ArmDescription loadUrdfFile(const std::string& path, const ChainEnds& ends) { return loadUrdfModelFile(path, ends).arm; }

}  // namespace ik6r::urdf
