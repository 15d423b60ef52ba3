#include "eyeinhand/sim/handeye_sim.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/validation.h"

namespace eyeinhand {
namespace {

TEST(HandEyeSim, ReportTruthIsTheReportsResult) {
  const Rigid3 x = HandEyeStudyWristFromCam();
  EXPECT_NEAR(DegFromRad(x.RotationVector().norm()), 1.98, 0.01);
  EXPECT_DOUBLE_EQ(x.translation.z(), 189.0);
}

// RR-0994 §5.1: three poses; on exact data the chain (5.1) is exactly constant. With the report's
// 0.5 px uniform noise and the true M_p^c, the chain M_r^o(i) = M_r^p(i) M_p^c M_c^o(i) only carries
// the error of each camera pose: its translation is R T_c^o(i) + const, so the distance of pose i to
// the mean of the three has E|d_i|^2 = (4/9) tr C_i + (1/9) sum_{j != i} tr C_j (C: covariance of the
// pose's translation, resp. of its rotation as a left perturbation), and over the poses
// RMS d = sqrt(2/3 mean tr C). Asserted over 20 seeds to 3 sampling sd of the RMS (120 squared
// components: sd ~ 1 / sqrt(2 * 120)).
TEST(HandEyeSim, ReportValidationThreePoses) {
  HandEyeSimOptions o;
  o.protocol = HandEyeProtocol::kReportValidation;
  o.with_points = true;
  const HandEyeSimScene exact = SimulateHandEye(o);
  ASSERT_EQ(exact.poses.size(), 3u);
  for (const auto& p : exact.poses) {
    ASSERT_TRUE(p.cam_from_object.has_value());
    EXPECT_GE(p.points.size(), 40u);
  }
  const ChainValidation v0 = ValidateChain(exact.poses, exact.wrist_from_cam, &exact.camera);
  ASSERT_TRUE(v0.IsUsable());
  EXPECT_LT(v0.max_translation, 1e-6);
  EXPECT_LT(v0.max_rotation_deg, 1e-7);
  // The printed M_c^o(2) translation (-204, -214, 559) is reproduced to the report's rounding.
  EXPECT_LT((exact.true_cam_from_object[1].translation - Eigen::Vector3d(-204, -214, 559)).norm(), 4.0);

  o.pixel_sd = 0.5;
  o.uniform_pixel_noise = true;
  double worst_t = 0.0, worst_r = 0.0, sum_t2 = 0.0, sum_r2 = 0.0, pred_t = 0.0, pred_r = 0.0;
  int count = 0;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    o.seed = seed;
    const HandEyeSimScene s = SimulateHandEye(o);
    const ChainValidation v = ValidateChain(s.poses, s.wrist_from_cam, &s.camera);
    ASSERT_TRUE(v.IsUsable());
    worst_t = std::max(worst_t, v.max_translation);
    worst_r = std::max(worst_r, v.max_rotation_deg);
    for (size_t i = 0; i < s.poses.size(); ++i) {
      sum_t2 += v.poses[i].translation * v.poses[i].translation;
      sum_r2 += std::pow(RadFromDeg(v.poses[i].rotation_deg), 2);
      // The camera pose's covariance from its points (rotation vector -> left perturbation).
      const PoseResult pr = EstimatePose(s.camera, s.poses[i].points);
      ASSERT_TRUE(pr.IsUsable()) << pr.message;
      const Eigen::Matrix3d jl = LeftJacobianSO3(pr.cam_from_object.RotationVector());
      pred_r += (jl * pr.covariance.topLeftCorner<3, 3>() * jl.transpose()).trace();
      pred_t += pr.covariance.bottomRightCorner<3, 3>().trace();
      ++count;
    }
  }
  const double rms_t = std::sqrt(sum_t2 / count), rms_r = std::sqrt(sum_r2 / count);
  const double want_t = std::sqrt(2.0 / 3.0 * pred_t / count), want_r = std::sqrt(2.0 / 3.0 * pred_r / count);
  std::printf("RR-0994 5.1 simulated, 20 seeds, 0.5 px uniform: worst spread %.3f mm, %.4f deg; RMS %.3f mm "
              "(predicted %.3f), %.4f deg (predicted %.4f)\n",
              worst_t, worst_r, rms_t, want_t, DegFromRad(rms_r), DegFromRad(want_r));
  const double sd = 1.0 / std::sqrt(2.0 * 2.0 * count);  // relative sd of an RMS of 2 dof x 3 per pose
  EXPECT_NEAR(rms_t / want_t, 1.0, 3.0 * sd);
  EXPECT_NEAR(rms_r / want_r, 1.0, 3.0 * sd);
}

// RR-0994 §4.2 protocol: wrist rotations only; Tsai and the refinement recover the report's M_p^c.
TEST(HandEyeSim, WristRotationProtocolRecoversReportTruth) {
  HandEyeSimOptions o;
  o.protocol = HandEyeProtocol::kWristRotations;
  o.num_poses = 10;
  o.max_rotation_deg = 6.0;
  o.with_points = true;
  const HandEyeSimScene exact = SimulateHandEye(o);
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kRefine}) {
    HandEyeOptions ho;
    ho.method = m;
    const HandEyeResult r = CalibrateHandEye(exact.poses, ho, &exact.camera);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_LT(TranslationDistance(r.wrist_from_cam, exact.wrist_from_cam), 1e-4);
  }
  o.pixel_sd = 0.5;
  o.uniform_pixel_noise = true;
  o.seed = 3;
  const HandEyeSimScene s = SimulateHandEye(o);
  HandEyeOptions ho;
  const HandEyeResult r = CalibrateHandEye(s.poses, ho, &s.camera);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  ASSERT_TRUE(r.refined_on_points);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(std::abs(r.wrist_from_cam.translation(k) - s.wrist_from_cam.translation(k)),
              4.0 * r.translation_sd(k) + 1e-9);
  EXPECT_LT(DegFromRad(RotationDistance(r.wrist_from_cam, s.wrist_from_cam)), 4.0 * r.rotation_sd_deg.norm());
}

