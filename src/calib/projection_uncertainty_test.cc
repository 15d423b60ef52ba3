#include "eyeinhand/calib/projection_uncertainty.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// The sample covariance of the projections of one point over the trials.
Eigen::Matrix2d SampleCovariance(const std::vector<Eigen::Vector2d>& samples) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : samples) mean += p;
  mean /= static_cast<double>(samples.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : samples) cov += (p - mean) * (p - mean).transpose();
  return cov / static_cast<double>(samples.size() - 1);
}

// Monte Carlo: 300 re-calibrations (opencv model k1 k2, 6 planar views of a 9 x 12 board, 0.3 px
// Gaussian noise) of the same scene; the projection of points fixed in the camera frame (a 5 x 4
// grid of pixels over the image, 500 mm away) spreads as ProjectionCovariance predicts from one
// calibration's covariance: each coordinate's sd within 15 % (the sampling error of an sd from 300
// trials is 1 / sqrt(600) = 4 %, the predicted one carries sigma's estimate, ~2 %).
// The Monte-Carlo scene: opencv model k1 k2, 6 planar views of a 9 x 12 board (30 mm) about
// 500 mm away, every point inside the 640 x 480 image.
struct Scene {
  Camera truth{CameraModelId::kOpenCv, 640, 480, {520, 522, 318, 243, -0.25, 0.1, 0, 0, 0, 0}};
  std::vector<Rigid3> poses;
  std::vector<Eigen::Vector3d> board;
  CalibrationOptions options;

  // `camera`: another truth (then every parameter the model does not fix by default is free).
  explicit Scene(std::mt19937& rng, const std::optional<Camera>& camera = std::nullopt) {
    if (camera) truth = *camera;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int r = 0; r < 9; ++r)
      for (int c = 0; c < 12; ++c) board.emplace_back(30.0 * c, 30.0 * r, 0.0);
    while (poses.size() < 6) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Matrix3d R = RotationFromAxisAngle(axis, 0.6 * std::abs(u(rng)));
      const Rigid3 pose(R, Eigen::Vector3d(25 * u(rng), 25 * u(rng), 500) - R * Eigen::Vector3d(165, 120, 0));
      bool inside = true;
      for (const auto& p : board) {
        Eigen::Vector2d px;
        inside &= truth.Project(pose * p, &px) && px.x() > 0 && px.y() > 0 && px.x() < 639 && px.y() < 479;
      }
      if (inside) poses.push_back(pose);
    }
    options.model = truth.model();
    if (!camera) options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  }

  // One calibration from new Gaussian noise of sd `sigma` px.
  CalibrationResult Calibrate(std::mt19937& rng, double sigma) const {
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<View> views;
    for (const Rigid3& pose : poses) {
      View v;
      for (const auto& p : board) {
        PointObservation o;
        o.object = p;
        truth.Project(pose * p, &o.image);
        o.image += Eigen::Vector2d(noise(rng), noise(rng));
        v.points.push_back(o);
      }
      views.push_back(v);
    }
    return CalibrateCamera(views, 640, 480, options);
  }
};

TEST(ProjectionCovariance, MatchesTheSpreadOfRecalibrations) {
  std::mt19937 rng(31);
  const Scene scene(rng);
  const Camera& truth = scene.truth;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;  // fixed in the camera frame
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) {
      pixels.emplace_back(20 + 150 * i, 20 + 146 * j);
      points.push_back(500.0 * *truth.RayFromImage(pixels.back()));
    }
  constexpr int kTrials = 300;
  std::vector<std::vector<Eigen::Vector2d>> projected(points.size());
  std::vector<Eigen::Matrix2d> predicted;
  for (int t = 0; t < kTrials; ++t) {
    const CalibrationResult r = scene.Calibrate(rng, 0.3);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    for (size_t k = 0; k < points.size(); ++k) {
      Eigen::Vector2d px;
      ASSERT_TRUE(r.camera.Project(points[k], &px));
      projected[k].push_back(px);
      if (t == 0) {
        // The ray of the pixel where this calibration sees the point, at its distance.
        const auto cov = ProjectionCovariance(r.camera, r.covariance, px, points[k].norm());
        ASSERT_TRUE(cov.has_value());
        predicted.push_back(*cov);
      }
    }
  }
  double worst = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Matrix2d cov = SampleCovariance(projected[k]);
    for (int a = 0; a < 2; ++a) {
      worst = std::max(worst, std::abs(std::sqrt(predicted[k](a, a) / cov(a, a)) - 1.0));
      EXPECT_NEAR(std::sqrt(predicted[k](a, a)) / std::sqrt(cov(a, a)), 1.0, 0.15)
          << "pixel " << pixels[k].transpose() << " coordinate " << a << ": predicted sd "
          << std::sqrt(predicted[k](a, a)) << " Monte Carlo " << std::sqrt(cov(a, a));
    }
  }
  std::printf("projection sd, predicted / Monte Carlo: worst relative difference %.3f over %zu points\n",
              worst, 2 * points.size());
}

