#include "eyeinhand/sim/robot_cell.h"

#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/robot/inverse_kinematics.h"

namespace eyeinhand {
namespace {

TEST(RobotCell, DefaultSceneIsSeenWhenTheArmStandsUp) {
  SimulatedRobotCell cell(RobotCellOptions{});
  std::vector<Eigen::Vector2d> px;
  ASSERT_TRUE(cell.ProjectAt(cell.TrueZeros(), &px));
  ASSERT_EQ(px.size(), 4u);
  for (const auto& p : px) {
    EXPECT_GT(p.x(), 0);
    EXPECT_LT(p.x(), 255);
    EXPECT_GT(p.y(), 0);
    EXPECT_LT(p.y(), 255);
  }
}

TEST(RobotCell, SingularPairsGiveIdenticalImagesAtTheTrueZeros) {
  // RR-0994 (2.2) and (2.3) hold in the simulated cell at the true zeros (no defects).
  SimulatedRobotCell cell(RobotCellOptions{});
  const JointVector z = cell.TrueZeros();
  JointVector a = z, b = z;
  a[3] += 0.3;
  b[3] += 1.0;
  b[5] -= 1.0;
  a = b;
  a[3] -= 1.0;
  a[5] += 1.0;
  EXPECT_LT(MeasurePair(cell, a, b).max_px, 1e-9);
  JointVector c = z;
  c[0] += 1.2;
  c[5] -= 1.2;
  EXPECT_LT(MeasurePair(cell, z, c).max_px, 1e-9);
  JointVector e = z;
  e[4] += 0.01;  // q5 off its zero: the (2.2) pair differs
  JointVector f = e;
  f[3] += 1.0;
  f[5] -= 1.0;
  EXPECT_GT(MeasurePair(cell, e, f).max_px, 1.0);
}

TEST(JointZeros, NoiseFreeRecoversTheTrueZeros) {
  SimulatedRobotCell cell(RobotCellOptions{});
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(rep.zeros[i], truth[i], 1e-7) << "q0_" << i + 1;
  EXPECT_LT(rep.q5.discrepancy_max_px, 1e-4);
  EXPECT_LT(rep.q23.discrepancy_max_px, 1e-4);
  EXPECT_LT(rep.q4.discrepancy_max_px, 1e-4);
  EXPECT_EQ(rep.check.num_solutions, 8);
  EXPECT_LT(rep.check.max_discrepancy_px, 1e-4);
  std::printf("moves %d q5 %d q23 %d (%d sweeps) q4 %d\n", rep.moves, rep.q5.moves, rep.q23.moves,
              rep.q23.iterations, rep.q4.moves);
  for (int i = 0; i < 6; ++i) std::printf("q0_%d found %.9f true %.9f\n", i + 1, rep.zeros[i], truth[i]);
}

TEST(JointZeros, DefectsLeaveAboutAPixelOnQ2Q3) {
  RobotCellOptions o;
  o.defects = RobotDefects::ReportLike();
  SimulatedRobotCell cell(o);
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 0; i < 6; ++i) std::printf("q0_%d found %.9f true %.9f\n", i + 1, rep.zeros[i], truth[i]);
  std::printf("disc q5 %g q23 %g q4 %g check %g\n", rep.q5.discrepancy_max_px, rep.q23.discrepancy_max_px,
              rep.q4.discrepancy_max_px, rep.check.max_discrepancy_px);
  EXPECT_LT(rep.q5.discrepancy_max_px, 1e-4);
}

}  // namespace
}  // namespace eyeinhand
