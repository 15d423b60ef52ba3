#include "eyeinhand/robot/robot_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// The six matrices of RR-0994 eq. (2.1), transcribed literally (rows of the printed 3x4 matrices).
Eigen::Matrix4d Printed(int i, double th, double l1, double l2, double l3) {
  const double c = std::cos(th), s = std::sin(th);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  switch (i) {
    case 0: m.topRows(3) << c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0; break;
    case 1: m.topRows(3) << -s, c, 0, 0, 0, 0, 1, 0, c, s, 0, l1; break;
    case 2: m.topRows(3) << c, -s, 0, l2, s, c, 0, 0, 0, 0, 1, 0; break;
    case 3: m.topRows(3) << 0, 0, 1, l3, c, -s, 0, 0, s, c, 0, 0; break;
    case 4: m.topRows(3) << s, c, 0, 0, 0, 0, 1, 0, c, -s, 0, 0; break;
    case 5: m.topRows(3) << 0, 0, 1, 0, c, -s, 0, 0, s, c, 0, 0; break;
  }
  return m;
}

JointVector RandomJoints(std::mt19937& rng, double range = kPi) {
  std::uniform_real_distribution<double> u(-range, range);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return q;
}

TEST(RobotModel, AidV5MatchesPrintedMatricesOfEq21) {
  const double l1 = 500, l2 = 450, l3 = 400;
  RobotModel robot = RobotModel::AidV5(l1, l2, l3);
  JointVector q0;
  q0 << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6;
  robot.SetZeros(q0);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng);
    Eigen::Matrix4d product = Eigen::Matrix4d::Identity();
    for (int i = 0; i < kNumJoints; ++i) {
      const Eigen::Matrix4d printed = Printed(i, q[i] - q0[i], l1, l2, l3);
      EXPECT_LT((robot.PrevFromJoint(i, q[i]).ToMatrix() - printed).norm(), 1e-14) << "joint " << i;
      product *= printed;
    }
    EXPECT_LT((robot.BaseFromWrist(q).ToMatrix() - product).norm(), 1e-11);
  }
}

TEST(RobotModel, AidV5StandsStraightUpAtZero) {
  // RR-0994 (2.1) at q = q0: M_0^6 = [I | (0, 0, L1 + L2 + L3)].
  RobotModel robot = RobotModel::AidV5(500, 450, 400);
  JointVector q0;
  q0 << 0.3, 0.2, -0.1, 0.05, 0.4, -0.7;
  robot.SetZeros(q0);
  const Rigid3 m = robot.BaseFromWrist(q0);
  EXPECT_LT((m.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT((m.translation - Eigen::Vector3d(0, 0, 1350)).norm(), 1e-12);
}

// n readings: revolute ones uniform in +-range (rad), prismatic ones in +-500 length units.
JointValues RandomReadings(const RobotModel& robot, std::mt19937& rng, double range = kPi) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  JointValues q(robot.num_joints());
  for (int i = 0; i < q.size(); ++i) q[i] = u(rng) * (robot.joint(i).type == JointType::kPrismatic ? 500.0 : range);
  return q;
}

// The presets and an 8-joint arm with a prismatic first joint along a general axis and a general
// revolute axis (no coordinate-axis fast path).
std::vector<RobotModel> TestArms() {
  std::vector<RobotModel> arms;
  for (const std::string& name : RobotModel::PresetNames()) arms.push_back(*RobotModel::Preset(name));
  std::vector<Joint> j = RobotModel::FrankaPanda().joints();
  Joint rail;
  rail.name = "rail";
  rail.type = JointType::kPrismatic;
  rail.axis = Eigen::Vector3d(1, 0.5, -0.2).normalized();
  rail.prev_from_joint_rest = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(10, 20, 30));
  rail.zero = 12.0;
  j.insert(j.begin(), rail);
  j[4].axis = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  arms.emplace_back("panda-on-rail", j, Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, -kPi / 4), Eigen::Vector3d(0, 0, 210.4)));
  return arms;
}

