#include "eyeinhand/handeye/handeye.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "handeye_test_util.h"

namespace eyeinhand {
namespace {

using namespace handeye_test;

const HandEyeMethod kAllLinear[] = {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin,
                                    HandEyeMethod::kDaniilidis, HandEyeMethod::kShah};
const HandEyeMethod kAll[] = {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                              HandEyeMethod::kShah, HandEyeMethod::kRefine};

HandEyeResult Solve(const Scene& s, HandEyeMethod m, const Camera* cam = nullptr) {
  HandEyeOptions o;
  o.method = m;
  return CalibrateHandEye(s.poses, o, cam);
}

TEST(HandEyeRepresentations, RoundTripsOverTheRange) {
  std::mt19937 rng(1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix3d r = RandomRotation(rng, kPi * 0.999);
    const Eigen::Vector3d p = HalfSineVectorFromRotation(r);
    EXPECT_LE(p.norm(), 2.0 + 1e-12);
    EXPECT_LT((RotationFromHalfSineVector(p) - r).norm(), 1e-9);
    const Eigen::Vector3d pp = HalfTangentVectorFromRotation(r);
    EXPECT_LT((RotationFromHalfTangentVector(pp) - r).norm(), 1e-9);
    const AxisAngle aa = AxisAngleFromRotation(r);
    EXPECT_NEAR(pp.norm(), 2.0 * std::tan(aa.angle / 2.0), 1e-9 * (1.0 + pp.norm()));
  }
}

// RR-0994 (4.9): As(P_A + P_B) y = P_B - P_A holds for y = P'_X / 2 = tan(t/2) U (not for P').
TEST(HandEyeRepresentations, Equation49HoldsForHalfOfPPrime) {
  std::mt19937 rng(2);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Matrix3d rx = RandomRotation(rng, 2.5), ra = RandomRotation(rng, 2.5);
    const Eigen::Matrix3d rb = rx.transpose() * ra * rx;  // R_A R_X = R_X R_B  (4.7)
    const Eigen::Vector3d pa = HalfSineVectorFromRotation(ra), pb = HalfSineVectorFromRotation(rb);
    const Eigen::Vector3d y = HalfTangentVectorFromRotation(rx) / 2.0;
    EXPECT_LT((Skew(pa + pb) * y - (pb - pa)).norm(), 1e-12);
  }
}

TEST(HandEyeRelativeMotion, SatisfiesAxEqualsXb) {
  std::mt19937 rng(3);
  const Scene s = MakeRandomScene(rng, 5);
  for (const RelativeMotion& m : RelativeMotions(s.poses)) {
    const Rigid3 lhs = m.wrist_j_from_wrist_i * s.wrist_from_cam;
    const Rigid3 rhs = s.wrist_from_cam * m.cam_j_from_cam_i;
    EXPECT_LT(RotationDistance(lhs, rhs), 1e-12);
    EXPECT_LT(TranslationDistance(lhs, rhs), 1e-9);
    // (4.8)
    const Eigen::Vector3d res = (m.wrist_j_from_wrist_i.rotation - Eigen::Matrix3d::Identity()) *
                                    s.wrist_from_cam.translation -
                                (s.wrist_from_cam.rotation * m.cam_j_from_cam_i.translation -
                                 m.wrist_j_from_wrist_i.translation);
    EXPECT_LT(res.norm(), 1e-9);
  }
}

// Exact recovery without noise, every solver, random motions over the whole range (relative
// rotations up to 180 degrees, X anywhere including near a half turn).
TEST(HandEyeExact, EverySolverOnRandomMotions) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 30; ++trial) {
    const Scene s = MakeRandomScene(rng, 3 + trial % 8);
    for (HandEyeMethod m : kAll) {
      const HandEyeResult r = Solve(s, m);
      ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
      EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-7) << HandEyeMethodName(m) << " " << trial;
      EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-6) << HandEyeMethodName(m) << " " << trial;
      EXPECT_LT(TransErr(r.base_from_object, s.base_from_object), 1e-6) << HandEyeMethodName(m);
      EXPECT_TRUE(r.outliers.empty()) << HandEyeMethodName(m);
    }
  }
}

