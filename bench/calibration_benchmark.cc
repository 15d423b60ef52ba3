// Camera calibration speed: eyeinhand against OpenCV 4 (cv::calibrateCamera,
// cv::solvePnP) and Ceres (the same nonlinear problem), side by side in one run on IDENTICAL data:
// the report's 240-point set (sim/rr0994_study.h, DefaultRr0994Scene().ExactObservations(), one
// view of 5 grid positions, non-coplanar) plus seeded uniform noise in [-0.5, 0.5] px (eps = 1 px,
// the report's "half" convention). The pixels are rounded to float once, because cv::calibrateCamera
// takes float points; every method sees those same numbers.
//
//   build/bench/calibration_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// After the timed benchmarks the program prints a summary: the median time of each method (own
// timing loop, 1 core), the ratios ours/peer, the parameter agreement with OpenCV on noise-free and
// noisy data, and the Ceres comparison (same start, same tolerances, final C2 of both).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "bench_main.h"
#include "bench_timing.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/sim/rr0994_study.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif
#ifdef EYEINHAND_HAVE_CERES
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#endif

namespace {

using namespace eyeinhand;

// Deterministic uniform noise in [-a, a): std::mt19937_64's output sequence is fixed by the
// standard, and the conversion to [0, 1) is done here (not by a library distribution).
struct Noise {
  std::mt19937_64 engine;
  double Uniform(double a) { return a * (2.0 * ((engine() >> 11) * 0x1.0p-53) - 1.0); }
};

struct Data {
  Rr0994Scene scene = DefaultRr0994Scene();
  std::vector<PointObservation> exact;  // float-rounded
  std::vector<PointObservation> noisy;  // float-rounded
  Data() {
    exact = scene.ExactObservations();
    noisy = exact;
    Noise rng{std::mt19937_64(20260101)};
    for (auto& p : noisy) p.image += Eigen::Vector2d(rng.Uniform(0.5), rng.Uniform(0.5));
    for (auto* set : {&exact, &noisy})
      for (auto& p : *set) {
        for (int k = 0; k < 3; ++k) p.object[k] = static_cast<float>(p.object[k]);
        for (int k = 0; k < 2; ++k) p.image[k] = static_cast<float>(p.image[k]);
      }
  }
  int width() const { return scene.camera.width(); }
  int height() const { return scene.camera.height(); }
};
const Data& GetData() {
  static const Data data;
  return data;
}

CalibrationOptions OursOptions(bool covariance) {
  CalibrationOptions o;
  o.compute_covariance = covariance;
  return o;
}
// The OpenCV-equivalent setup: opencv model with only k1 free.
CalibrationOptions OursOpenCvOptions(bool covariance) {
  CalibrationOptions o;
  o.model = CameraModelId::kOpenCv;
  o.fixed = {{"k2", 0.0}, {"k3", 0.0}, {"p1", 0.0}, {"p2", 0.0}};
  o.compute_covariance = covariance;
  return o;
}

// ---- ours --------------------------------------------------------------------------------------

void BM_Ours_Linear(benchmark::State& state) {
  const Data& d = GetData();
  for (auto _ : state) benchmark::DoNotOptimize(CalibrateLinear(d.noisy, d.width(), d.height()));
}
BENCHMARK(BM_Ours_Linear);

void BM_Ours_Calibrate(benchmark::State& state) {
  const Data& d = GetData();
  const std::vector<View> views = {View{"v", d.noisy}};
  const CalibrationOptions o = state.range(1) ? OursOpenCvOptions(state.range(0)) : OursOptions(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(CalibrateCamera(views, d.width(), d.height(), o));
}
// args: (with standard deviations, opencv model with k1)
BENCHMARK(BM_Ours_Calibrate)->ArgNames({"sd", "opencv"})->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1});

void BM_Ours_Pose(benchmark::State& state) {
  const Data& d = GetData();
  PoseOptions o;
  o.compute_covariance = state.range(0);
  for (auto _ : state) benchmark::DoNotOptimize(EstimatePose(d.scene.camera, d.noisy, o));
}
BENCHMARK(BM_Ours_Pose)->ArgName("sd")->Arg(0)->Arg(1);

