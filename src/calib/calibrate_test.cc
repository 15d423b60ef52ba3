#include "eyeinhand/calib/calibrate.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "pose_kernel.h"

namespace eyeinhand {
namespace {

double RelErr(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

// A random pose looking at the target from distance `depth` with a tilt of up to `tilt` rad.
Rigid3 RandomPose(std::mt19937& rng, const Eigen::Vector3d& target_centre, double depth, double tilt) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  const Eigen::Matrix3d R = RotationFromAxisAngle(axis, tilt * std::abs(u(rng)));
  // Place the target centre on the optical axis (with some offset) at the given depth.
  const Eigen::Vector3d centre_in_cam(0.05 * depth * u(rng), 0.05 * depth * u(rng), depth);
  return Rigid3(R, centre_in_cam - R * target_centre);
}

std::vector<PointObservation> Observe(const Camera& cam, const Rigid3& cam_from_object,
                                      const std::vector<Eigen::Vector3d>& points) {
  std::vector<PointObservation> out;
  for (const auto& p : points) {
    PointObservation obs;
    obs.object = p;
    if (!cam.Project(cam_from_object * p, &obs.image)) continue;
    out.push_back(obs);
  }
  return out;
}

std::vector<Eigen::Vector3d> Grid(int rows, int cols, double pitch, const std::vector<double>& z) {
  std::vector<Eigen::Vector3d> pts;
  for (double zz : z)
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) pts.emplace_back(c * pitch, r * pitch, zz);
  return pts;
}

TEST(CalibrateCamera, ExactRecoveryReportModelManyRandomCameras) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const double f = 200.0 + 1300.0 * u(rng);
    const int w = 640, h = 480;
    // Distortion up to +-8% at 400 px from the principal point (the report's camera 2 has 6% at
    // 130 px).
    const double kd = (2.0 * u(rng) - 1.0) * 5e-7;
    const Camera truth = Camera::Rr0994(f, f * (0.7 + 0.6 * u(rng)), w * (0.35 + 0.3 * u(rng)),
                                        h * (0.35 + 0.3 * u(rng)), kd, w, h);
    // The report's target scaled so that it fills a similar part of the image for any focal length.
    const double s = f / 400.0;
    const auto pts = Grid(6, 8, 30.0 * s, {0.0, 50.0 * s, 100.0 * s, 150.0 * s, 200.0 * s});
    const Rigid3 pose = RandomPose(rng, Eigen::Vector3d(105, 75, 100) * s, 700.0 * s, 0.6);
    const std::vector<View> views = {View{"v", Observe(truth, pose, pts)}};
    ASSERT_EQ(views[0].points.size(), pts.size());
    const CalibrationResult r = CalibrateCamera(views, w, h);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    for (int i = 0; i < 4; ++i) EXPECT_LT(RelErr(r.camera.params()[i], truth.params()[i]), 1e-9) << i;
    EXPECT_NEAR(r.camera.params()[4], kd, 1e-9 * std::abs(kd) + 1e-18);
    EXPECT_LT(RotationDistance(r.views[0].cam_from_object, pose), 1e-9);
    EXPECT_LT(TranslationDistance(r.views[0].cam_from_object, pose), 1e-9 * pose.translation.norm());
    EXPECT_LT(r.rms_px, 1e-8);
  }
}

TEST(CalibrateCamera, ExactRecoveryOpenCvModelFromPlanarViews) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double f = 400.0 + 800.0 * u(rng);
    const Camera truth = Camera::OpenCv({.fx = f, .fy = f * (0.95 + 0.1 * u(rng)),
                                         .cx = 320 + 30 * (u(rng) - 0.5),
                                         .cy = 240 + 30 * (u(rng) - 0.5),
                                         .k1 = -0.25 + 0.1 * u(rng), .k2 = 0.1 * u(rng),
                                         .p1 = 1e-3 * (u(rng) - 0.5), .p2 = 1e-3 * (u(rng) - 0.5),
                                         .width = 640, .height = 480});
    const auto pts = Grid(9, 12, 20.0, {0.0});
    std::vector<View> views;
    std::vector<Rigid3> poses;
    for (int v = 0; v < 6; ++v) {
      poses.push_back(RandomPose(rng, Eigen::Vector3d(110, 80, 0), 1.8 * f, 0.7));
      views.push_back(View{"v" + std::to_string(v), Observe(truth, poses.back(), pts)});
    }
    CalibrationOptions options;
    options.model = CameraModelId::kOpenCv;
    options.fixed["k3"] = 0.0;
    const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    for (int i = 0; i < 8; ++i)
      EXPECT_NEAR(r.camera.params()[i], truth.params()[i], 1e-9 * std::max(1.0, std::abs(truth.params()[i])))
          << truth.ParamNames()[i];
    EXPECT_EQ(r.camera.params()[8], 0.0);
    EXPECT_EQ(r.stddev[8], 0.0);
    for (size_t v = 0; v < views.size(); ++v)
      EXPECT_LT(RotationDistance(r.views[v].cam_from_object, poses[v]), 1e-9);
  }
}

TEST(CalibrateCamera, FixedParametersAndEqualFocal) {
  std::mt19937 rng(13);
  const Camera truth = Camera::Rr0994(500, 500, 300, 250, 0.0, 640, 480);
  const auto pts = Grid(6, 8, 30.0, {0.0, 100.0, 200.0});
  const Rigid3 pose = RandomPose(rng, Eigen::Vector3d(105, 75, 100), 1500, 0.4);
  const std::vector<View> views = {View{"v", Observe(truth, pose, pts)}};
  CalibrationOptions options;
  options.fixed["kd"] = 0.0;
  options.fixed["cx"] = 300.0;
  options.equal_focal = true;
  const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_EQ(r.camera.params()[4], 0.0);
  EXPECT_EQ(r.camera.cx(), 300.0);
  EXPECT_EQ(r.camera.fx(), r.camera.fy());
  EXPECT_NEAR(r.camera.fx(), 500.0, 1e-8);
  EXPECT_EQ(r.stddev[2], 0.0);
  EXPECT_EQ(r.num_free_params, 2 + 6);  // f shared, cy
}