// Relative rotations within 0.01 degree of a half turn, and X itself a half turn.
TEST(HandEyeExact, HalfTurns) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Scene s = MakeRandomScene(rng, 6);
    if (trial % 2 == 0) s.wrist_from_cam.rotation = RotationFromVector(kPi * RandomUnitVector(rng));
    // Pose k+1 = pose k turned by (pi - 1e-4) about a random axis of the wrist.
    for (int k = 1; k < 6; ++k) {
      const Eigen::Matrix3d turn = RotationFromVector((kPi - 1e-4 * (k % 2)) * RandomUnitVector(rng));
      s.poses[k].base_from_wrist.rotation = s.poses[k - 1].base_from_wrist.rotation * turn;
    }
    CloseChain(&s);
    for (HandEyeMethod m : kAll) {
      const HandEyeResult r = Solve(s, m);
      ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
      EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-6) << HandEyeMethodName(m) << " " << trial;
      EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-5) << HandEyeMethodName(m) << " " << trial;
    }
  }
}

// The report's protocol: pure wrist rotations, T_r(ij)^p = 0 (RR-0994 §4.2).
TEST(HandEyeExact, PureWristRotations) {
  std::mt19937 rng(6);
  Scene s = MakeRandomScene(rng, 5);
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d(1, 1, 0).normalized()};
  for (int k = 0; k < 5; ++k) {
    s.poses[k].base_from_wrist.translation = Eigen::Vector3d(400, 100, 600);
    s.poses[k].base_from_wrist.rotation =
        k == 0 ? Eigen::Matrix3d::Identity() : RotationFromAxisAngle(axes[k - 1], RadFromDeg(20.0));
  }
  CloseChain(&s);
  for (HandEyeMethod m : kAll) {
    const HandEyeResult r = Solve(s, m);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-8) << HandEyeMethodName(m);
    EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-7) << HandEyeMethodName(m);
  }
}

// The pure-translation alternative (remark of §4.2): rotation from constant-orientation moves.
TEST(HandEyeExact, Translations) {
  std::mt19937 rng(7);
  Scene s = MakeRandomScene(rng, 6);
  const Eigen::Matrix3d r0 = RandomRotation(rng);
  const Eigen::Vector3d o(300, 0, 500);
  s.poses[0].base_from_wrist = Rigid3(r0, o);
  s.poses[1].base_from_wrist = Rigid3(r0, o + Eigen::Vector3d(100, 0, 0));
  s.poses[2].base_from_wrist = Rigid3(r0, o + Eigen::Vector3d(0, 100, 0));
  CloseChain(&s);
  const HandEyeResult r = Solve(s, HandEyeMethod::kTranslations);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-8);
  EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-7);
  EXPECT_EQ(r.num_pairs_used, 3);
}

TEST(HandEyeDegenerate, TooFewPoses) {
  std::mt19937 rng(8);
  Scene s = MakeRandomScene(rng, 2);
  for (HandEyeMethod m : kAll) {
    const HandEyeResult r = Solve(s, m);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("at least 3 poses"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("two non-parallel axes"), std::string::npos) << r.message;
  }
}

