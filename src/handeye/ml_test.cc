// The noise-adaptive refinement, eye-to-hand and scale: accuracy and honesty of the covariance under
// noise conventions other than the model's own parametrisation, without OpenCV (bench/ compares).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "handeye_internal.h"
#include "handeye_test_util.h"

namespace eyeinhand {
namespace {

using namespace handeye_test;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct MonteCarlo {
  double mean_chi2 = 0.0;
  std::vector<double> rot_deg, trans;                  // default method
  std::vector<double> best_linear_rot, best_linear_trans;  // per trial, of each linear solver: medians below
  std::vector<std::vector<double>> lin_rot, lin_trans;
  HandEyeNoiseEstimate last_noise;
  // Points: per trial, tr(model^-1 robust) / 6 and e^T model^-1 e.
  std::vector<double> robust_ratio;
  double mean_chi2_model = 0.0;
  int vertical_selected = 0;  // trials whose robot rotation model has base z separate
};

const HandEyeMethod kLinear[] = {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                                 HandEyeMethod::kShah};

// Trials on one geometry, fresh noise per trial; the default method with every noise component
// estimated; e^T C^-1 e of wrist_from_cam (base_from_cam).
MonteCarlo RunTrials(const Scene& base, const NoiseSpec& noise, HandEyeMount mount, int trials, bool points,
               double pixel_sd, uint32_t seed,
               HandEyeRobotRotationModel rotation_model = HandEyeRobotRotationModel::kSelect) {
  std::mt19937 rng(seed);
  MonteCarlo mc;
  mc.lin_rot.resize(4);
  mc.lin_trans.resize(4);
  HandEyeOptions o;
  o.mount = mount;
  o.detect_outliers = false;
  o.robot_rotation_model = rotation_model;
  double chi2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    Scene s = base;
    AddNoise(&s.poses, noise, rng);
    if (points) {
      AddPixelNoise(&s, pixel_sd, rng);
      // The closed forms get the camera poses from the noisy points, as a user's would.
      for (HandEyePose& p : s.poses) {
        const std::optional<Rigid3> c = PoseFromPoints(s.camera, p.points, *p.cam_from_object);
        EXPECT_TRUE(c.has_value());
        if (c) p.cam_from_object = *c;
      }
    }
    const HandEyeResult r = CalibrateHandEye(s.poses, o, points ? &s.camera : nullptr);
    EXPECT_TRUE(r.IsUsable()) << r.message;
    if (!r.IsUsable()) {
      chi2 += 1e6;  // counted, not skipped
      continue;
    }
    EXPECT_TRUE(r.has_covariance);
    const auto e = PoseError(r.wrist_from_cam, s.wrist_from_cam);
    chi2 += e.dot(r.covariance.ldlt().solve(e));
    if (points) {
      EXPECT_TRUE(r.has_robust_covariance);
      const Eigen::LDLT<Matrix6d> model(r.model_covariance);
      mc.robust_ratio.push_back(model.solve(r.robust_covariance).trace() / 6.0);
      mc.mean_chi2_model += e.dot(model.solve(e)) / trials;
      // The reported covariance is at least the model's in every direction.
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(r.covariance - r.model_covariance).eigenvalues().minCoeff(),
                -1e-9 * r.model_covariance.trace());
    }
    mc.rot_deg.push_back(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam));
    mc.trans.push_back(TransErr(r.wrist_from_cam, s.wrist_from_cam));
    mc.last_noise = r.noise;
    mc.vertical_selected += r.noise.robot_rotation_base_axes.has_value();
    for (int k = 0; k < 4; ++k) {
      HandEyeOptions lo = o;
      lo.method = kLinear[k];
      const HandEyeResult l = CalibrateHandEye(s.poses, lo);
      EXPECT_TRUE(l.IsUsable()) << l.message;
      mc.lin_rot[k].push_back(RotErrDeg(l.wrist_from_cam, s.wrist_from_cam));
      mc.lin_trans[k].push_back(TransErr(l.wrist_from_cam, s.wrist_from_cam));
    }
  }
  mc.mean_chi2 = chi2 / trials;
  return mc;
}