// The sd of an sd estimated from n samples is about sd / sqrt(2 (n - 1)).
double SdOfSd(int n) { return 1.0 / std::sqrt(2.0 * (n - 1)); }

// Monte Carlo of the full propagation (intrinsics and poses), as mrcal's test does: a grid of
// pixels over the image, each unprojected by the true camera at `distance` (or as a direction)
// and fixed in the views' object frames by the true poses; each re-calibration maps it back
// through its own poses (the mean over the views) and projects it with its own parameters. Over
// the grid, the sd in the predicted worst direction (what ProjectionUncertaintyOverImage reports)
// and each coordinate's sd match the prediction from one calibration's covariance within 15 %:
// the sampling error of an sd from 400 trials is 1 / sqrt(798) = 3.5 %, the prediction carries
// sigma's estimate (1 / sqrt(2 dof) = 2 %) and its linearisation at a noisy solution.
void ExpectFullPropagationMatchesMonteCarlo(double distance) {
  std::mt19937 rng(57);
  const Scene scene(rng);
  const Camera& truth = scene.truth;
  const bool at_infinity = std::isinf(distance);
  constexpr int kCols = 8, kRows = 6, kTrials = 400;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<std::vector<Eigen::Vector3d>> in_object;  // per pixel, per view
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) {
      pixels.emplace_back(639.0 * c / (kCols - 1), 479.0 * r / (kRows - 1));
      const Eigen::Vector3d ray = *truth.RayFromImage(pixels.back());
      std::vector<Eigen::Vector3d> x;
      for (const Rigid3& pose : scene.poses)
        x.push_back(at_infinity ? Eigen::Vector3d(pose.rotation.transpose() * ray)
                                : Eigen::Vector3d(pose.Inverse() * (distance * ray)));
      in_object.push_back(x);
    }
  auto project = [&](const CalibrationResult& r, size_t k, Eigen::Vector2d* px) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < scene.poses.size(); ++j) {
      const Rigid3& pose = r.views[j].cam_from_object;
      x += at_infinity ? Eigen::Vector3d(pose.rotation * in_object[k][j]) : Eigen::Vector3d(pose * in_object[k][j]);
    }
    x /= static_cast<double>(scene.poses.size());
    return r.camera.Project(x, px);
  };
  std::vector<std::vector<Eigen::Vector2d>> projected(pixels.size());
  std::vector<Eigen::Matrix2d> predicted, intrinsics_only;
  for (int t = 0; t < kTrials; ++t) {
    const CalibrationResult r = scene.Calibrate(rng, 0.3);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    for (size_t k = 0; k < pixels.size(); ++k) {
      Eigen::Vector2d px;
      ASSERT_TRUE(project(r, k, &px));
      projected[k].push_back(px);
      if (t == 0) {
        const auto cov = ProjectionCovariance(r, px, distance);
        ASSERT_TRUE(cov.has_value()) << pixels[k].transpose();
        predicted.push_back(*cov);
        intrinsics_only.push_back(
            *ProjectionCovariance(r.camera, r.covariance, px, at_infinity ? 1e9 : distance));
      }
    }
  }
  const double tolerance = 0.15;
  ASSERT_GT(tolerance, 4 * SdOfSd(kTrials));
  double worst = 0.0, worst_intrinsics_only = 0.0;
  for (size_t k = 0; k < pixels.size(); ++k) {
    const Eigen::Matrix2d cov = SampleCovariance(projected[k]);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(predicted[k]);
    const Eigen::Vector2d e = eig.eigenvectors().col(1);
    const double predicted_worst = std::sqrt(eig.eigenvalues()(1));
    const double observed_worst = std::sqrt(e.dot(cov * e));
    worst = std::max(worst, std::abs(predicted_worst / observed_worst - 1.0));
    worst_intrinsics_only = std::max(
        worst_intrinsics_only, std::abs(std::sqrt(e.dot(intrinsics_only[k] * e)) / observed_worst - 1.0));
    EXPECT_NEAR(predicted_worst / observed_worst, 1.0, tolerance)
        << "pixel " << pixels[k].transpose() << ": predicted worst-direction sd " << predicted_worst
        << " px, Monte Carlo " << observed_worst;
    for (int a = 0; a < 2; ++a) {
      worst = std::max(worst, std::abs(std::sqrt(predicted[k](a, a) / cov(a, a)) - 1.0));
      EXPECT_NEAR(std::sqrt(predicted[k](a, a) / cov(a, a)), 1.0, tolerance)
          << "pixel " << pixels[k].transpose() << " coordinate " << a;
    }
  }
  std::printf("distance %g: projection sd (intrinsics and poses), predicted / Monte Carlo: worst "
              "relative difference %.3f over %zu pixels; intrinsics only: %.3f\n",
              distance, worst, pixels.size(), worst_intrinsics_only);
  // The poses' share is what makes the difference: the intrinsics-only covariance (a point fixed
  // in the camera frame) does not describe this spread.
  EXPECT_GT(worst_intrinsics_only, tolerance);
}