TEST(RobotModel, FramesAndJacobianAgreeWithFiniteDifferences) {
  for (const RobotModel& robot : TestArms()) {
    const std::string name = robot.name();
    const int n = robot.num_joints();
    std::mt19937 rng(2);
    for (int trial = 0; trial < 20; ++trial) {
      const JointValues q = RandomReadings(robot, rng);
      JointFrames frames;
      robot.Frames(q, &frames);
      ASSERT_EQ(static_cast<int>(frames.size()), n + 1);
      EXPECT_LT(((frames[n] * robot.last_from_wrist()).ToMatrix() - robot.BaseFromWrist(q).ToMatrix()).norm(),
                1e-10);
      const JacobianN J = robot.GeometricJacobian(q);
      ASSERT_EQ(J.cols(), n);
      const double h = 1e-6;
      for (int i = 0; i < n; ++i) {
        JointValues qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Rigid3 mp = robot.BaseFromWrist(qp), mm = robot.BaseFromWrist(qm);
        const Eigen::Vector3d v = (mp.translation - mm.translation) / (2 * h);
        const Eigen::Vector3d w = VectorFromRotation(mp.rotation * mm.rotation.transpose()) / (2 * h);
        // Central differences: error O(h^2 |x|) ~ 1e-12 * 1000 mm, plus rounding 1e-16 * 1000 / h.
        EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-5) << name << " joint " << i;
        EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-8) << name << " joint " << i;
      }
    }
  }
}

TEST(RobotModel, StandardAndModifiedDhDescribeTheSameArm) {
  // PUMA-like arm in both conventions (Craig's modified table of the same geometry).
  const double h = kPi / 2;
  std::vector<DhRow> standard = {{{0, h, 0, 0}, {431.8, 0, 0, 0}, {20.3, -h, 150.05, 0},
                                             {0, h, 431.8, 0}, {0, -h, 0, 0}, {0, 0, 0, 0}}};
  std::vector<DhRow> modified = {{{0, 0, 0, 0}, {0, h, 0, 0}, {431.8, 0, 150.05, 0},
                                             {20.3, -h, 431.8, 0}, {0, h, 0, 0}, {0, -h, 0, 0}}};
  const RobotModel a = RobotModel::FromStandardDh("s", standard);
  const RobotModel b = RobotModel::FromModifiedDh("m", modified);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng);
    // Both give the same wrist centre (frames differ only in the last joint's orientation convention).
    JointFrames fa, fb;
    a.Frames(q, &fa);
    b.Frames(q, &fb);
    EXPECT_LT(((fa[6] * a.last_from_wrist()).translation - fb[6].translation).norm(), 1e-9);
  }
}

TEST(RobotModel, RejectsWrongJointCountAndZeroAxis) {
  EXPECT_THROW(RobotModel("x", std::vector<Joint>{}), InvalidArgument);
  EXPECT_THROW(RobotModel("x", std::vector<Joint>(kMaxJoints + 1)), InvalidArgument);
  EXPECT_NO_THROW(RobotModel("x", std::vector<Joint>(5)));
  std::vector<Joint> six(6);
  six[2].axis = Eigen::Vector3d::Zero();
  EXPECT_THROW(RobotModel("x", six), InvalidArgument);
  EXPECT_FALSE(RobotModel::Preset("puma").has_value());
  // Joint vectors of the wrong size are caller bugs, refused before any access.
  const RobotModel panda = RobotModel::FrankaPanda();
  EXPECT_THROW(panda.BaseFromWrist(JointVector::Zero()), InvalidArgument);
}

