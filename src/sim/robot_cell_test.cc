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

// Another image at the same configuration is not a move, and carries new noise.
TEST(RobotCell, ObserveAgainCountsAnImageNotAMove) {
  RobotCellOptions o;
  o.noise_sigma_px = 0.1;
  SimulatedRobotCell cell(o);
  const JointVector q = cell.TrueZeros();
  const CameraObservation a = cell.MoveAndObserve(q);
  const CameraObservation b = cell.ObserveAgain(q);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_EQ(cell.moves(), 1);
  EXPECT_EQ(cell.images(), 2);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_NE(a.points[0], b.points[0]);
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
}

TEST(JointZeros, DefectsLeaveAboutAPixelOnQ2Q3) {
  RobotCellOptions o;
  o.defects = RobotDefects::ReportLike();
  SimulatedRobotCell cell(o);
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  const JointVector truth = cell.TrueZeros();
  // RR-0994 sec. 2.5: q0_5 perfect, q0_2/q0_3 leave about a pixel, the IK check <= 3 px.
  EXPECT_LT(rep.q5.discrepancy_max_px, 1e-4);
  EXPECT_NEAR(rep.zeros[4], truth[4], 1e-7);
  EXPECT_GT(rep.q23.discrepancy_max_px, 0.5);
  EXPECT_LT(rep.q23.discrepancy_max_px, 2.0);
  EXPECT_LT(rep.check.max_discrepancy_px, 3.0);
}

TEST(JointZeros, WithNoiseWithinThreePredictedSd) {
  RobotCellOptions o;
  o.noise_sigma_px = 0.1;
  o.seed = 3;
  SimulatedRobotCell cell(o);
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  const JointVector truth = cell.TrueZeros();
  // Every zero within 3 of its predicted sd (the chain's propagation included); 4 checks, each
  // failing with probability 0.27 % if the sd is right. Many seeds: src/sim/joint_zeros_test.cc.
  for (int i = 1; i <= 4; ++i)
    EXPECT_LT(std::abs(rep.zeros[i] - truth[i]), 3.0 * std::sqrt(rep.covariance(i, i))) << "q0_" << i + 1;
  // The general identification on the same cell and noise is within its own 3 sd too.
  SimulatedRobotCell cell2(o);
  IdentificationOptions io;
  io.pixel_sigma = 0.1;
  io.noise_known = true;
  const IdentificationResult id = IdentifyKinematics(SimulateIdentificationProblem(cell2, 50, 4), io);
  ASSERT_EQ(id.status, Status::kOk);
  for (int i = 1; i <= 4; ++i) EXPECT_LT(std::abs(id.zeros[i].value - truth[i]), 3 * id.zeros[i].sd);
}

TEST(JointZeros, SearchThatCannotBracketStopsWithAStatus) {
  SimulatedRobotCell cell(RobotCellOptions{});
  JointZeroOptions o;
  o.search.half_range = 1e-4;  // +-0.006 deg around a zero that is 0.9 deg away
  o.search.max_shifts = 2;
  const ZeroSearchResult r = FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), o);
  EXPECT_EQ(r.status, Status::kNoConvergence);
  EXPECT_NE(r.message.find("bracket"), std::string::npos);
  EXPECT_LT(r.moves, 200);
}

TEST(JointZeros, LostSceneIsReportedNotHung) {
  RobotCellOptions co;
  co.require_in_image = true;
  SimulatedRobotCell cell(co);
  const ZeroSearchResult r = FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), JointZeroOptions{});
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("outside the image"), std::string::npos);
}