// The statistical stopping rule (last step shorter than last_step_sd sd) against the classic
// tolerance alone (last_step_sd = 0): the estimates agree to 1e-3 sd and the sd to 1e-3
// (relative), on noisy data with the OpenCV model (k1 free, where the rule saves an iteration);
// bad values of the option are refused.
TEST(CalibrateCamera, LastStepRuleChangesTheEstimateByFarLessThanItsSd) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  const Camera truth(CameraModelId::kOpenCv, 256, 256, {400, 500, 121, 141, -0.05, 0, 0, 0, 0, 0});
  const auto pts = Grid(6, 8, 30.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  const Rigid3 pose = RandomPose(rng, Eigen::Vector3d(75, 105, 100), 900, 0.3);
  auto obs = Observe(truth, pose, pts);
  for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
  const std::vector<View> views = {View{"v", obs}};
  CalibrationOptions fast;
  fast.model = CameraModelId::kOpenCv;
  fast.fixed = {{"k2", 0.0}, {"k3", 0.0}, {"p1", 0.0}, {"p2", 0.0}};
  CalibrationOptions classic = fast;
  classic.last_step_sd = 0.0;
  const CalibrationResult a = CalibrateCamera(views, 256, 256, fast);
  const CalibrationResult b = CalibrateCamera(views, 256, 256, classic);
  ASSERT_TRUE(a.IsUsable()) << a.message;
  ASSERT_TRUE(b.IsUsable()) << b.message;
  EXPECT_LE(a.iterations, b.iterations);
  for (int k : {0, 1, 2, 3, 4}) {
    ASSERT_GT(b.stddev[k], 0.0) << k;
    EXPECT_LE(std::abs(a.camera.params()[k] - b.camera.params()[k]), 1e-3 * b.stddev[k]) << k;
    EXPECT_NEAR(a.stddev[k] / b.stddev[k], 1.0, 1e-3) << k;
  }
  for (double bad : {-0.1, 2.0, std::nan("")}) {
    CalibrationOptions o = fast;
    o.last_step_sd = bad;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << bad;
    EXPECT_NE(why.find("last_step_sd"), std::string::npos) << why;
  }
  // The same rule in EstimatePose.
  PoseOptions pose_classic;
  pose_classic.last_step_sd = 0.0;
  const PoseResult pa = EstimatePose(truth, obs);
  const PoseResult pb = EstimatePose(truth, obs, pose_classic);
  ASSERT_TRUE(pa.IsUsable()) << pa.message;
  ASSERT_TRUE(pb.IsUsable()) << pb.message;
  EXPECT_LE(pa.iterations, pb.iterations);
  Vector6d va, vb;
  va << pa.cam_from_object.RotationVector(), pa.cam_from_object.translation;
  vb << pb.cam_from_object.RotationVector(), pb.cam_from_object.translation;
  for (int k = 0; k < 6; ++k) EXPECT_LE(std::abs(va[k] - vb[k]), 1e-3 * pb.stddev[k]) << k;
  PoseOptions pose_bad;
  pose_bad.last_step_sd = -1.0;
  const PoseResult pc = EstimatePose(truth, obs, pose_bad);
  EXPECT_EQ(pc.status, Status::kInvalidInput);
  EXPECT_NE(pc.message.find("last_step_sd"), std::string::npos) << pc.message;
  EXPECT_FALSE(pose_bad.IsValid());
  PoseOptions negative_iterations;
  negative_iterations.max_iterations = -1;
  std::string why;
  EXPECT_FALSE(negative_iterations.IsValid(&why));
  EXPECT_EQ(EstimatePose(truth, obs, negative_iterations).message, "pose options: " + why);
}

// A fixed parameter is held at its given value, which must be finite, or (std::nullopt) at the
// initial estimate.
TEST(CalibrationOptions, FixedValuesAreFiniteOrTheInitialEstimate) {
  CalibrationOptions o;
  o.fixed["kd"] = std::nullopt;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.fixed["kd"] = bad;
    EXPECT_FALSE(o.IsValid(&why)) << bad;
    EXPECT_NE(why.find("fixed value of 'kd' is not finite"), std::string::npos) << why;
  }
}

TEST(EstimatePose, ExactRecoveryWithDistortionBothMethods) {
  std::mt19937 rng(14);
  const Camera cam = Camera::Rr0994(387, 578, 120, 153, -4e-7, 256, 256);
  const auto pts = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3 pose = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
    const auto obs = Observe(cam, pose, pts);
    const PoseResult r = EstimatePose(cam, obs);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_LT(RotationDistance(r.cam_from_object, pose), 1e-10);
    EXPECT_LT(TranslationDistance(r.cam_from_object, pose), 1e-8);
  }
}

// EstimatePose and CalibrateCamera with every intrinsic fixed solve the same problem from
// different starts. Each last step is shorter than 0.01 sd (last_step_sd), and after it
// Gauss-Newton's quadratic convergence leaves far less: the poses agree to 1e-3 sd, and so do the
// standard deviations (relative; they come from the Jacobian before each last step).
// One camera of every model for the 256 x 256 test scenes (k3 of the opencv one as given).
std::vector<Camera> EveryModelCameras(double k3) {
  return {Camera::Rr0994(387, 578, 120, 153, -4e-7, 256, 256),
          Camera(CameraModelId::kOpenCv, 256, 256,
                 {387, 578, 120, 153, -0.1, 0.05, 1e-3, -1e-3, k3, 0.0}),
          Camera(CameraModelId::kOpenCv, 256, 256,
                 {387, 578, 120, 153, -0.1, 0.05, 1e-3, -1e-3, k3, 0.7}),
          Camera(CameraModelId::kRational, 256, 256,
                 {387, 578, 120, 153, 0.5, 0.1, 1e-3, -1e-3, 0.01, 0.6, 0.1, 0.01, 1e-3, -1e-3, 2e-3,
                  1e-3, 0.3}),
          Camera(CameraModelId::kFisheye, 256, 256, {387, 578, 120, 153, 0.05, -0.02, 0.01, -0.002}),
          Camera(CameraModelId::kDoubleSphere, 256, 256, {387, 578, 120, 153, -0.18, 0.59}),
          Camera(CameraModelId::kEucm, 256, 256, {387, 578, 120, 153, 0.63, 1.05})};
}

TEST(EstimatePose, SameAsCalibrateCameraWithEveryIntrinsicFixed) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  for (const Camera& cam : EveryModelCameras(0.0)) {
    const auto pts = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
    for (int trial = 0; trial < 5; ++trial) {
      const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
      auto obs = Observe(cam, truth, pts);
      for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
      const PoseResult pose = EstimatePose(cam, obs);
      ASSERT_TRUE(pose.IsUsable()) << pose.message;
      CalibrationOptions options;
      options.model = cam.model();
      options.initial_camera = cam;
      for (std::string_view name : cam.ParamNames()) options.fixed[std::string(name)] = std::nullopt;
      const CalibrationResult cal = CalibrateCamera({View{"v", obs}}, 256, 256, options);
      ASSERT_TRUE(cal.IsUsable()) << cal.message;
      Vector6d a, b;
      a << pose.cam_from_object.RotationVector(), pose.cam_from_object.translation;
      b << cal.views[0].cam_from_object.RotationVector(), cal.views[0].cam_from_object.translation;
      for (int k = 0; k < 6; ++k) {
        EXPECT_LE(std::abs(a[k] - b[k]), 1e-3 * pose.stddev[k]) << k;
        EXPECT_NEAR(pose.stddev[k] / cal.views[0].pose_stddev[k], 1.0, 1e-3) << k;
      }
      EXPECT_NEAR(pose.c2, cal.c2, 1e-9 * cal.c2);
    }
  }
}

// The pose-only sums run four points at a time (vector kernel; the n % 4 remaining points by the
// scalar code). Checked against an independent computation: at the returned pose the Gauss-Newton
// step of C2, with the Jacobian by central differences through Rigid3 and Camera::Project, is
// below 1e-3 sd (a stationary point), and the reported covariance is sigma^2 (J^T J)^-1 of that
// Jacobian (relative 1e-5: the difference step's error). Every model (the kernel runs each
// model's own Pixel template on four lanes), with distortion, every remainder n % 4; a point
// behind the camera inside a group of four is refused.
// Checks a pose estimate p0 against the normal equations of `residuals` formed by central
// differences at p0: a Gauss-Newton step below 1e-3 sd (p0 is the optimum) and the reported sd
// equal to sqrt(sigma^2 (J^T J)^-1) to 1e-5. Returns sigma^2 = |r|^2 / (m - 6).
double ExpectPoseOptimumOf(const std::function<Eigen::VectorXd(const Vector6d&)>& residuals,
                           const Vector6d& p0, const Vector6d& stddev, const std::string& what) {
  const Eigen::VectorXd res = residuals(p0);
  Eigen::MatrixXd J(res.size(), 6);
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-6 : 1e-4;
    Vector6d a = p0, b = p0;
    a[k] += h;
    b[k] -= h;
    J.col(k) = (residuals(a) - residuals(b)) / (2.0 * h);
  }
  const Matrix6d JtJ = J.transpose() * J;
  const Vector6d step = JtJ.ldlt().solve(J.transpose() * res);
  const double sigma2 = res.squaredNorm() / (res.size() - 6);
  const Matrix6d cov = sigma2 * JtJ.inverse();
  for (int k = 0; k < 6; ++k) {
    const double sd = std::sqrt(cov(k, k));
    EXPECT_LE(std::abs(step[k]), 1e-3 * sd) << what << " k " << k;
    EXPECT_NEAR(stddev[k] / sd, 1.0, 1e-5) << what << " k " << k;
  }
  return sigma2;
}

