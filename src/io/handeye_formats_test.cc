#include "eyeinhand/io/handeye_formats.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <random>
#include <sstream>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

Rigid3 RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d rv(n(rng), n(rng), n(rng));
  return Rigid3::FromRotationVector(rv, Eigen::Vector3d(50 * n(rng), 50 * n(rng), 50 * n(rng)));
}

// The tokens of the line that starts with `prefix`.
std::vector<std::string> LineTokens(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::istringstream words(line.substr(prefix.size()));
    std::vector<std::string> tokens;
    for (std::string w; words >> w;) tokens.push_back(w);
    return tokens;
  }
  return {};
}

TEST(HandEyeFormats, RollPitchYawRoundTripsIncludingGimbalLock) {
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = RandomPose(rng).rotation;
    EXPECT_LT((RotationFromRollPitchYaw(RollPitchYawFromRotation(r)) - r).norm(), 1e-12);
  }
  const Eigen::Matrix3d lock = RotationFromRollPitchYaw({0.3, M_PI / 2, -0.2});
  EXPECT_LT((RotationFromRollPitchYaw(RollPitchYawFromRotation(lock)) - lock).norm(), 1e-9);
  // URDF's convention on a single axis: yaw is about z.
  EXPECT_NEAR(RollPitchYawFromRotation(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix()).z(),
              0.5, 1e-15);
}

TEST(HandEyeFormats, RosTextRebuildsTheTransformInMetres) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Rigid3 x = RandomPose(rng);
    const std::string text = RosStaticTransformText(x, 0.001, "tool0", "camera_optical_frame");
    const auto t = LineTokens(text, "rosrun tf2_ros static_transform_publisher ");
    ASSERT_EQ(t.size(), 9u) << text;
    EXPECT_EQ(t[7], "tool0");
    EXPECT_EQ(t[8], "camera_optical_frame");
    const Eigen::Vector3d xyz(std::stod(t[0]), std::stod(t[1]), std::stod(t[2]));
    const Eigen::Quaterniond q(std::stod(t[6]), std::stod(t[3]), std::stod(t[4]), std::stod(t[5]));
    EXPECT_LT((xyz - x.translation * 0.001).norm(), 1e-15);
    EXPECT_LT((q.toRotationMatrix() - x.rotation).norm(), 1e-14);
    // The URDF origin gives the same rotation.
    const auto origin = LineTokens(text, "#     <origin xyz=\"");
    ASSERT_FALSE(origin.empty());
    const std::size_t rpy_at = text.find("rpy=\"") + 5;
    std::istringstream rpy_in(text.substr(rpy_at, text.find('"', rpy_at) - rpy_at));
    Eigen::Vector3d rpy;
    rpy_in >> rpy.x() >> rpy.y() >> rpy.z();
    EXPECT_LT((RotationFromRollPitchYaw(rpy) - x.rotation).norm(), 1e-14);
    const auto ros2 = LineTokens(text, "ros2 run tf2_ros static_transform_publisher ");
    ASSERT_EQ(ros2.size(), 18u);
    EXPECT_EQ(ros2[0], "--x");
    EXPECT_EQ(std::stod(ros2[13]), q.w());
  }
  EXPECT_THROW(RosStaticTransformText(Rigid3(), 1.0, "tool 0", "cam"), InputError);
  EXPECT_THROW(RosStaticTransformText(Rigid3(), 1.0, "tool0", ""), InputError);
}

TEST(HandEyeFormats, VispPoseVectorOfThePublishedFrankaResult) {
  // ViSP's eye-in-hand tutorial prints eMc as a matrix (6 digits) and as a pose vector
  // (INDEX.md section 11): the matrix written as vpPoseVector gives that vector to the
  // rounding of the matrix (5e-7 per entry -> ~1e-6 rad).
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRows<3>() << -0.0110121, -0.999915, 0.0069391, 0.0577152,  //
      0.999929, -0.0109794, 0.00473584, -0.0339249,                //
      -0.00465925, 0.00699075, 0.999965, -0.0422769;
  Rigid3 e_from_c = Rigid3::FromMatrix(m);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(e_from_c.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  e_from_c.rotation = svd.matrixU() * svd.matrixV().transpose();  // nearest rotation
  const YAML::Node y = YAML::Load(VispPoseVectorYaml(e_from_c, 1.0));
  EXPECT_EQ(y["rows"].as<int>(), 6);
  EXPECT_EQ(y["cols"].as<int>(), 1);
  ASSERT_EQ(y["data"].size(), 6u);
  const double published[6] = {0.05771519632, -0.03392488515, -0.04227690244,
                               0.001783530191, 0.009173747947, 1.581782359};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(y["data"][i][0].as<double>(), published[i], 1e-5) << i;
  // mm data -> metres.
  const YAML::Node mm = YAML::Load(VispPoseVectorYaml(Rigid3(Eigen::Matrix3d::Identity(), {10, 20, 30}), 0.001));
  EXPECT_DOUBLE_EQ(mm["data"][2][0].as<double>(), 0.03);
}

// Eye-to-hand X is base_from_cam: its ROS transform hangs from the base, not from the flange.
TEST(HandEyeFormats, DefaultParentFrameFollowsTheMount) {
  EXPECT_EQ(DefaultParentFrame(HandEyeMount::kEyeInHand), "tool0");
  EXPECT_EQ(DefaultParentFrame(HandEyeMount::kEyeToHand), "base_link");
  const std::string text =
      RosStaticTransformText(Rigid3(), 0.001, DefaultParentFrame(HandEyeMount::kEyeToHand), "camera_optical_frame");
  const std::vector<std::string> ros1 = LineTokens(text, "rosrun tf2_ros static_transform_publisher ");
  ASSERT_EQ(ros1.size(), 9u) << text;
  EXPECT_EQ(ros1[7], "base_link");
  EXPECT_NE(text.find("<parent link=\"base_link\"/>"), std::string::npos) << text;
}

TEST(HandEyeFormats, NamesAndUnits) {
  EXPECT_EQ(HandEyeFormatFromName("ros"), HandEyeFormat::kRos);
  EXPECT_EQ(HandEyeFormatFromName("visp"), HandEyeFormat::kVisp);
  EXPECT_EQ(HandEyeFormatFromName("urdf"), std::nullopt);
  EXPECT_EQ(MetresPerUnit("mm"), 0.001);
  EXPECT_EQ(MetresPerUnit("furlong"), std::nullopt);
}

}  // namespace
}  // namespace eyeinhand
