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

TEST(RobotJson, ErrorsNameTheField) {
  auto msg = [](const std::string& text) {
    try {
      RobotFromJson(JsonField(nlohmann::json::parse(text), "r.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,1]}]})").find("expected 6 joints, got 1"), std::string::npos);
  EXPECT_NE(msg(R"({"joints": [{"axis": [0,0,0]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]},{"axis": [0,0,1]}]})")
                .find("joints[0].axis"),
            std::string::npos);
  EXPECT_NE(msg(R"({"dh": "x", "rows": []})").find("'dh'"), std::string::npos);
  EXPECT_THROW(ReadRobot("no-such-robot"), InputError);
}

}  // namespace
}  // namespace eyeinhand