// Franka's published modified-DH table at two configurations whose flange pose follows from the
// table by hand: at q = 0 the arm stands up with joint 4's offsets cancelling in x (0.0825 out,
// 0.0825 back) and the last link reaching 0.088 forward; the flange is 0.107 below joint 7's
// frame, its z axis pointing down. With q4 = -pi/2 the forearm (0.384 up, -0.0825 offset) turns
// horizontal.
TEST(RobotModel, FrankaPandaPresetAtKnownPoses) {
  const RobotModel panda = RobotModel::FrankaPanda();
  ASSERT_EQ(panda.num_joints(), 7);
  EXPECT_FALSE(panda.Is6R());
  const Rigid3 zero = panda.BaseFromWrist(JointValues::Zero(7));
  EXPECT_LT((zero.translation - Eigen::Vector3d(88.0, 0.0, 333.0 + 316.0 + 384.0 - 107.0)).norm(), 1e-9);
  EXPECT_LT((zero.rotation - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm(), 1e-12);
  // q4 = -90 deg: joint 4 sits at (82.5, 0, 649) with its axis along base -y; the turn lays the
  // forearm along +x. Joint 5's -82.5 (along joint 4's turned x, base -z) lifts it to z = 731.5
  // and its 384 runs along +x; joint 7's 88 runs down (-z) and the flange's 107 back along -x.
  // Flange axes: x = -z_base, y = -y_base, z = -x_base.
  JointValues q = JointValues::Zero(7);
  q[3] = -kPi / 2;
  const Rigid3 bent = panda.BaseFromWrist(q);
  EXPECT_LT((bent.translation - Eigen::Vector3d(82.5 + 384.0 - 107.0, 0.0, 649.0 + 82.5 - 88.0)).norm(), 1e-9)
      << bent.translation.transpose();
  Eigen::Matrix3d axes;
  axes << 0, 0, -1, 0, -1, 0, -1, 0, 0;
  EXPECT_LT((bent.rotation - axes).norm(), 1e-12);
}

TEST(RobotModel, PrismaticJointTranslatesAlongItsAxis) {
  // A three-axis gantry (standard DH with prismatic rows) plus a revolute wrist.
  const double h = kPi / 2;
  std::vector<DhRow> rows = {{0, -h, 0, -h, JointType::kPrismatic}, {0, -h, 0, -h, JointType::kPrismatic},
                             {0, 0, 0, 0, JointType::kPrismatic}, {0, 0, 50.0, 0, JointType::kRevolute}};
  const RobotModel gantry = RobotModel::FromStandardDh("gantry", rows);
  JointValues a(4), b(4);
  a << 100, 200, 300, 0.3;
  b << 130, 200, 300, 0.3;
  const Rigid3 ma = gantry.BaseFromWrist(a), mb = gantry.BaseFromWrist(b);
  // Joint 1 moves along base z by its reading; the rotation does not change.
  EXPECT_LT(((mb.translation - ma.translation) - Eigen::Vector3d(0, 0, 30)).norm(), 1e-12);
  EXPECT_LT((mb.rotation - ma.rotation).norm(), 1e-15);
  // Prismatic Jacobian columns are (axis; 0) in the base frame.
  const JacobianN J = gantry.GeometricJacobian(a);
  EXPECT_LT((J.col(0) - (Vector6d() << 0, 0, 1, 0, 0, 0).finished()).norm(), 1e-15);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(J.col(i).head<3>().norm(), 1.0, 1e-15);
  EXPECT_LT((J.block<3, 3>(3, 0).norm()), 1e-15);
  // The zero of a prismatic joint shifts its reading.
  RobotModel shifted = gantry;
  JointValues z = JointValues::Zero(4);
  z[0] = 30;
  shifted.SetZeros(z);
  EXPECT_LT((shifted.BaseFromWrist(b).ToMatrix() - ma.ToMatrix()).norm(), 1e-12);
}

TEST(InverseKinematics, RefusesArmsThatAreNotSixRevolute) {
  const InverseKinematicsResult panda = InverseKinematics::Create(RobotModel::FrankaPanda());
  EXPECT_EQ(panda.status, Status::kInvalidInput);
  EXPECT_FALSE(panda.solver);
  EXPECT_NE(panda.message.find("7 joints"), std::string::npos) << panda.message;
  std::vector<Joint> j = RobotModel::KukaKr6R900().joints();
  j[0].type = JointType::kPrismatic;
  const InverseKinematicsResult prismatic = InverseKinematics::Create(RobotModel("p", j));
  EXPECT_EQ(prismatic.status, Status::kInvalidInput);
  EXPECT_NE(prismatic.message.find("not all revolute"), std::string::npos);
}

// fk(ik(M)) = M for all returned solutions; the solution that produced M is among them.
void CheckRoundTrip(const RobotModel& robot, const JointVector& q, double tol_mm, double tol_rad,
                    int* total_solutions = nullptr, bool expect_original = true) {
  const InverseKinematicsResult setup = InverseKinematics::Create(robot);
  ASSERT_TRUE(setup.IsUsable()) << setup.message;
  const InverseKinematics& ik = *setup.solver;
  const Rigid3 m = robot.BaseFromWrist(q);
  IkOptions opt;
  opt.hint_q1 = q[0];
  opt.hint_q4 = q[3];
  const IkResult r = ik.Solve(m, opt);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_GE(r.num_solutions, 1);
  double best = 1e9;
  for (int k = 0; k < r.num_solutions; ++k) {
    const Rigid3 mk = robot.BaseFromWrist(r.solutions[k].q);
    EXPECT_LT(TranslationDistance(mk, m), tol_mm) << robot.name() << " solution " << k;
    EXPECT_LT(RotationDistance(mk, m), tol_rad) << robot.name() << " solution " << k;
    JointVector d = r.solutions[k].q - q;
    for (int i = 0; i < kNumJoints; ++i) d[i] = WrapAngle(d[i]);
    best = std::min(best, d.norm());
  }
  if (total_solutions) *total_solutions += r.num_solutions;
  // The original q is one of the solutions unless a singularity made a joint free.
  const auto& s0 = r.solutions[0];
  if (expect_original && !s0.shoulder_singular && !s0.wrist_singular && !s0.elbow_singular)
    EXPECT_LT(best, 1e-6);
}

TEST(InverseKinematics, RoundTripOnRandomPoses) {
  for (const std::string& name : RobotModel::PresetNames()) {
    RobotModel robot = *RobotModel::Preset(name);
    if (!robot.Is6R()) continue;  // closed-form inverse for 6R arms only
    JointVector q0;
    q0 << 0.01, -0.02, 0.03, -0.04, 0.05, -0.06;
    robot.SetZeros(q0);
    std::mt19937 rng(4);
    int total = 0;
    for (int trial = 0; trial < 500; ++trial) CheckRoundTrip(robot, RandomJoints(rng), 1e-8, 1e-10, &total);
    // aid-v5: 8 solutions for every generic pose. KR 6: the "back" shoulder branch is out of reach
    // for part of the poses (its 25 mm shoulder offset points the other way), so at least 4.
    if (name == "aid-v5") EXPECT_EQ(total, 8 * 500);
    EXPECT_GE(total, 4 * 500) << name;
  }
}

TEST(InverseKinematics, RoundTripNearAndAtTheReportsSingularities) {
  RobotModel robot = RobotModel::AidV5();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> tiny(-1e-7, 1e-7);
  for (int trial = 0; trial < 100; ++trial) {
    JointVector q = RandomJoints(rng);
    // Extended arm on the base axis (2.3), wrist aligned (2.2): exactly and nearly.
    JointVector a = q;
    a[1] = a[2] = a[4] = 0.0;
    // At a singularity the joint angles are determined only to ~sqrt(machine eps), but the pose is
    // not: the solver takes every sine and cosine from its equation (the elbow at the tangent point,
    // the wrist angle from |w4 x y|), so the pose holds to rounding over a 1350 mm arm (~1e-13 mm,
    // ~1e-15 rad): 1e-9 mm and 1e-12 rad.
    CheckRoundTrip(robot, a, 1e-9, 1e-12, nullptr, false);
    JointVector b = a;
    b[1] += tiny(rng);
    b[2] += tiny(rng);
    b[4] += tiny(rng);
    CheckRoundTrip(robot, b, 1e-9, 1e-12, nullptr, false);
    JointVector c = q;
    c[4] = 1e-4 * tiny(rng) * 1e7;  // wrist within 1e-4 rad of alignment
    CheckRoundTrip(robot, c, 1e-8, 1e-9);
  }
}

TEST(InverseKinematics, ExtendedArmGivesOneElbowSolutionLabelledUp) {
  // RR-0994 (2.3): arm extended (theta_2 = theta_3 = 0). The two elbow solutions merge into the
  // tangent point, returned once (theta_3 = 0 exactly) per shoulder and wrist branch, labelled "up"
  // by convention; the same within the tangent tolerance (theta_3 = 1e-9 < sqrt(tol / (L2 L3))).
  RobotModel robot = RobotModel::AidV5();
  JointVector q0;
  q0 << 0.01, -0.02, 0.03, -0.04, 0.05, -0.06;
  robot.SetZeros(q0);
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  std::mt19937 rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    for (const double th3 : {0.0, 1e-9}) {
      JointVector q = RandomJoints(rng);
      q[1] = q0[1];
      q[2] = q0[2] + th3;
      if (std::abs(std::sin(q[4] - q0[4])) < 0.1) q[4] += 1.0;  // away from the wrist singularity
      const Rigid3 m = robot.BaseFromWrist(q);
      const IkResult r = ik.Solve(m);
      ASSERT_EQ(r.status, Status::kOk) << r.message;
      ASSERT_EQ(r.num_solutions, 4);
      for (int k = 0; k < r.num_solutions; ++k) {
        const IkSolution& s = r.solutions[k];
        EXPECT_TRUE(s.elbow_singular);
        EXPECT_TRUE(s.configuration.elbow_up);
        EXPECT_FALSE(s.wrist_singular);
        EXPECT_LT(std::abs(s.q[2] - q0[2]), 1e-12);
        // The pose error of the merged solution is second order in theta_3: ~L2 L3 th3^2 / L.
        EXPECT_LT(TranslationDistance(robot.BaseFromWrist(s.q), m), 1e-9);
        EXPECT_LT(RotationDistance(robot.BaseFromWrist(s.q), m), 1e-12);
      }
    }
  }
}