TEST(EstimatePose, VectorKernelAgreesWithNumericNormalEquations) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  const auto grid = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  for (const Camera& cam : EveryModelCameras(0.01)) {
    for (int n : {240, 237, 238, 239, 7}) {
      const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
      auto obs = Observe(cam, truth, grid);
      ASSERT_GE(static_cast<int>(obs.size()), n);
      std::shuffle(obs.begin(), obs.end(), rng);  // (the first 7 of the grid are collinear)
      obs.resize(n);
      for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
      // Without the statistical stopping rule (last_step_sd = 0) the covariance comes from the
      // Jacobian at the returned pose itself, not at one up to 0.01 sd before it (with 7 points
      // that moves the sd by ~1e-5).
      PoseOptions exact_stop;
      exact_stop.last_step_sd = 0.0;
      const PoseResult r = EstimatePose(cam, obs, exact_stop);
      ASSERT_TRUE(r.IsUsable()) << r.message;
      Vector6d p0;
      p0 << r.cam_from_object.RotationVector(), r.cam_from_object.translation;
      auto residuals = [&](const Vector6d& p) {
        const Rigid3 pose = Rigid3::FromRotationVector(p.head<3>(), p.tail<3>());
        Eigen::VectorXd res(2 * n);
        for (int i = 0; i < n; ++i) {
          Eigen::Vector2d px;
          EXPECT_TRUE(cam.Project(pose * obs[i].object, &px));
          res.segment<2>(2 * i) = px - obs[i].image;
        }
        return res;
      };
      const std::string what = std::string(CameraModelName(cam.model())) + " n " + std::to_string(n);
      ExpectPoseOptimumOf(residuals, p0, r.stddev, what);
      EXPECT_NEAR(r.c2, residuals(p0).squaredNorm(), 1e-12 * r.c2);
    }
    // A point far behind the camera, second of the first group of four.
    const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
    auto obs = Observe(cam, truth, grid);
    obs[1].object = truth.Inverse() * Eigen::Vector3d(0.0, 0.0, -2000.0);
    const PoseResult r = EstimatePose(cam, obs);
    EXPECT_FALSE(r.IsUsable());
    EXPECT_NE(r.message.find("behind"), std::string::npos) << r.message;
  }
}

// The calibration's per-view sums with free intrinsics go four points at a time through the
// vector kernel (AccumulateLanes: the model's ParamRows and Pixel on the lanes) and the n % 4
// others through the scalar code. The kernel must give the sums of the point-by-point code: for
// every model, n % 4 = 0..3, unweighted and with anisotropic image_cov, for a compile-time number
// of free intrinsics (all of them; fx = fy with cx, cy) and a run-time one (everything but cy),
// J^T J, J^T r, C2 and the largest squared residual agree to 1e-12 of their scale (each entry
// H_ab relative to sqrt(H_aa H_bb) >= sum |terms|, g_a to sqrt(H_aa C2); the two orders of
// summation of ~240 terms differ by ~n eps = 5e-14 of that). A point behind the camera in a group
// of four is refused by both.
TEST(CalibrationKernel, VectorSumsWithFreeIntrinsicsEqualThePointByPointSums) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> noise(-0.5, 0.5), unit(0.0, 1.0);
  const auto grid = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  for (const Camera& cam : EveryModelCameras(0.01)) {
    for (int n : {240, 237, 238, 239}) {
      for (bool weighted : {false, true}) {
        const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
        auto obs = Observe(cam, truth, grid);
        ASSERT_GE(static_cast<int>(obs.size()), n);
        std::shuffle(obs.begin(), obs.end(), rng);
        obs.resize(n);
        for (auto& o : obs) {
          o.image += Eigen::Vector2d(noise(rng), noise(rng));
          if (weighted) {
            const Eigen::Matrix2d A = (Eigen::Matrix2d() << 0.2 + unit(rng), 0.0, unit(rng) - 0.5,
                                       0.2 + unit(rng)).finished();
            o.image_cov = 0.1 * A * A.transpose();
          }
        }
        // The truth moved a little: residuals of ~1 px on top of the noise.
        Vector6d pose;
        pose << truth.RotationVector() + Eigen::Vector3d(1e-3, -2e-3, 1e-3),
            truth.translation + Eigen::Vector3d(0.5, -0.3, 2.0);
        const std::vector<Eigen::Vector3d> whitening = internal::ViewWhitening(obs);
        ASSERT_EQ(whitening.empty(), !weighted);
        const internal::PointLanes lanes(obs, whitening);
        const Eigen::Vector3d* w = weighted ? whitening.data() : nullptr;
        const std::string what = std::string(CameraModelName(cam.model())) + " n " +
                                 std::to_string(n) + (weighted ? " weighted" : "");
        VisitCameraModel(cam.model(), [&](auto model) {
          using Model = decltype(model);
          const double* p = cam.params().data();
          const double max_r2 = MaxValidRadius2<Model>(p);
          auto compare = [&]<int K>(std::vector<int> free_of_full, const char* map_name) {
            const internal::LaneFreeMap lane_map(free_of_full);
            const int* map = free_of_full.data();
            if constexpr (K == Model::kNumParams) map = nullptr;  // the identity
            internal::ViewSums<K> vec, ref;
            const bool vec_ok = internal::AccumulateView<Model, K>(p, max_r2, obs, pose, map, &vec,
                                                                   &lanes, w, &lane_map);
            const bool ref_ok = internal::AccumulateView<Model, K>(p, max_r2, obs, pose, map, &ref,
                                                                   nullptr, w, nullptr);
            ASSERT_TRUE(vec_ok && ref_ok) << what << " " << map_name;
            ASSERT_EQ(vec.H.rows(), lane_map.num_free + 6);
            const int N = static_cast<int>(ref.H.rows());
            for (int b = 0; b < N; ++b) {
              for (int a = 0; a < N; ++a)
                EXPECT_LE(std::abs(vec.H(a, b) - ref.H(a, b)),
                          1e-12 * std::sqrt(ref.H(a, a) * ref.H(b, b)))
                    << what << " " << map_name << " H(" << a << ", " << b << ")";
              EXPECT_LE(std::abs(vec.g(b) - ref.g(b)), 1e-12 * std::sqrt(ref.H(b, b) * ref.c2))
                  << what << " " << map_name << " g(" << b << ")";
            }
            EXPECT_NEAR(vec.c2, ref.c2, 1e-12 * ref.c2) << what << " " << map_name;
            EXPECT_NEAR(vec.max2, ref.max2, 1e-12 * ref.max2) << what << " " << map_name;
          };
          std::vector<int> all(Model::kNumParams), focal(Model::kNumParams, -1),
              no_cy(Model::kNumParams);
          for (int i = 0; i < Model::kNumParams; ++i) all[i] = i;
          focal[0] = focal[1] = 0, focal[2] = 1, focal[3] = 2;  // fx = fy, cx, cy
          for (int i = 0, f = 0; i < Model::kNumParams; ++i) no_cy[i] = i == 3 ? -1 : f++;
          compare.template operator()<Model::kNumParams>(all, "all free");
          compare.template operator()<3>(focal, "fx = fy, cx, cy");
          compare.template operator()<internal::kDynamicFree>(no_cy, "all but cy (run-time K)");
        });
      }
    }
    // A point far behind the camera, third of the first group of four.
    const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
    auto obs = Observe(cam, truth, grid);
    obs[2].object = truth.Inverse() * Eigen::Vector3d(0.0, 0.0, -2000.0);
    const internal::PointLanes lanes(obs, {});
    VisitCameraModel(cam.model(), [&](auto model) {
      using Model = decltype(model);
      std::vector<int> all(Model::kNumParams);
      for (int i = 0; i < Model::kNumParams; ++i) all[i] = i;
      const internal::LaneFreeMap lane_map(all);
      internal::ViewSums<internal::kDynamicFree> sums;
      Vector6d pose;
      pose << truth.RotationVector(), truth.translation;
      const double* p = cam.params().data();
      const bool ok = internal::AccumulateView<Model, internal::kDynamicFree>(
          p, MaxValidRadius2<Model>(p), obs, pose, all.data(), &sums, &lanes, nullptr, &lane_map);
      EXPECT_FALSE(ok) << CameraModelName(cam.model());
    });
  }
}