// Median of v over the trials drawn in idx.
double MedianOf(const std::vector<double>& v, const std::vector<int>& idx) {
  std::vector<double> w;
  for (int i : idx) w.push_back(v[i]);
  return Median(w);
}

// e^T C^-1 e has mean 6 (6 dof) when C is right: the goal is a mean in [0.8, 1.25] x 6. Over T trials
// the sum of e^T C^-1 e is chi-square with 6 T dof when C is right, so the mean over 6 has a
// sampling sd of sqrt(2 / (6 T)): the goal is asserted to that sampling error (3 sd). The default's
// median errors must be at or below the best closed form's; the sd of the difference of medians
// over the same trials is estimated by a paired bootstrap of the trials, and the comparison is
// asserted to 3 of those sd (a difference below that is a tie the trials cannot resolve).
void ExpectHonestAndBest(const MonteCarlo& mc, const char* what) {
  const int trials = static_cast<int>(mc.rot_deg.size());
  ASSERT_GT(trials, 0) << what;
  const double mc_sd = std::sqrt(2.0 / (6.0 * trials));
  EXPECT_GT(mc.mean_chi2 / 6.0, 0.8 - 3.0 * mc_sd) << what;
  EXPECT_LT(mc.mean_chi2 / 6.0, 1.25 + 3.0 * mc_sd) << what;
  std::vector<int> all(trials);
  for (int i = 0; i < trials; ++i) all[i] = i;
  // Median of the default minus the best closed form's, and its bootstrap sd.
  auto gap = [&](const std::vector<double>& ours, const std::vector<std::vector<double>>& lin,
                 const std::vector<int>& idx, double* best) {
    *best = 1e300;
    for (const std::vector<double>& l : lin) *best = std::min(*best, MedianOf(l, idx));
    return MedianOf(ours, idx) - *best;
  };
  double best_rot = 0.0, best_trans = 0.0, unused = 0.0;
  const double gap_rot = gap(mc.rot_deg, mc.lin_rot, all, &best_rot);
  const double gap_trans = gap(mc.trans, mc.lin_trans, all, &best_trans);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, trials - 1);
  double s_rot = 0.0, s_trans = 0.0;
  const int resamples = 200;
  for (int b = 0; b < resamples; ++b) {
    std::vector<int> idx(trials);
    for (int& i : idx) i = pick(rng);
    s_rot += std::pow(gap(mc.rot_deg, mc.lin_rot, idx, &unused) - gap_rot, 2);
    s_trans += std::pow(gap(mc.trans, mc.lin_trans, idx, &unused) - gap_trans, 2);
  }
  const double sd_rot = std::sqrt(s_rot / resamples), sd_trans = std::sqrt(s_trans / resamples);
  EXPECT_LE(gap_rot, 3.0 * sd_rot) << what << ": rotation median " << Median(mc.rot_deg) << " vs " << best_rot;
  EXPECT_LE(gap_trans, 3.0 * sd_trans) << what << ": translation median " << Median(mc.trans) << " vs "
                                       << best_trans;
  std::printf("%-36s mean chi2 / 6 %.3f (sampling sd %.3f), median %.4f deg %.3f, best closed form %.4f deg "
              "%.3f (gap sd %.4f deg %.3f)\n",
              what, mc.mean_chi2 / 6.0, mc_sd, Median(mc.rot_deg), Median(mc.trans), best_rot, best_trans, sd_rot,
              sd_trans);
  std::printf("%-36s last trial's noise: robot %.3g deg %.3g, camera %.3g deg, target %.3g deg, translation %.3g, "
              "pixel %.3g\n",
              "", DegFromRad(mc.last_noise.robot_rotation), mc.last_noise.robot_translation,
              DegFromRad(mc.last_noise.camera_rotation), DegFromRad(mc.last_noise.target_rotation),
              mc.last_noise.translation, mc.last_noise.pixel.value_or(0.0));
}

