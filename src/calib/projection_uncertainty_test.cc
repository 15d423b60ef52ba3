#include "eyeinhand/calib/projection_uncertainty.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// Monte Carlo: 300 re-calibrations (opencv model k1 k2, 6 planar views of a 9 x 12 board, 0.3 px
// Gaussian noise) of the same scene; the projection of points fixed in the camera frame (a 5 x 4
// grid of pixels over the image, 500 mm away) spreads as ProjectionCovariance predicts from one
// calibration's covariance: each coordinate's sd within 15 % (the sampling error of an sd from 300
// trials is 1 / sqrt(600) = 4 %, the predicted one carries sigma's estimate, ~2 %).
TEST(ProjectionCovariance, MatchesTheSpreadOfRecalibrations) {
  const Camera truth(CameraModelId::kOpenCv, 640, 480, {520, 522, 318, 243, -0.25, 0.1, 0, 0, 0, 0});
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Rigid3> poses;
  std::vector<Eigen::Vector3d> board;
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
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;  // fixed in the camera frame
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) {
      pixels.emplace_back(20 + 150 * i, 20 + 146 * j);
      points.push_back(500.0 * *truth.RayFromImage(pixels.back()));
    }
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  std::normal_distribution<double> noise(0.0, 0.3);
  constexpr int kTrials = 300;
  std::vector<std::vector<Eigen::Vector2d>> projected(points.size());
  std::vector<Eigen::Matrix2d> predicted;
  for (int t = 0; t < kTrials; ++t) {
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
    const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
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
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : projected[k]) mean += p;
    mean /= kTrials;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : projected[k]) cov += (p - mean) * (p - mean).transpose();
    cov /= kTrials - 1;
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
