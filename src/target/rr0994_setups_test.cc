#include "eyeinhand/target/rr0994_setups.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// The calibration study's 240 centres all lie >= 6 px inside the 256 x 256 image (the condition the
// grid was chosen under).
TEST(Rr0994Setups, CalibrationStudyGridInsideTheImage) {
  const Camera camera = Rr0994SimulationCamera();
  const Rigid3 pose = CalibrationStudyCamFromObject();
  const std::vector<Eigen::Vector3d> centres = CalibrationStudyTarget().Centres();
  ASSERT_EQ(centres.size(), 240u);
  double margin = 1e9;
  for (const Eigen::Vector3d& x : centres) {
    Eigen::Vector2d px;
    ASSERT_TRUE(camera.Project(pose * x, &px));
    margin = std::min({margin, px.x(), px.y(), camera.width() - 1 - px.x(), camera.height() - 1 - px.y()});
  }
  EXPECT_GE(margin, 6.0);
}

// The two wrist_from_cam of the report's experiments are the same measurement (§4.2): a rotation of
// 1.98 deg (the printed matrix, to its 4 decimals) and T = (0, -8, 189) mm; the joint-zero cell
// only replaces the printed axis.
TEST(Rr0994Setups, WristFromCamOfBothExperimentsIsTheMeasuredOne) {
  const Rigid3 printed = HandEyeStudyWristFromCam(), cell = JointZeroCellWristFromCam();
  EXPECT_NEAR(DegFromRad(AxisAngleFromRotation(printed.rotation).angle), 1.98, 0.02);
  EXPECT_NEAR(DegFromRad(AxisAngleFromRotation(cell.rotation).angle), 1.98, 1e-12);
  EXPECT_EQ(printed.translation, Eigen::Vector3d(0, -8, 189));
  EXPECT_EQ(cell.translation, printed.translation);
  EXPECT_LE((printed.rotation.transpose() * printed.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Rr0994Setups, TargetsOfTheExperiments) {
  const DiskGridTarget d = DefaultDiskGridTarget(), c = CalibrationStudyTarget();
  EXPECT_EQ(d.DisksPerPlane(), 48);
  EXPECT_EQ(c.DisksPerPlane(), 48);
  EXPECT_EQ(d.stage_z, c.stage_z);
  EXPECT_EQ(d.pitch, 32.0);
  EXPECT_EQ(c.pitch, 30.0);
  const std::vector<Eigen::Vector3d> h = HandEyeStudyTargetPoints();
  ASSERT_EQ(h.size(), 240u);
  EXPECT_EQ(h[1] - h[0], Eigen::Vector3d(0, 20, 0));
  EXPECT_EQ(h[8] - h[0], Eigen::Vector3d(20, 0, 0));
  EXPECT_EQ(h[48] - h[0], Eigen::Vector3d(0, 0, -50));
}

}  // namespace
}  // namespace eyeinhand