TEST(Identification, NoiseFreeRecoversTheIdentifiableZerosExactly) {
  SimulatedRobotCell cell(RobotCellOptions{});
  const IdentificationProblem p = SimulateIdentificationProblem(cell, 50, 7);
  ASSERT_EQ(p.configurations.size(), 50u);
  const IdentificationResult r = IdentifyKinematics(p);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 1; i <= 4; ++i) {
    EXPECT_TRUE(r.zeros[i].identified);
    EXPECT_NEAR(r.zeros[i].value, truth[i], 1e-9) << r.zeros[i].name;
  }
  // q0_1 and q0_6 merge with base_from_object / wrist_from_cam: detected by rank and fixed.
  EXPECT_FALSE(r.zeros[0].identified);
  EXPECT_FALSE(r.zeros[5].identified);
  EXPECT_NE(r.zeros[0].reason.find("base_from_object"), std::string::npos);
  EXPECT_NE(r.zeros[5].reason.find("wrist_from_cam"), std::string::npos);
  EXPECT_EQ(r.rank, r.num_candidates - 2);
  EXPECT_LT(r.rms_px, 1e-6);
  EXPECT_EQ(r.information.size(), 50u);
}

TEST(Identification, WithNoiseWithinThreePredictedSd) {
  RobotCellOptions o;
  o.noise_sigma_px = 0.2;
  o.seed = 11;
  SimulatedRobotCell cell(o);
  const IdentificationProblem p = SimulateIdentificationProblem(cell, 50, 8);
  IdentificationOptions io;
  io.pixel_sigma = 0.2;
  io.noise_known = true;
  const IdentificationResult r = IdentifyKinematics(p, io);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 1; i <= 4; ++i) {
    EXPECT_GT(r.zeros[i].sd, 0.0);
    EXPECT_LT(std::abs(r.zeros[i].value - truth[i]), 3.0 * r.zeros[i].sd) << r.zeros[i].name;
  }
  // The a-posteriori sigma agrees with the simulated noise (chi-square with ~380 dof: +-15%).
  EXPECT_NEAR(r.sigma, 1.0, 0.15);
}

TEST(Identification, WithLinkLengthsNoiseFree) {
  RobotCellOptions o;
  o.defects.d_l1 = 0.3;
  o.defects.d_l2 = -0.2;
  o.defects.d_l3 = 0.25;
  SimulatedRobotCell cell(o);
  const IdentificationProblem p = SimulateIdentificationProblem(cell, 50, 9);
  IdentificationOptions io;
  io.estimate_link_lengths = true;
  const IdentificationResult r = IdentifyKinematics(p, io);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(r.zeros[i].value, truth[i], 1e-8) << r.zeros[i].name;
  ASSERT_FALSE(r.lengths.empty());
  // L1 (translation of joint 2 along axis 1) merges with base_from_object; L2, L3 are found.
  for (const auto& l : r.lengths) {
    if (l.name == "L.q2.z") EXPECT_FALSE(l.identified);
    if (l.name == "L.q3.x") EXPECT_NEAR(l.value, 450.0 - 0.2, 1e-6);
    if (l.name == "L.q4.x") EXPECT_NEAR(l.value, 400.0 + 0.25, 1e-6);
  }
}

TEST(Identification, RequiredButUnidentifiableIsDegenerateWithTheRank) {
  SimulatedRobotCell cell(RobotCellOptions{});
  const IdentificationProblem p = SimulateIdentificationProblem(cell, 20, 10);
  IdentificationOptions io;
  io.required = {"q0_1"};
  const IdentificationResult r = IdentifyKinematics(p, io);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("q0_1"), std::string::npos);
  EXPECT_NE(r.message.find("rank"), std::string::npos);
}

TEST(Identification, OneRepeatedConfigurationCannotIdentifyTheZeros) {
  SimulatedRobotCell cell(RobotCellOptions{});
  IdentificationProblem p = SimulateIdentificationProblem(cell, 20, 10);
  for (auto& c : p.configurations) c = p.configurations[0];
  IdentificationOptions io;
  io.required = {"q0_2", "q0_3", "q0_4", "q0_5"};
  const IdentificationResult r = IdentifyKinematics(p, io);
  EXPECT_EQ(r.status, Status::kDegenerate);
  // One pose determines only the camera's pose: the frames themselves are already not separable.
  EXPECT_NE(r.message.find("rank"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace eyeinhand