TEST(HandEyeDegenerate, ParallelAxes) {
  std::mt19937 rng(9);
  Scene s = MakeRandomScene(rng, 5);
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  for (int k = 0; k < 5; ++k)
    s.poses[k].base_from_wrist.rotation = RotationFromAxisAngle(axis, RadFromDeg(15.0 * k));
  CloseChain(&s);
  AddPoseNoise(&s, 0.01, 0.05, 0.01, 0.05, rng);
  for (HandEyeMethod m : kAll) {
    const HandEyeResult r = Solve(s, m);
    EXPECT_EQ(r.status, Status::kDegenerate) << HandEyeMethodName(m);
    EXPECT_NE(r.message.find("same axis"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("rotation condition"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("perpendicular"), std::string::npos) << r.message;
    EXPECT_LT(r.rotation_condition, 0.02);
  }
}

TEST(HandEyeDegenerate, NoRotation) {
  std::mt19937 rng(10);
  Scene s = MakeRandomScene(rng, 5);
  for (int k = 0; k < 5; ++k) s.poses[k].base_from_wrist.rotation = Eigen::Matrix3d::Identity();
  CloseChain(&s);
  for (HandEyeMethod m : kAll) {
    const HandEyeResult r = Solve(s, m);
    EXPECT_EQ(r.status, Status::kDegenerate) << HandEyeMethodName(m);
    EXPECT_NE(r.message.find("no pair of poses rotates"), std::string::npos) << r.message;
  }
  // The translation method gets the rotation but cannot get T_X without rotations.
  const HandEyeResult t = Solve(s, HandEyeMethod::kTranslations);
  EXPECT_EQ(t.status, Status::kDegenerate);
  EXPECT_NE(t.message.find("rotations"), std::string::npos) << t.message;
}

TEST(HandEyeDegenerate, MissingCameraPoseIsInvalidInput) {
  std::mt19937 rng(11);
  Scene s = MakeRandomScene(rng, 4);
  s.poses[2].cam_from_object.reset();
  const HandEyeResult r = Solve(s, HandEyeMethod::kTsai);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("'p2'"), std::string::npos) << r.message;
}

// A translation so large that its square overflows (the mutation campaign's 1e308 in a DATA.json)
// is bad input naming the pose, for every method, never an infinite answer; the limit itself passes.
TEST(HandEyeDegenerate, HugeTranslationIsInvalidInput) {
  std::mt19937 rng(13);
  Scene s = MakeRandomScene(rng, 6);
  for (const bool robot : {true, false}) {
    Scene bad = s;
    (robot ? bad.poses[3].base_from_wrist.translation : bad.poses[3].cam_from_object->translation).y() = 1e308;
    for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kTranslations, HandEyeMethod::kParkMartin,
                            HandEyeMethod::kDaniilidis, HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
      const HandEyeResult r = Solve(bad, m);
      EXPECT_EQ(r.status, Status::kInvalidInput) << HandEyeMethodName(m) << ": " << r.message;
      EXPECT_NE(r.message.find("pose 'p3'"), std::string::npos) << r.message;
      EXPECT_NE(r.message.find(robot ? "base_from_wrist" : "cam_from_object"), std::string::npos) << r.message;
      EXPECT_TRUE(r.wrist_from_cam.translation.allFinite()) << HandEyeMethodName(m);
    }
  }
  Scene edge = s;
  edge.poses[3].base_from_wrist.translation.y() = kMaxHandEyeTranslation;
  EXPECT_EQ(Solve(edge, HandEyeMethod::kTsai).message.find("beyond the limit"), std::string::npos);
}

TEST(HandEyeRobust, TinyRotationPairsDropped) {
  std::mt19937 rng(12);
  Scene s = MakeRandomScene(rng, 6);
  s.poses[1].base_from_wrist.rotation =
      s.poses[0].base_from_wrist.rotation * RotationFromVector(RadFromDeg(0.2) * RandomUnitVector(rng));
  CloseChain(&s);
  const HandEyeResult r = Solve(s, HandEyeMethod::kTsai);
  ASSERT_TRUE(r.IsUsable());
  EXPECT_EQ(r.num_pairs_dropped, 1);
  EXPECT_EQ(r.num_pairs_used, 14);
}