// The same pose with the OpenCV-compatible model (the scene's intrinsics, zero distortion
// coefficients: the same pinhole; its linear start undistorts iteratively).
void BM_Ours_PoseOpenCvModel(benchmark::State& state) {
  const Data& d = GetData();
  const Camera& c = d.scene.camera;
  const Camera opencv(CameraModelId::kOpenCv, c.width(), c.height(),
                      {c.fx(), c.fy(), c.cx(), c.cy(), 0.0, 0.0, 0.0, 0.0, 0.0});
  for (auto _ : state) benchmark::DoNotOptimize(EstimatePose(opencv, d.noisy));
}
BENCHMARK(BM_Ours_PoseOpenCvModel);

void BM_Ours_PoseLinear(benchmark::State& state) {
  const Data& d = GetData();
  for (auto _ : state) benchmark::DoNotOptimize(EstimatePoseLinear(d.scene.camera, d.noisy));
}
BENCHMARK(BM_Ours_PoseLinear);

constexpr StudyTableId kAllTables[] = {StudyTableId::kTable31Lagrange, StudyTableId::kTable32Nonlinear,
                                       StudyTableId::kTable33Lagrange, StudyTableId::kTable33Nonlinear};
void RunWholeStudy() {
  const Rr0994Scene scene = DefaultRr0994Scene();
  for (StudyTableId id : kAllTables) benchmark::DoNotOptimize(RunStudyTable(id, scene, StudyOptions{}));
}
void BM_Ours_WholeStudy(benchmark::State& state) {
  for (auto _ : state) RunWholeStudy();
}
BENCHMARK(BM_Ours_WholeStudy)->Unit(benchmark::kMillisecond);

// ---- OpenCV ------------------------------------------------------------------------------------
#ifdef EYEINHAND_HAVE_OPENCV
struct CvData {
  std::vector<std::vector<cv::Point3f>> object{1};
  std::vector<std::vector<cv::Point2f>> image{1}, image_exact{1};
  cv::Mat guess;  // the linear (Lagrange) intrinsics, as eyeinhand starts from them
  cv::Mat true_k;
  CvData() {
    const Data& d = GetData();
    for (size_t i = 0; i < d.noisy.size(); ++i) {
      const auto& p = d.noisy[i];
      object[0].emplace_back(p.object.x(), p.object.y(), p.object.z());
      image[0].emplace_back(p.image.x(), p.image.y());
      image_exact[0].emplace_back(d.exact[i].image.x(), d.exact[i].image.y());
    }
    const LinearCalibrationResult lin = CalibrateLinear(d.noisy, d.width(), d.height());
    guess = (cv::Mat_<double>(3, 3) << lin.camera.fx(), 0, lin.camera.cx(), 0, lin.camera.fy(), lin.camera.cy(), 0, 0, 1);
    const Camera& c = d.scene.camera;
    true_k = (cv::Mat_<double>(3, 3) << c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1);
  }
};
const CvData& GetCvData() {
  static const CvData data;
  return data;
}
constexpr int kCvFlags = cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;

struct CvCalibration {
  cv::Mat k, dist, sd_intr, sd_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  double rms = 0;
};
CvCalibration CvCalibrate(bool with_sd, bool exact = false) {
  const CvData& c = GetCvData();
  CvCalibration r;
  r.k = c.guess.clone();
  r.dist = cv::Mat::zeros(5, 1, CV_64F);
  const cv::Size size(GetData().width(), GetData().height());
  const auto& image = exact ? c.image_exact : c.image;
  if (with_sd)
    r.rms = cv::calibrateCamera(c.object, image, size, r.k, r.dist, r.rvecs, r.tvecs, r.sd_intr, r.sd_extr,
                                r.per_view, kCvFlags);
  else
    r.rms = cv::calibrateCamera(c.object, image, size, r.k, r.dist, r.rvecs, r.tvecs, kCvFlags);
  return r;
}

void BM_OpenCv_CalibrateCamera(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(CvCalibrate(state.range(0)));
}
BENCHMARK(BM_OpenCv_CalibrateCamera)->ArgName("sd")->Arg(0)->Arg(1);

void BM_OpenCv_SolvePnP(benchmark::State& state) {
  const CvData& c = GetCvData();
  const int method = state.range(0) ? cv::SOLVEPNP_ITERATIVE : cv::SOLVEPNP_SQPNP;
  for (auto _ : state) {
    cv::Mat rvec, tvec;
    cv::solvePnP(c.object[0], c.image[0], c.true_k, cv::noArray(), rvec, tvec, false, method);
    benchmark::DoNotOptimize(tvec);
  }
}
BENCHMARK(BM_OpenCv_SolvePnP)->ArgName("iterative")->Arg(0)->Arg(1);
#endif