// Remark of §4.2: the rotation from two perpendicular pure translations is less precise than the
// rotation from wrist rotations (same noise on the poses).
TEST(HandEyeSim, PureTranslationsLessPrecise) {
  double err_tsai = 0.0, err_trans = 0.0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    HandEyeSimOptions o;
    o.protocol = HandEyeProtocol::kWristRotations;
    o.num_poses = 7;
    o.max_rotation_deg = 10.0;
    o.seed = 100 + t;
    HandEyeSimScene s = SimulateHandEye(o);
    // Two perpendicular 50 mm wrist translations from pose 1 (constant orientation).
    for (int axis = 0; axis < 2; ++axis) {
      HandEyePose p = s.poses[0];
      p.name = "translated" + std::to_string(axis);
      p.base_from_wrist.translation += 50.0 * Eigen::Vector3d::Unit(axis);
      s.poses.push_back(p);
    }
    std::mt19937 rng(t);
    std::normal_distribution<double> n(0.0, 1.0);
    for (HandEyePose& p : s.poses) {
      p.cam_from_object = (p.base_from_wrist * s.wrist_from_cam).Inverse() * s.base_from_object;
      p.base_from_wrist.translation += 0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      p.base_from_wrist.rotation = RotationFromVector(RadFromDeg(0.02) * Eigen::Vector3d(n(rng), n(rng), n(rng))) *
                                   p.base_from_wrist.rotation;
      p.cam_from_object->translation += 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      p.cam_from_object->rotation = RotationFromVector(RadFromDeg(0.05) * Eigen::Vector3d(n(rng), n(rng), n(rng))) *
                                    p.cam_from_object->rotation;
    }
    HandEyeOptions ho;
    ho.method = HandEyeMethod::kTsai;
    const HandEyeResult a = CalibrateHandEye(s.poses, ho);
    ho.method = HandEyeMethod::kTranslations;
    const HandEyeResult b = CalibrateHandEye(s.poses, ho);
    ASSERT_TRUE(a.IsUsable()) << a.message;
    ASSERT_TRUE(b.IsUsable()) << b.message;
    err_tsai += std::pow(DegFromRad(RotationDistance(a.wrist_from_cam, s.wrist_from_cam)), 2);
    err_trans += std::pow(DegFromRad(RotationDistance(b.wrist_from_cam, s.wrist_from_cam)), 2);
  }
  // A 50 mm move measured to ~0.4 mm gives a direction to ~0.4/50 rad = 0.5 degree; the rotations
  // give ~0.05 degree. Expect at least a factor 2 in RMS.
  EXPECT_GT(std::sqrt(err_trans / trials), 2.0 * std::sqrt(err_tsai / trials));
}