// The conventions: robot 0.05 deg / 0.1 mm (flange frame), camera 0.1 deg / 0.5 mm, the
// object 600-900 mm away.
const NoiseSpec kAboutCamera{0.05, 0.1, 0.1, 0.5, CameraNoise::kAboutCamera};
const NoiseSpec kAboutTarget{0.05, 0.1, 0.1, 0.5, CameraNoise::kAboutTarget};
const NoiseSpec kRobotDominant{0.2, 1.0, 0.02, 0.05, CameraNoise::kAboutTarget};

TEST(HandEyeML, PosesCameraNoiseAboutTheCameraCentre) {
  std::mt19937 rng(31);
  const Scene s = MakeViewingScene(rng, 10, 40.0, false);
  ExpectHonestAndBest(RunTrials(s, kAboutCamera, HandEyeMount::kEyeInHand, 200, false, 0.0, 1), "eye-in-hand, about camera");
}

TEST(HandEyeML, PosesCameraNoiseAboutTheTarget) {
  std::mt19937 rng(32);
  const Scene s = MakeViewingScene(rng, 10, 40.0, false);
  ExpectHonestAndBest(RunTrials(s, kAboutTarget, HandEyeMount::kEyeInHand, 200, false, 0.0, 2), "eye-in-hand, about target");
}

TEST(HandEyeML, PosesRobotDominant) {
  std::mt19937 rng(33);
  const Scene s = MakeViewingScene(rng, 10, 40.0, false);
  const MonteCarlo mc = RunTrials(s, kRobotDominant, HandEyeMount::kEyeInHand, 200, false, 0.0, 3);
  ExpectHonestAndBest(mc, "eye-in-hand, robot dominant");
  // Isotropic robot errors: the vertical model is kept when 2 (l_v - l_i) > 2, about chi-square(1):
  // p = 0.157 per trial; 3 binomial sd above the mean at most.
  std::printf("vertical model kept in %d of 200 trials\n", mc.vertical_selected);
  EXPECT_LT(mc.vertical_selected, 200 * 0.157 + 3.0 * std::sqrt(200 * 0.157 * 0.843));
}

// Pose-only, robot rotation errors of an upright robot deflecting under gravity: 0.3 degree about
// the base's horizontal axes, 0.03 about its vertical, the robot the dominant error (camera 0.02 deg
// / 0.05 mm about the target), 10 poses; eye-in-hand and eye-to-hand (there the robot's error is
// about the base axes while the chain's rotation is in the flange frame).
void ExpectVerticalModelKeptAndBetter(const Scene& s, HandEyeMount mount, uint32_t seed, const char* what) {
  NoiseSpec robot{0.0, 0.5, 0.02, 0.05, CameraNoise::kAboutTarget};
  robot.robot_rot_base_deg = Eigen::Vector3d(0.3, 0.3, 0.03);
  const MonteCarlo iso = RunTrials(s, robot, mount, 100, false, 0.0, seed, HandEyeRobotRotationModel::kIsotropic);
  const MonteCarlo sel = RunTrials(s, robot, mount, 100, false, 0.0, seed);
  std::printf("%s: isotropic model: chi2 / 6 %.3f, median %.4f deg %.3f mm\n", what, iso.mean_chi2 / 6,
              Median(iso.rot_deg), Median(iso.trans));
  std::printf("%s: selected model: chi2 / 6 %.3f, median %.4f deg %.3f mm, vertical kept in %d of 100\n", what,
              sel.mean_chi2 / 6, Median(sel.rot_deg), Median(sel.trans), sel.vertical_selected);
  ExpectHonestAndBest(sel, what);
  // A tenfold sd ratio with 10 poses: the vertical model is kept in most trials, and it makes X more
  // accurate than the isotropic model on the same trials (sign test, 3 sd above half).
  EXPECT_GT(sel.vertical_selected, 50) << what;
  int better = 0;
  for (size_t t = 0; t < sel.rot_deg.size(); ++t) better += sel.rot_deg[t] < iso.rot_deg[t];
  EXPECT_GT(better, 50 + 3 * 5) << what << ": trials where the selected model's rotation error is smaller";
  ASSERT_TRUE(sel.last_noise.robot_rotation_base_axes.has_value()) << what;
}

