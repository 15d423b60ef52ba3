// Monte Carlo of the joint-zero procedures under pixel noise (robot/joint_zeros.h): over 100 seeds
// per noise level, the mean of z^2 = (error / predicted sd)^2 of each zero is chi-square / 100.
#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/robot/joint_zeros.h"
#include "eyeinhand/sim/robot_cell.h"

namespace eyeinhand {
namespace {

TEST(JointZerosMonteCarlo, PredictedSdMatchesTheScatter) {
  // chi-square with 100 dof: [63.9, 148.2] holds 99.9 % (two-sided 0.05 % each): mean z^2 within
  // [0.64, 1.48] if the predicted sd is right. The designs' stopping rule and the estimated sd add a
  // few percent; a sd wrong by 25 % fails.
  const int kSeeds = 100;
  for (double noise : {0.1, 0.5}) {
    double sum_z2[kNumJoints] = {0};
    for (int seed = 1; seed <= kSeeds; ++seed) {
      RobotCellOptions o;
      o.noise_sigma_px = noise;
      o.seed = static_cast<unsigned>(1000 + seed);
      SimulatedRobotCell cell(o);
      const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
      ASSERT_EQ(rep.status, Status::kOk) << rep.message << " seed " << seed;
      const JointVector truth = cell.TrueZeros();
      for (int i = 1; i <= 4; ++i) {
        const double z = (rep.zeros[i] - truth[i]) / std::sqrt(rep.covariance(i, i));
        sum_z2[i] += z * z;
      }
    }
    for (int i = 1; i <= 4; ++i) {
      const double mean = sum_z2[i] / kSeeds;
      EXPECT_GT(mean, 0.64) << "q0_" << i + 1 << " noise " << noise;
      EXPECT_LT(mean, 1.48) << "q0_" << i + 1 << " noise " << noise;
    }
  }
}

}  // namespace
}  // namespace eyeinhand