TEST(ProjectionCovariance, IntrinsicsAndPosesMatchTheSpreadOfRecalibrationsAtTheBoardDistance) {
  ExpectFullPropagationMatchesMonteCarlo(500.0);
}

TEST(ProjectionCovariance, IntrinsicsAndPosesMatchTheSpreadOfRecalibrationsAtInfinity) {
  ExpectFullPropagationMatchesMonteCarlo(std::numeric_limits<double>::infinity());
}

// The Schur form of the joint covariance and the propagation against a dense computation: the
// full Jacobian of every residual with respect to (free intrinsics, v_j, t_j of every view) by
// central differences, Sigma = sigma^2 (J^T J)^-1, its blocks against covariance,
// pose_from_params and pose_covariance_given_params, and J_q Sigma J_q^T (J_q of the mean-over-views
// map by central differences) against ProjectionCovariance, at 500 mm and at infinity.
// One case of the dense check: the scene, whether fx = fy, and the full parameter index of each
// free parameter (a shared focal length sets fx and fy).
void ExpectDensePropagation(Scene scene, bool equal_focal, const std::vector<int>& free,
                            std::mt19937& rng) {
  scene.poses.resize(3);
  scene.options.equal_focal = equal_focal;
  // Converged to machine precision, so that the covariance's linearisation point (before the last,
  // negligible step) is the solution at which the dense Jacobian is taken.
  scene.options.last_step_sd = 0.0;
  scene.options.function_tolerance = 1e-15;
  scene.options.parameter_tolerance = 1e-15;
  const CalibrationResult r = scene.Calibrate(rng, 0.3);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const int K = static_cast<int>(free.size()), N = static_cast<int>(r.views.size()), P = K + 6 * N;
  std::vector<Eigen::Vector3d> v0;
  for (const ViewCalibration& v : r.views) v0.push_back(v.cam_from_object.RotationVector());
  // State -> camera and poses.
  auto unpack = [&](const Eigen::VectorXd& x, Camera* cam, std::vector<Rigid3>* poses) {
    std::vector<double> p = r.camera.params();
    for (int a = 0; a < K; ++a) p[free[a]] = x[a];
    if (equal_focal) p[1] = p[0];
    *cam = Camera(r.camera.model(), r.camera.width(), r.camera.height(), p);
    poses->clear();
    for (int j = 0; j < N; ++j)
      poses->push_back(Rigid3::FromRotationVector(x.segment<3>(K + 6 * j), x.segment<3>(K + 6 * j + 3)));
  };
  Eigen::VectorXd x0(P);
  for (int a = 0; a < K; ++a) x0[a] = r.camera.params()[free[a]];
  for (int j = 0; j < N; ++j) x0.segment<6>(K + 6 * j) << v0[j], r.views[j].cam_from_object.translation;
  // The residuals of the calibration's own views (re-simulated: the same noise is not needed, the
  // Jacobian does not depend on it).
  auto residuals = [&](const Eigen::VectorXd& x) {
    Camera cam;
    std::vector<Rigid3> poses;
    unpack(x, &cam, &poses);
    Eigen::VectorXd out(2 * N * scene.board.size());
    int k = 0;
    for (int j = 0; j < N; ++j)
      for (const Eigen::Vector3d& X : scene.board) {
        Eigen::Vector2d q;
        cam.Project(poses[j] * X, &q);
        out.segment<2>(k) = q;
        k += 2;
      }
    return out;
  };
  auto numeric_jacobian = [&](auto f, const Eigen::VectorXd& x) {
    const Eigen::VectorXd f0 = f(x);
    Eigen::MatrixXd J(f0.size(), x.size());
    for (int a = 0; a < x.size(); ++a) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[a]));
      Eigen::VectorXd xp = x, xm = x;
      xp[a] += h;
      xm[a] -= h;
      J.col(a) = (f(xp) - f(xm)) / (2 * h);
    }
    return J;
  };
  const Eigen::MatrixXd J = numeric_jacobian(residuals, x0);
  const double s2 = r.weighted_sigma * r.weighted_sigma;
  const Eigen::MatrixXd cov = s2 * (J.transpose() * J).inverse();
  // Compared relative to the scale sqrt(Sigma_aa Sigma_bb) of each entry.
  auto expect_block = [&](const Eigen::MatrixXd& ours, int row, int col, const std::string& what) {
    for (int a = 0; a < ours.rows(); ++a)
      for (int b = 0; b < ours.cols(); ++b) {
        const double scale = std::sqrt(cov(row + a, row + a) * cov(col + b, col + b));
        EXPECT_NEAR(ours(a, b) / scale, cov(row + a, col + b) / scale, 1e-4) << what << " (" << a << ", " << b << ")";
      }
  };
  Eigen::MatrixXd cov_c(K, K);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) cov_c(a, b) = r.covariance(free[a], free[b]);
  expect_block(cov_c, 0, 0, "intrinsics");
  std::vector<Eigen::MatrixXd> A(N);
  for (int j = 0; j < N; ++j) {
    A[j].resize(6, K);
    for (int a = 0; a < K; ++a) A[j].col(a) = r.views[j].pose_from_params.col(free[a]);
    expect_block(cov_c * A[j].transpose(), 0, K + 6 * j, "intrinsics x pose " + std::to_string(j));
    for (int i = 0; i < N; ++i) {
      Eigen::MatrixXd block = A[i] * cov_c * A[j].transpose();
      if (i == j) block += r.views[j].pose_covariance_given_params;
      expect_block(block, K + 6 * i, K + 6 * j, "pose " + std::to_string(i) + " x pose " + std::to_string(j));
    }
  }
  for (const double distance : {500.0, std::numeric_limits<double>::infinity()}) {
    for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(320, 240), Eigen::Vector2d(10, 15), Eigen::Vector2d(600, 400)}) {
      const Eigen::Vector3d ray = *r.camera.RayFromImage(pixel);
      std::vector<Eigen::Vector3d> x_obj;
      for (const ViewCalibration& v : r.views)
        x_obj.push_back(std::isinf(distance) ? Eigen::Vector3d(v.cam_from_object.rotation.transpose() * ray)
                                             : Eigen::Vector3d(v.cam_from_object.Inverse() * (distance * ray)));
      auto projection = [&](const Eigen::VectorXd& x) {
        Camera cam;
        std::vector<Rigid3> poses;
        unpack(x, &cam, &poses);
        Eigen::Vector3d m = Eigen::Vector3d::Zero();
        for (int j = 0; j < N; ++j)
          m += std::isinf(distance) ? Eigen::Vector3d(poses[j].rotation * x_obj[j]) : Eigen::Vector3d(poses[j] * x_obj[j]);
        Eigen::Vector2d q;
        cam.Project(m / N, &q);
        return Eigen::VectorXd(q);
      };
      const Eigen::MatrixXd Jq = numeric_jacobian(projection, x0);
      const Eigen::Matrix2d dense = Jq * cov * Jq.transpose();
      const Eigen::Matrix2d ours = *ProjectionCovariance(r, pixel, distance);
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          EXPECT_NEAR(ours(a, b), dense(a, b), 1e-4 * std::sqrt(dense(a, a) * dense(b, b)))
              << "pixel " << pixel.transpose() << " distance " << distance;
    }
  }
}