struct RecoveryCase {
  Camera truth;
  std::set<std::string> freed;
  std::map<std::string, std::optional<double>> fixed;
  // The parameters lie along a curved valley of C2 where the linearised sd does not describe
  // their spread (the double sphere within 90 degrees of the axis: fx, xi and alpha trade off, and
  // the valley has several minima a fraction of sigma^2 apart); only the C2 test applies.
  bool valley = false;
};

// Calibrates each case from 8 planar views of a 9 x 12 board (pitch 30) at `depth`, tilted up to
// `tilt` rad, every point inside the image and at most `max_angle` rad off the optical axis, with
// 0.2 px Gaussian noise: each free parameter within 4.5 sd of the truth (sd from the covariance),
// and the noise level recovered (sigma within 10%: dof ~1700, relative sd of sigma ~1.7%). The
// optimum is the one the truth leads to: C2 at most sigma^2 above the calibration started from the
// truth (a likelihood-ratio statistic below 1: no worse than that optimum by what the data can tell).
void ExpectRecovery(const std::vector<RecoveryCase>& cases, double depth, double tilt,
                    double max_angle, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.2);
  const auto board = Grid(9, 12, 30.0, {0.0});
  for (const RecoveryCase& c : cases) {
    const std::string name(CameraModelName(c.truth.model()));
    const int w = c.truth.width(), h = c.truth.height();
    std::vector<View> views;
    while (views.size() < 8) {
      const Rigid3 pose = RandomPose(rng, Eigen::Vector3d(165, 120, 0), depth, tilt);
      auto obs = Observe(c.truth, pose, board);
      int inside = 0;
      for (const auto& o : obs) {
        const Eigen::Vector3d x = pose * o.object;
        inside += o.image.x() > 0 && o.image.y() > 0 && o.image.x() < w - 1 && o.image.y() < h - 1 &&
                  std::atan2(x.head<2>().norm(), x.z()) < max_angle;
      }
      if (obs.size() != board.size() || inside != static_cast<int>(obs.size())) continue;
      for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
      views.push_back(View{"v" + std::to_string(views.size()), obs});
    }
    CalibrationOptions options;
    options.model = c.truth.model();
    options.freed = c.freed;
    options.fixed = c.fixed;
    const CalibrationResult r = CalibrateCamera(views, w, h, options);
    ASSERT_TRUE(r.IsUsable()) << name << ": " << r.message;
    EXPECT_NEAR(r.sigma_px, 0.2, 0.02) << name;
    CalibrationOptions from_truth = options;
    from_truth.initial_camera = c.truth;
    const CalibrationResult t = CalibrateCamera(views, w, h, from_truth);
    ASSERT_TRUE(t.IsUsable()) << name << ": " << t.message;
    EXPECT_LE(r.c2, t.c2 + 0.2 * 0.2) << name;
    if (c.valley) continue;
    for (int i = 0; i < r.camera.NumParams(); ++i) {
      if (r.stddev[i] == 0.0) continue;  // fixed
      EXPECT_LE(std::abs(r.camera.params()[i] - c.truth.params()[i]), 4.5 * r.stddev[i])
          << name << " " << r.camera.ParamNames()[i] << " = " << r.camera.params()[i] << " truth "
          << c.truth.params()[i] << " sd " << r.stddev[i];
    }
  }
}

// Every model from planar views at 500 mm; the wide-angle cameras see the board up to ~60
// degrees off the axis.
TEST(CalibrateCamera, EveryModelRecoversItsParametersFromPlanarViews) {
  ExpectRecovery(
      {{Camera(CameraModelId::kOpenCv, 640, 480, {520, 522, 318, 243, -0.25, 0.1, 1e-3, -5e-4, 0, 0.4}),
        {"skew"}, {{"k3", 0.0}}},
       {Camera(CameraModelId::kRational, 640, 480,
               {520, 522, 318, 243, 0.3, 0.02, 1e-3, -5e-4, 0.0, 0.55, 0.05, 0.0, 0, 0, 0, 0, 0}),
        {}, {{"k3", 0.0}, {"k6", 0.0}}},
       {Camera(CameraModelId::kFisheye, 640, 480, {300, 301, 322, 238, 0.02, -0.01, 0.005, -0.001}), {}, {}},
       {Camera(CameraModelId::kDoubleSphere, 640, 480, {250, 251, 322, 238, -0.15, 0.58}), {}, {}},
       {Camera(CameraModelId::kEucm, 640, 480, {300, 301, 322, 238, 0.6, 1.1}), {}, {}}},
      500.0, 0.6, M_PI / 2, 21);
}

// Wide-angle lenses seen as they are used: the board close to the lens (170 mm) and up to 85
// degrees off the axis; from the generic ray model start (wide_angle_init.cc) every wide-angle model
// reaches the truth's optimum.
TEST(CalibrateCamera, WideAngleModelsConvergeOnWideViews) {
  ExpectRecovery(
      {{Camera(CameraModelId::kFisheye, 1280, 960, {230, 231, 642, 478, 0.03, -0.01, 0.004, -0.001}), {}, {}},
       {Camera(CameraModelId::kDoubleSphere, 1280, 960, {180, 181, 642, 478, -0.2, 0.6}), {}, {}, true},
       {Camera(CameraModelId::kEucm, 1280, 960, {230, 231, 642, 478, 0.62, 1.05}), {}, {}}},
      170.0, 0.7, 85.0 * M_PI / 180.0, 22);
}