// ---- Ceres -------------------------------------------------------------------------------------
#ifdef EYEINHAND_HAVE_CERES
// RR-0994 eq. (3.4), pose as angle-axis + translation: the same problem as CalibrateCamera(rr0994).
struct Rr0994Residual {
  double X, Y, Z, u, v;
  template <typename T>
  bool operator()(const T* intr, const T* pose, T* res) const {
    const T p[3] = {T(X), T(Y), T(Z)};
    T q[3];
    ceres::AngleAxisRotatePoint(pose, p, q);
    for (int k = 0; k < 3; ++k) q[k] += pose[3 + k];
    const T a = intr[0] * q[0] / q[2], b = intr[1] * q[1] / q[2];
    const T g = T(1.0) + intr[4] * (a * a + b * b);
    res[0] = intr[2] + a * g - T(u);
    res[1] = intr[3] + b * g - T(v);
    return true;
  }
};

struct CeresStart {
  double intr[5];
  double pose[6];
};
// The start both solvers use: the Lagrange intrinsics (Kd = 0) and the linear pose (3.16).
CeresStart StartFromLinear() {
  const Data& d = GetData();
  const LinearCalibrationResult lin = CalibrateLinear(d.noisy, d.width(), d.height());
  const LinearPoseResult pose = EstimatePoseLinear(lin.camera, d.noisy);
  CeresStart s;
  for (int i = 0; i < 5; ++i) s.intr[i] = lin.camera.params()[i];
  const Eigen::Vector3d rv = pose.cam_from_object.RotationVector();
  for (int i = 0; i < 3; ++i) s.pose[i] = rv[i], s.pose[3 + i] = pose.cam_from_object.translation[i];
  return s;
}
const CeresStart& GetStart() {
  static const CeresStart s = StartFromLinear();
  return s;
}
Camera StartCamera() {
  const CeresStart& s = GetStart();
  return Camera(CameraModelId::kRr0994, GetData().width(), GetData().height(),
                std::vector<double>(s.intr, s.intr + 5));
}

struct CeresRun {
  double c2 = 0;
  double intr[5];
  int iterations = 0;
};
CeresRun CeresSolve(ceres::LinearSolverType solver) {
  const Data& d = GetData();
  CeresStart x = GetStart();
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  for (const auto& p : d.noisy) {
    auto* cost = new ceres::AutoDiffCostFunction<Rr0994Residual, 2, 5, 6>(
        new Rr0994Residual{p.object.x(), p.object.y(), p.object.z(), p.image.x(), p.image.y()});
    problem.AddResidualBlock(cost, nullptr, x.intr, x.pose);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = solver;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-10;
  options.parameter_tolerance = 1e-10;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  CeresRun r;
  r.c2 = 2.0 * summary.final_cost;
  std::copy(x.intr, x.intr + 5, r.intr);
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  return r;
}

void BM_Ceres_Nonlinear(benchmark::State& state) {
  const auto solver = state.range(0) ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  for (auto _ : state) benchmark::DoNotOptimize(CeresSolve(solver));
}
BENCHMARK(BM_Ceres_Nonlinear)->ArgName("schur")->Arg(0)->Arg(1);

// Ours on the same problem from the same start (intrinsics given; the pose starts from (3.16) with
// them, as for Ceres), without standard deviations.
CalibrationResult OursFromStart() {
  const Data& d = GetData();
  CalibrationOptions o = OursOptions(false);
  o.initial_camera = StartCamera();
  return CalibrateCamera({View{"v", d.noisy}}, d.width(), d.height(), o);
}
void BM_Ours_NonlinearFromStart(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(OursFromStart());
}
BENCHMARK(BM_Ours_NonlinearFromStart);
#endif

// ---- summary -----------------------------------------------------------------------------------

using bench::MedianSeconds;

[[maybe_unused]] double MaxRelDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]) / std::max(1e-300, std::abs(b[i])));
  return m;
}