TEST(HandEyeRobust, OutlierPoseDetectedAndRemoved) {
  std::mt19937 rng(13);
  Scene s = MakeViewingScene(rng, 12, 40.0, false);
  AddPoseNoise(&s, 0.02, 0.1, 0.05, 0.3, rng);
  s.poses[7].cam_from_object = Perturb(*s.poses[7].cam_from_object, RadFromDeg(3.0), 20.0, rng);
  HandEyeOptions o;
  o.method = HandEyeMethod::kRefine;
  const HandEyeResult r = CalibrateHandEye(s.poses, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  ASSERT_EQ(r.outliers.size(), 1u);
  EXPECT_EQ(r.outliers[0], "p7");
  EXPECT_TRUE(r.residuals[7].outlier);
  o.reject_outliers = true;
  const HandEyeResult c = CalibrateHandEye(s.poses, o);
  ASSERT_TRUE(c.IsUsable()) << c.message;
  EXPECT_FALSE(c.residuals[7].used);
  EXPECT_LT(RotErrDeg(c.wrist_from_cam, s.wrist_from_cam), RotErrDeg(r.wrist_from_cam, s.wrist_from_cam));
  EXPECT_LT(RotErrDeg(c.wrist_from_cam, s.wrist_from_cam), 0.2);
}

// Exact points: the refinement on points recovers X, Z (and the intrinsics when freed).
TEST(HandEyeRefine, PointsExact) {
  std::mt19937 rng(14);
  Scene s = MakeViewingScene(rng, 8);
  Camera cam = s.camera;
  // Start from a perturbed linear solution.
  HandEyeResult start = SolveShah(s.poses);
  ASSERT_TRUE(start.IsUsable());
  start.wrist_from_cam = Perturb(start.wrist_from_cam, RadFromDeg(1.0), 5.0, rng);
  HandEyeOptions o;
  const HandEyeResult r = RefineHandEye(s.poses, start, o, &cam);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_TRUE(r.refined_on_points);
  EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-8);
  EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-6);
  EXPECT_LT(*r.rms_px, 1e-6);
  o.refine_intrinsics = true;
  Camera off = cam;
  off.mutable_params()[0] += 10.0;
  off.mutable_params()[2] -= 4.0;
  const HandEyeResult ri = RefineHandEye(s.poses, start, o, &off);
  ASSERT_TRUE(ri.IsUsable()) << ri.message;
  ASSERT_TRUE(ri.camera.has_value()) << ri.message;
  EXPECT_LT(*ri.rms_px, 1e-6) << ri.message;
  EXPECT_NEAR(ri.camera->fx(), 800.0, 1e-6);
  EXPECT_NEAR(ri.camera->cx(), 320.0, 1e-6);
  EXPECT_LT(TransErr(ri.wrist_from_cam, s.wrist_from_cam), 1e-5);
}

// Monte-Carlo: the errors of the pose-based refinement agree with its predicted covariance.
TEST(HandEyeRefine, PoseNoiseErrorsWithinPredictedSd) {
  std::mt19937 rng(15);
  const int trials = 150;
  HandEyeOptions o;
  o.method = HandEyeMethod::kRefine;
  o.detect_outliers = false;
  o.noise.robot_rotation = RadFromDeg(0.05);
  o.noise.robot_translation = 0.1;
  o.noise.camera_rotation = 0.0;
  o.noise.target_rotation = RadFromDeg(0.1);
  o.noise.camera_translation = 0.5;
  Scene base = MakeViewingScene(rng, 10, 40.0, false);
  double chi2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    Scene s = base;
    AddPoseNoise(&s, 0.05, 0.1, 0.1, 0.5, rng);
    const HandEyeResult r = CalibrateHandEye(s.poses, o);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    ASSERT_TRUE(r.has_covariance);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = VectorFromRotation(r.wrist_from_cam.rotation * s.wrist_from_cam.rotation.transpose());
    e.tail<3>() = r.wrist_from_cam.translation - s.wrist_from_cam.translation;
    chi2 += e.dot(r.covariance.ldlt().solve(e));
  }
  // Mean of chi2 with 6 dof is 6, its sd over `trials` is sqrt(12 / trials) ~ 0.28.
  const double mean = chi2 / trials;
  EXPECT_GT(mean, 6.0 - 4.0 * std::sqrt(12.0 / trials));
  EXPECT_LT(mean, 6.0 + 4.0 * std::sqrt(12.0 / trials));
}

// Monte-Carlo: pixel noise, refinement on points; errors vs predicted sd.
TEST(HandEyeRefine, PixelNoiseErrorsWithinPredictedSd) {
  std::mt19937 rng(16);
  const Scene base = MakeViewingScene(rng, 8);
  const int trials = 40;
  double chi2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    Scene s = base;
    AddPixelNoise(&s, 0.5, rng);
    HandEyeOptions o;
    o.detect_outliers = false;
    const HandEyeResult r = CalibrateHandEye(s.poses, o, &s.camera);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    ASSERT_TRUE(r.refined_on_points);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = VectorFromRotation(r.wrist_from_cam.rotation * s.wrist_from_cam.rotation.transpose());
    e.tail<3>() = r.wrist_from_cam.translation - s.wrist_from_cam.translation;
    chi2 += e.dot(r.covariance.ldlt().solve(e));
    EXPECT_NEAR(*r.rms_px, 0.5 * std::sqrt(2.0), 0.15);
  }
  const double mean = chi2 / trials;
  EXPECT_GT(mean, 6.0 - 4.0 * std::sqrt(12.0 / trials));
  EXPECT_LT(mean, 6.0 + 4.0 * std::sqrt(12.0 / trials));
}