// Robot pose noise from joint-angle noise through a 7-joint arm (Franka Panda; anisotropic,
// correlated rotation / translation, pose dependent), not the refinement's isotropic robot model:
// the default method stays at or below the best closed form (the benchmark compares OpenCV) and its
// covariance stays honest. Over T trials of a right covariance, sum e^T C^-1 e is chi-square with 6T
// dof: the mean over 6 is asserted within the issue's [0.8, 1.25] widened by 3 sampling sd
// sqrt(2 / (6T)); medians to 3 paired-bootstrap sd of their difference.
TEST(HandEyeSim, JointSpaceRobotNoiseSevenJoints) {
  const RobotModel robot = RobotModel::FrankaPanda();
  HandEyeJointNoiseOptions o;
  o.q_nominal.resize(7);
  o.q_nominal << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;  // Franka's "ready" pose
  o.joint_sd_deg = 0.02;
  o.camera_rotation_sd_deg = 0.05;
  o.camera_translation_sd = 0.2;
  o.wrist_from_cam = Rigid3(RotationFromVector(Eigen::Vector3d(0.1, -0.05, 0.2)), Eigen::Vector3d(30, -50, 80));
  std::mt19937 rng(11);
  const int trials = 200;
  double chi2 = 0.0;
  std::vector<double> ours_r, ours_t;
  std::vector<std::vector<double>> lin_r(4), lin_t(4);
  const HandEyeMethod linear[] = {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                                  HandEyeMethod::kShah};
  for (int t = 0; t < trials; ++t) {
    const HandEyeSimScene s = SimulateHandEyeJointNoise(robot, o, rng);
    HandEyeOptions ho;
    ho.detect_outliers = false;
    const HandEyeResult r = CalibrateHandEye(s.poses, ho);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    ASSERT_TRUE(r.has_covariance);
    Vector6d e;
    e << VectorFromRotation(r.wrist_from_cam.rotation * s.wrist_from_cam.rotation.transpose()),
        r.wrist_from_cam.translation - s.wrist_from_cam.translation;
    chi2 += e.dot(r.covariance.ldlt().solve(e));
    ours_r.push_back(DegFromRad(RotationDistance(r.wrist_from_cam, s.wrist_from_cam)));
    ours_t.push_back(TranslationDistance(r.wrist_from_cam, s.wrist_from_cam));
    for (int k = 0; k < 4; ++k) {
      ho.method = linear[k];
      const HandEyeResult l = CalibrateHandEye(s.poses, ho);
      ASSERT_TRUE(l.IsUsable()) << l.message;
      lin_r[k].push_back(DegFromRad(RotationDistance(l.wrist_from_cam, s.wrist_from_cam)));
      lin_t[k].push_back(TranslationDistance(l.wrist_from_cam, s.wrist_from_cam));
    }
  }
  const double mean = chi2 / (6.0 * trials), mc_sd = std::sqrt(2.0 / (6.0 * trials));
  auto median_of = [](const std::vector<double>& v, const std::vector<int>& idx) {
    std::vector<double> w;
    for (int i : idx) w.push_back(v[i]);
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    return w[w.size() / 2];
  };
  // Default's median minus the best closed form's, over the trials in idx.
  auto gap = [&](const std::vector<double>& ours, const std::vector<std::vector<double>>& lin,
                 const std::vector<int>& idx, double* best) {
    *best = 1e300;
    for (const auto& l : lin) *best = std::min(*best, median_of(l, idx));
    return median_of(ours, idx) - *best;
  };
  std::vector<int> all(trials);
  for (int i = 0; i < trials; ++i) all[i] = i;
  double best_r = 0.0, best_t = 0.0, unused = 0.0;
  const double gap_r = gap(ours_r, lin_r, all, &best_r), gap_t = gap(ours_t, lin_t, all, &best_t);
  std::mt19937 brng(7);
  std::uniform_int_distribution<int> pick(0, trials - 1);
  double s_r = 0.0, s_t = 0.0;
  for (int b = 0; b < 200; ++b) {
    std::vector<int> idx(trials);
    for (int& i : idx) i = pick(brng);
    s_r += std::pow(gap(ours_r, lin_r, idx, &unused) - gap_r, 2);
    s_t += std::pow(gap(ours_t, lin_t, idx, &unused) - gap_t, 2);
  }
  const double sd_r = std::sqrt(s_r / 200), sd_t = std::sqrt(s_t / 200);
  std::printf("joint noise 0.02 deg (Panda), camera 0.05 deg / 0.2 mm: mean chi2 / 6 %.3f (sampling sd %.3f), "
              "median %.4f deg %.3f mm, best closed form %.4f deg %.3f mm (gap sd %.4f deg %.3f mm)\n",
              mean, mc_sd, median_of(ours_r, all), median_of(ours_t, all), best_r, best_t, sd_r, sd_t);
  EXPECT_GT(mean, 0.8 - 3.0 * mc_sd);
  EXPECT_LT(mean, 1.25 + 3.0 * mc_sd);
  EXPECT_LE(gap_r, 3.0 * sd_r);
  EXPECT_LE(gap_t, 3.0 * sd_t);
}

}  // namespace
}  // namespace eyeinhand