TEST(InverseKinematics, WristSingularityIsLabelledNoflip) {
  // theta_5 = 0: axes 4 and 6 aligned, only theta_4 + theta_6 determined; theta_4 = hint.
  const RobotModel robot = RobotModel::AidV5();
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  std::mt19937 rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q = RandomJoints(rng);
    q[4] = 0.0;
    IkOptions opt;
    opt.hint_q4 = 0.3;
    const Rigid3 m = robot.BaseFromWrist(q);
    const IkResult r = ik.Solve(m, opt);
    ASSERT_EQ(r.status, Status::kOk) << r.message;
    ASSERT_GE(r.num_solutions, 1);
    for (int k = 0; k < r.num_solutions; ++k) {
      const IkSolution& s = r.solutions[k];
      if (!s.wrist_singular) continue;  // the branch with theta_5 = pi - ... is not singular
      EXPECT_FALSE(s.configuration.wrist_flip);
      EXPECT_NEAR(s.q[3], 0.3, 1e-15);
      EXPECT_LT(TranslationDistance(robot.BaseFromWrist(s.q), m), 1e-9);
      EXPECT_LT(RotationDistance(robot.BaseFromWrist(s.q), m), 1e-12);
    }
  }
}

// A wrist whose axes are concurrent but not orthogonal: the general subproblem-2 path (the presets
// take the shortcut of orthogonal wrists for the second wrist solution).
RobotModel SkewedWrist(double tilt5, double tilt6) {
  RobotModel robot = RobotModel::AidV5();
  Rigid3 t5 = robot.joint(4).prev_from_joint_rest;
  t5.rotation = t5.rotation * AxisRotation(Eigen::Vector3d::UnitX(), tilt5);
  robot.SetPrevFromJointRest(4, t5);
  Rigid3 t6 = robot.joint(5).prev_from_joint_rest;
  t6.rotation = t6.rotation * AxisRotation(Eigen::Vector3d::UnitY(), tilt6);
  robot.SetPrevFromJointRest(5, t6);
  return robot;
}

