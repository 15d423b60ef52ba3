#include "eyeinhand/camera/camera.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "eyeinhand/testing/numeric_diff.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

constexpr double kPiForTest = 3.14159265358979323846;

// Cameras exercising both models: no distortion, the report's cameras 1 and 2 (ch. 3.4), and an
// OpenCV camera with the distortion of OpenCV's left01..14 reference calibration.
std::vector<Camera> TestCameras() {
  return {
      Camera::Rr0994(400, 500, 121, 141, 0.0, 256, 256),
      Camera::Rr0994(387, 578, 120, 153, -4e-7, 256, 256),
      Camera::Rr0994(208, 296, 151, 146, -3.5e-6, 256, 256),
      Camera::Rr0994(300, 310, 128, 128, 2e-6, 256, 256),
      Camera::OpenCv({.fx = 535.9, .fy = 535.9, .cx = 342.3, .cy = 235.6, .width = 640,
                      .height = 480}),
      Camera::OpenCv({.fx = 535.9, .fy = 535.9, .cx = 342.3, .cy = 235.6, .k1 = -0.2664,
                      .k2 = -0.0386, .p1 = 1.78e-3, .p2 = -2.8e-4, .k3 = 0.2384, .width = 640,
                      .height = 480}),
      Camera::OpenCv({.fx = 832.5, .fy = 832.53, .cx = 303.959, .cy = 206.585, .k1 = -0.228601,
                      .k2 = 0.190353, .width = 640, .height = 480}),
      // Zhang's published camera with its skew.
      Camera(CameraModelId::kOpenCv, 640, 480,
             {832.5, 832.53, 303.959, 206.585, -0.228601, 0.190353, 0, 0, 0, 0.204494}),
      // A wide lens in the rational model, thin prism and skew.
      Camera(CameraModelId::kRational, 1280, 800,
             {610, 612, 641, 398, 0.9, 0.12, 1e-3, -5e-4, 0.01, 1.25, 0.3, 0.03, 1e-3, -2e-4,
              5e-4, 1e-4, 0.3}),
      // Fisheye lenses (equidistant k1..k4 of typical 180-degree and 120-degree lenses).
      // (image corners at 78 and 40 degrees off the axis)
      Camera(CameraModelId::kFisheye, 1280, 1024, {600, 601, 640, 512, -0.02, 0.01, -0.008, 0.002}),
      Camera(CameraModelId::kFisheye, 752, 480, {460, 459, 367, 248, 0.1, -0.05, 0.02, -0.003}),
      // Double sphere and EUCM: parameters of the order of Usenko et al.'s table (EuRoC 752x480),
      // and wider ones (image corners within 90 degrees of the axis: the models' domain here).
      Camera(CameraModelId::kDoubleSphere, 752, 480, {313.2, 313.1, 376.0, 240.0, -0.18, 0.59}),
      Camera(CameraModelId::kDoubleSphere, 1024, 1024, {500, 501, 512, 511, 0.2, 0.6}),
      Camera(CameraModelId::kEucm, 752, 480, {460.8, 459.5, 365.8, 249.3, 0.63, 1.05}),
      Camera(CameraModelId::kEucm, 1024, 1024, {500, 501, 512, 511, 0.55, 0.9}),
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
  const Camera cam = Camera::OpenCv({.fx = 500, .fy = 510, .cx = 320, .cy = 240, .k1 = -0.3,
                                     .k2 = 0.1, .p1 = 0.001, .p2 = -0.002, .k3 = 0.05, .width = 640,
                                     .height = 480});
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
      ASSERT_TRUE(ray.has_value()) << CameraModelName(cam.model()) << " " << cam.fx();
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
        for (int i = 0; i < c.NumParams(); ++i) c.mutable_params()[i] = p(i);
        Eigen::Vector2d out;
        c.Project(x, &out);
        return out;
      };
      const Eigen::VectorXd params =
          Eigen::Map<const Eigen::VectorXd>(cam.params().data(), cam.NumParams());
      // (central differences: truncation ~h^2 |f'''|; the rational model's high-order terms
      // reach a few 1e-7 of the Jacobian)
      EXPECT_LT(testing::RelativeMaxError(J_point, testing::NumericJacobian(f_point, x, 1e-7)), 1e-6)
          << CameraModelName(cam.model()) << " " << cam.fx() << " " << x.transpose();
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

// The validity region: where the radial map stops increasing the projection folds over; a point
// beyond it is refused (it would land on the pixel of another ray), and the inverse never
// returns a ray beyond it.
TEST(Camera, PointsBeyondTheFoldAreRefused) {
  // OpenCV model with k1 < 0 only: r (1 + k1 r^2) peaks at r^2 = -1 / (3 k1).
  const double k1 = -0.3;
  const Camera cam = Camera::OpenCv({.fx = 500, .fy = 500, .cx = 320, .cy = 240, .k1 = k1,
                                     .width = 640, .height = 480});
  const double r_peak = std::sqrt(-1.0 / (3.0 * k1));
  EXPECT_NEAR(std::sqrt(cam.MaxValidRadius2()), r_peak, 1e-9 * r_peak);
  Eigen::Vector2d pixel;
  EXPECT_TRUE(cam.Project(Eigen::Vector3d(0.99 * r_peak, 0, 1), &pixel));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(1.01 * r_peak, 0, 1), &pixel));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 3.0 * r_peak, 1), &pixel));
  // The pixel of the peak has a ray; pixels beyond the peak's image have none.
  const double u_peak = 320 + 500 * r_peak * (1 + k1 * r_peak * r_peak);
  EXPECT_TRUE(cam.NormalizedFromImage(Eigen::Vector2d(320 + 0.99 * (u_peak - 320), 240)).has_value());
  EXPECT_FALSE(cam.NormalizedFromImage(Eigen::Vector2d(320 + 1.01 * (u_peak - 320), 240)).has_value());
  // The report's model: the same fold in pixel units, s = -1 / (3 Kd).
  const Camera rr = Camera::Rr0994(208, 296, 151, 146, -3.5e-6, 256, 256);
  EXPECT_NEAR(rr.MaxValidRadius2(), 1.0 / (3.0 * 3.5e-6), 1e-8 / (3.0 * 3.5e-6));
  // Fisheye: theta (1 + k1 theta^2) peaks at theta^2 = -1 / (3 k1): beyond 90 degrees for
  // k1 = -0.1 (every point in front is valid); at theta^2 = 2/3, r = tan(theta), for k1 = -0.5.
  EXPECT_TRUE(std::isinf(Camera(CameraModelId::kFisheye, 640, 480, {300, 300, 320, 240, -0.1, 0, 0, 0})
                             .MaxValidRadius2()));
  const Camera fe(CameraModelId::kFisheye, 640, 480, {300, 300, 320, 240, -0.5, 0, 0, 0});
  const double th = std::sqrt(2.0 / 3.0);
  EXPECT_NEAR(std::sqrt(fe.MaxValidRadius2()), std::tan(th), 1e-9);
  EXPECT_FALSE(fe.Project(Eigen::Vector3d(1.01 * std::tan(th), 0, 1), &pixel));
  // No distortion, double sphere and EUCM: increasing everywhere in front of the camera.
  for (const Camera& c : {Camera::OpenCv({.fx = 500, .fy = 500, .cx = 320, .cy = 240, .width = 640,
                                          .height = 480}),
                          Camera(CameraModelId::kDoubleSphere, 752, 480, {313, 313, 376, 240, -0.18, 0.59}),
                          Camera(CameraModelId::kEucm, 752, 480, {460, 459, 365, 249, 0.63, 1.05})})
    EXPECT_TRUE(std::isinf(c.MaxValidRadius2())) << CameraModelName(c.model());
}