TEST(ProjectionCovariance, EqualsTheDensePropagationOfTheFullCovariance) {
  std::mt19937 rng(77);
  {
    SCOPED_TRACE("opencv, fx fy cx cy k1 k2");
    ExpectDensePropagation(Scene(rng), false, {0, 1, 2, 3, 4, 5}, rng);
  }
  {
    SCOPED_TRACE("opencv, equal focal: f cx cy k1 k2");
    ExpectDensePropagation(Scene(rng), true, {0, 2, 3, 4, 5}, rng);
  }
  {
    SCOPED_TRACE("fisheye, all 8 parameters");
    const Camera fisheye(CameraModelId::kFisheye, 640, 480, {330, 331, 318, 243, 0.03, -0.01, 0.004, -0.001});
    ExpectDensePropagation(Scene(rng, fisheye), false, {0, 1, 2, 3, 4, 5, 6, 7}, rng);
  }
}

// The grid: the worst-direction sd of ProjectionCovariance at each grid pixel, corners included.
TEST(ProjectionUncertaintyOverImage, IsTheWorstDirectionSdOnAnEvenGrid) {
  std::mt19937 rng(5);
  const Scene scene(rng);
  const CalibrationResult r = scene.Calibrate(rng, 0.3);
  ASSERT_TRUE(r.IsUsable());
  const ProjectionUncertaintyGrid grid = ProjectionUncertaintyOverImage(r, 400.0, 5, 4);
  ASSERT_TRUE(grid.IsUsable()) << grid.message;
  ASSERT_EQ(grid.pixels.size(), 20u);
  EXPECT_EQ(grid.pixels.front(), Eigen::Vector2d(0, 0));
  EXPECT_EQ(grid.pixels.back(), Eigen::Vector2d(639, 479));
  EXPECT_EQ(grid.pixels[6], Eigen::Vector2d(639.0 / 4, 479.0 / 3));
  std::vector<double> sorted = grid.sd_px;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_DOUBLE_EQ(grid.median_sd_px, 0.5 * (sorted[9] + sorted[10]));
  EXPECT_DOUBLE_EQ(grid.worst_sd_px, sorted.back());
  for (size_t k = 0; k < grid.pixels.size(); ++k) {
    const Eigen::Matrix2d cov = *ProjectionCovariance(r, grid.pixels[k], 400.0);
    const double trace = cov.trace(), det = cov.determinant();
    EXPECT_NEAR(grid.sd_px[k], std::sqrt(0.5 * trace + std::sqrt(0.25 * trace * trace - det)), 1e-12);
  }
  // The corners are known worse than the centre, where the board was.
  EXPECT_GT(grid.sd_px.front(), grid.sd_px[6]);
  EXPECT_FALSE(ProjectionUncertaintyOverImage(r, 400.0, 1, 4).IsUsable());
  EXPECT_FALSE(ProjectionUncertaintyOverImage(r, -1.0, 5, 4).IsUsable());
  CalibrationResult no_cov = r;
  no_cov.covariance.resize(0, 0);
  EXPECT_FALSE(ProjectionUncertaintyOverImage(no_cov, 400.0, 5, 4).IsUsable());
  EXPECT_FALSE(ProjectionCovariance(no_cov, {300, 200}, 400.0).has_value());
}

TEST(ProjectionCovariance, RefusesWhatItCannotPropagate) {
  const Camera cam(CameraModelId::kOpenCv, 640, 480, {520, 522, 318, 243, -0.25, 0.1, 0, 0, 0, 0});
  const Eigen::MatrixXd cov = Eigen::MatrixXd::Identity(10, 10);
  EXPECT_TRUE(ProjectionCovariance(cam, cov, {300, 200}, 500).has_value());
  EXPECT_FALSE(ProjectionCovariance(cam, Eigen::MatrixXd::Identity(9, 9), {300, 200}, 500).has_value());
  EXPECT_FALSE(ProjectionCovariance(cam, cov, {300, 200}, 0.0).has_value());
  EXPECT_FALSE(ProjectionCovariance(cam, cov, {300, 200}, NAN).has_value());
  // With every parameter fixed (zero covariance) the projection is exact.
  EXPECT_EQ(ProjectionCovariance(cam, Eigen::MatrixXd::Zero(10, 10), {300, 200}, 500)->norm(), 0.0);
}

}  // namespace
}  // namespace eyeinhand