TEST(InverseKinematics, RoundTripWithSkewedWrist) {
  const RobotModel robot = SkewedWrist(0.3, 0.2);
  std::mt19937 rng(10);
  int total = 0;
  for (int trial = 0; trial < 300; ++trial) CheckRoundTrip(robot, RandomJoints(rng), 1e-8, 1e-10, &total);
  // The skewed wrist reaches some orientations in one way only; every pose has its own q among them.
  EXPECT_GE(total, 4 * 300);
}

TEST(InverseKinematics, OrthogonalWristShortcutMatchesTheGeneralSolution) {
  // A skew of 1e-10 rad takes the general path; its solutions differ from the shortcut's by
  // O(1e-10) times the conditioning (|sin theta_5| > 0.2 here): below 1e-8.
  const RobotModel robot = RobotModel::AidV5();
  const RobotModel skewed = SkewedWrist(1e-10, 0.0);
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  const InverseKinematics ik_skewed = InverseKinematics::Create(skewed).solver.value();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    JointVector q = RandomJoints(rng);
    if (std::abs(std::sin(q[4])) < 0.2) q[4] += 1.0;
    const Rigid3 m = robot.BaseFromWrist(q);
    const IkResult a = ik.Solve(m), b = ik_skewed.Solve(m);
    ASSERT_EQ(a.status, Status::kOk);
    ASSERT_EQ(b.status, Status::kOk);
    ASSERT_EQ(a.num_solutions, b.num_solutions);
    for (int k = 0; k < a.num_solutions; ++k) {
      EXPECT_EQ(a.solutions[k].configuration.Label(), b.solutions[k].configuration.Label());
      JointVector d = a.solutions[k].q - b.solutions[k].q;
      for (int i = 0; i < kNumJoints; ++i) d[i] = WrapAngle(d[i]);
      EXPECT_LT(d.lpNorm<Eigen::Infinity>(), 1e-8) << "solution " << k;
    }
  }
}

