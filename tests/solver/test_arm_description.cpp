#include "ik6r/arm_description.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "ik6r/forward.hpp"
#include "ik6r/paper/protocol.hpp"

namespace ik6r {
namespace {

void expectSameKinematics(const Arm& a, const Arm& b) {
  paper::Rng rng(4);
  for (int n = 0; n < 200; ++n) {
    const Joints<double> q = paper::randomJoints(rng);
    const PoseError<double> e = poseError(forward(a, q), forward(b, q));
    ASSERT_LT(e.position, 1e-12);
    ASSERT_LT(e.rotation, 1e-12);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(a.continuous[i], b.continuous[i]);
    if (!a.continuous[i]) {
      EXPECT_NEAR(a.lower[i], b.lower[i], 1e-12);
      EXPECT_NEAR(a.upper[i], b.upper[i], 1e-12);
    }
  }
}

std::string expectError(const std::string& text) {
  try {
    parseArmDescription(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << text;
  return {};
}

TEST(ArmDescription, ShippedFilesEqualTheBuiltInPresets) {
  for (const char* name : presetNames()) {
    const ArmDescription file = loadArmDescription(std::string(IK6R_ARMS_DIR) + "/" + name + ".json");
    const ArmDescription builtin = presetArmDescription(name);
    EXPECT_EQ(file.name, builtin.name);
    expectSameKinematics(file.arm, builtin.arm);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(file.motors[i].id, builtin.motors[i].id);
      EXPECT_EQ(file.motors[i].model, builtin.motors[i].model);
      EXPECT_DOUBLE_EQ(file.max_velocity[i], builtin.max_velocity[i]);
    }
  }
}

TEST(ArmDescription, JsonRoundTrip) {
  for (const char* name : presetNames()) {
    const ArmDescription d = presetArmDescription(name);
    const ArmDescription back = parseArmDescription(toJson(d));
    expectSameKinematics(d.arm, back.arm);
    EXPECT_EQ(back.joint_names, d.joint_names);
  }
}

TEST(ArmDescription, PresetNameLoadsWithoutAFile) {
  EXPECT_EQ(loadArmDescription("paper").name, "paper");
  EXPECT_THROW(presetArmDescription("nope"), std::invalid_argument);
  EXPECT_THROW(loadArmDescription("/no/such/file.json"), std::runtime_error);
}

TEST(ArmDescription, ErrorsNameTheField) {
  EXPECT_NE(expectError("[1,2]").find("arm file"), std::string::npos);
  EXPECT_NE(expectError("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(expectError(R"({"joints": []})").find("geometry"), std::string::npos);
  const std::string geo = R"("geometry": {"d1":0.1,"a1":0,"a2":0.5,"a3":0,"d4":0.4,"d6":0.1})";
  EXPECT_NE(expectError("{" + geo + R"(, "joints": [1,2,3]})").find("joints"), std::string::npos);
  const std::string j = R"({"lower":-1,"upper":1})";
  const std::string six = "[" + j + "," + j + "," + j + "," + j + "," + j + "," + j + "]";
  EXPECT_NO_THROW(parseArmDescription("{" + geo + R"(, "joints": )" + six + "}"));
  EXPECT_NE(expectError("{" + geo + R"(, "joints": [{"lower":2,"upper":1},)" + j + "," + j + "," + j + "," + j + "," + j + "]}")
                .find("joints[0].lower"),
            std::string::npos);
  EXPECT_NE(expectError(R"({"geometry": {"d1":0.1,"a1":0,"a2":"x","a3":0,"d4":0.4,"d6":0.1}, "joints": )" + six + "}")
                .find("geometry.a2"),
            std::string::npos);
  EXPECT_NE(expectError("{" + geo + R"(, "joints": )" + six + R"(, "motors": [{"id":1,"model":"H54-100-S500-R"}]})")
                .find("motors"),
            std::string::npos);
  EXPECT_NE(expectError(R"({"opw": {"a1":0,"a2":0,"b":0.1,"c1":0.4,"c2":0.3,"c3":0.3,"c4":0.1}, "joints": )" + six + "}")
                .find("opw.b"),
            std::string::npos);
}

TEST(ArmDescription, ToolTransformFromFile) {
  const std::string geo = R"("geometry": {"d1":0.081,"a1":0.077,"a2":0.52,"a3":0.066,"d4":0.409,"d6":0.18})";
  const std::string j = R"({"lower":-3,"upper":3})";
  const std::string six = "[" + j + "," + j + "," + j + "," + j + "," + j + "," + j + "]";
  const ArmDescription d = parseArmDescription(
      "{" + geo + R"(, "joints": )" + six +
      R"(, "tool": {"position": {"x": 0, "y": 0, "z": 0.1}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}})");
  const Arm plain = paperArm<double>();
  const Joints<double> q{0.1, 1.2, 1.4, 0.3, 0.5, 0.2};
  const Pose<double> a = forward(d.arm, q), b = forward(plain, q);
  const Vec3<double> off = a.p - b.p;
  EXPECT_NEAR(std::sqrt(dot(off, off)), 0.1, 1e-12);
}

}  // namespace
}  // namespace ik6r