TEST(CalibrateCamera, BadInputAndDegenerateData) {
  const Camera truth = Camera::Rr0994(400, 500, 121, 141, 0.0, 256, 256);
  const Rigid3 pose = Rigid3::FromRotationVector({0.2, 0.1, 0.3}, {-100, -120, 500});
  const auto pts = Grid(6, 8, 32.0, {0.0, 100.0});
  const std::vector<View> good = {View{"good", Observe(truth, pose, pts)}};

  EXPECT_EQ(CalibrateCamera({}, 256, 256).status, Status::kInvalidInput);
  EXPECT_EQ(CalibrateCamera(good, 0, 256).status, Status::kInvalidInput);

  std::vector<View> few = good;
  few[0].points.resize(3);
  auto r = CalibrateCamera(few, 256, 256);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("good"), std::string::npos) << r.message;

  std::vector<View> nan = good;
  nan[0].points[5].image.x() = NAN;
  EXPECT_EQ(CalibrateCamera(nan, 256, 256).status, Status::kInvalidInput);

  std::vector<View> collinear(1);
  for (int i = 0; i < 10; ++i) collinear[0].points.push_back({Eigen::Vector3d(i, 2 * i, 3 * i), Eigen::Vector2d(i, i)});
  r = CalibrateCamera(collinear, 256, 256);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;

  CalibrationOptions bad_name;
  bad_name.fixed["k1"] = 0.0;  // not an rr0994 parameter
  r = CalibrateCamera(good, 256, 256, bad_name);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("k1"), std::string::npos);

  // A single planar view cannot determine Fx, Fy, Xc, Yc and Kd together.
  const std::vector<View> one_plane = {View{"plane", Observe(truth, pose, Grid(6, 8, 32.0, {0.0}))}};
  r = CalibrateCamera(one_plane, 256, 256);
  EXPECT_EQ(r.status, Status::kDegenerate) << r.message;
}

TEST(CalibrateCamera, ReportedStddevMatchesMonteCarloSpread) {
  // Planar multi-view OpenCV calibration under Gaussian noise: the reported sd (noise estimated
  // from the residuals) must match the spread of the estimates over trials. With 400 trials the
  // empirical sd has a relative standard error of 1/sqrt(2*399) = 3.5%: 15% is > 4 standard errors.
  std::mt19937 rng(15);
  const Camera truth = Camera::OpenCv({.fx = 800, .fy = 805, .cx = 322, .cy = 236, .k1 = -0.2,
                                       .k2 = 0.08, .width = 640, .height = 480});
  const auto pts = Grid(7, 10, 25.0, {0.0});
  std::vector<Rigid3> poses;
  std::vector<View> exact;
  for (int v = 0; v < 5; ++v) {
    poses.push_back(RandomPose(rng, Eigen::Vector3d(112, 75, 0), 420, 0.6));  // the board fills the image
    exact.push_back(View{"v", Observe(truth, poses.back(), pts)});
  }
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  const double sigma = 0.3;
  std::normal_distribution<double> noise(0.0, sigma);
  const int trials = 400;
  std::vector<std::vector<double>> est;
  std::vector<double> reported(9, 0.0);
  for (int t = 0; t < trials; ++t) {
    std::vector<View> views = exact;
    for (auto& v : views)
      for (auto& p : v.points) p.image += Eigen::Vector2d(noise(rng), noise(rng));
    const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    est.push_back(r.camera.params());
    for (int i = 0; i < 9; ++i) reported[i] += r.stddev[i] / trials;
  }
  const PredictedUncertainty crlb = PredictCalibrationUncertainty(exact, truth, poses, options, sigma);
  ASSERT_TRUE(crlb.IsUsable()) << crlb.message;
  for (int i = 0; i < 6; ++i) {
    double mean = 0, ss = 0;
    for (const auto& e : est) mean += e[i] / trials;
    for (const auto& e : est) ss += (e[i] - mean) * (e[i] - mean);
    const double sd = std::sqrt(ss / (trials - 1));
    EXPECT_NEAR(reported[i] / sd, 1.0, 0.15) << truth.ParamNames()[i];
    EXPECT_NEAR(crlb.camera_stddev[i] / sd, 1.0, 0.15) << truth.ParamNames()[i];
    EXPECT_LT(std::abs(mean - truth.params()[i]), 4.0 * sd / std::sqrt(trials)) << truth.ParamNames()[i];
  }
}

// A covariance with principal standard deviations (s_major, s_minor) along a random direction.
Eigen::Matrix2d RandomCovariance(std::mt19937& rng, double s_major, double s_minor) {
  std::uniform_real_distribution<double> angle(0.0, kPi);
  const double a = angle(rng);
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R * Eigen::Vector2d(s_major * s_major, s_minor * s_minor).asDiagonal() * R.transpose();
}

// A draw of N(0, cov).
Eigen::Vector2d DrawFrom(std::mt19937& rng, const Eigen::Matrix2d& cov) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Matrix2d L = cov.llt().matrixL();
  return L * Eigen::Vector2d(n01(rng), n01(rng));
}

// image_cov = s^2 I on every point scales the criterion by 1 / s^2: the same estimate, the same
// covariance (weighted_sigma = sigma_px / s), the same pixel figures. Checked for the calibration
// (free intrinsics, scalar kernel) and for the pose (vector kernel: 237 points = 59 groups of four
// and a remainder of one).
TEST(CalibrateCamera, UniformImageCovarianceGivesTheUnweightedEstimate) {
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Camera truth = Camera::OpenCv({.fx = 800, .fy = 805, .cx = 322, .cy = 236, .k1 = -0.2,
                                       .k2 = 0.08, .width = 640, .height = 480});
  const auto pts = Grid(7, 10, 25.0, {0.0});
  std::vector<View> plain, uniform;
  for (int v = 0; v < 5; ++v) {
    plain.push_back(View{"v", Observe(truth, RandomPose(rng, Eigen::Vector3d(112, 75, 0), 420, 0.6), pts)});
    for (auto& p : plain.back().points) p.image += Eigen::Vector2d(noise(rng), noise(rng));
  }
  const double s = 0.3;
  uniform = plain;
  for (auto& v : uniform)
    for (auto& p : v.points) p.image_cov = s * s * Eigen::Matrix2d::Identity();
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  const CalibrationResult a = CalibrateCamera(plain, 640, 480, options);
  const CalibrationResult b = CalibrateCamera(uniform, 640, 480, options);
  ASSERT_TRUE(a.IsUsable()) << a.message;
  ASSERT_TRUE(b.IsUsable()) << b.message;
  EXPECT_FALSE(a.weighted);
  EXPECT_TRUE(b.weighted);
  for (int i = 0; i < truth.NumParams(); ++i) {
    // (the two runs differ by rounding only: the estimate is far closer than its sd, ~1e-3)
    EXPECT_NEAR(b.camera.params()[i], a.camera.params()[i], 1e-9 * std::max(1.0, std::abs(a.camera.params()[i])))
        << truth.ParamNames()[i];
    EXPECT_NEAR(b.stddev[i], a.stddev[i], 1e-6 * a.stddev[i] + 1e-300) << truth.ParamNames()[i];
  }
  EXPECT_NEAR(b.rms_px, a.rms_px, 1e-9 * a.rms_px);
  EXPECT_NEAR(b.sigma_px, a.sigma_px, 1e-9 * a.sigma_px);
  EXPECT_NEAR(b.weighted_sigma, a.sigma_px / s, 1e-9 * a.sigma_px / s);
  EXPECT_EQ(a.weighted_sigma, a.sigma_px);
  EXPECT_EQ(a.weighted_c2, a.c2);

  const auto grid = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  auto obs = Observe(truth, RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5), grid);
  obs.resize(237);
  for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
  auto obs_cov = obs;
  for (auto& o : obs_cov) o.image_cov = s * s * Eigen::Matrix2d::Identity();
  const PoseResult pa = EstimatePose(truth, obs), pb = EstimatePose(truth, obs_cov);
  ASSERT_TRUE(pa.IsUsable()) << pa.message;
  ASSERT_TRUE(pb.IsUsable()) << pb.message;
  EXPECT_TRUE(pb.weighted);
  EXPECT_LT(RotationDistance(pa.cam_from_object, pb.cam_from_object), 1e-12);
  EXPECT_LT(TranslationDistance(pa.cam_from_object, pb.cam_from_object), 1e-9);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(pb.stddev[k], pa.stddev[k], 1e-6 * pa.stddev[k]);
  EXPECT_NEAR(pb.rms_px, pa.rms_px, 1e-9 * pa.rms_px);
}

