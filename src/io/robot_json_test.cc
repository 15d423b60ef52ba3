#include "eyeinhand/io/robot_json.h"

#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

TEST(RobotJson, PerJointRoundTrip) {
  const RobotModel a = RobotModel::KukaKr6R900();
  const nlohmann::json j = RobotToJson(a);
  const RobotModel b = RobotFromJson(JsonField(j, "mem.json"));
  JointVector q;
  q << 0.1, -0.4, 0.7, 1.1, -0.3, 2.0;
  EXPECT_LT((a.BaseFromWrist(q).ToMatrix() - b.BaseFromWrist(q).ToMatrix()).norm(), 1e-9);
}

TEST(RobotJson, DhFormMatchesPreset) {
  const nlohmann::json j = nlohmann::json::parse(R"({"name": "kr6", "dh": "standard", "rows": [
    {"a": 25, "alpha_deg": -90, "d": 400}, {"a": 455, "offset_deg": -90}, {"a": 35, "alpha_deg": -90},
    {"alpha_deg": 90, "d": 420}, {"alpha_deg": -90}, {"d": 80}]})");
  const RobotModel m = RobotFromJson(JsonField(j, "kr6.json"));
  const RobotModel p = RobotModel::KukaKr6R900();
  JointVector q;
  q << 0.3, 0.2, -0.1, 0.5, 0.4, -0.2;
  EXPECT_LT((m.BaseFromWrist(q).ToMatrix() - p.BaseFromWrist(q).ToMatrix()).norm(), 1e-9);
}

TEST(RobotJson, SevenJointModifiedDhMatchesPandaPreset) {
  // Franka's table as a user would type it (mm, degrees), with the flange as last_from_wrist.
  const nlohmann::json j = nlohmann::json::parse(R"({"name": "panda", "dh": "modified", "rows": [
    {"d": 333}, {"alpha_deg": -90}, {"alpha_deg": 90, "d": 316}, {"a": 82.5, "alpha_deg": 90},
    {"a": -82.5, "alpha_deg": -90, "d": 384}, {"alpha_deg": 90}, {"a": 88, "alpha_deg": 90}],
    "last_from_wrist": {"translation": [0, 0, 107]}})");
  const RobotModel m = RobotFromJson(JsonField(j, "panda.json"));
  const RobotModel p = RobotModel::FrankaPanda();
  ASSERT_EQ(m.num_joints(), 7);
  JointValues q(7);
  q << 0.3, -0.2, 0.1, -1.9, 0.4, 1.6, -0.7;
  EXPECT_LT((m.BaseFromWrist(q).ToMatrix() - p.BaseFromWrist(q).ToMatrix()).norm(), 1e-9);
}

TEST(RobotJson, PrismaticPerJointRoundTrip) {
  const nlohmann::json j = nlohmann::json::parse(R"({"name": "rail-arm", "joints": [
    {"name": "rail", "type": "prismatic", "axis": [1, 0, 0], "zero": 25},
    {"name": "q1", "translation": [0, 0, 300], "axis": [0, 0, 1], "zero_deg": 10},
    {"name": "lift", "type": "prismatic", "translation": [100, 0, 0], "axis": [0, 0, 1]}]})");
  const RobotModel a = RobotFromJson(JsonField(j, "rail.json"));
  ASSERT_EQ(a.num_joints(), 3);
  EXPECT_EQ(a.joint(0).type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(a.joint(0).zero, 25.0);
  EXPECT_NEAR(a.joint(1).zero, 10.0 * kPi / 180.0, 1e-15);
  // Reading 25 on the rail is its zero; the lift raises the wrist by its reading.
  JointValues q(3);
  q << 25.0, 10.0 * kPi / 180.0, 40.0;
  EXPECT_LT((a.BaseFromWrist(q).translation - Eigen::Vector3d(100, 0, 340)).norm(), 1e-12);
  const RobotModel b = RobotFromJson(JsonField(RobotToJson(a), "mem.json"));
  ASSERT_EQ(b.num_joints(), 3);
  EXPECT_EQ(b.joint(2).type, JointType::kPrismatic);
  q << 10.0, 0.4, -30.0;
  EXPECT_LT((a.BaseFromWrist(q).ToMatrix() - b.BaseFromWrist(q).ToMatrix()).norm(), 1e-12);
}

TEST(RobotJson, AnglesOfAnyFiniteSizeGiveFiniteKinematics) {
  // Degrees times pi overflow past 5.7e307: the conversion must not (1e308 deg is a finite angle).
  for (const char* text :
       {R"({"name": "a", "joints": [{"axis": [0, 0, 1], "zero_deg": 1e308}, {"translation": [0, 0, 300], "axis": [0, 1, 0], "zero_deg": -1.7e308}]})",
        R"({"name": "b", "dh": "standard", "rows": [{"a": 25, "alpha_deg": 1e308, "d": 400}, {"a": 455, "offset_deg": -1e308}]})"}) {
    SCOPED_TRACE(text);
    const RobotModel m = RobotFromJson(JsonField(nlohmann::json::parse(text), "r.json"));
    EXPECT_TRUE(m.BaseFromWrist(m.Zeros()).ToMatrix().allFinite());
    const RobotModel back = RobotFromJson(JsonField(RobotToJson(m), "mem.json"));
    EXPECT_TRUE(back.BaseFromWrist(back.Zeros()).ToMatrix().allFinite());
  }
}

TEST(RobotJson, ErrorsNameTheField) {
  auto msg = [](const std::string& text) {
    try {
      RobotFromJson(JsonField(nlohmann::json::parse(text), "r.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(R"({"joints": []})").find("expected 1 to 64 joints, got 0"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1], "zero": 3}]})").find("use 'zero_deg'"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1], "type": "prismatic", "zero_deg": 3}]})").find("use 'zero'"),
            std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1], "type": "spherical"}]})").find("joints[0].type"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1], "axiz": [0,0,1]}]})").find("unknown key 'axiz'"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1]}], "flange": {}})").find("unknown key 'flange'"), std::string::npos);
  EXPECT_NE(msg(R"({"dh": "standard", "rows": [{"a": 1, "theta": 2}]})").find("unknown key 'theta'"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,0]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]}]})")
                .find("joints[0].axis"),
            std::string::npos);
  EXPECT_NE(msg(R"({"dh": "x", "rows": []})").find("'dh'"), std::string::npos);
  EXPECT_THROW(ReadRobot("no-such-robot"), InputError);
}

}  // namespace
}  // namespace eyeinhand