TEST(InverseKinematics, VerticalWristConfigurationIsShoulderSingular) {
  // RR-0994 (2.4): wrist centre on the base axis at height h < L1 + L2 + L3, z6 = z0.
  const RobotModel robot = RobotModel::AidV5();
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  const Rigid3 target(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1100));
  const IkResult r = ik.Solve(target);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_GE(r.num_solutions, 2);
  for (int k = 0; k < r.num_solutions; ++k) {
    EXPECT_TRUE(r.solutions[k].shoulder_singular);
    EXPECT_LT(TranslationDistance(robot.BaseFromWrist(r.solutions[k].q), target), 1e-9);
    EXPECT_LT(RotationDistance(robot.BaseFromWrist(r.solutions[k].q), target), 1e-10);
  }
}

TEST(InverseKinematics, UnreachablePosesAreReported) {
  const RobotModel robot = RobotModel::AidV5();
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  const IkResult far = ik.Solve(Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(2000, 0, 500)));
  EXPECT_EQ(far.status, Status::kUnreachable);
  EXPECT_FALSE(far.message.empty());
  // Too close to the shoulder: |wrist - axis 2| < |L2 - L3|.
  const IkResult close = ik.Solve(Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 510)));
  EXPECT_EQ(close.status, Status::kUnreachable);
}

TEST(InverseKinematics, RejectsArmsWithoutConcurrentWrist) {
  RobotModel robot = RobotModel::AidV5();
  Rigid3 t = robot.joint(4).prev_from_joint_rest;
  t.translation.x() += 0.3;  // axis 5 misses axis 4 by 0.3 mm
  robot.SetPrevFromJointRest(4, t);
  const InverseKinematicsResult ik = InverseKinematics::Create(robot);
  EXPECT_EQ(ik.status, Status::kInvalidInput);
  EXPECT_FALSE(ik.solver);
  EXPECT_NE(ik.message.find("concurrent"), std::string::npos);
}

}  // namespace
}  // namespace eyeinhand
