#include "ik6r/arm_description.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace ik6r {
namespace {

using nlohmann::json;


ArmDescription describe(std::string name, std::string title, const Arm& arm, const Joints<double>& vmax,
                        const Joints<double>& amax, const std::array<const char*, 6>& models) {
  ArmDescription d;
  d.name = std::move(name);
  d.title = std::move(title);
  for (int i = 0; i < 6; ++i) {
    d.joint_names[static_cast<std::size_t>(i)] = "joint" + std::to_string(i + 1);
    d.motors[static_cast<std::size_t>(i)] = MotorConfig{i + 1, models[static_cast<std::size_t>(i)], 1, 0.0};
  }
  d.arm = arm;
  d.max_velocity = vmax;
  d.max_acceleration = amax;
  return d;
}

// Teleoperation limits, well under the motors' no-load speeds (H54 ~3.4 rad/s, H42 ~2.9 rad/s).
constexpr Joints<double> kTeleopVelocity{1.0, 1.0, 1.0, 1.5, 1.5, 1.5};
constexpr Joints<double> kTeleopAcceleration{3.0, 3.0, 3.0, 5.0, 5.0, 5.0};
constexpr std::array<const char*, 6> kPaperMotors{"H54-100-S500-R", "H54-200-S500-R", "H54-200-S500-R",
                                                  "H54-100-S500-R", "H42-20-S300-R",  "H42-20-S300-R"};

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw std::runtime_error(field + ": " + message);
}

double number(const json& j, const char* key, const std::string& where, bool required = true, double fallback = 0) {
  const std::string field = where.empty() ? std::string(key) : where + "." + key;
  if (!j.contains(key)) {
    if (required) fail(field, "missing");
    return fallback;
  }
  const json& v = j.at(key);
  if (!v.is_number()) fail(field, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(field, "must be finite");
  return d;
}

Joints<double> six(const json& j, const char* key, const std::string& where) {
  const std::string field = where + "." + key;
  if (!j.contains(key) || !j.at(key).is_array() || j.at(key).size() != 6) fail(field, "must be an array of 6 numbers");
  Joints<double> r{};
  for (std::size_t i = 0; i < 6; ++i) {
    if (!j.at(key)[i].is_number()) fail(field + "[" + std::to_string(i) + "]", "must be a number");
    r[i] = j.at(key)[i].get<double>();
  }
  return r;
}


}  // namespace

ArmDescription paperArmDescription() {
  return describe("paper", "6R arm of the paper (Table 1), Dynamixel Pro motors (Table 2)", paperArm<double>(),
                  kTeleopVelocity, kTeleopAcceleration, kPaperMotors);
}

const std::array<const char*, 3>& presetNames() noexcept {
  static constexpr std::array<const char*, 3> names{"paper", "kuka-kr6-r700", "abb-irb2400"};
  return names;
}