// The weighted pose against the normal equations of the whitened residuals L^-1 r (C = L L^T),
// formed by central differences through Camera::Project: the optimum (a Gauss-Newton step of the
// numeric system is < 1e-3 sd) and the covariance weighted_sigma^2 (J^T C^-1 J)^-1 (to 1e-5), for
// every model, through the vector kernel (n % 4 = 0..3) with anisotropic covariances.
TEST(EstimatePose, WeightedKernelAgreesWithNumericWhitenedNormalEquations) {
  std::mt19937 rng(22);
  const auto grid = Grid(6, 8, 32.0, {0.0, 50.0, 100.0, 150.0, 200.0});
  for (const Camera& cam : EveryModelCameras(0.01)) {
    for (int n : {240, 237, 238, 239, 15}) {
      const Rigid3 truth = RandomPose(rng, Eigen::Vector3d(112, 80, 100), 900, 0.5);
      auto obs = Observe(cam, truth, grid);
      ASSERT_GE(static_cast<int>(obs.size()), n);
      std::shuffle(obs.begin(), obs.end(), rng);
      obs.resize(n);
      std::vector<Eigen::Matrix2d> L_inv(n);
      for (int i = 0; i < n; ++i) {
        // a third without image_cov (unit weight), the others anisotropic, some 10x larger
        if (i % 3 == 0) {
          obs[i].image += DrawFrom(rng, 0.09 * Eigen::Matrix2d::Identity());
          L_inv[i].setIdentity();
          continue;
        }
        const Eigen::Matrix2d cov = RandomCovariance(rng, i % 3 == 1 ? 0.15 : 1.5, 0.1);
        obs[i].image_cov = cov;
        obs[i].image += DrawFrom(rng, cov);
        L_inv[i] = Eigen::Matrix2d(cov.llt().matrixL()).inverse();
      }
      PoseOptions exact_stop;
      exact_stop.last_step_sd = 0.0;
      const PoseResult r = EstimatePose(cam, obs, exact_stop);
      ASSERT_TRUE(r.IsUsable()) << CameraModelName(cam.model()) << " n " << n << ": " << r.message;
      ASSERT_TRUE(r.weighted);
      Vector6d p0;
      p0 << r.cam_from_object.RotationVector(), r.cam_from_object.translation;
      auto residuals = [&](const Vector6d& p, bool whiten) {
        const Rigid3 pose = Rigid3::FromRotationVector(p.head<3>(), p.tail<3>());
        Eigen::VectorXd res(2 * n);
        for (int i = 0; i < n; ++i) {
          Eigen::Vector2d px;
          EXPECT_TRUE(cam.Project(pose * obs[i].object, &px));
          res.segment<2>(2 * i) = whiten ? Eigen::Vector2d(L_inv[i] * (px - obs[i].image))
                                         : Eigen::Vector2d(px - obs[i].image);
        }
        return res;
      };
      const std::string what = std::string(CameraModelName(cam.model())) + " n " + std::to_string(n);
      const double s2 = ExpectPoseOptimumOf([&](const Vector6d& p) { return residuals(p, true); }, p0,
                                            r.stddev, what);
      EXPECT_NEAR(r.weighted_sigma * r.weighted_sigma, s2, 1e-10 * s2);
      EXPECT_NEAR(r.c2, residuals(p0, false).squaredNorm(), 1e-9 * r.c2);  // (pixel C2)
    }
  }
}

// Simulated planar views where a third of the points have 10x the noise along a random direction
// (image_cov = the covariance they are drawn from, 0.2 px isotropic for the others): over the
// trials, the weighted calibration's error is below the unweighted one for every free intrinsic,
// and its reported sd matches the spread of its estimates. With T trials the empirical sd has a
// relative standard error of 1 / sqrt(2 (T - 1)) (4.1% for T = 300): the 16% tolerance is 4 of
// them. weighted_sigma estimates the factor on image_cov (1 here): per trial within 5 / sqrt(2 dof).
TEST(CalibrateCamera, ImageCovarianceWeightingBeatsUnweightedAndItsSdMatchesTheSpread) {
  std::mt19937 rng(23);
  const Camera truth = Camera::OpenCv({.fx = 800, .fy = 805, .cx = 322, .cy = 236, .k1 = -0.2,
                                       .k2 = 0.08, .width = 640, .height = 480});
  const auto pts = Grid(7, 10, 25.0, {0.0});
  std::vector<View> exact;
  for (int v = 0; v < 5; ++v)
    exact.push_back(View{"v", Observe(truth, RandomPose(rng, Eigen::Vector3d(112, 75, 0), 420, 0.6), pts)});
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  const int trials = 300, k = 6;  // fx fy cx cy k1 k2
  std::vector<std::vector<double>> weighted_est, plain_est;
  std::vector<double> reported(k, 0.0);
  for (int t = 0; t < trials; ++t) {
    std::vector<View> views = exact, plain;
    for (auto& v : views)
      for (size_t i = 0; i < v.points.size(); ++i) {
        auto& p = v.points[i];
        p.image_cov = i % 3 == 0 ? RandomCovariance(rng, 2.0, 0.2) : 0.04 * Eigen::Matrix2d::Identity();
        p.image += DrawFrom(rng, p.image_cov);
      }
    plain = views;
    for (auto& v : plain)
      for (auto& p : v.points) p.image_cov.setZero();
    const CalibrationResult w = CalibrateCamera(views, 640, 480, options);
    const CalibrationResult u = CalibrateCamera(plain, 640, 480, options);
    ASSERT_TRUE(w.IsUsable()) << w.message;
    ASSERT_TRUE(u.IsUsable()) << u.message;
    ASSERT_TRUE(w.weighted);
    EXPECT_NEAR(w.weighted_sigma, 1.0, 5.0 / std::sqrt(2.0 * w.dof));
    weighted_est.push_back(w.camera.params());
    plain_est.push_back(u.camera.params());
    for (int i = 0; i < k; ++i) reported[i] += w.stddev[i] / trials;
  }
  for (int i = 0; i < k; ++i) {
    double mse_w = 0, mse_u = 0, mean = 0, ss = 0;
    for (int t = 0; t < trials; ++t) {
      mse_w += std::pow(weighted_est[t][i] - truth.params()[i], 2) / trials;
      mse_u += std::pow(plain_est[t][i] - truth.params()[i], 2) / trials;
      mean += weighted_est[t][i] / trials;
    }
    for (int t = 0; t < trials; ++t) ss += std::pow(weighted_est[t][i] - mean, 2);
    const double sd = std::sqrt(ss / (trials - 1));
    std::printf("%s: rms error weighted / unweighted %.3f, reported sd / spread %.3f\n",
                std::string(truth.ParamNames()[i]).c_str(), std::sqrt(mse_w / mse_u), reported[i] / sd);
    EXPECT_LT(mse_w, mse_u) << truth.ParamNames()[i];
    EXPECT_NEAR(reported[i] / sd, 1.0, 0.16) << truth.ParamNames()[i];
  }
}