// A radial map whose derivative dips below zero only between two close roots (1e-6 apart in s),
// placed between two field angles of MaxValidRadius2's grid: the map folds there by a hair, which no
// grid of radii sees; the polynomial models' regions come from the derivative's roots and end at
// the first one.
TEST(Camera, NarrowFoldOfThePolynomialModelsIsFound) {
  const double pi = 3.141592653589793;
  auto dip = [](double s1, double* c1, double* c2) {  // 1 + 3 c1 s + 5 c2 s^2 = (1 - s/s1)(1 - s/s2)
    const double s2 = s1 * (1.0 + 1e-6);
    *c1 = -(1.0 / s1 + 1.0 / s2) / 3.0;
    *c2 = 1.0 / (s1 * s2) / 5.0;
  };
  Eigen::Vector2d pixel;
  // OpenCV: r (1 + k1 s + k2 s^2), the fold at r between the grid's 100th and 101st angles.
  const double r1 = std::tan(pi / 2 * 100.5 / 257.0);
  double k1, k2;
  dip(r1 * r1, &k1, &k2);
  const Camera cv = Camera::OpenCv({.fx = 500, .fy = 500, .cx = 320, .cy = 240, .k1 = k1, .k2 = k2,
                                    .width = 640, .height = 480});
  EXPECT_NEAR(std::sqrt(cv.MaxValidRadius2()), r1, 1e-9 * r1);
  EXPECT_TRUE(cv.Project(Eigen::Vector3d(0.999 * r1, 0, 1), &pixel));
  EXPECT_FALSE(cv.Project(Eigen::Vector3d(1.001 * r1, 0, 1), &pixel));
  // Fisheye: theta (1 + k1 t + k2 t^2), t = theta^2, the fold at the same field angle.
  const double th1 = pi / 2 * 100.5 / 257.0;
  dip(th1 * th1, &k1, &k2);
  const Camera fe(CameraModelId::kFisheye, 640, 480, {300, 300, 320, 240, k1, k2, 0, 0});
  EXPECT_NEAR(std::sqrt(fe.MaxValidRadius2()), std::tan(th1), 1e-9 * std::tan(th1));
  EXPECT_FALSE(fe.Project(Eigen::Vector3d(1.001 * std::tan(th1), 0, 1), &pixel));
}