// Under noise the linear solvers stay within a small factor of the Cramer-Rao bound, the
// covariance of the maximum likelihood with the true noise given (checked honest above): over the
// trials, RMS error / RMS predicted sd below 3 in rotation and translation (1.0-1.5 here), on one
// geometry with a 40 degree view spread.
TEST(HandEyeNoise, LinearSolversNearTheBound) {
  std::mt19937 rng(17);
  const Scene base = MakeViewingScene(rng, 10, 40.0, false);
  HandEyeOptions ml;
  ml.detect_outliers = false;
  ml.noise.robot_rotation = RadFromDeg(0.05);
  ml.noise.robot_translation = 0.1;
  ml.noise.camera_rotation = 0.0;
  ml.noise.target_rotation = RadFromDeg(0.1);
  ml.noise.camera_translation = 0.5;
  const int trials = 50;
  double bound_r = 0.0, bound_t = 0.0;
  std::vector<double> err_r(std::size(kAllLinear), 0.0), err_t(std::size(kAllLinear), 0.0);
  for (int t = 0; t < trials; ++t) {
    Scene s = base;
    AddPoseNoise(&s, 0.05, 0.1, 0.1, 0.5, rng);
    const HandEyeResult r = CalibrateHandEye(s.poses, ml);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    bound_r += r.covariance.topLeftCorner<3, 3>().trace();
    bound_t += r.covariance.bottomRightCorner<3, 3>().trace();
    for (size_t k = 0; k < std::size(kAllLinear); ++k) {
      const HandEyeResult l = Solve(s, kAllLinear[k]);
      ASSERT_TRUE(l.IsUsable()) << l.message;
      err_r[k] += std::pow(RadFromDeg(RotErrDeg(l.wrist_from_cam, s.wrist_from_cam)), 2);
      err_t[k] += std::pow(TransErr(l.wrist_from_cam, s.wrist_from_cam), 2);
    }
  }
  for (size_t k = 0; k < std::size(kAllLinear); ++k) {
    const double ratio_r = std::sqrt(err_r[k] / bound_r), ratio_t = std::sqrt(err_t[k] / bound_t);
    std::printf("%-12s RMS error / bound: rotation %.2f, translation %.2f\n",
                std::string(HandEyeMethodName(kAllLinear[k])).c_str(), ratio_r, ratio_t);
    EXPECT_LT(ratio_r, 3.0) << HandEyeMethodName(kAllLinear[k]);
    EXPECT_LT(ratio_t, 3.0) << HandEyeMethodName(kAllLinear[k]);
  }
}

TEST(HandEyeOptions, Validation) {
  HandEyeOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.min_pair_rotation = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(HandEyeMethodFromName("daniilidis"), HandEyeMethod::kDaniilidis);
  EXPECT_FALSE(HandEyeMethodFromName("bogus").has_value());
}

// Options that fail IsValid come back as kInvalidInput with IsValid's reason, for every method and
// for the refinement, without an estimate.
TEST(HandEyeOptions, InvalidOptionsAreReportedByStatus) {
  std::mt19937 rng(13);
  const Scene s = MakeRandomScene(rng, 6);
  const HandEyeResult good = Solve(s, HandEyeMethod::kRefine);
  ASSERT_TRUE(good.IsUsable()) << good.message;
  HandEyeOptions bad;
  bad.min_pair_rotation = -1;
  std::string why;
  ASSERT_FALSE(bad.IsValid(&why));
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kShah, HandEyeMethod::kTranslations, HandEyeMethod::kRefine}) {
    bad.method = m;
    const HandEyeResult r = CalibrateHandEye(s.poses, bad);
    EXPECT_EQ(r.status, Status::kInvalidInput) << HandEyeMethodName(m);
    EXPECT_NE(r.message.find(why), std::string::npos) << r.message;
  }
  const HandEyeResult refined = RefineHandEye(s.poses, good, bad);
  EXPECT_EQ(refined.status, Status::kInvalidInput);
  EXPECT_NE(refined.message.find(why), std::string::npos) << refined.message;
}

}  // namespace
}  // namespace eyeinhand