TEST(HandEyeML, PosesVerticalRobotRotation) {
  std::mt19937 rng(51);
  ExpectVerticalModelKeptAndBetter(MakeViewingScene(rng, 10, 40.0, false), HandEyeMount::kEyeInHand, 11,
                                   "poses, vertical robot rotation");
}

TEST(HandEyeML, EyeToHandPosesVerticalRobotRotation) {
  std::mt19937 rng(52);
  ExpectVerticalModelKeptAndBetter(MakeEyeToHandScene(rng, 10, 40.0, false), HandEyeMount::kEyeToHand, 12,
                                   "eye-to-hand poses, vertical robot rotation");
}

TEST(HandEyeML, EyeToHandPoses) {
  std::mt19937 rng(34);
  const Scene s = MakeEyeToHandScene(rng, 10, 40.0, false);
  ExpectHonestAndBest(RunTrials(s, kAboutCamera, HandEyeMount::kEyeToHand, 200, false, 0.0, 4), "eye-to-hand, about camera");
  ExpectHonestAndBest(RunTrials(s, kAboutTarget, HandEyeMount::kEyeToHand, 200, false, 0.0, 5), "eye-to-hand, about target");
}

// On points with the robot as the dominant error (the Franka situation): the robot is estimated as
// such and the covariance stays honest.
TEST(HandEyeML, PointsWithRobotNoise) {
  std::mt19937 rng(35);
  const Scene s = MakeViewingScene(rng, 10, 35.0, true);
  const NoiseSpec robot{0.1, 0.5, 0.0, 0.0, CameraNoise::kAboutTarget};
  const MonteCarlo mc = RunTrials(s, robot, HandEyeMount::kEyeInHand, 60, true, 0.3, 6);
  ExpectHonestAndBest(mc, "points, robot 0.1 deg / 0.5 mm, 0.3 px");
  // Isotropic errors: the vertical model is kept when 2 (l_v - l_i) > 2, about chi-square(1) here:
  // p = 0.157 per trial; 3 binomial sd above the mean at most.
  std::printf("vertical model kept in %d of 60 trials\n", mc.vertical_selected);
  EXPECT_LT(mc.vertical_selected, 60 * 0.157 + 3.0 * std::sqrt(60 * 0.157 * 0.843));
  // The sandwich is unbiased under the model (CR2's leverage correction; without it the mean would
  // be about 1 - 12 / 60, the stations' mean leverage): the mean of tr(model^-1 robust) / 6 is 1 to
  // 3 standard errors of the mean over the trials, plus the few percent by which the model-based
  // covariance is inflated for the error of the estimated variances.
  double mean = 0.0, sq = 0.0;
  for (double v : mc.robust_ratio) mean += v / mc.robust_ratio.size();
  for (double v : mc.robust_ratio) sq += (v - mean) * (v - mean) / (mc.robust_ratio.size() - 1.0);
  const double se = std::sqrt(sq / mc.robust_ratio.size());
  std::printf("tr(model^-1 robust) / 6: mean %.3f, standard error %.3f\n", mean, se);
  EXPECT_NEAR(mean, 1.0, 3.0 * se + 0.05);
  ASSERT_TRUE(mc.last_noise.pixel.has_value());
  // One trial's estimates: 540 pixel residuals, 30 robot components each: loose statistical bounds.
  EXPECT_NEAR(*mc.last_noise.pixel, 0.3, 0.3 * 0.2);
  EXPECT_NEAR(DegFromRad(mc.last_noise.robot_rotation), 0.1, 0.1 * 0.6);
  EXPECT_NEAR(mc.last_noise.robot_translation, 0.5, 0.5 * 0.6);
}

