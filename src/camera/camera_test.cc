#include "eyeinhand/camera/camera.h"

#include <gtest/gtest.h>

#include <random>

#include "eyeinhand/testing/numeric_diff.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// Cameras exercising both models: no distortion, the report's cameras 1 and 2 (ch. 3.4), and an
// OpenCV camera with the distortion of OpenCV's left01..14 reference calibration.
std::vector<Camera> TestCameras() {
  return {
      Camera::Rr0994(400, 500, 121, 141, 0.0, 256, 256),
      Camera::Rr0994(387, 578, 120, 153, -4e-7, 256, 256),
      Camera::Rr0994(208, 296, 151, 146, -3.5e-6, 256, 256),
      Camera::Rr0994(300, 310, 128, 128, 2e-6, 256, 256),
      Camera::OpenCv(535.9, 535.9, 342.3, 235.6, 0, 0, 0, 0, 0, 640, 480),
      Camera::OpenCv(535.9, 535.9, 342.3, 235.6, -0.2664, -0.0386, 1.78e-3, -2.8e-4, 0.2384, 640, 480),
      Camera::OpenCv(832.5, 832.53, 303.959, 206.585, -0.228601, 0.190353, 0, 0, 0, 640, 480),
  };
}

TEST(Camera, ReportModelEquation34) {
  const Camera cam = Camera::Rr0994(400, 500, 121, 141, -4e-7, 256, 256);
  const Eigen::Vector3d x(-30.0, 12.0, 480.0);
  Eigen::Vector2d pixel;
  ASSERT_TRUE(cam.Project(x, &pixel));
  // RR-0994 eq. (3.4) written out term by term.
  const double xz = x.x() / x.z(), yz = x.y() / x.z();
  const double s = 400.0 * 400.0 * xz * xz + 500.0 * 500.0 * yz * yz;
  EXPECT_NEAR(pixel.x(), 400.0 * xz + 121.0 + (-4e-7) * 400.0 * xz * s, 1e-12);
  EXPECT_NEAR(pixel.y(), 500.0 * yz + 141.0 + (-4e-7) * 500.0 * yz * s, 1e-12);
}

TEST(Camera, OpenCvModelMatchesReferenceFormula) {
  const Camera cam = Camera::OpenCv(500, 510, 320, 240, -0.3, 0.1, 0.001, -0.002, 0.05, 640, 480);
  const Eigen::Vector3d X(0.3, -0.2, 1.1);
  Eigen::Vector2d pixel;
  ASSERT_TRUE(cam.Project(X, &pixel));
  const double x = X.x() / X.z(), y = X.y() / X.z(), r2 = x * x + y * y;
  const double g = 1 - 0.3 * r2 + 0.1 * r2 * r2 + 0.05 * r2 * r2 * r2;
  const double xd = x * g + 2 * 0.001 * x * y + (-0.002) * (r2 + 2 * x * x);
  const double yd = y * g + 0.001 * (r2 + 2 * y * y) + 2 * (-0.002) * x * y;
  EXPECT_NEAR(pixel.x(), 500 * xd + 320, 1e-12);
  EXPECT_NEAR(pixel.y(), 510 * yd + 240, 1e-12);
}

TEST(Camera, AnalyticJacobiansMatchNumeric) {
  std::mt19937 rng(7);
  for (const Camera& cam : TestCameras()) {
    std::uniform_real_distribution<double> uu(0.1 * cam.width(), 0.9 * cam.width());
    std::uniform_real_distribution<double> vv(0.1 * cam.height(), 0.9 * cam.height());
    for (int trial = 0; trial < 50; ++trial) {
      // A point whose image is inside the frame, at a random depth.
      const auto ray = cam.RayFromImage(Eigen::Vector2d(uu(rng), vv(rng)));
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d x = *ray * std::uniform_real_distribution<double>(0.3, 3000.0)(rng);
      Eigen::Vector2d pixel;
      Eigen::Matrix<double, 2, 3> J_point;
      Eigen::Matrix<double, 2, Eigen::Dynamic> J_params;
      ASSERT_TRUE(cam.Project(x, &pixel, &J_point, &J_params));
      auto f_point = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
        Eigen::Vector2d out;
        cam.Project(p.head<3>(), &out);
        return out;
      };
      auto f_params = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
        Camera c = cam;
        for (int i = 0; i < c.NumParams(); ++i) c.params()[i] = p(i);
        Eigen::Vector2d out;
        c.Project(x, &out);
        return out;
      };
      const Eigen::VectorXd params =
          Eigen::Map<const Eigen::VectorXd>(cam.params().data(), cam.NumParams());
      EXPECT_LT(testing::RelativeMaxError(J_point, testing::NumericJacobian(f_point, x, 1e-7)), 1e-7);
      // Distortion coefficients are tiny in pixel units: step them on their own scale.
      Eigen::MatrixXd numeric(2, cam.NumParams());
      for (int j = 0; j < cam.NumParams(); ++j) {
        const double h = j < 4 ? 1e-5 * std::max(1.0, std::abs(params(j)))
                               : (cam.model() == CameraModelId::kRr0994 ? 1e-8 : 1e-6);
        Eigen::VectorXd pp = params, pm = params;
        pp(j) += h;
        pm(j) -= h;
        numeric.col(j) = (f_params(pp) - f_params(pm)) / (2 * h);
      }
      for (int j = 0; j < cam.NumParams(); ++j) {
        const double scale = 1.0 + numeric.col(j).cwiseAbs().maxCoeff();
        EXPECT_LT((J_params.col(j) - numeric.col(j)).cwiseAbs().maxCoeff() / scale, 1e-6)
            << CameraModelName(cam.model()) << " param " << cam.ParamNames()[j];
      }
    }
  }
}