void PrintSummary() {
  const Data& d = GetData();
  const std::vector<View> views = {View{"v", d.noisy}};
  std::printf("\n== Summary (median thread CPU time of own timing loop; 240 points, eps = 1 px) ==\n");
  const double lin = MedianSeconds([&] { CalibrateLinear(d.noisy, d.width(), d.height()); });
  const double cal = MedianSeconds([&] { CalibrateCamera(views, d.width(), d.height(), OursOptions(false)); });
  const double cal_sd = MedianSeconds([&] { CalibrateCamera(views, d.width(), d.height(), OursOptions(true)); });
  const double cal_cv = MedianSeconds([&] { CalibrateCamera(views, d.width(), d.height(), OursOpenCvOptions(false)); });
  const double cal_cv_sd = MedianSeconds([&] { CalibrateCamera(views, d.width(), d.height(), OursOpenCvOptions(true)); });
  PoseOptions po;
  const double pose = MedianSeconds([&] { EstimatePose(d.scene.camera, d.noisy, po); });
  po.compute_covariance = false;
  const double pose_nosd = MedianSeconds([&] { EstimatePose(d.scene.camera, d.noisy, po); });
  const double pose_lin = MedianSeconds([&] { EstimatePoseLinear(d.scene.camera, d.noisy); });
  const double study = MedianSeconds(RunWholeStudy, 5);
  std::printf("ours  linear (3.6)-(3.14)                    %9.1f us\n", lin * 1e6);
  std::printf("ours  linear + nonlinear, rr0994, no sd      %9.1f us\n", cal * 1e6);
  std::printf("ours  linear + nonlinear, rr0994, with sd    %9.1f us\n", cal_sd * 1e6);
  std::printf("ours  linear + nonlinear, opencv k1, no sd   %9.1f us\n", cal_cv * 1e6);
  std::printf("ours  linear + nonlinear, opencv k1, with sd %9.1f us\n", cal_cv_sd * 1e6);
  std::printf("ours  pose (3.16) + nonlinear, with sd       %9.1f us\n", pose * 1e6);
  std::printf("ours  pose (3.16) + nonlinear, no sd         %9.1f us\n", pose_nosd * 1e6);
  std::printf("ours  pose linear (3.16) alone               %9.1f us\n", pose_lin * 1e6);
  std::printf("      (iterations: calibration rr0994 %d, opencv %d, pose %d)\n",
              CalibrateCamera(views, d.width(), d.height(), OursOptions(true)).iterations,
              CalibrateCamera(views, d.width(), d.height(), OursOpenCvOptions(true)).iterations,
              EstimatePose(d.scene.camera, d.noisy).iterations);
  std::printf("ours  whole study, 4 tables x 4 eps x 100    %9.1f ms  (goal < 200 ms)\n", study * 1e3);
#ifdef EYEINHAND_HAVE_OPENCV
  const CvData& c = GetCvData();
  const double cv_cal = MedianSeconds([] { CvCalibrate(false); });
  const double cv_cal_sd = MedianSeconds([] { CvCalibrate(true); });
  auto pnp = [&](int method) {
    return MedianSeconds([&] {
      cv::Mat rvec, tvec;
      cv::solvePnP(c.object[0], c.image[0], c.true_k, cv::noArray(), rvec, tvec, false, method);
    });
  };
  const double sqpnp = pnp(cv::SOLVEPNP_SQPNP), iterative = pnp(cv::SOLVEPNP_ITERATIVE);
  std::printf("opencv calibrateCamera (guess, k1 only)      %9.1f us\n", cv_cal * 1e6);
  std::printf("opencv calibrateCamera + stdDeviations       %9.1f us\n", cv_cal_sd * 1e6);
  std::printf("opencv solvePnP SQPNP                        %9.1f us\n", sqpnp * 1e6);
  std::printf("opencv solvePnP ITERATIVE                    %9.1f us\n", iterative * 1e6);
  std::printf("ratios (peer time / our time; > 1 means ours is faster):\n");
  std::printf("  calibrateCamera plain / ours rr0994 with sd   %6.1fx  (goal >= 15x)\n", cv_cal / cal_sd);
  std::printf("  calibrateCamera plain / ours opencv with sd   %6.1fx\n", cv_cal / cal_cv_sd);
  std::printf("  calibrateCamera with sd / ours opencv with sd %6.1fx\n", cv_cal_sd / cal_cv_sd);
  std::printf("  calibrateCamera plain / ours opencv no sd     %6.1fx\n", cv_cal / cal_cv);
  std::printf("  SQPNP / ours pose with sd                     %6.1fx  (goal > 1)\n", sqpnp / pose);
  std::printf("  ITERATIVE / ours pose with sd                 %6.1fx\n", iterative / pose);
  std::printf("  SQPNP / ours pose linear                      %6.1fx\n", sqpnp / pose_lin);

  // Parameter agreement: our opencv model with k1 only vs cv::calibrateCamera, same float data.
  for (int exact = 1; exact >= 0; --exact) {
    const std::vector<View> v = {View{"v", exact ? d.exact : d.noisy}};
    const CalibrationResult ours = CalibrateCamera(v, d.width(), d.height(), OursOpenCvOptions(true));
    const CvCalibration cv = CvCalibrate(true, exact);
    const std::vector<double> theirs = {cv.k.at<double>(0, 0), cv.k.at<double>(1, 1), cv.k.at<double>(0, 2),
                                        cv.k.at<double>(1, 2)};
    std::vector<double> mine(ours.camera.params().begin(), ours.camera.params().begin() + 4);
    const double k1_ours = ours.camera.Param("k1"), k1_cv = cv.dist.at<double>(0);
    const Eigen::Vector3d rv = ours.views[0].cam_from_object.RotationVector();
    const Eigen::Vector3d tv = ours.views[0].cam_from_object.translation;
    for (int i = 0; i < 3; ++i) {
      mine.push_back(rv[i]);
      mine.push_back(tv[i]);
    }
    std::vector<double> theirs_all = theirs;
    for (int i = 0; i < 3; ++i) {
      theirs_all.push_back(cv.rvecs[0].at<double>(i));
      theirs_all.push_back(cv.tvecs[0].at<double>(i));
    }
    std::printf("%s data: max relative difference ours vs OpenCV, fx fy cx cy + pose: %.2e; k1 ours %.9g opencv %.9g "
                "(abs diff %.2e, our sd %.2e); rms ours %.6f opencv %.6f px\n",
                exact ? "noise-free" : "noisy", MaxRelDiff(mine, theirs_all), k1_ours, k1_cv,
                std::abs(k1_ours - k1_cv), ours.stddev[4], ours.rms_px, cv.rms);
    if (!exact) {
      // OpenCV divides C2 by (N - p) with N the number of points, we by (2N - p) coordinates.
      const double n = ours.num_points, p = ours.num_free_params;
      std::printf("  sd ours / opencv %.5f (expected from the dof sqrt((N-p)/(2N-p)) = %.5f)\n",
                  ours.stddev[0] / cv.sd_intr.at<double>(0), std::sqrt((n - p) / (2 * n - p)));
      std::printf("  sd fx fy cx cy k1: ours");
      for (int i = 0; i < 5; ++i) std::printf(" %.4g", ours.stddev[i]);
      std::printf("  opencv");
      for (int i = 0; i < 5; ++i) std::printf(" %.4g", cv.sd_intr.at<double>(i));
      std::printf("\n");
    }
  }
#endif
#ifdef EYEINHAND_HAVE_CERES
  const double ours_nl = MedianSeconds([] { OursFromStart(); });
  const double ceres_qr = MedianSeconds([] { CeresSolve(ceres::DENSE_QR); });
  const double ceres_schur = MedianSeconds([] { CeresSolve(ceres::DENSE_SCHUR); });
  const CalibrationResult o = OursFromStart();
  const CeresRun cq = CeresSolve(ceres::DENSE_QR), cs = CeresSolve(ceres::DENSE_SCHUR);
  std::printf("nonlinear (3.15) rr0994 from the same start (Lagrange intrinsics, linear pose), no sd:\n");
  std::printf("  ours %.1f us (%d it, C2 %.10g) | Ceres DENSE_QR %.1f us (%d it, C2 %.10g) | DENSE_SCHUR %.1f us (%d it, C2 %.10g)\n",
              ours_nl * 1e6, o.iterations, o.c2, ceres_qr * 1e6, cq.iterations, cq.c2, ceres_schur * 1e6,
              cs.iterations, cs.c2);
  // Parameter agreement in units of the parameter's sd (kd ~ 1e-8 is not far from 0 here, so a
  // relative difference would mislead).
  const CalibrationResult with_sd = CalibrateCamera({View{"v", d.noisy}}, d.width(), d.height(), OursOptions(true));
  double max_z = 0;
  for (int i = 0; i < 5; ++i) max_z = std::max(max_z, std::abs(cq.intr[i] - o.camera.params()[i]) / with_sd.stddev[i]);
  std::printf("  Ceres / ours: DENSE_QR %.1fx, DENSE_SCHUR %.1fx; relative C2 difference %.2e; max |param diff| / sd %.2e\n",
              ceres_qr / ours_nl, ceres_schur / ours_nl, std::abs(cq.c2 - o.c2) / o.c2, max_z);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  return eyeinhand::bench::RunBenchmarksThenSummary(argc, argv, PrintSummary);
}