// Robot rotation errors that are not the model's isotropic ones: large about the base's horizontal
// axes, small about its vertical (a deflection under gravity), 10 stations on points. The model-based
// covariance is then overconfident; the reported one (the larger of it and the per-station
// sandwich) is honest. Under the model itself (PointsWithRobotNoise) the sandwich is unbiased for
// the same covariance: tr(model^-1 robust) / 6 averages 1, to its sampling error over the trials.
TEST(HandEyeML, PointsAnisotropicRobotRotation) {
  std::mt19937 rng(43);
  const Scene s = MakeViewingScene(rng, 10, 35.0, true);
  NoiseSpec robot{0.0, 0.3, 0.0, 0.0, CameraNoise::kAboutTarget};
  robot.robot_rot_base_deg = Eigen::Vector3d(0.4, 0.02, 0.02);
  const MonteCarlo mc = RunTrials(s, robot, HandEyeMount::kEyeInHand, 100, true, 0.3, 8);
  std::printf("model-based covariance alone: mean chi2 / 6 %.3f, vertical selected %d\n", mc.mean_chi2_model / 6.0, mc.vertical_selected);
  ExpectHonestAndBest(mc, "points, anisotropic robot rotation");
}

// Robot rotation errors of an upright robot deflecting under gravity on points: 0.3 degree about the
// base's horizontal axes, 0.03 about its vertical, 10 stations; the isotropic and the selected model
// on the same trials (printed; both asserted honest and at or below the best closed form).
struct ModelPair {
  MonteCarlo iso, sel;
};
ModelPair ExpectBothModelsHonest(const Scene& s, HandEyeMount mount, int trials, uint32_t seed, const char* what) {
  NoiseSpec robot{0.0, 0.5, 0.0, 0.0, CameraNoise::kAboutTarget};
  robot.robot_rot_base_deg = Eigen::Vector3d(0.3, 0.3, 0.03);
  ModelPair r{RunTrials(s, robot, mount, trials, true, 0.3, seed, HandEyeRobotRotationModel::kIsotropic),
              RunTrials(s, robot, mount, trials, true, 0.3, seed)};
  std::printf("isotropic model: chi2 / 6 %.3f, median %.4f deg %.3f mm\n", r.iso.mean_chi2 / 6,
              Median(r.iso.rot_deg), Median(r.iso.trans));
  std::printf("selected model: chi2 / 6 %.3f, median %.4f deg %.3f mm, vertical kept in %d of %d\n",
              r.sel.mean_chi2 / 6, Median(r.sel.rot_deg), Median(r.sel.trans), r.sel.vertical_selected, trials);
  ExpectHonestAndBest(r.sel, what);
  ExpectHonestAndBest(r.iso, (std::string(what) + ", isotropic model").c_str());
  return r;
}

TEST(HandEyeML, PointsVerticalRobotRotation) {
  std::mt19937 rng(47);
  const ModelPair r = ExpectBothModelsHonest(MakeViewingScene(rng, 10, 35.0, true), HandEyeMount::kEyeInHand, 100, 9,
                                             "points, vertical robot rotation");
  // A tenfold sd ratio with 10 stations: the vertical model is kept in most trials, and it makes X
  // more accurate than the isotropic model on the same trials (medians of paired trials: the
  // vertical model's error is below the isotropic one's in more than half of them).
  EXPECT_GT(r.sel.vertical_selected, 50);
  int better = 0;
  for (size_t t = 0; t < r.sel.rot_deg.size(); ++t) better += r.sel.rot_deg[t] < r.iso.rot_deg[t];
  EXPECT_GT(better, 50 + 3 * 5) << "trials where the selected model's rotation error is smaller";
}

