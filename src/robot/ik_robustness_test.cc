// InverseKinematics::Solve never returns a non-finite joint angle: a pose that is not finite (a
// rotation vector of 1e308 deg overflows) is invalid input, and solutions with non-finite angles
// are dropped with a degenerate status when none is left.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/robot/inverse_kinematics.h"

namespace eyeinhand {
namespace {

TEST(IkRobustness, NonFinitePoseIsInvalidInput) {
  const InverseKinematicsResult setup = InverseKinematics::Create(*RobotModel::Preset("aid-v5"));
  ASSERT_TRUE(setup.IsUsable()) << setup.message;
  const InverseKinematics& ik = *setup.solver;
  // --pose 500,0,800,0,1e308,0: the rotation vector's norm overflows; NaN joints were returned as ok.
  const Rigid3 target = Rigid3::FromRotationVector(Eigen::Vector3d(0, RadFromDeg(1e308), 0), Eigen::Vector3d(500, 0, 800));
  const IkResult r = ik.Solve(target);
  for (int k = 0; k < r.num_solutions; ++k) EXPECT_TRUE(r.solutions[k].q.allFinite());
  if (!target.rotation.allFinite()) {
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_EQ(r.num_solutions, 0);
  }
  Rigid3 nan_t;
  nan_t.translation.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ik.Solve(nan_t).status, Status::kInvalidInput);
}

TEST(IkRobustness, SolutionsAreFiniteOverRandomAndExtremePoses) {
  for (const std::string& name : RobotModel::PresetNames()) {
    const RobotModel robot = *RobotModel::Preset(name);
    const InverseKinematicsResult setup = InverseKinematics::Create(robot);
    if (!setup.IsUsable()) continue;
    const InverseKinematics& ik = *setup.solver;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
      // Poses from reachable to far outside the workspace (translations up to 1e12).
      const double scale = std::pow(10.0, 3.0 * (i % 5));
      const Rigid3 target = Rigid3::FromRotationVector(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0,
                                                       Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale);
      const IkResult r = ik.Solve(target);
      for (int k = 0; k < r.num_solutions; ++k) ASSERT_TRUE(r.solutions[k].q.allFinite()) << name << " pose " << i;
      if (r.status == Status::kOk) EXPECT_GT(r.num_solutions, 0);
    }
  }
}

}  // namespace
}  // namespace eyeinhand