ArmDescription presetArmDescription(const std::string& name) {
  if (name == "paper") return paperArmDescription();
  // The industrial presets keep the paper's motor table so the mock board can drive them.
  if (name == "kuka-kr6-r700")
    return describe(name, "KUKA KR6 R700 sixx (OPW parameters)", kukaKr6R700<double>(), kTeleopVelocity,
                    kTeleopAcceleration, kPaperMotors);
  if (name == "abb-irb2400")
    return describe(name, "ABB IRB 2400/10 (OPW parameters)", abbIrb2400<double>(), kTeleopVelocity,
                    kTeleopAcceleration, kPaperMotors);
  std::string known;
  for (const char* n : presetNames()) known += std::string(known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown arm preset '" + name + "' (known: " + known + ")");
}

ArmDescription parseArmDescription(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    fail("arm file", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail("arm file", "must be a JSON object");
  ArmDescription d = paperArmDescription();
  d.name = j.value("name", std::string("custom"));
  d.title = j.value("title", d.name);
  Arm& a = d.arm;
  if (j.contains("opw") && j.contains("geometry")) fail("geometry", "give either geometry or opw, not both");
  if (j.contains("opw")) {
    const json& o = j.at("opw");
    if (!o.is_object()) fail("opw", "must be an object");
    if (std::fabs(number(o, "b", "opw", false, 0.0)) > 0) fail("opw.b", "lateral offset b must be 0 for this arm class");
    const Joints<double> sign = o.contains("sign_corrections") ? six(o, "sign_corrections", "opw") : Joints<double>{1, 1, 1, 1, 1, 1};
    const Joints<double> off = o.contains("offsets") ? six(o, "offsets", "opw") : Joints<double>{};
    for (double s : sign)
      if (s != 1 && s != -1) fail("opw.sign_corrections", "entries must be 1 or -1");
    a = armFromOpw<double>(number(o, "a1", "opw"), number(o, "a2", "opw"), number(o, "c1", "opw"), number(o, "c2", "opw"),
                           number(o, "c3", "opw"), number(o, "c4", "opw"), sign, off);
  } else if (j.contains("geometry")) {
    const json& g = j.at("geometry");
    if (!g.is_object()) fail("geometry", "must be an object");
    a = Arm{};
    a.d1 = number(g, "d1", "geometry"); a.a1 = number(g, "a1", "geometry"); a.a2 = number(g, "a2", "geometry");
    a.a3 = number(g, "a3", "geometry"); a.d4 = number(g, "d4", "geometry"); a.d6 = number(g, "d6", "geometry");
  } else {
    fail("geometry", "missing (give geometry {d1,a1,a2,a3,d4,d6} or opw {a1,a2,b,c1,c2,c3,c4})");
  }
  if (!(a.a2 > 0)) fail("geometry.a2", "upper arm length must be > 0");
  if (!(a.d4 > 0)) fail("geometry.d4", "forearm length must be > 0");
  if (!(a.d6 >= 0)) fail("geometry.d6", "must be >= 0");

  if (!j.contains("joints") || !j.at("joints").is_array() || j.at("joints").size() != 6)
    fail("joints", "must be an array of 6 joint objects");
  const bool from_opw = j.contains("opw");
  for (std::size_t i = 0; i < 6; ++i) {
    const json& jj = j.at("joints")[i];
    const std::string w = "joints[" + std::to_string(i) + "]";
    if (!jj.is_object()) fail(w, "must be an object");
    d.joint_names[i] = jj.value("name", "joint" + std::to_string(i + 1));
    if (!from_opw) {
      a.direction[i] = number(jj, "direction", w, false, 1.0);
      a.offset[i] = number(jj, "offset", w, false, 0.0);
      if (a.direction[i] != 1 && a.direction[i] != -1) fail(w + ".direction", "must be 1 or -1");
    }
    a.continuous[i] = jj.value("continuous", false);
    a.lower[i] = number(jj, "lower", w, !a.continuous[i], -kPi<double>);
    a.upper[i] = number(jj, "upper", w, !a.continuous[i], kPi<double>);
    if (!(a.lower[i] <= a.upper[i])) fail(w + ".lower", "must not exceed upper");
    d.max_velocity[i] = number(jj, "max_velocity", w, false, kTeleopVelocity[i]);
    d.max_acceleration[i] = number(jj, "max_acceleration", w, false, kTeleopAcceleration[i]);
    if (!(d.max_velocity[i] > 0)) fail(w + ".max_velocity", "must be > 0");
    if (!(d.max_acceleration[i] > 0)) fail(w + ".max_acceleration", "must be > 0");
  }
  if (j.contains("tool")) {
    const json& t = j.at("tool");
    const Pose<double> opw_tool = a.tool;  // OPW presets already carry their flange rotation
    Pose<double> tool;
    if (t.contains("position")) {
      const json& p = t.at("position");
      tool.p = {number(p, "x", "tool.position"), number(p, "y", "tool.position"), number(p, "z", "tool.position")};
    }
    if (t.contains("orientation")) {
      const json& q = t.at("orientation");
      const double x = number(q, "x", "tool.orientation"), y = number(q, "y", "tool.orientation"),
                   z = number(q, "z", "tool.orientation"), w = number(q, "w", "tool.orientation");
      const double n = std::sqrt(x * x + y * y + z * z + w * w);
      if (std::fabs(n - 1) > kQuaternionNormTolerance) fail("tool.orientation", "quaternion norm " + std::to_string(n) + " is not 1");
      tool.R = rotationOf(Quaternion<double>{x, y, z, w});
    }
    a.tool = opw_tool * tool;
  }
  if (j.contains("motors")) {
    const json& m = j.at("motors");
    if (!m.is_array() || m.size() != 6) fail("motors", "must be an array of 6 motor objects");
    for (std::size_t i = 0; i < 6; ++i) {
      const std::string w = "motors[" + std::to_string(i) + "]";
      const json& mm = m[i];
      if (!mm.is_object()) fail(w, "must be an object");
      const double id = number(mm, "id", w);
      if (id < 1 || id > 252 || id != std::floor(id)) fail(w + ".id", "must be an integer 1..252");
      d.motors[i].id = static_cast<int>(id);
      if (!mm.contains("model") || !mm.at("model").is_string()) fail(w + ".model", "must be a model name string");
      d.motors[i].model = mm.at("model").get<std::string>();
      const double dir = number(mm, "direction", w, false, 1.0);
      if (dir != 1 && dir != -1) fail(w + ".direction", "must be 1 or -1");
      d.motors[i].direction = static_cast<int>(dir);
      d.motors[i].zero_offset = number(mm, "zero_offset", w, false, 0.0);
    }
    for (std::size_t i = 0; i < 6; ++i)
      for (std::size_t k = i + 1; k < 6; ++k)
        if (d.motors[i].id == d.motors[k].id) fail("motors[" + std::to_string(k) + "].id", "duplicate motor id");
  }
  return d;
}

ArmDescription loadArmDescription(const std::string& path_or_preset) {
  for (const char* n : presetNames())
    if (path_or_preset == n) return presetArmDescription(path_or_preset);
  std::ifstream in(path_or_preset);
  if (!in) throw std::runtime_error("arm file '" + path_or_preset + "': cannot open (and it is not a preset name)");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return parseArmDescription(ss.str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("arm file '" + path_or_preset + "': " + e.what());
  }
}

std::string toJson(const ArmDescription& d) {
  const Arm& a = d.arm;
  json j;
  j["name"] = d.name;
  j["title"] = d.title;
  j["geometry"] = {{"d1", a.d1}, {"a1", a.a1}, {"a2", a.a2}, {"a3", a.a3}, {"d4", a.d4}, {"d6", a.d6}};
  json joints = json::array();
  for (std::size_t i = 0; i < 6; ++i) {
    json jj = {{"name", d.joint_names[i]}, {"direction", a.direction[i]}, {"offset", a.offset[i]},
               {"lower", a.lower[i]}, {"upper", a.upper[i]}, {"continuous", a.continuous[i]},
               {"max_velocity", d.max_velocity[i]}, {"max_acceleration", d.max_acceleration[i]}};
    joints.push_back(jj);
  }
  j["joints"] = joints;
  const Quaternion<double> q = quaternionOf(a.tool.R);
  j["tool"] = {{"position", {{"x", a.tool.p.x}, {"y", a.tool.p.y}, {"z", a.tool.p.z}}},
               {"orientation", {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}}};
  json motors = json::array();
  for (const MotorConfig& m : d.motors)
    motors.push_back({{"id", m.id}, {"model", m.model}, {"direction", m.direction}, {"zero_offset", m.zero_offset}});
  j["motors"] = motors;
  return j.dump(2);
}

}  // namespace ik6r