// The same errors eye-to-hand: the robot's rotation errors are about the base axes, the stations'
// corrections are taken there too.
TEST(HandEyeML, EyeToHandPointsVerticalRobotRotation) {
  std::mt19937 rng(53);
  const ModelPair r = ExpectBothModelsHonest(MakeEyeToHandScene(rng, 10, 35.0, true), HandEyeMount::kEyeToHand, 60,
                                             13, "eye-to-hand points, vertical robot rotation");
  // The tenfold ratio about the base axes is seen (with the corrections' axes taken in the flange
  // frame it is kept in about a third of the trials).
  EXPECT_GT(r.sel.vertical_selected, 45);
}

TEST(HandEyeML, EyeToHandPoints) {
  std::mt19937 rng(36);
  const Scene s = MakeEyeToHandScene(rng, 10, 35.0, true);
  const NoiseSpec robot{0.05, 0.2, 0.0, 0.0, CameraNoise::kAboutTarget};
  ExpectHonestAndBest(RunTrials(s, robot, HandEyeMount::kEyeToHand, 60, true, 0.3, 7), "eye-to-hand points");
}

// Exact data, eye-to-hand: every solver recovers base_from_cam and wrist_from_object.
TEST(HandEyeEyeToHand, ExactEverySolver) {
  std::mt19937 rng(37);
  const Scene s = MakeEyeToHandScene(rng, 8, 40.0, true);
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
    HandEyeOptions o;
    o.method = m;
    o.mount = HandEyeMount::kEyeToHand;
    for (const Camera* cam : {static_cast<const Camera*>(nullptr), &s.camera}) {
      const HandEyeResult r = CalibrateHandEye(s.poses, o, cam);
      ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
      EXPECT_EQ(r.mount, HandEyeMount::kEyeToHand);
      EXPECT_LT(RotErrDeg(r.base_from_cam(), s.wrist_from_cam), 1e-6) << HandEyeMethodName(m);
      EXPECT_LT(TransErr(r.base_from_cam(), s.wrist_from_cam), 1e-5) << HandEyeMethodName(m);
      EXPECT_LT(TransErr(r.wrist_from_object(), s.base_from_object), 1e-5) << HandEyeMethodName(m);
    }
  }
  // Solved as eye-in-hand, the same data is inconsistent.
  const HandEyeResult wrong = CalibrateHandEye(s.poses, HandEyeOptions{});
  if (wrong.IsUsable()) EXPECT_GT(wrong.rms_translation, 1.0);
}

// Scale: beyond kAllPairsUpTo poses the pair count is linear and the result exact.
TEST(HandEyeScale, LinearPairsExactResults) {
  std::mt19937 rng(38);
  const Scene s = MakeRandomScene(rng, 2000);
  HandEyeOptions o;
  const handeye_internal::PairSet pairs = handeye_internal::MakePairs(s.poses, o);
  EXPECT_LE(pairs.rotating.size(), 3u * 2000u);
  EXPECT_GE(pairs.rotating.size(), 2u * 2000u);
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
    o.method = m;
    const HandEyeResult r = CalibrateHandEye(s.poses, o);
    ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
    EXPECT_LT(RotErrDeg(r.wrist_from_cam, s.wrist_from_cam), 1e-6) << HandEyeMethodName(m);
    EXPECT_LT(TransErr(r.wrist_from_cam, s.wrist_from_cam), 1e-5) << HandEyeMethodName(m);
  }
}

