#include "eyeinhand/robot/identification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// Camera-pose observations of a target from a robot whose zeros differ from the nominal ones:
// noise-free, so the identifiable zeros must come back to rounding.
IdentificationProblem PoseProblem(const RobotModel& nominal, const RobotModel& truth, int configurations,
                                  unsigned seed, const Rigid3& wrist_from_cam, const Rigid3& base_from_object) {
  IdentificationProblem p;
  p.robot = nominal;
  p.camera = Camera::Rr0994(800, 800, 320, 240, 0, 640, 480);
  p.wrist_from_cam = wrist_from_cam;
  p.base_from_object = base_from_object;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < configurations; ++k) {
    IdentificationConfiguration c;
    c.q.resize(nominal.num_joints());
    for (int i = 0; i < c.q.size(); ++i)
      c.q[i] = nominal.joint(i).type == JointType::kPrismatic ? 300.0 * u(rng) : 1.5 * u(rng);
    const Rigid3 base_from_cam = truth.BaseFromWrist(c.q) * wrist_from_cam;
    c.cam_from_object = base_from_cam.Inverse() * base_from_object;
    p.configurations.push_back(c);
  }
  return p;
}

TEST(Identification, SevenJointArmRecoversInjectedZerosWithoutNoise) {
  const RobotModel nominal = RobotModel::FrankaPanda();
  RobotModel truth = nominal;
  JointValues offsets(7);
  offsets << 0.01, -0.02, 0.015, 0.03, -0.012, 0.02, -0.025;  // rad
  truth.SetZeros(nominal.Zeros() + offsets);
  const Rigid3 wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.05, 1.5), Eigen::Vector3d(50, -10, 40));
  const Rigid3 base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(3.0, 0.1, 0), Eigen::Vector3d(600, 0, 0));
  const IdentificationResult r =
      IdentifyKinematics(PoseProblem(nominal, truth, 40, 5, wrist_from_cam, base_from_object));
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_EQ(r.zeros.size(), 7u);
  for (int i = 1; i <= 5; ++i) {
    EXPECT_TRUE(r.zeros[i].identified) << r.zeros[i].name;
    EXPECT_NEAR(r.zeros[i].value, truth.joint(i).zero, 1e-9) << r.zeros[i].name;
  }
  // The first and last zeros merge with base_from_object and wrist_from_cam, as for a 6R arm.
  EXPECT_FALSE(r.zeros[0].identified);
  EXPECT_FALSE(r.zeros[6].identified);
  // The chain with the identified model reproduces every observation.
  for (const auto& c : PoseProblem(nominal, truth, 5, 9, wrist_from_cam, base_from_object).configurations) {
    const Rigid3 pred = (r.robot.BaseFromWrist(c.q) * r.wrist_from_cam).Inverse() * r.base_from_object;
    EXPECT_LT(TranslationDistance(pred, *c.cam_from_object), 1e-6);
    EXPECT_LT(RotationDistance(pred, *c.cam_from_object), 1e-9);
  }
}

// Progress: the iterations, then one unit per configuration; never backwards, within the total,
// the same result as without a callback.
TEST(Identification, ProgressCountsIterationsThenConfigurations) {
  const RobotModel nominal = RobotModel::FrankaPanda();
  RobotModel truth = nominal;
  JointValues offsets(7);
  offsets << 0.01, -0.02, 0.015, 0.03, -0.012, 0.02, -0.025;
  truth.SetZeros(nominal.Zeros() + offsets);
  const Rigid3 wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.05, 1.5), Eigen::Vector3d(50, -10, 40));
  const Rigid3 base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(3.0, 0.1, 0), Eigen::Vector3d(600, 0, 0));
  const IdentificationProblem problem = PoseProblem(nominal, truth, 30, 5, wrist_from_cam, base_from_object);
  IdentificationOptions o;
  std::vector<std::pair<long, long>> calls;
  o.progress = [&](long done, long total) { calls.emplace_back(done, total); };
  const IdentificationResult r = IdentifyKinematics(problem, o);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const long total = o.max_iterations + 30;
  ASSERT_GE(calls.size(), 31u);
  int iterations = 0;
  for (size_t k = 0; k < calls.size(); ++k) {
    EXPECT_EQ(calls[k].second, total) << k;
    EXPECT_GE(calls[k].first, 0) << k;
    EXPECT_LT(calls[k].first, total) << k;
    if (k > 0) EXPECT_GE(calls[k].first, calls[k - 1].first) << k;
    iterations += calls[k].first < o.max_iterations;
  }
  EXPECT_EQ(calls.back().first, total - 1);
  EXPECT_GE(iterations, 1);
  const IdentificationResult quiet = IdentifyKinematics(problem);
  for (size_t i = 0; i < r.zeros.size(); ++i) EXPECT_EQ(r.zeros[i].value, quiet.zeros[i].value) << i;
}

TEST(Identification, PrismaticJointZeroIsIdentified) {
  // A rail (prismatic, along base x) carrying the Panda: the rail's zero is a length.
  std::vector<Joint> j = RobotModel::FrankaPanda().joints();
  Joint rail;
  rail.name = "rail";
  rail.type = JointType::kPrismatic;
  rail.axis = Eigen::Vector3d::UnitX();
  j.insert(j.begin(), rail);
  const RobotModel nominal("panda-on-rail", j, Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 107)));
  RobotModel truth = nominal;
  JointValues offsets = JointValues::Zero(8);
  offsets[0] = 4.0;   // length units
  offsets[3] = 0.02;  // rad
  truth.SetZeros(offsets);
  const Rigid3 wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.05, 1.5), Eigen::Vector3d(50, -10, 40));
  const Rigid3 base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(3.0, 0.1, 0), Eigen::Vector3d(600, 0, 0));
  IdentificationOptions o;
  o.estimate_base_from_object = false;  // a known target: the rail's zero is then observable
  const IdentificationResult r =
      IdentifyKinematics(PoseProblem(nominal, truth, 40, 6, wrist_from_cam, base_from_object), o);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_TRUE(r.zeros[0].identified) << r.zeros[0].reason;
  EXPECT_NEAR(r.zeros[0].value, 4.0, 1e-7);
  EXPECT_NEAR(r.zeros[3].value, 0.02, 1e-9);
}

TEST(Identification, RefusesMismatchedJointCounts) {
  const RobotModel panda = RobotModel::FrankaPanda();
  IdentificationProblem p = PoseProblem(panda, panda, 3, 1, Rigid3(), Rigid3());
  p.configurations[1].q = JointValues::Zero(6);
  const IdentificationResult joints = IdentifyKinematics(p);
  EXPECT_EQ(joints.status, Status::kInvalidInput);
  EXPECT_NE(joints.message.find("configuration 1: 6 joint values for a robot of 7"), std::string::npos)
      << joints.message;
  IdentificationOptions o;
  o.estimate_zero = {true, true};
  const IdentificationResult zeros = IdentifyKinematics(PoseProblem(panda, panda, 3, 1, Rigid3(), Rigid3()), o);
  EXPECT_EQ(zeros.status, Status::kInvalidInput);
  EXPECT_NE(zeros.message.find("estimate_zero has 2 entries for 7 joints"), std::string::npos) << zeros.message;
}

}  // namespace
}  // namespace eyeinhand