// The rational model with a numerator and denominator nearly sharing a root (what a calibration
// drifts to when the views do not determine the denominator): here the denominator is negative
// (a pole pair) only for r^2 within 1e-5 of s0, where the numerator has a double root, so that the
// radial map is smooth on both sides; s0 lies between two radii of the 256-angle grid. The validity
// region must end where a dense scan of the map first sees it stop increasing or undefined.
TEST(Camera, RationalFoldNextToANearlyCancelledPoleIsFound) {
  const double t = std::tan(M_PI / 2 * 82.5 / 257.0), s0 = t * t, d = 1e-5;
  const double p1 = s0 - d, p2 = s0 + d;
  // N = (1 - s/s0)^2 (1 + 0.2 s), D = (1 - s/p1)(1 - s/p2)(1 + 0.1 s): the coefficients of s..s^3.
  auto cubic = [](double a, double b, double c) {  // (1 - s/a)(1 - s/b)(1 + c s)
    const double e1 = 1 / a + 1 / b, e2 = 1 / (a * b);
    return std::array<double, 3>{c - e1, e2 - c * e1, c * e2};
  };
  const auto n = cubic(s0, s0, 0.2), den = cubic(p1, p2, 0.1);
  const Camera cam(CameraModelId::kRational, 1280, 960,
                   {640, 640, 640, 480, n[0], n[1], 0, 0, n[2], den[0], den[1], den[2], 0, 0, 0, 0, 0});
  auto map = [&](double s, double* value) {
    const double D = 1 + s * (den[0] + s * (den[1] + s * den[2]));
    *value = std::sqrt(s) * (1 + s * (n[0] + s * (n[1] + s * n[2]))) / D;
    return D > 0.0;
  };
  const int steps = 2000000;
  const double from = s0 - 0.01, ds = 0.02 / steps;
  double fold = std::numeric_limits<double>::infinity(), prev = 0.0, v = 0.0;
  ASSERT_TRUE(map(from, &prev));
  for (int i = 1; i <= steps && std::isinf(fold); ++i, prev = v)
    if (!map(from + i * ds, &v) || !(v > prev)) fold = from + (i - 1) * ds;
  ASSERT_TRUE(std::isfinite(fold));
  EXPECT_NEAR(cam.MaxValidRadius2(), fold, 2.0 * ds);
  Eigen::Vector2d pixel;
  EXPECT_TRUE(cam.Project(Eigen::Vector3d(std::sqrt(fold - 1e-4), 0, 1), &pixel));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, std::sqrt(s0), 1), &pixel));  // on the pole pair
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(std::sqrt(s0 + 1e-3), 0, 1), &pixel));  // smooth again, beyond it
  // Without the pair, r (1 + 0.2 r^2) / (1 + 0.1 r^2) increases everywhere: the fold is the pair's.
  const Camera smooth(CameraModelId::kRational, 1280, 960,
                      {640, 640, 640, 480, 0.2, 0, 0, 0, 0, 0.1, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(std::isinf(smooth.MaxValidRadius2()));
}

// Wide-angle models project and invert rays up to 85 degrees off the axis, in every direction.
TEST(Camera, WideAngleModelsInvertToStatedAccuracyAtLargeAngles) {
  const std::vector<Camera> cams = {
      Camera(CameraModelId::kFisheye, 1280, 1024, {380, 381, 640, 512, -0.02, 0.01, -0.008, 0.002}),
      Camera(CameraModelId::kDoubleSphere, 752, 480, {313.2, 313.1, 376.0, 240.0, -0.18, 0.59}),
      Camera(CameraModelId::kEucm, 752, 480, {460.8, 459.5, 365.8, 249.3, 0.63, 1.05})};
  for (const Camera& cam : cams) {
    for (double deg : {0.0, 1e-6, 10.0, 45.0, 70.0, 85.0}) {
      for (double phi = 0.0; phi < 6.28; phi += 0.7) {
        const double t = deg * kPiForTest / 180.0;
        const Eigen::Vector3d ray(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
        Eigen::Vector2d pixel;
        ASSERT_TRUE(cam.Project(ray * 2.0, &pixel)) << CameraModelName(cam.model()) << " " << deg;
        const auto back = cam.RayFromImage(pixel);
        ASSERT_TRUE(back.has_value()) << CameraModelName(cam.model()) << " " << deg;
        // 1e-10 px at a focal length of ~400 px is ~2.5e-13 rad; the ray is within 1e-11 rad.
        EXPECT_LT((*back - ray).norm(), 1e-11) << CameraModelName(cam.model()) << " " << deg;
      }
    }
  }
}

TEST(Camera, ModelParameterRangesAreChecked) {
  std::string why;
  EXPECT_FALSE(Camera(CameraModelId::kDoubleSphere, 10, 10, {1, 1, 5, 5, 0.1, 1.2}).IsValid(&why));
  EXPECT_NE(why.find("alpha"), std::string::npos);
  EXPECT_FALSE(Camera(CameraModelId::kDoubleSphere, 10, 10, {1, 1, 5, 5, -1.0, 0.5}).IsValid(&why));
  EXPECT_NE(why.find("xi"), std::string::npos);
  EXPECT_FALSE(Camera(CameraModelId::kEucm, 10, 10, {1, 1, 5, 5, 0.5, 0.0}).IsValid(&why));
  EXPECT_NE(why.find("beta"), std::string::npos);
  EXPECT_TRUE(Camera(CameraModelId::kEucm, 10, 10, {1, 1, 5, 5, 0.5, 1.0}).IsValid(&why));
  // Skew: K carries it; skew is default-fixed in the pinhole models only.
  const Camera sk(CameraModelId::kOpenCv, 640, 480, {800, 801, 320, 240, 0, 0, 0, 0, 0, 0.5});
  EXPECT_EQ(sk.K()(0, 1), 0.5);
  EXPECT_TRUE(sk.HasNoDistortion());
  EXPECT_EQ(CameraDefaultFixedParams(CameraModelId::kOpenCv).size(), 1u);
  EXPECT_EQ(CameraDefaultFixedParams(CameraModelId::kRational).size(), 5u);
  EXPECT_EQ(CameraDefaultFixedParams(CameraModelId::kFisheye).size(), 0u);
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

// Camera::OpenCv puts each named parameter at its place (the ones left out at 0, skew 0);
// SetParams refuses a vector of another size and leaves the camera as it was; the validity region
// follows parameters changed by SetParams or through mutable_params.
TEST(Camera, NamedFactoryAndCheckedParameterChanges) {
  Camera cam = Camera::OpenCv({.fx = 500, .fy = 510, .cx = 320, .cy = 240, .k1 = -0.3, .p2 = 1e-3,
                               .width = 640, .height = 480});
  EXPECT_EQ(cam.params(), (std::vector<double>{500, 510, 320, 240, -0.3, 0, 0, 1e-3, 0, 0}));
  EXPECT_EQ(cam.width(), 640);
  EXPECT_EQ(cam.height(), 480);
  // k1 < 0: r (1 + k1 r^2) stops increasing at r^2 = -1 / (3 k1).
  EXPECT_NEAR(cam.MaxValidRadius2(), 1.0 / 0.9, 1e-6);
  const std::vector<double> before = cam.params();
  EXPECT_FALSE(cam.SetParams({500, 510, 320, 240}));
  EXPECT_EQ(cam.params(), before);
  std::vector<double> no_distortion = before;
  no_distortion[4] = 0.0;
  no_distortion[7] = 0.0;
  ASSERT_TRUE(cam.SetParams(no_distortion));
  EXPECT_EQ(cam.params(), no_distortion);
  EXPECT_TRUE(std::isinf(cam.MaxValidRadius2()));
  ASSERT_EQ(cam.mutable_params().size(), before.size());
  cam.mutable_params()[4] = -0.3;
  EXPECT_NEAR(cam.MaxValidRadius2(), 1.0 / 0.9, 1e-6);
}

TEST(Camera, ParameterNamesAndModelNames) {
  const Camera cam = Camera::OpenCv({.fx = 1, .fy = 2, .cx = 3, .cy = 4, .k1 = 5, .k2 = 6, .p1 = 7,
                                     .p2 = 8, .k3 = 9, .width = 10, .height = 10});
  EXPECT_EQ(cam.ParamIndex("k3"), 8);
  EXPECT_EQ(cam.Param("p1"), 7.0);
  EXPECT_EQ(cam.ParamIndex("kd"), -1);
  EXPECT_THROW(cam.Param("kd"), InvalidArgument);
  for (auto id : kAllCameraModels) EXPECT_EQ(CameraModelFromName(CameraModelName(id)), id);
  EXPECT_FALSE(CameraModelFromName("pinhole").has_value());
}

}  // namespace
}  // namespace eyeinhand