// The leave-one-out of the outlier search (sums minus one pose) equals Shah on the other poses.
TEST(HandEyeScale, DowndatedLeaveOneOutEqualsResolve) {
  std::mt19937 rng(39);
  Scene s = MakeViewingScene(rng, 9, 40.0, false);
  AddPoseNoise(&s, 0.05, 0.1, 0.1, 0.5, rng);
  HandEyeOptions o;
  o.method = HandEyeMethod::kShah;
  const HandEyeResult r = CalibrateHandEye(s.poses, o);
  ASSERT_TRUE(r.IsUsable());
  for (size_t i = 0; i < s.poses.size(); ++i) {
    std::vector<HandEyePose> rest;
    for (size_t j = 0; j < s.poses.size(); ++j)
      if (j != i) rest.push_back(s.poses[j]);
    const HandEyeResult l = SolveShah(rest, o);
    ASSERT_TRUE(l.IsUsable());
    const Rigid3 chain = s.poses[i].base_from_wrist * l.wrist_from_cam * *s.poses[i].cam_from_object;
    ASSERT_TRUE(r.residuals[i].loo_translation.has_value());
    EXPECT_NEAR(*r.residuals[i].loo_translation, TranslationDistance(chain, l.base_from_object), 1e-9);
    EXPECT_NEAR(*r.residuals[i].loo_rotation_deg, DegFromRad(RotationDistance(chain, l.base_from_object)), 1e-9);
  }
}

// Given noise: the sources fixed by the user are used as given.
TEST(HandEyeML, GivenNoiseIsKept) {
  std::mt19937 rng(40);
  Scene s = MakeViewingScene(rng, 10, 40.0, false);
  AddNoise(&s.poses, kAboutCamera, rng);
  HandEyeOptions o;
  o.noise.robot_rotation = RadFromDeg(0.05);
  o.noise.robot_translation = 0.1;
  o.noise.camera_rotation = RadFromDeg(0.1);
  o.noise.target_rotation = 0.0;
  o.noise.camera_translation = 0.5;
  const HandEyeResult r = CalibrateHandEye(s.poses, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_FALSE(r.noise.estimated);
  EXPECT_NEAR(DegFromRad(r.noise.camera_rotation), 0.1, 1e-12);
  EXPECT_NEAR(r.noise.translation, std::sqrt(0.01 + 0.25), 1e-12);
  HandEyeOptions bad;
  bad.noise.robot_rotation = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("noise"), std::string::npos);
}