TEST(CalibrateCamera, ImageCovarianceThatIsNotPositiveDefiniteIsRefused) {
  std::mt19937 rng(24);
  const Camera truth = Camera::OpenCv({.fx = 800, .fy = 805, .cx = 322, .cy = 236, .k1 = -0.2,
                                       .k2 = 0.08, .width = 640, .height = 480});
  const auto pts = Grid(7, 10, 25.0, {0.0});
  std::vector<View> views;
  for (int v = 0; v < 3; ++v)
    views.push_back(View{"v" + std::to_string(v), Observe(truth, RandomPose(rng, Eigen::Vector3d(112, 75, 0), 420, 0.6), pts)});
  views[1].points[4].image_cov << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  const CalibrationResult r = CalibrateCamera(views, 640, 480);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_EQ(r.message, "view 'v1' point 4: image_cov is not a finite positive definite covariance");
  const PoseResult p = EstimatePose(truth, views[1].points);
  EXPECT_EQ(p.status, Status::kInvalidInput);

  // use_image_cov = false ignores every image_cov: the same result as without them, exactly.
  for (auto& v : views)
    for (size_t i = 0; i < v.points.size(); i += 2) v.points[i].image_cov = RandomCovariance(rng, 1.0, 0.1);
  views[1].points[4].image_cov << 1.0, 2.0, 2.0, 1.0;
  std::vector<View> plain = views;
  for (auto& v : plain)
    for (auto& q : v.points) q.image_cov.setZero();
  CalibrationOptions ignore;
  ignore.use_image_cov = false;
  const CalibrationResult a = CalibrateCamera(views, 640, 480, ignore);
  const CalibrationResult b = CalibrateCamera(plain, 640, 480);
  ASSERT_TRUE(a.IsUsable()) << a.message;
  ASSERT_TRUE(b.IsUsable()) << b.message;
  EXPECT_FALSE(a.weighted);
  EXPECT_EQ(a.camera.params(), b.camera.params());
  EXPECT_EQ(a.stddev, b.stddev);
  PoseOptions ignore_pose;
  ignore_pose.use_image_cov = false;
  const PoseResult pa = EstimatePose(truth, views[1].points, ignore_pose);
  const PoseResult pb = EstimatePose(truth, plain[1].points);
  ASSERT_TRUE(pa.IsUsable()) << pa.message;
  EXPECT_FALSE(pa.weighted);
  EXPECT_EQ(pa.cam_from_object.translation, pb.cam_from_object.translation);
}

// Whether the rational camera's radial map r N(r^2) / D(r^2) is defined and increasing over the
// radii of the views' points at their poses, by a dense scan of r^2 (independent of the model's own
// validity region): a calibration must never end on a camera that folds or has a pole among them.
bool RationalMapIncreasesOverPoints(const Camera& cam, const std::vector<View>& views,
                                    const std::vector<Rigid3>& cam_from_object) {
  double s_max = 0.0;
  for (size_t j = 0; j < views.size(); ++j)
    for (const PointObservation& o : views[j].points) {
      const Eigen::Vector3d x = cam_from_object[j] * o.object;
      s_max = std::max(s_max, (x.head<2>() / x.z()).squaredNorm());
    }
  const auto& p = cam.params();
  double prev = 0.0;
  const int steps = 200000;
  for (int i = 1; i <= steps; ++i) {
    const double s = s_max * i / steps;
    const double d = 1 + s * (p[9] + s * (p[10] + s * p[11]));
    const double v = std::sqrt(s) * (1 + s * (p[4] + s * (p[5] + s * p[8]))) / d;
    if (!(d > 0.0) || !(v > prev)) return false;
    prev = v;
  }
  return true;
}

std::vector<Rigid3> PosesOf(const CalibrationResult& r) {
  std::vector<Rigid3> poses;
  for (const ViewCalibration& v : r.views) poses.push_back(v.cam_from_object);
  return poses;
}

// The stop is at the minimum or says it is not. Levenberg-Marquardt stops when a damped step
// predicts a decrease below (last_step_sd sigma)^2; in the long, nearly flat valley of a rational
// model whose numerator and denominator nearly share a factor, the damping alone makes that step
// short. On planar views other than the benchmark's: a result that names no undetermined parameter
// ends within 0.01 sigma^2 of C2's minimum (a long run without the statistical stop: 1e-4 sigma^2
// per last step, with linear convergence a few times that), and one that names them (the message
// says "not at the minimum") is above that minimum by more than the stop's tolerance.
TEST(CalibrateCamera, SaysWhenTheStopIsNotAtTheMinimum) {
  struct Case {
    Camera truth;
    std::map<std::string, std::optional<double>> fixed;
    int side;       // corners per row and column of the board
    double pitch;
    double depth;   // of the board centre, +-20 %
    int num_views;
  };
  const Camera rational(CameraModelId::kRational, 1280, 960,
                        {640, 641, 642, 478, 0.62, 0.11, 8e-4, -6e-4, 0.004, 0.95, 0.25, 0.02, 0, 0, 0, 0, 0});
  const std::vector<Case> cases = {
      {rational, {}, 10, 30.0, 350.0, 12},
      {rational, {}, 14, 20.0, 450.0, 20},
      {rational, {}, 16, 17.78, 450.0, 20},
      {rational, {{"k4", 0.0}, {"k5", 0.0}, {"k6", 0.0}}, 14, 20.0, 450.0, 20},
      {Camera(CameraModelId::kOpenCv, 640, 480, {832.5, 832.53, 303.959, 206.585, -0.228601, 0.190353, 0, 0, 0, 0}),
       {{"k3", 0.0}, {"p1", 0.0}, {"p2", 0.0}}, 10, 20.0, 550.0, 6},
      {Camera(CameraModelId::kFisheye, 1280, 960, {330, 331, 642, 478, 0.03, -0.01, 0.004, -0.001}), {}, 12, 20.0,
       350.0, 15}};
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int flagged = 0, unflagged = 0;
  for (const Case& c : cases) {
    const std::string name = std::string(CameraModelName(c.truth.model())) + " " + std::to_string(c.num_views) +
                             " views" + (c.fixed.count("k4") ? ", k4..k6 fixed" : "");
    const int w = c.truth.width(), h = c.truth.height();
    const double half = 0.5 * (c.side - 1) * c.pitch;
    const auto board = Grid(c.side, c.side, c.pitch, {0.0});
    std::vector<View> views;
    for (int tries = 0; static_cast<int>(views.size()) < c.num_views; ++tries) {
      ASSERT_LT(tries, 100000) << name << ": the board does not fit in the image";
      // Tilted up to 0.7 rad, its centre up to 0.15 depth off the axis.
      const Eigen::Matrix3d R = RotationFromAxisAngle(Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(),
                                                      0.35 * (1.0 + u(rng)));
      const Eigen::Vector3d centre(0.15 * c.depth * u(rng), 0.15 * c.depth * u(rng), c.depth * (1.0 + 0.2 * u(rng)));
      const Rigid3 pose(R, centre - R * Eigen::Vector3d(half, half, 0.0));
      auto obs = Observe(c.truth, pose, board);
      bool inside = obs.size() == board.size();
      for (const auto& o : obs)
        inside = inside && o.image.x() > 0 && o.image.y() > 0 && o.image.x() < w - 1 && o.image.y() < h - 1;
      if (!inside) continue;
      for (auto& o : obs) o.image += Eigen::Vector2d(noise(rng), noise(rng));
      views.push_back(View{"v" + std::to_string(views.size()), obs});
    }
    CalibrationOptions options;
    options.model = c.truth.model();
    options.fixed = c.fixed;
    const CalibrationResult r = CalibrateCamera(views, w, h, options);
    const bool rational_model = c.truth.model() == CameraModelId::kRational;
    if (rational_model && (r.IsUsable() || r.status == Status::kNoConvergence))
      EXPECT_TRUE(RationalMapIncreasesOverPoints(r.camera, views, PosesOf(r))) << name;
    if (r.status == Status::kNoConvergence) {  // not silent: the status says so
      std::printf("%s: %s\n", name.c_str(), r.message.c_str());
      continue;
    }
    ASSERT_TRUE(r.IsUsable()) << name << ": " << r.message;
    CalibrationOptions long_run = options;
    long_run.last_step_sd = 0.0;
    long_run.function_tolerance = long_run.parameter_tolerance = 1e-15;
    long_run.max_iterations = 3000;
    long_run.initial_camera = r.camera;
    const CalibrationResult m = CalibrateCamera(views, w, h, long_run);
    ASSERT_LE(m.c2, r.c2 * (1.0 + 1e-12)) << name << ": " << m.message;
    // The reference is a camera too: no pole or fold among the points (a long run drifts towards
    // a numerator and denominator sharing a root, where both sit within a hair of each other).
    if (rational_model) EXPECT_TRUE(RationalMapIncreasesOverPoints(m.camera, views, PosesOf(m))) << name;
    const double sigma2 = r.sigma_px * r.sigma_px;
    const double tolerance = 0.01 * sigma2;  // CalibrationResult::remaining_decrease_c2's threshold
    std::printf("%s: C2 %.6f, minimum %.6f (%d more iterations, %s): %.3g sigma^2 above; %s\n", name.c_str(), r.c2,
                m.c2, m.iterations, m.IsUsable() ? "converged" : "not converged", (r.c2 - m.c2) / sigma2,
                r.message.c_str());
    if (r.nearly_undetermined.empty()) {
      ++unflagged;
      EXPECT_EQ(r.remaining_decrease_c2, 0.0) << name;
      EXPECT_EQ(r.message.find("nearly undetermined"), std::string::npos) << name << ": " << r.message;
      EXPECT_LE(r.c2 - m.c2, 0.01 * sigma2) << name;
    } else {
      ++flagged;
      EXPECT_NE(r.message.find("nearly undetermined"), std::string::npos) << name << ": " << r.message;
      for (const std::string& p : r.nearly_undetermined) EXPECT_NE(r.message.find(p), std::string::npos) << p;
      if (r.remaining_decrease_c2 > 0.0) EXPECT_GT(r.c2 - m.c2, tolerance) << name;
    }
  }
  // Both answers occur on these sets, so both branches above are exercised.
  EXPECT_GT(flagged, 0);
  EXPECT_GT(unflagged, 0);
}

