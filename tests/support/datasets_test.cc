// Golden tests on published calibration data (../shared/data, see its INDEX.md). Each test skips
// when the data folder is absent; the data is never copied into the repository.
#include "support/datasets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

fs::path SharedData(const std::string& sub) { return fs::path(EYEINHAND_SHARED_DATA_DIR) / sub; }

#define SKIP_WITHOUT(dir)                                                             \
  if (!fs::is_directory(SharedData(dir))) GTEST_SKIP() << SharedData(dir) << " is absent"

double Sd(const CalibrationResult& r, const char* name) { return r.stddev[r.camera.ParamIndex(name)]; }

void PrintCompare(const char* what, const CalibrationResult& r, const std::vector<std::string>& names,
                  const std::vector<double>& reference) {
  std::printf("%s: rms %.4f px, sigma %.4f px, %d iterations\n", what, r.rms_px, r.sigma_px, r.iterations);
  for (size_t i = 0; i < names.size(); ++i) {
    const double v = r.camera.Param(names[i]);
    const double sd = Sd(r, names[i].c_str());
    std::printf("  %-3s ours %.8g  ref %.8g  diff %.3g  sd %.3g  diff/sd %.3f\n", names[i].c_str(), v,
                reference[i], v - reference[i], sd, sd > 0 ? (v - reference[i]) / sd : 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Readers

TEST(Datasets, ReadNumbersRejectsText) {
  const fs::path file = fs::temp_directory_path() / "eyeinhand_datasets_test_bad.txt";
  {
    std::ofstream out(file);
    out << "1 2 3\n4 x 6\n";
  }
  EXPECT_THROW(ReadNumbers(file), InputError);
  EXPECT_EQ(ReadNumbers(file, /*stop_at_text=*/true).size(), 4u);
  EXPECT_THROW(ReadXyzUvTable(file), InputError);
  fs::remove(file);
  EXPECT_THROW(ReadNumbers(file), InputError);  // missing file
}

TEST(Datasets, WillsonRotationMatchesCalTran) {
  const double a = 0.3, b = -0.2, g = 1.1;
  Eigen::Matrix3d expected;  // cal_tran.c, INDEX.md section 3
  expected << std::cos(b) * std::cos(g), std::cos(g) * std::sin(a) * std::sin(b) - std::cos(a) * std::sin(g),
      std::sin(a) * std::sin(g) + std::cos(a) * std::cos(g) * std::sin(b),  //
      std::cos(b) * std::sin(g), std::sin(a) * std::sin(b) * std::sin(g) + std::cos(a) * std::cos(g),
      std::cos(a) * std::sin(b) * std::sin(g) - std::cos(g) * std::sin(a),  //
      -std::sin(b), std::cos(b) * std::sin(a), std::cos(a) * std::cos(b);
  EXPECT_LE((WillsonRotation(a, b, g) - expected).norm(), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Zhang (1998), five views of a planar pattern.

TEST(GoldenZhang, ReproducesPublishedResult) {
  SKIP_WITHOUT("zhang1998_imagingbook");
  const fs::path dir = SharedData("zhang1998_imagingbook");
  std::vector<fs::path> data;
  for (int i = 1; i <= 5; ++i) data.push_back(dir / ("data" + std::to_string(i) + ".txt"));
  const std::vector<View> views = ReadZhangDataset(dir / "Model.txt", data);
  ASSERT_EQ(views.size(), 5u);
  ASSERT_EQ(views[0].points.size(), 256u);

  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;

  // Zhang's complete result: alpha gamma beta u0 v0, k1 k2, then R (3 rows), t per image.
  const std::vector<double> z = ReadNumbers(dir / "calibration-result-zhang-withdistortion.txt");
  ASSERT_EQ(z.size(), 7u + 5u * 12u);
  const double alpha = z[0], gamma = z[1], beta = z[2], u0 = z[3], v0 = z[4], k1 = z[5], k2 = z[6];
  const std::vector<std::string> names = {"fx", "fy", "cx", "cy", "k1", "k2"};
  const std::vector<double> published = {alpha, beta, u0, v0, k1, k2};
  PrintCompare("Zhang, ours vs published", r, names, published);

  // Zhang's model has a skew gamma that ours has not. Its effect on the other parameters is the
  // fit of our model to the exact images of Zhang's own model (his parameters, skew and poses):
  // to first order, dropping a parameter from a least-squares problem shifts the others by an
  // amount that depends only on the Jacobian, not on the noise. So ours should equal
  // published + skew_shift up to the rounding of the printed numbers and second-order terms.
  std::vector<View> synthetic = views;
  for (int j = 0; j < 5; ++j) {
    const double* b = &z[7 + 12 * j];
    Eigen::Matrix3d R;
    R << b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8];
    const Eigen::Vector3d t(b[9], b[10], b[11]);
    for (auto& p : synthetic[j].points) {
      const Eigen::Vector3d xc = R * p.object + t;
      const double x = xc.x() / xc.z(), y = xc.y() / xc.z(), r2 = x * x + y * y;
      const double g = 1.0 + k1 * r2 + k2 * r2 * r2;
      p.image = {alpha * x * g + gamma * y * g + u0, beta * y * g + v0};
    }
  }
  const CalibrationResult s = CalibrateCamera(synthetic, 640, 480, options);
  ASSERT_TRUE(s.IsUsable()) << s.message;
  std::printf("skew shift (our fit of Zhang's exact model minus Zhang's values), rms %.4f px:\n", s.rms_px);
  // Half a unit of the last printed digit of alpha beta u0 v0 k1 k2.
  const std::vector<double> rounding = {0.05, 0.005, 0.0005, 0.0005, 5e-7, 5e-7};
  for (size_t i = 0; i < names.size(); ++i) {
    const double shift = s.camera.Param(names[i]) - published[i];
    const double expected = published[i] + shift;
    const double sd = Sd(r, names[i].c_str());
    std::printf("  %-3s shift %.4g  ours - (published + shift) %.3g  (sd %.3g)\n", names[i].c_str(), shift,
                r.camera.Param(names[i]) - expected, sd);
    // Without the skew correction the difference is a fraction of our sd (the skew shifts are
    // 0.02-0.33 sd).
    EXPECT_LE(std::abs(r.camera.Param(names[i]) - published[i]), 0.5 * sd) << names[i];
    // With it, the same least-squares minimum: within the printed rounding plus 1% of an sd
    // (second-order terms; measured: <= 0.2% of an sd, fx and fy to 5e-4 px, k1 to 2e-6).
    EXPECT_LE(std::abs(r.camera.Param(names[i]) - expected), rounding[i] + 0.01 * sd) << names[i];
  }

  // Reprojection: INDEX.md's check of the published parameters gives 0.35 0.23 0.54 0.24 0.21 px
  // per view, 0.337 px overall; our least-squares minimum without skew is at most that plus the
  // small skew contribution.
  std::printf("per view rms:");
  const double index_rms[5] = {0.35, 0.23, 0.54, 0.24, 0.21};
  for (size_t j = 0; j < r.views.size(); ++j) {
    std::printf(" %.3f", r.views[j].rms_px);
    // Two printed decimals, plus the skew's contribution (the exact-model fit leaves 0.0175 px).
    EXPECT_NEAR(r.views[j].rms_px, index_rms[j], 0.005 + s.rms_px) << views[j].name;
  }
  std::printf("\n");
  // Our minimum (one parameter fewer) cannot be below Zhang's own, and lies within the skew's
  // contribution of the 0.337 px that the published parameters give.
  EXPECT_NEAR(r.rms_px, 0.337, 0.0015 + s.rms_px);
}

// Zhang's own model: the opencv model with k1, k2 and the skew gamma free. Two checks:
// * the model's least-squares optimum from an independent fit (scipy least_squares on the same
//   corners: 832.49980 / 0.204499 / 832.52964 / 303.95890 / 206.58524, -0.228601, 0.190354):
//   reproduced to half a unit of its printed digits, plus 1e-5 sd for the convergence tolerance
//   of either fit;
// * the published numbers: to half a unit of their printed digits plus 2e-4 sd. The published
//   skew, k1 and k2 differ from that optimum by one to ten units of their last printed digit
//   (skew 0.204494 vs 0.204499: 6e-5 sd; k1 1.2e-4 sd; k2 4e-5 sd), far below what the data
//   determine; alpha, beta, u0, v0 match to their printed digits.
TEST(GoldenZhang, ReproducesPublishedResultWithSkew) {
  SKIP_WITHOUT("zhang1998_imagingbook");
  const fs::path dir = SharedData("zhang1998_imagingbook");
  std::vector<fs::path> data;
  for (int i = 1; i <= 5; ++i) data.push_back(dir / ("data" + std::to_string(i) + ".txt"));
  const std::vector<View> views = ReadZhangDataset(dir / "Model.txt", data);
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  options.freed = {"skew"};
  const CalibrationResult r = CalibrateCamera(views, 640, 480, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const std::vector<double> z = ReadNumbers(dir / "calibration-result-zhang-withdistortion.txt");
  ASSERT_GE(z.size(), 7u);
  const std::vector<std::string> names = {"fx", "skew", "fy", "cx", "cy", "k1", "k2"};
  const std::vector<double> published(z.begin(), z.begin() + 7);  // alpha gamma beta u0 v0 k1 k2
  PrintCompare("Zhang with skew, ours vs published", r, names, published);
  const std::vector<double> optimum = {832.49980, 0.204499, 832.52964, 303.95890, 206.58524, -0.228601, 0.190354};
  const std::vector<double> optimum_half_digit = {5e-6, 5e-7, 5e-6, 5e-6, 5e-6, 5e-7, 5e-7};
  const std::vector<double> published_half_digit = {0.05, 5e-7, 0.005, 5e-4, 5e-4, 5e-7, 5e-7};
  for (size_t i = 0; i < names.size(); ++i) {
    const double value = r.camera.Param(names[i]), sd = Sd(r, names[i].c_str());
    EXPECT_LE(std::abs(value - optimum[i]), optimum_half_digit[i] + 1e-5 * sd) << names[i];
    EXPECT_LE(std::abs(value - published[i]), published_half_digit[i] + 2e-4 * sd) << names[i];
  }
  EXPECT_EQ(r.num_free_params, 7 + 6 * 5);
  EXPECT_GT(Sd(r, "skew"), 0.0);
}

// ---------------------------------------------------------------------------------------------
// OpenCV's calib1.dat (7 views, Bouguet's model k1 k2 p1 p2).

TEST(GoldenOpenCvCalib1, ReproducesBouguetResult) {
  SKIP_WITHOUT("opencv_extra_calib1");
  const OpenCvCalib1Dataset d = ReadOpenCvCalib1(SharedData("opencv_extra_calib1/calib1.dat"));
  ASSERT_EQ(d.views.size(), 7u);
  ASSERT_EQ(d.views[0].points.size(), 35u);
  ASSERT_EQ(d.stddev.size(), 60u);
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.fixed = {{"k3", 0.0}};
  const CalibrationResult r = CalibrateCamera(d.views, d.width, d.height, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const std::vector<std::string> names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};
  const std::vector<double> published = {d.fc[0], d.fc[1], d.cc[0], d.cc[1], d.kc[0], d.kc[1], d.kc[2], d.kc[3]};
  PrintCompare("calib1, ours vs Bouguet", r, names, published);
  // Same model, same data, same criterion: the same minimum. Bouguet's optimiser stopped after 11
  // iterations, so fx, fy differ by ~1e-3 px (beyond the 5 printed decimals) but by < 0.001 sd.
  const std::vector<double> rounding = {5e-6, 5e-6, 5e-6, 5e-6, 5e-6, 5e-6, 5e-6, 5e-6};
  // The file's standard deviations are OpenCV's: sigma^2 = C2 / (N - p) with N the number of points
  // (not coordinates), ours C2 / (2N - p). So ours = file * sqrt((N - p) / (2N - p)).
  const double n = r.num_points, p = r.num_free_params;
  const double sd_ratio = std::sqrt((n - p) / (2 * n - p));
  std::printf("  sd ratio expected from the dof: %.5f\n", sd_ratio);
  for (size_t i = 0; i < names.size(); ++i) {
    const double sd = Sd(r, names[i].c_str());
    std::printf("  %-3s our sd %.4g  file sd %.4g  ratio %.5f\n", names[i].c_str(), sd, d.stddev[i], sd / d.stddev[i]);
    EXPECT_LE(std::abs(r.camera.Param(names[i]) - published[i]), rounding[i] + 0.01 * sd) << names[i];
    EXPECT_NEAR(sd / d.stddev[i], sd_ratio, 2e-3 * sd_ratio) << names[i];
  }
  // Poses: the printed 3x3 blocks (5 decimals) are rotations to ~1e-5 rad.
  for (size_t j = 0; j < r.views.size(); ++j) {
    const double dr = RotationDistance(r.views[j].cam_from_object, d.cam_from_object[j]);
    const double dt = TranslationDistance(r.views[j].cam_from_object, d.cam_from_object[j]);
    const double* file_sd = &d.stddev[18 + 6 * j];
    std::printf("  view %zu: rot %.3g rad, trans %.3g, rms %.3f, t sd ratio %.5f\n", j, dr, dt, r.views[j].rms_px,
                r.views[j].pose_stddev[5] / file_sd[5]);
    EXPECT_LE(dr, 3e-5);
    EXPECT_LE(dt, 0.01 * r.views[j].pose_stddev.tail<3>().norm());
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(r.views[j].pose_stddev[k] / file_sd[k], sd_ratio, 2e-3 * sd_ratio);
  }
  // Bouguet's "pixel error" is the standard deviation of the x and y residuals.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  for (size_t j = 0; j < d.views.size(); ++j)
    for (const auto& pt : d.views[j].points) {
      Eigen::Vector2d px;
      ASSERT_TRUE(r.camera.Project(r.views[j].cam_from_object * pt.object, &px));
      const Eigen::Vector2d e = pt.image - px;
      sum += e;
      sum2 += e.cwiseProduct(e);
    }
  const Eigen::Vector2d mean = sum / n;
  const Eigen::Vector2d err = (sum2 / (n - 1) - mean.cwiseProduct(mean) * n / (n - 1)).cwiseSqrt();
  std::printf("  pixel error ours %.5f %.5f file %.5f %.5f\n", err.x(), err.y(), d.pixel_error.x(), d.pixel_error.y());
  EXPECT_NEAR(err.x(), d.pixel_error.x(), 1e-4);
  EXPECT_NEAR(err.y(), d.pixel_error.y(), 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Willson's Tsai test data (synthetic, generator ground truth known).

WillsonTsaiCamera WillsonTruthNonCoplanar() {
  WillsonTsaiCamera c;
  c.ncx = c.nfx = 576;
  c.dx = c.dy = c.dpx = c.dpy = 0.023;
  c.cx = 262, c.cy = 212, c.sx = 1, c.f = 70, c.kappa1 = -0.0006;
  c.t = {-100, -85, 2000};
  c.r = {RadFromDeg(30), RadFromDeg(1), RadFromDeg(2)};
  return c;
}

WillsonTsaiCamera WillsonTruthCoplanar() {
  WillsonTsaiCamera c = WillsonTruthNonCoplanar();
  c.f = 270;
  c.t = {150, -75, 6600};
  c.r = {RadFromDeg(20), RadFromDeg(5), RadFromDeg(88)};
  return c;
}

View ProjectWillson(const WillsonTsaiCamera& cam, View view) {
  for (auto& p : view.points) EXPECT_TRUE(cam.Project(p.object, &p.image));
  return view;
}

constexpr int kWillsonWidth = 576, kWillsonHeight = 480;

TEST(GoldenWillson, PublishedModelReprojectsData) {
  SKIP_WITHOUT("tsai_willson_v3.0b3");
  const fs::path dir = SharedData("tsai_willson_v3.0b3");
  for (const char* name : {"ncc", "cc"}) {
    const View data = ReadXyzUvTable(dir / (std::string(name) + "_cd.dat"));
    const WillsonTsaiCamera cam = ReadWillsonTsaiCamera(dir / (std::string(name) + "_cpcc.dat"));
    const View model = ProjectWillson(cam, data);
    double c2 = 0;
    for (size_t i = 0; i < data.points.size(); ++i) c2 += (model.points[i].image - data.points[i].image).squaredNorm();
    std::printf("%s: Willson's calibrated model reprojects with rms %.4f px\n", name,
                std::sqrt(c2 / data.points.size()));
  }
}

TEST(GoldenWillson, NonCoplanarReportModel) {
  SKIP_WITHOUT("tsai_willson_v3.0b3");
  const View data = ReadXyzUvTable(SharedData("tsai_willson_v3.0b3/ncc_cd.dat"));
  ASSERT_EQ(data.points.size(), 300u);
  const WillsonTsaiCamera truth = WillsonTruthNonCoplanar();
  for (CameraModelId model : {CameraModelId::kRr0994, CameraModelId::kOpenCv}) {
    CalibrationOptions options;
    options.model = model;
    if (model == CameraModelId::kOpenCv) options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
    const CalibrationResult r = CalibrateCamera({data}, kWillsonWidth, kWillsonHeight, options);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const CalibrationResult s =
        CalibrateCamera({ProjectWillson(truth, data)}, kWillsonWidth, kWillsonHeight, options);
    ASSERT_TRUE(s.IsUsable()) << s.message;
    const std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
    const std::vector<double> t = {truth.Fx(), truth.Fy(), truth.cx, truth.cy};
    PrintCompare(model == CameraModelId::kRr0994 ? "ncc rr0994 vs truth" : "ncc opencv vs truth", r, names, t);
    PrintCompare("  exact data of the truth, fitted", s, names, t);
    const Rigid3 T = truth.CamFromWorld();
    std::printf("  pose: rot %.3g rad (exact fit %.3g), trans %.3g mm (exact fit %.3g); T ours %.3f %.3f %.3f\n",
                RotationDistance(r.views[0].cam_from_object, T), RotationDistance(s.views[0].cam_from_object, T),
                TranslationDistance(r.views[0].cam_from_object, T),
                TranslationDistance(s.views[0].cam_from_object, T), r.views[0].cam_from_object.translation.x(),
                r.views[0].cam_from_object.translation.y(), r.views[0].cam_from_object.translation.z());
    // Model mismatch: Tsai's distortion acts on the distorted side (Xu = Xd (1 + kappa1 Rd^2)),
    // ours on the undistorted side; the exact images of the truth fitted with our model give the
    // estimate the data would give without noise. The noisy data must lie within 3 sd of that.
    for (size_t i = 0; i < names.size(); ++i) {
      const double bias = s.camera.Param(names[i]) - t[i];
      EXPECT_LE(std::abs(r.camera.Param(names[i]) - t[i]), 3 * Sd(r, names[i].c_str()) + std::abs(bias)) << names[i];
      EXPECT_LE(std::abs(bias), 0.2 * Sd(r, names[i].c_str())) << names[i];  // mismatch << noise
    }
    EXPECT_LE(RotationDistance(r.views[0].cam_from_object, T),
              3 * r.views[0].pose_stddev.head<3>().norm() + RotationDistance(s.views[0].cam_from_object, T));
    EXPECT_LE(TranslationDistance(r.views[0].cam_from_object, T),
              3 * r.views[0].pose_stddev.tail<3>().norm() + TranslationDistance(s.views[0].cam_from_object, T));
    EXPECT_LE(std::abs(r.camera.params()[4] - s.camera.params()[4]), 3 * r.stddev[4]);
    // Residuals: the data's noise (image 0.02 px + target 0.04 mm ~ 0.06 px) as Willson's own fit.
    EXPECT_LE(r.rms_px, 0.0895 * 1.01);
    std::printf("  tz sd %.3g; distortion ours %.6g (sd %.3g) exact-fit %.6g; first-order kd = -kappa1 dp^2 = %.6g, k1 = -kappa1 f^2 = %.6g\n",
                r.views[0].pose_stddev[5], r.camera.params()[4], r.stddev[4], s.camera.params()[4],
                -truth.kappa1 * truth.dpx * truth.dpx, -truth.kappa1 * truth.f * truth.f);
  }
}

TEST(GoldenWillson, CoplanarOpenCvModel) {
  SKIP_WITHOUT("tsai_willson_v3.0b3");
  const View data = ReadXyzUvTable(SharedData("tsai_willson_v3.0b3/cc_cd.dat"));
  ASSERT_EQ(data.points.size(), 100u);
  const WillsonTsaiCamera truth = WillsonTruthCoplanar();
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  options.equal_focal = true;
  options.fixed = {{"cx", truth.cx}, {"cy", truth.cy}, {"k2", 0.0}, {"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  const CalibrationResult r = CalibrateCamera({data}, kWillsonWidth, kWillsonHeight, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const CalibrationResult s = CalibrateCamera({ProjectWillson(truth, data)}, kWillsonWidth, kWillsonHeight, options);
  ASSERT_TRUE(s.IsUsable()) << s.message;
  PrintCompare("cc opencv vs truth", r, {"fx", "k1"}, {truth.Fx(), -truth.kappa1 * truth.f * truth.f});
  PrintCompare("  exact data of the truth, fitted", s, {"fx", "k1"}, {truth.Fx(), -truth.kappa1 * truth.f * truth.f});
  const Rigid3 T = truth.CamFromWorld();
  // One distant plane (6.6 m, 190 mm target): the focal length is known to ~4%. Model mismatch
  // (k1 only vs Tsai's inverse distortion) as in the non-coplanar test.
  EXPECT_LE(std::abs(r.camera.fx() - truth.Fx()), 3 * Sd(r, "fx") + std::abs(s.camera.fx() - truth.Fx()));
  EXPECT_LE(std::abs(r.camera.Param("k1") - s.camera.Param("k1")), 3 * Sd(r, "k1"));
  EXPECT_LE(TranslationDistance(r.views[0].cam_from_object, T),
            3 * r.views[0].pose_stddev.tail<3>().norm() + TranslationDistance(s.views[0].cam_from_object, T));
  EXPECT_LE(r.rms_px, 0.1102 * 1.15);  // Willson's own fit (f, kappa1, Cx, Cy free) gives 0.110 px
  std::printf("  pose: rot %.3g rad, trans %.3g mm, tz %.2f sd %.3g\n", RotationDistance(r.views[0].cam_from_object, T),
              TranslationDistance(r.views[0].cam_from_object, T), r.views[0].cam_from_object.translation.z(),
              r.views[0].pose_stddev[5]);
}

// ---------------------------------------------------------------------------------------------
// Heikkila's 3-D target (no published reference result in the data).

TEST(GoldenHeikkila, NonCoplanarTargetConverges) {
  SKIP_WITHOUT("heikkila_cademo");
  const View data = ReadXyzUvTable(SharedData("heikkila_cademo/cademo_data3d.txt"));
  ASSERT_EQ(data.points.size(), 491u);
  const LinearCalibrationResult lin = CalibrateLinear(data.points, 768, 576);
  ASSERT_TRUE(lin.IsUsable()) << lin.message;
  for (CameraModelId model : {CameraModelId::kRr0994, CameraModelId::kOpenCv}) {
    CalibrationOptions options;
    options.model = model;
    if (model == CameraModelId::kOpenCv) options.fixed = {{"k3", 0.0}};
    const CalibrationResult r = CalibrateCamera({data}, 768, 576, options);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    std::printf("heikkila %s: linear rms %.4f, nonlinear rms %.4f max %.4f sigma %.4f it %d\n",
                std::string(CameraModelName(model)).c_str(), lin.rms_px, r.rms_px, r.max_px, r.sigma_px, r.iterations);
    EXPECT_LT(r.rms_px, lin.rms_px);
    EXPECT_LT(r.max_px, 1.0);
    EXPECT_NEAR(r.sigma_px, r.rms_px * std::sqrt(1.0 * r.num_points / r.dof), 1e-12);
    // Split-half check of the reported sd: the even and odd points are two independent samples of
    // the same target; their estimates differ by N(0, sd_even^2 + sd_odd^2) if the residuals are
    // noise (not model error).
    View even, odd;
    for (size_t i = 0; i < data.points.size(); ++i) (i % 2 ? odd : even).points.push_back(data.points[i]);
    const CalibrationResult e = CalibrateCamera({even}, 768, 576, options);
    const CalibrationResult o = CalibrateCamera({odd}, 768, 576, options);
    ASSERT_TRUE(e.IsUsable() && o.IsUsable());
    for (int i = 0; i < r.camera.NumParams(); ++i) {
      const double sd = r.stddev[i];
      const double z = (e.camera.params()[i] - o.camera.params()[i]) /
                       std::max(1e-300, std::hypot(e.stddev[i], o.stddev[i]));
      std::printf("  %s %.6g sd %.3g  even-odd z %.2f\n", std::string(r.camera.ParamNames()[i]).c_str(),
                  r.camera.params()[i], sd, z);
      if (r.camera.ParamNames()[i] == "k3" || r.camera.ParamNames()[i] == "skew") continue;  // fixed
      EXPECT_TRUE(std::isfinite(sd) && sd > 0.0);
      // Only where the model fits: the report's one-term model leaves systematic residuals here
      // (max 0.84 px vs 0.25 px with k1 k2 p1 p2; its kd halves differ by 3.1 sd).
      if (model == CameraModelId::kOpenCv) EXPECT_LE(std::abs(z), 4.0);
    }
  }
}

}  // namespace
}  // namespace eyeinhand