// Convention checks: each usual mistake is named, the consistent data pass, and noise alone is
// not mistaken for one.
TEST(HandEyeConventions, UsualMistakesNamed) {
  std::mt19937 rng(41);
  Scene s = MakeViewingScene(rng, 10, 40.0, false);
  AddNoise(&s.poses, kAboutCamera, rng);
  const ConventionCheck ok = CheckConventions(s.poses);
  EXPECT_FALSE(ok.inconsistent) << ok.rotation_deg << " deg " << ok.translation;
  EXPECT_FALSE(ok.likely_fix.has_value());
  struct Case {
    HandEyeInputFix mistake;
    const char* option;
  };
  // Inverting either list of an inverted list's chain fits too (the other chain form): "--invert-"
  // is what the inversion cases assert.
  const Case cases[] = {{{.invert_robot = true}, "-poses"},
                        {{.invert_camera = true}, "-poses"},
                        {{.transpose_robot = true}, "--transpose-robot-rotations"},
                        {{.robot_scale = 0.001}, "--robot-scale 1000"}};
  for (const Case& c : cases) {
    const std::vector<HandEyePose> wrong = ApplyInputFix(s.poses, c.mistake);
    const ConventionCheck k = CheckConventions(wrong);
    EXPECT_TRUE(k.inconsistent) << c.option;
    ASSERT_TRUE(k.likely_fix.has_value()) << c.option << ": " << k.message;
    EXPECT_NE(k.message.find(c.option), std::string::npos) << k.message;
    // The named fix restores a consistent chain.
    EXPECT_FALSE(CheckConventions(ApplyInputFix(wrong, *k.likely_fix)).inconsistent) << c.option;
  }
  // Quaternions stored in one order and read in the other (simulated here by hand: the rotation's
  // quaternion (w, x, y, z) written in one order and taken in the other).
  auto misread = [](const Eigen::Matrix3d& r, bool xyzw_as_wxyz) {
    const Eigen::Quaterniond q(r);
    const Eigen::Vector4d file = xyzw_as_wxyz ? Eigen::Vector4d(q.x(), q.y(), q.z(), q.w())
                                              : Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    const Eigen::Quaterniond read = xyzw_as_wxyz ? Eigen::Quaterniond(file(0), file(1), file(2), file(3))
                                                 : Eigen::Quaterniond(file(3), file(0), file(1), file(2));
    return read.normalized().toRotationMatrix();
  };
  const struct {
    bool robot, xyzw_as_wxyz;
    const char* option;
  } quaternion_cases[] = {{true, true, "--robot-quaternions-misread xyzw"},
                          {true, false, "--robot-quaternions-misread wxyz"},
                          {false, true, "--camera-quaternions-misread xyzw"},
                          {false, false, "--camera-quaternions-misread wxyz"}};
  for (const auto& c : quaternion_cases) {
    std::vector<HandEyePose> wrong = s.poses;
    for (HandEyePose& p : wrong) {
      Eigen::Matrix3d& r = c.robot ? p.base_from_wrist.rotation : p.cam_from_object->rotation;
      r = misread(r, c.xyzw_as_wxyz);
    }
    const ConventionCheck k = CheckConventions(wrong);
    EXPECT_TRUE(k.inconsistent) << c.option;
    ASSERT_TRUE(k.likely_fix.has_value()) << c.option << ": " << k.message;
    EXPECT_NE(k.message.find(c.option), std::string::npos) << k.message;
    // The named fix gives back the rotations (to rounding: two quaternion conversions).
    const std::vector<HandEyePose> fixed = ApplyInputFix(wrong, *k.likely_fix);
    for (size_t i = 0; i < fixed.size(); ++i) {
      EXPECT_LT(AngleBetween(fixed[i].base_from_wrist.rotation, s.poses[i].base_from_wrist.rotation), 1e-9);
      EXPECT_LT(AngleBetween(fixed[i].cam_from_object->rotation, s.poses[i].cam_from_object->rotation), 1e-9);
    }
  }
  // Eye-to-hand data calibrated as eye-in-hand: one pose list looks inverted (either inversion
  // closes the chain, with X and Z swapped), and the message names the other mount.
  std::mt19937 rng2(42);
  Scene e = MakeEyeToHandScene(rng2, 10, 40.0, false);
  AddNoise(&e.poses, kAboutCamera, rng2);
  const ConventionCheck k = CheckConventions(e.poses);
  ASSERT_TRUE(k.likely_fix.has_value()) << k.message;
  EXPECT_NE(k.likely_fix->invert_robot, k.likely_fix->invert_camera) << k.message;
  EXPECT_NE(k.message.find("the other mount"), std::string::npos) << k.message;
  HandEyeOptions eth;
  eth.mount = HandEyeMount::kEyeToHand;
  EXPECT_FALSE(CheckConventions(e.poses, eth).inconsistent);
}

}  // namespace
}  // namespace eyeinhand

namespace eyeinhand {
namespace {

// Progress: once per refinement iteration, (iteration, max_iterations), counting up; the result is
// the one without a callback.
TEST(HandEyeML, ProgressOncePerIterationWithTheSameResult) {
  std::mt19937 rng(41);
  Scene s = MakeViewingScene(rng, 10, 40.0, false);
  AddNoise(&s.poses, kAboutCamera, rng);
  HandEyeOptions o;
  std::vector<std::pair<long, long>> calls;
  o.progress = [&](long done, long total) { calls.emplace_back(done, total); };
  const HandEyeResult r = CalibrateHandEye(s.poses, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  ASSERT_EQ(static_cast<int>(calls.size()), r.iterations);
  for (size_t k = 0; k < calls.size(); ++k) EXPECT_EQ(calls[k], std::make_pair(static_cast<long>(k), 100L)) << k;
  const HandEyeResult quiet = CalibrateHandEye(s.poses, HandEyeOptions{});
  EXPECT_EQ(r.wrist_from_cam.translation, quiet.wrist_from_cam.translation);
}

}  // namespace
}  // namespace eyeinhand