// A converged result is at the minimum. On 24 random opencv-rational cameras (with thin prism, 15-24
// planar views) the flat valley of numerator and denominator nearly sharing a factor makes the
// damped step short; a stop on that step alone ended up to ~10 sigma^2 above the minimum while it
// reported convergence (LevenbergMarquardtOptions::confirm_stop). Every result with status ok must
// lie within 0.01 sigma^2 of the minimum found by a long run from it (the statistical stop's own
// tolerance is (0.01 sigma)^2 per last step); the others say they did not converge or are degenerate
// at a minimum whose intrinsics are rank deficient, and name the parameters that move together.
TEST(CalibrateCamera, ConvergedRationalResultsAreAtTheMinimum) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.2);
  const auto board = Grid(16, 16, 17.78, {0.0});
  const double half = 0.5 * 15 * 17.78;
  int converged = 0, degenerate = 0, unconverged = 0;
  for (int trial = 0; trial < 24; ++trial) {
    Camera truth;
    do {
      std::vector<double> p(17, 0.0);
      p[0] = 600.0 + 100.0 * u(rng);
      p[1] = p[0] * (1.0 + 0.002 * u(rng));
      p[2] = 640.0 + 10.0 * u(rng);
      p[3] = 480.0 + 10.0 * u(rng);
      const double scale[8] = {0.3, 0.1, 5e-4, 5e-4, 0.01, 0.5, 0.2, 0.02};  // k1 k2 p1 p2 k3 k4 k5 k6
      for (int k = 0; k < 8; ++k) p[4 + k] = scale[k] * u(rng);
      p[9] += 0.5;
      for (int k = 0; k < 4; ++k) p[12 + k] = (k % 2 ? 4e-4 : 2e-3) * u(rng);
      truth = Camera(CameraModelId::kRational, 1280, 960, p);
    } while (!truth.RayFromImage({0, 0}) || !truth.RayFromImage({1279, 0}) || !truth.RayFromImage({0, 959}) ||
             !truth.RayFromImage({1279, 959}));
    const double depth = 350.0 + 150.0 * (1.0 + u(rng));
    const int num_views = 15 + trial % 10;
    std::vector<View> views;
    for (int tries = 0; static_cast<int>(views.size()) < num_views; ++tries) {
      ASSERT_LT(tries, 100000) << "trial " << trial << ": the board does not fit in the image";
      const double angle = 0.35 * (1.0 + u(rng));
      const Eigen::Vector3d axis(u(rng), u(rng), u(rng));
      const double cx = 0.15 * depth * u(rng), cy = 0.15 * depth * u(rng), cz = depth * (1.0 + 0.2 * u(rng));
      const Eigen::Matrix3d R = RotationFromAxisAngle(axis.normalized(), angle);
      const Rigid3 pose(R, Eigen::Vector3d(cx, cy, cz) - R * Eigen::Vector3d(half, half, 0.0));
      auto obs = Observe(truth, pose, board);
      bool inside = obs.size() == board.size();
      for (const auto& o : obs) inside = inside && o.image.x() > 0 && o.image.y() > 0 && o.image.x() < 1279 && o.image.y() < 959;
      if (!inside) continue;
      for (auto& o : obs) {
        const double ex = noise(rng), ey = noise(rng);
        o.image += Eigen::Vector2d(ex, ey);
      }
      views.push_back(View{"v" + std::to_string(views.size()), obs});
    }
    CalibrationOptions options;
    options.model = CameraModelId::kRational;
    options.freed = {"s1", "s2", "s3", "s4"};
    const CalibrationResult r = CalibrateCamera(views, 1280, 960, options);
    if (r.status == Status::kDegenerate) {  // at a minimum whose intrinsics are rank deficient
      ++degenerate;
      EXPECT_FALSE(r.nearly_undetermined.empty()) << "trial " << trial << ": " << r.message;
      for (const std::string& p : r.nearly_undetermined)
        EXPECT_NE(r.message.find(p), std::string::npos) << "trial " << trial << ": " << r.message;
      EXPECT_NE(r.message.find("fix"), std::string::npos) << "trial " << trial << ": " << r.message;
    }
    if (r.status == Status::kNoConvergence) {  // says along which parameters
      ++unconverged;
      EXPECT_FALSE(r.nearly_undetermined.empty()) << "trial " << trial << ": " << r.message;
    }
    if (r.status != Status::kOk) continue;  // no_convergence or degenerate: said so
    ++converged;
    CalibrationOptions long_run = options;
    long_run.last_step_sd = 0.0;
    long_run.function_tolerance = long_run.parameter_tolerance = 1e-15;
    long_run.max_iterations = 3000;  // from the same start: the same path, past the default's stop
    const CalibrationResult m = CalibrateCamera(views, 1280, 960, long_run);
    ASSERT_GT(m.c2, 0.0) << "trial " << trial << ": " << m.message;
    const double sigma2 = r.sigma_px * r.sigma_px;
    EXPECT_LE(r.c2 - m.c2, 0.01 * sigma2) << "trial " << trial << ": " << (r.c2 - m.c2) / sigma2
                                          << " sigma^2 above the minimum; " << r.message << " | long run: "
                                          << StatusName(m.status) << " " << m.c2 << " " << m.message;
  }
  EXPECT_GE(converged, 4);  // the assertions above are exercised
  EXPECT_GE(degenerate, 1);
  EXPECT_GE(unconverged, 1);
}

}  // namespace
}  // namespace eyeinhand
