// The joint-zero procedures of RR-0994 ch. 2 (robot/joint_zeros.h) under pixel noise, on the
// simulated cell: errors against the predicted sd, the information bound of the pairs, the general
// identification, the chain's propagation, bounded cost.
#include "eyeinhand/robot/joint_zeros.h"

#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/robot/identification.h"
#include "eyeinhand/util/error.h"
#include "eyeinhand/sim/robot_cell.h"

namespace eyeinhand {
namespace {

SimulatedRobotCell MakeCell(double noise, unsigned seed, bool defects = false) {
  RobotCellOptions o;
  o.noise_sigma_px = noise;
  o.seed = seed;
  if (defects) o.defects = RobotDefects::ReportLike();
  return SimulatedRobotCell(o);
}

// Noise-free signed discrepancy of the (2.3) pair at (q2, q3), through the cell's true projection.
Eigen::VectorXd PairQ23(const SimulatedRobotCell& cell, double q2, double q3, double d) {
  JointVector a = cell.TrueZeros();
  a[1] = q2;
  a[2] = q3;
  JointVector b = a;
  b[0] += d;
  b[5] -= d;
  std::vector<Eigen::Vector2d> pa, pb;
  EXPECT_TRUE(cell.ProjectAt(a, &pa));
  EXPECT_TRUE(cell.ProjectAt(b, &pb));
  Eigen::VectorXd r(2 * pa.size());
  for (size_t k = 0; k < pa.size(); ++k) r.segment<2>(2 * k) = pa[k] - pb[k];
  return r;
}

TEST(JointZerosNoise, NoiseFreeToRoundingLevel) {
  // The designs shrink until the affine model's residual is at rounding level (1e-10 px), so the
  // zeros come out far below the 1e-9 rad step tolerance.
  SimulatedRobotCell cell = MakeCell(0.0, 1);
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  const JointVector truth = cell.TrueZeros();
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(rep.zeros[i], truth[i], 1e-10) << "q0_" << i + 1;
  EXPECT_EQ(rep.q23.images_per_configuration, 1);  // no noise probed: one image per configuration
  EXPECT_EQ(rep.q5.noise_px, 0.0);
}

TEST(JointZerosNoise, EachZeroWithinFourPredictedSd) {
  // 4 zeros x 3 noise levels x 4 seeds = 48 checks. With a right sd, P(|z| > 4) = 6.3e-5 each (0.3 %
  // for all 48; the sd comes from fits with >= 100 residual degrees of freedom, ~7 % relative error).
  // The sd must not be grossly too large either: per zero, sum z^2 over the 12 runs is chi-square
  // with 12 dof, above 3.07 with probability 99.9 % (fails if the sd is over-estimated ~2x).
  double sum_z2[kNumJoints] = {0};
  for (double noise : {0.05, 0.1, 0.3}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SimulatedRobotCell cell = MakeCell(noise, seed);
      const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
      ASSERT_EQ(rep.status, Status::kOk) << rep.message;
      const JointVector truth = cell.TrueZeros();
      for (int i = 1; i <= 4; ++i) {
        const double sd = std::sqrt(rep.covariance(i, i));
        ASSERT_GT(sd, 0.0);
        const double z = (rep.zeros[i] - truth[i]) / sd;
        EXPECT_LT(std::abs(z), 4.0) << "q0_" << i + 1 << " noise " << noise << " seed " << seed;
        sum_z2[i] += z * z;
      }
      // The probed noise is the simulated one (4 images x 8 coordinates, 24 dof: +-50 % at 99.9 %).
      EXPECT_NEAR(rep.q23.noise_px, noise, 0.5 * noise);
    }
  }
  for (int i = 1; i <= 4; ++i) EXPECT_GT(sum_z2[i], 3.07) << "q0_" << i + 1;
}

TEST(JointZerosNoise, Q2Q3NearTheInformationBoundOfThePairAndTheGeneralMethod) {
  // The Cramer-Rao bound of the (2.3) pair at the truth: one pair image (two images) gives covariance
  // 2 sigma^2 (J^T J)^-1, J the noise-free slope of the signed discrepancy. The search cannot beat
  // the bound for the images it took (images / 2 pair images), and pooling its designs should not
  // waste much: predicted sd within [0.9, 2.5] x the bound for its images (0.9: the sd is itself
  // estimated, ~7 %; 2.5: coarse scans, alternation and first designs spend up to ~1/4 of the images).
  const double noise = 0.1;
  SimulatedRobotCell cell = MakeCell(noise, 7);
  const JointZeroOptions options;
  const JointVector z = cell.TrueZeros();
  const double h = 1e-6;
  Eigen::MatrixXd J(8, 2);
  J.col(0) = (PairQ23(cell, z[1] + h, z[2], options.d_q23) - PairQ23(cell, z[1] - h, z[2], options.d_q23)) / (2 * h);
  J.col(1) = (PairQ23(cell, z[1], z[2] + h, options.d_q23) - PairQ23(cell, z[1], z[2] - h, options.d_q23)) / (2 * h);
  const Eigen::Matrix2d crlb_pair = 2 * noise * noise * (J.transpose() * J).inverse();
  const ZeroSearchResult r = FindZerosQ2Q3(cell, cell.nominal(), z[4], cell.nominal().Zeros(), options);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const double pair_images = r.images / 2.0;
  for (int k = 0; k < 2; ++k) {
    const double bound = std::sqrt(crlb_pair(k, k) / pair_images);
    EXPECT_GT(r.search_sd[k], 0.9 * bound) << k;
    EXPECT_LT(r.search_sd[k], 2.5 * bound) << k;
  }
  // The general identification with 50 configurations on the same cell and noise: the procedure's
  // budget (up to 8 designs x 9 configurations x 32 images) brings q0_2/q0_3 to its level.
  SimulatedRobotCell cell2 = MakeCell(noise, 7);
  IdentificationOptions io;
  io.pixel_sigma = noise;
  io.noise_known = true;
  const IdentificationResult id = IdentifyKinematics(SimulateIdentificationProblem(cell2, 50, 8), io);
  ASSERT_EQ(id.status, Status::kOk);
  for (int k = 0; k < 2; ++k) EXPECT_LT(r.search_sd[k], 2.0 * id.zeros[k + 1].sd) << k;
  // The flat direction: the smaller slope is two orders below the larger one (docs/robot.md).
  ASSERT_EQ(r.slopes_px_per_rad.size(), 2u);
  EXPECT_LT(r.slopes_px_per_rad[1], 0.02 * r.slopes_px_per_rad[0]);
}

TEST(JointZerosNoise, UpstreamGainIsTheSensitivityOfTheResult) {
  // Noise-free: the gain of (2.3) on the q0_5 it is given equals the change of its result when q0_5
  // moves (finite difference of two runs; the gain's own central difference is +-1e-3 rad).
  SimulatedRobotCell cell = MakeCell(0.0, 1);
  const JointVector z = cell.TrueZeros();
  const double dq5 = 2e-4;
  const ZeroSearchResult a = FindZerosQ2Q3(cell, cell.nominal(), z[4], cell.nominal().Zeros(), JointZeroOptions{}, 1e-8);
  const ZeroSearchResult b = FindZerosQ2Q3(cell, cell.nominal(), z[4] + dq5, cell.nominal().Zeros(), JointZeroOptions{});
  ASSERT_EQ(a.status, Status::kOk) << a.message;
  ASSERT_EQ(b.status, Status::kOk) << b.message;
  ASSERT_EQ(a.upstream_joints, std::vector<int>{4});
  ASSERT_EQ(a.upstream_gain.rows(), 2);
  for (int k = 0; k < 2; ++k) {
    const double fd = (b.zeros[k] - a.zeros[k]) / dq5;
    EXPECT_NEAR(a.upstream_gain(k, 0), fd, 1e-3 * (1.0 + std::abs(fd))) << k;
  }
  // The propagated variance adds G var G^T to the search's own.
  EXPECT_NEAR(a.covariance(0, 0), a.search_sd[0] * a.search_sd[0] + a.upstream_gain(0, 0) * a.upstream_gain(0, 0) * 1e-8,
              1e-12 * a.covariance(0, 0) + 1e-30);
}

TEST(JointZerosNoise, DefectsLeaveAboutAPixelUnderNoiseToo) {
  // RR-0994 sec. 2.5 with 0.1 px noise: the fitted model (noise averaged out) keeps about a pixel on
  // the (2.3) pair (1.05 px noise-free), q0_5 stays within its predicted sd (axes 4 and 6 remain
  // coaxial), the check of sec. 2.5 within the report's 3 px.
  SimulatedRobotCell cell = MakeCell(0.1, 2, true);
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  ASSERT_EQ(rep.status, Status::kOk) << rep.message;
  EXPECT_GT(rep.q23.fitted_discrepancy_max_px, 0.5);
  EXPECT_LT(rep.q23.fitted_discrepancy_max_px, 2.0);
  // q0_5 to the noise floor: the fitted value at the zero has per-coordinate sd <= sqrt(2) 0.1 /
  // sqrt(7) = 0.053 px (>= 7 pairs in a design); the largest of 4 points' norms (Rayleigh) stays below
  // 3.7 sd = 0.2 px at 99.9 %.
  EXPECT_LT(rep.q5.fitted_discrepancy_max_px, 0.2);
  EXPECT_LT(std::abs(rep.zeros[4] - cell.TrueZeros()[4]), 4.0 * rep.q5.predicted_sd[0]);
  EXPECT_LT(rep.check.max_discrepancy_px, 3.0);
}

TEST(JointZerosNoise, HopelessNoiseEndsWithinTheMoveBound) {
  // 20 px of noise on a 256 px image: whatever the outcome, the search stops within its bound:
  // probe 1 + coarse scans 2 x 11 x (max_shifts + 1) + designs 2 x 7 x max_refinements + finish 2.
  SimulatedRobotCell cell = MakeCell(20.0, 3);
  const JointZeroOptions o;
  const ZeroSearchResult r = FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), o);
  const int bound = 1 + 2 * o.search.coarse_samples * (o.search.max_shifts + 1) +
                    2 * o.search.samples_per_window * o.search.max_refinements + 2;
  EXPECT_LE(r.moves, bound);
  EXPECT_LE(r.images, 4 + 2 * o.search.coarse_samples * (o.search.max_shifts + 1) +
                          2 * o.search.samples_per_window * o.search.max_refinements * o.max_images_per_configuration +
                          2 * o.max_images_per_configuration);
  if (r.status == Status::kOk) {
    EXPECT_GT(r.predicted_sd[0], 0.0);
  } else {
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(JointZerosNoise, FixedImagesPerConfigurationAndAveraging) {
  SimulatedRobotCell cell = MakeCell(0.2, 4);
  JointZeroOptions o;
  o.images_per_configuration = 3;
  const ZeroSearchResult r = FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), o);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.images_per_configuration, 3);
  // MeasurePairVector averages: the sd of each component of r with K = 16 images per configuration
  // is sqrt(2) sigma / 4. 300 pairs x 8 components (2400 dof): the sample sd within +-8 % (> 5 sigma).
  const JointVector z = cell.TrueZeros();
  JointVector b = z;
  b[3] += 1.0;
  b[5] -= 1.0;
  double ss = 0.0;
  int n = 0;
  for (int rep = 0; rep < 300; ++rep) {
    const PairVector v = MeasurePairVector(cell, z, b, 16);
    ASSERT_TRUE(v.ok) << v.message;
    ss += v.r.squaredNorm();
    n += static_cast<int>(v.r.size());
  }
  EXPECT_NEAR(std::sqrt(ss / n), std::sqrt(2.0) * 0.2 / 4.0, 0.08 * std::sqrt(2.0) * 0.2 / 4.0);
}

TEST(JointZerosNoise, InvalidOptionsAreReportedByStatus) {
  SimulatedRobotCell cell = MakeCell(0.0, 1);
  JointZeroOptions o;
  o.target_sd = 0.0;
  const ZeroSearchResult q5 = FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), o);
  EXPECT_EQ(q5.status, Status::kInvalidInput);
  EXPECT_NE(q5.message.find("target_sd"), std::string::npos) << q5.message;
  EXPECT_EQ(q5.moves, 0);  // nothing measured
  o = JointZeroOptions{};
  o.max_images_per_configuration = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_images_per_configuration"), std::string::npos);
  const ZeroSearchResult q23 =
      FindZerosQ2Q3(cell, cell.nominal(), 0.0, cell.nominal().Zeros(), JointZeroOptions{}, -1.0);
  EXPECT_EQ(q23.status, Status::kInvalidInput);
  EXPECT_NE(q23.message.find("q05_variance"), std::string::npos) << q23.message;
}

}  // namespace
}  // namespace eyeinhand