TEST(Camera, UnprojectInvertsProjectToStatedAccuracy) {
  std::mt19937 rng(8);
  for (const Camera& cam : TestCameras()) {
    std::uniform_real_distribution<double> uu(0.0, cam.width() - 1.0);
    std::uniform_real_distribution<double> vv(0.0, cam.height() - 1.0);
    for (int trial = 0; trial < 500; ++trial) {
      const Eigen::Vector2d pixel(uu(rng), vv(rng));
      const auto m = cam.NormalizedFromImage(pixel);
      ASSERT_TRUE(m.has_value()) << CameraModelName(cam.model()) << " " << pixel.transpose();
      EXPECT_LT((cam.ImageFromNormalized(*m) - pixel).norm(), 1e-9);
      const auto ray = cam.RayFromImage(pixel);
      Eigen::Vector2d back;
      ASSERT_TRUE(cam.Project(*ray * 5.0, &back));
      EXPECT_LT((back - pixel).norm(), 1e-9);
    }
  }
}

TEST(Camera, UnprojectFailsBeyondTheFold) {
  // Kd < 0: r (1 + Kd r^2) peaks at r = 1/sqrt(-3 Kd); a pixel beyond the peak has no preimage.
  const Camera cam = Camera::Rr0994(208, 296, 151, 146, -3.5e-6, 256, 256);
  const double peak = 2.0 / (3.0 * std::sqrt(3.0 * 3.5e-6));
  EXPECT_FALSE(cam.NormalizedFromImage(Eigen::Vector2d(151 + peak * 1.01, 146)).has_value());
  EXPECT_TRUE(cam.NormalizedFromImage(Eigen::Vector2d(151 + peak * 0.9, 146)).has_value());
}

TEST(Camera, PointsBehindOrInvalidAreRejected) {
  const Camera cam = Camera::Rr0994(400, 500, 121, 141, 0.0, 256, 256);
  Eigen::Vector2d pixel;
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, -1), &pixel));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, 0), &pixel));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(NAN, 0, 1), &pixel));
  std::string why;
  EXPECT_FALSE(Camera::Rr0994(-1, 500, 121, 141, 0, 256, 256).IsValid(&why));
  EXPECT_NE(why.find("positive"), std::string::npos);
  EXPECT_FALSE(Camera::Rr0994(400, 500, NAN, 141, 0, 256, 256).IsValid(&why));
  EXPECT_NE(why.find("cx"), std::string::npos);
  EXPECT_THROW(Camera(CameraModelId::kOpenCv, 10, 10, {1, 2, 3}), InvalidArgument);
}

TEST(Camera, ParameterNamesAndModelNames) {
  const Camera cam = Camera::OpenCv(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10);
  EXPECT_EQ(cam.ParamIndex("k3"), 8);
  EXPECT_EQ(cam.Param("p1"), 7.0);
  EXPECT_EQ(cam.ParamIndex("kd"), -1);
  EXPECT_THROW(cam.Param("kd"), InvalidArgument);
  for (auto id : {CameraModelId::kRr0994, CameraModelId::kOpenCv})
    EXPECT_EQ(CameraModelFromName(CameraModelName(id)), id);
  EXPECT_FALSE(CameraModelFromName("pinhole").has_value());
}

}  // namespace
}  // namespace eyeinhand
