// Multi-view calibration with every camera model against OpenCV 4, side by side in one run on
// IDENTICAL float data: planar views of a 16 x 16 corner board (Zhang's 256 points per view, pitch
// 17.78 mm as his model plane) seen by a known camera, seeded Gaussian noise of 0.2 px, every pixel
// rounded to float once (OpenCV takes float points).
//
//   build/bench/camera_models_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// Sets: "zhang" (Zhang's published camera, opencv model with k1 k2; 5, 50 and 500 views), "rational"
// (CALIB_RATIONAL_MODEL: k1..k6, p1, p2), "thin-prism" (+ s1..s4), "fisheye" (cv::fisheye, 70
// degrees off the axis at most) and "fisheye-wide" (up to 85 degrees, board close to the lens).
// After the timed benchmarks the program prints the summary: per set the median CPU time of ours
// (with standard deviations) and OpenCV's plain call, their ratio, the RMS of both, and the largest
// parameter difference (relative, and in units of our sd); then which side stops short of the
// common optimum (each solver started at the other's answer, against ours with tight tolerances).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "bench_main.h"
#include "bench_timing.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

using namespace eyeinhand;
using bench::MedianSeconds;

struct Set {
  std::string name;
  Camera truth;
  CalibrationOptions options;
  std::vector<View> views;
  int cv_flags = 0;  // calibrateCamera flags, or cv::fisheye flags when fisheye
  bool fisheye = false;
};

// Deterministic Gaussian noise (Box-Muller on std::mt19937_64, whose sequence the standard fixes).
struct Noise {
  std::mt19937_64 engine;
  double Uniform01() { return ((engine() >> 11) + 0.5) * 0x1.0p-53; }
  double Gaussian(double sd) {
    return sd * std::sqrt(-2.0 * std::log(Uniform01())) * std::cos(2.0 * M_PI * Uniform01());
  }
};

// n views of the board at `depth` (mm), tilted up to `tilt` rad, every corner inside the image and
// at most max_angle off the optical axis.
std::vector<View> MakeViews(const Camera& cam, int n, double depth, double tilt, double max_angle,
                            uint64_t seed) {
  Noise rng{std::mt19937_64(seed)};
  constexpr int kSide = 16;
  constexpr double kPitch = 17.78;
  const double half = 0.5 * (kSide - 1) * kPitch;
  std::vector<View> views;
  while (static_cast<int>(views.size()) < n) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rng.Uniform01() - 0.5, rng.Uniform01() - 0.5, rng.Uniform01() - 0.5).normalized();
    const Eigen::Matrix3d R = RotationFromAxisAngle(axis, tilt * rng.Uniform01());
    const Eigen::Vector3d centre((rng.Uniform01() - 0.5) * 0.3 * depth, (rng.Uniform01() - 0.5) * 0.3 * depth,
                                 depth * (0.8 + 0.4 * rng.Uniform01()));
    const Rigid3 cam_from_object(R, centre - R * Eigen::Vector3d(half, half, 0.0));
    View view;
    view.name = "v" + std::to_string(views.size());
    bool ok = true;
    for (int r = 0; r < kSide && ok; ++r)
      for (int c = 0; c < kSide && ok; ++c) {
        PointObservation obs;
        obs.object = Eigen::Vector3d(c * kPitch, r * kPitch, 0.0);
        const Eigen::Vector3d x = cam_from_object * obs.object;
        ok = std::atan2(x.head<2>().norm(), x.z()) < max_angle && cam.Project(x, &obs.image) &&
             obs.image.x() > 0 && obs.image.y() > 0 && obs.image.x() < cam.width() - 1 &&
             obs.image.y() < cam.height() - 1;
        obs.image += Eigen::Vector2d(rng.Gaussian(0.2), rng.Gaussian(0.2));
        for (int k = 0; k < 3; ++k) obs.object[k] = static_cast<float>(obs.object[k]);
        for (int k = 0; k < 2; ++k) obs.image[k] = static_cast<float>(obs.image[k]);
        view.points.push_back(obs);
      }
    if (ok) views.push_back(std::move(view));
  }
  return views;
}

// Zhang's published calibration (skew dropped) as the truth of the "zhang" sets.
Camera ZhangCamera() {
  return Camera(CameraModelId::kOpenCv, 640, 480,
                {832.5, 832.53, 303.959, 206.585, -0.228601, 0.190353, 0, 0, 0, 0});
}

Set ZhangSet(int n) {
  Set s{"zhang/" + std::to_string(n), ZhangCamera(), {}, {}, 0, false};
  s.options.model = CameraModelId::kOpenCv;
  s.options.fixed = {{"p1", 0.0}, {"p2", 0.0}, {"k3", 0.0}};
  s.views = MakeViews(s.truth, n, 550.0, 0.7, M_PI / 2, 1000 + n);
#ifdef EYEINHAND_HAVE_OPENCV
  s.cv_flags = cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
#endif
  return s;
}

std::vector<Set> MakeSets() {
  std::vector<Set> sets;
  for (int n : {5, 50, 500}) sets.push_back(ZhangSet(n));
  Set rational{"rational", Camera(CameraModelId::kRational, 1280, 960,
                                  {640, 641, 642, 478, 0.62, 0.11, 8e-4, -6e-4, 0.004, 0.95, 0.25, 0.02,
                                   0, 0, 0, 0, 0}),
               {}, {}, 0, false};
  rational.options.model = CameraModelId::kRational;
  rational.views = MakeViews(rational.truth, 20, 450.0, 0.7, M_PI / 2, 7);
  Set prism = rational;
  prism.name = "thin-prism";
  prism.truth.mutable_params()[12] = 2e-3;
  prism.truth.mutable_params()[13] = -4e-4;
  prism.truth.mutable_params()[14] = -1.5e-3;
  prism.truth.mutable_params()[15] = 3e-4;
  prism.options.freed = {"s1", "s2", "s3", "s4"};
  prism.views = MakeViews(prism.truth, 20, 450.0, 0.7, M_PI / 2, 8);
  Set fisheye{"fisheye", Camera(CameraModelId::kFisheye, 1280, 960,
                                {330, 331, 642, 478, 0.03, -0.01, 0.004, -0.001}),
              {}, {}, 0, true};
  fisheye.options.model = CameraModelId::kFisheye;
  fisheye.views = MakeViews(fisheye.truth, 20, 350.0, 0.7, 70.0 * M_PI / 180.0, 9);
  Set wide = fisheye;
  wide.name = "fisheye-wide";
  wide.truth = Camera(CameraModelId::kFisheye, 1280, 960, {230, 231, 642, 478, 0.03, -0.01, 0.004, -0.001});
  wide.views = MakeViews(wide.truth, 20, 170.0, 0.7, 85.0 * M_PI / 180.0, 10);
#ifdef EYEINHAND_HAVE_OPENCV
  rational.cv_flags = cv::CALIB_RATIONAL_MODEL;
  prism.cv_flags = cv::CALIB_RATIONAL_MODEL | cv::CALIB_THIN_PRISM_MODEL;
  fisheye.cv_flags = wide.cv_flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW;
#endif
  for (Set* s : {&rational, &prism, &fisheye, &wide}) sets.push_back(*s);
  return sets;
}

const std::vector<Set>& Sets() {
  static const std::vector<Set> sets = MakeSets();
  return sets;
}

CalibrationResult Ours(const Set& s, bool sd) {
  CalibrationOptions o = s.options;
  o.compute_covariance = sd;
  return CalibrateCamera(s.views, s.truth.width(), s.truth.height(), o);
}

void BM_Ours(benchmark::State& state) {
  const Set& s = Sets()[state.range(0)];
  state.SetLabel(s.name);
  for (auto _ : state) benchmark::DoNotOptimize(Ours(s, true));
}
BENCHMARK(BM_Ours)->ArgName("set")->DenseRange(0, 6)->Unit(benchmark::kMicrosecond);

#ifdef EYEINHAND_HAVE_OPENCV
struct CvResult {
  bool ok = true;
  std::string error;
  std::vector<double> params;  // in our model's order (skew 0)
  std::vector<Rigid3> poses;
  double seconds = 0.0;
};

// OpenCV's call with its default criteria, or from `guess` (our parameter order) with `criteria`.
CvResult CvCalibrate(const Set& s, const std::vector<double>* guess = nullptr,
                     cv::TermCriteria criteria = cv::TermCriteria()) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const View& v : s.views) {
    object.emplace_back();
    image.emplace_back();
    for (const PointObservation& p : v.points) {
      object.back().emplace_back(p.object.x(), p.object.y(), p.object.z());
      image.back().emplace_back(p.image.x(), p.image.y());
    }
  }
  const cv::Size size(s.truth.width(), s.truth.height());
  CvResult r;
  cv::Mat K, D;
  std::vector<cv::Mat> rvecs, tvecs;
  int flags = s.cv_flags;
  if (!criteria.isValid())
    criteria = s.fisheye ? cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON)
                         : cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, DBL_EPSILON);
  if (guess != nullptr) {
    const std::vector<double>& g = *guess;
    K = (cv::Mat_<double>(3, 3) << g[0], 0, g[2], 0, g[1], g[3], 0, 0, 1);
    const int n_dist = static_cast<int>(g.size()) - 4 - (s.truth.ParamIndex("skew") >= 0 ? 1 : 0);
    D = cv::Mat(1, s.fisheye ? 4 : std::min(n_dist, 14), CV_64F);
    for (int i = 0; i < static_cast<int>(D.total()); ++i) D.at<double>(i) = g[4 + i];
    flags |= s.fisheye ? cv::fisheye::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_USE_INTRINSIC_GUESS;
  }
  try {
    if (s.fisheye) {
      std::vector<std::vector<cv::Point3d>> obj_d;
      std::vector<std::vector<cv::Point2d>> img_d;
      for (size_t j = 0; j < object.size(); ++j) {
        obj_d.emplace_back(object[j].begin(), object[j].end());
        img_d.emplace_back(image[j].begin(), image[j].end());
      }
      cv::fisheye::calibrate(obj_d, img_d, size, K, D, rvecs, tvecs, flags, criteria);
    } else {
      cv::calibrateCamera(object, image, size, K, D, rvecs, tvecs, flags, criteria);
    }
  } catch (const cv::Exception& e) {
    r.ok = false;
    r.error = e.what();
    const auto nl = r.error.find('\n');
    if (nl != std::string::npos) r.error.resize(nl);
    return r;
  }
  r.params = {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2)};
  const int n = s.truth.NumParams() - 4 - (s.truth.ParamIndex("skew") >= 0 ? 1 : 0);
  for (int i = 0; i < n; ++i) r.params.push_back(i < static_cast<int>(D.total()) ? D.at<double>(i) : 0.0);
  if (s.truth.ParamIndex("skew") >= 0) r.params.push_back(0.0);
  for (size_t j = 0; j < rvecs.size(); ++j) {
    const Eigen::Vector3d rv(rvecs[j].at<double>(0), rvecs[j].at<double>(1), rvecs[j].at<double>(2));
    const Eigen::Vector3d tv(tvecs[j].at<double>(0), tvecs[j].at<double>(1), tvecs[j].at<double>(2));
    r.poses.push_back(Rigid3::FromRotationVector(rv, tv));
  }
  return r;
}

void BM_OpenCv(benchmark::State& state) {
  const Set& s = Sets()[state.range(0)];
  state.SetLabel(s.name);
  for (auto _ : state) benchmark::DoNotOptimize(CvCalibrate(s));
}
// OpenCV's Levenberg-Marquardt is dense in the 6 n pose parameters: 500 views are left out.
BENCHMARK(BM_OpenCv)->ArgName("set")->Arg(0)->Arg(1)->DenseRange(3, 6)->Unit(benchmark::kMicrosecond);

// RMS (px) of a camera and poses on the set's points, through our projection; inf if a point does
// not project.
double Rms(const Set& s, const Camera& cam, const std::vector<Rigid3>& poses) {
  double c2 = 0.0;
  int n = 0;
  for (size_t j = 0; j < s.views.size(); ++j)
    for (const PointObservation& p : s.views[j].points) {
      Eigen::Vector2d px;
      if (!cam.Project(poses[j] * p.object, &px)) return INFINITY;
      c2 += (px - p.image).squaredNorm();
      ++n;
    }
  return std::sqrt(c2 / n);
}
#endif

int NumPoints(const Set& s) {
  int n = 0;
  for (const View& v : s.views) n += static_cast<int>(v.points.size());
  return n;
}

// The set's options with the statistical stop off and tight tolerances: the reference minimum.
CalibrationOptions TightOptions(const Set& s, int max_iterations) {
  CalibrationOptions o = s.options;
  o.last_step_sd = 0.0;
  o.function_tolerance = o.parameter_tolerance = 1e-15;
  o.max_iterations = max_iterations;
  return o;
}

#ifdef EYEINHAND_HAVE_OPENCV
// The largest difference of `p` from `ref` over the free parameters (sd > 0): relative to ref, and
// in units of sd.
struct ParamDiff {
  double rel = 0.0, z = 0.0;
};
ParamDiff MaxParamDiff(const std::vector<double>& p, const std::vector<double>& ref, const std::vector<double>& sd) {
  ParamDiff out;
  for (size_t k = 0; k < ref.size(); ++k) {
    if (!(sd[k] > 0.0)) continue;  // fixed
    const double d = std::abs(p[k] - ref[k]);
    out.rel = std::max(out.rel, d / std::abs(ref[k]));
    out.z = std::max(out.z, d / sd[k]);
  }
  return out;
}

// Which side stops short of the common optimum: each solver started at the other's answer, against
// ours with the statistical stop off. `ours` and `cv` are the default results of the summary.
void PrintSameOptimumRow(const Set& s, const CalibrationResult& ours, const CvResult& cv) {
  const CalibrationOptions tight_options = TightOptions(s, 1000);
  const CalibrationResult tight = CalibrateCamera(s.views, s.truth.width(), s.truth.height(), tight_options);
  const bool reference = tight.IsUsable() && tight.stddev.size() == static_cast<size_t>(tight.camera.NumParams());
  const std::vector<double>& optimum = tight.camera.params();
  auto diff = [&](const std::vector<double>& p) {
    if (!reference) return std::string("-");
    const ParamDiff d = MaxParamDiff(p, optimum, tight.stddev);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1e/%.1e", d.rel, d.z);
    return std::string(buf);
  };
  const CvResult cv_from_ours =
      CvCalibrate(s, &optimum, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, DBL_EPSILON));
  CalibrationOptions from_cv_options = tight_options;
  from_cv_options.initial_camera = Camera(s.truth.model(), s.truth.width(), s.truth.height(), cv.params);
  const CalibrationResult ours_from_cv = CalibrateCamera(s.views, s.truth.width(), s.truth.height(), from_cv_options);
  char dc2[32] = "-";
  if (reference) {
    const double rms_cv = Rms(s, *from_cv_options.initial_camera, cv.poses);
    std::snprintf(dc2, sizeof dc2, "%.2e", NumPoints(s) * (rms_cv * rms_cv - tight.rms_px * tight.rms_px));
  }
  std::printf("%-14s %6zu %16s %16s %18s %18s%s\n", s.name.c_str(), s.views.size(), diff(ours.camera.params()).c_str(),
              dc2, cv_from_ours.ok ? diff(cv_from_ours.params).c_str() : "failed",
              diff(ours_from_cv.camera.params()).c_str(),
              tight.IsUsable() ? "" : "  (tight run: no convergence in 1000 iterations)");
}
#endif

// Random opencv-rational cameras (with and without thin prism): is the benchmark's one set typical?
// Cameras whose rational map has a ray at every image corner; 15-24 views of the 16 x 16 board at
// 350-650 mm (MakeViews); our default run against a tight run (statistical stop off, tolerances
// 1e-15, 3000 iterations) and, with OpenCV, the time of its plain calibrateCamera and its C2 above
// that tight run (through our projection).
void PrintRandomRational() {
  constexpr int kTrials = 12;
  const bool print_trials = std::getenv("EYEINHAND_BENCH_TRIALS") != nullptr;
  std::printf("\n== Random opencv-rational cameras (%d per row; 15-24 views, 256 points each, noise 0.2 px) ==\n",
              kTrials);
  std::printf("%-11s %9s %9s %11s %13s %13s %14s %11s %13s\n", "model", "converged", "med_iter", "max_iter",
              "max_c2_above", "med_ours_us", "med_opencv_us", "med_ratio", "cv_c2_above");
  for (const bool prism : {false, true}) {
    Noise rng{std::mt19937_64(prism ? 2024 : 2023)};
    auto u = [&] { return 2.0 * rng.Uniform01() - 1.0; };
    std::vector<int> iterations;
    std::vector<double> t_ours, t_cv, ratio, cv_above;
    int converged = 0;
    double max_above = 0.0;
    for (int t = 0; t < kTrials; ++t) {
      Camera truth;
      do {
        const double f = 600.0 + 100.0 * u();
        std::vector<double> p = {f, f * (1.0 + 0.002 * u()), 640.0 + 10.0 * u(), 480.0 + 10.0 * u(),
                                 0.3 * u(), 0.1 * u(), 5e-4 * u(), 5e-4 * u(), 0.01 * u(), 0.5 + 0.5 * u(),
                                 0.2 * u(), 0.02 * u(), 0, 0, 0, 0, 0};
        if (prism) {
          p[12] = 2e-3 * u();
          p[13] = 4e-4 * u();
          p[14] = 2e-3 * u();
          p[15] = 4e-4 * u();
        }
        truth = Camera(CameraModelId::kRational, 1280, 960, p);
      } while (!truth.RayFromImage({0, 0}) || !truth.RayFromImage({1279, 0}) || !truth.RayFromImage({0, 959}) ||
               !truth.RayFromImage({1279, 959}));
      Set s{"random", truth, {}, {}, 0, false};
      s.options.model = CameraModelId::kRational;
      if (prism) s.options.freed = {"s1", "s2", "s3", "s4"};
      s.views = MakeViews(truth, 15 + t % 10, 350.0 + 300.0 * rng.Uniform01(), 0.7, M_PI / 2,
                          (prism ? 7000 : 6000) + t);
      const CalibrationResult ours = Ours(s, true);
      const CalibrationResult tight = CalibrateCamera(s.views, 1280, 960, TightOptions(s, 3000));
      iterations.push_back(ours.iterations);
      if (ours.status == Status::kOk) ++converged;
      const double sigma2 = ours.sigma_px * ours.sigma_px;
      if (ours.status == Status::kOk && tight.c2 > 0.0) max_above = std::max(max_above, (ours.c2 - tight.c2) / sigma2);
      t_ours.push_back(MedianSeconds([&] { Ours(s, true); }, 5));
      if (print_trials) {
        std::printf("  %2d %2zu views: %-15s %3d it, %8.4f sigma^2 above the tight run (%s, %d it), %zu nearly undetermined\n",
                    t, s.views.size(), std::string(StatusName(ours.status)).c_str(), ours.iterations,
                    (ours.c2 - tight.c2) / sigma2, std::string(StatusName(tight.status)).c_str(), tight.iterations,
                    ours.nearly_undetermined.size());
        if (ours.status != Status::kOk) std::printf("     %s\n", ours.message.c_str());
      }
#ifdef EYEINHAND_HAVE_OPENCV
      s.cv_flags = cv::CALIB_RATIONAL_MODEL | (prism ? cv::CALIB_THIN_PRISM_MODEL : 0);
      const CvResult cv = CvCalibrate(s);
      if (cv.ok) {
        t_cv.push_back(MedianSeconds([&] { CvCalibrate(s); }, 3));
        ratio.push_back(t_cv.back() / t_ours.back());
        const double rms_cv = Rms(s, Camera(CameraModelId::kRational, 1280, 960, cv.params), cv.poses);
        cv_above.push_back((NumPoints(s) * rms_cv * rms_cv - tight.c2) / sigma2);
      }
#endif
    }
    auto median = [](auto v) -> double {
      if (v.empty()) return NAN;
      std::sort(v.begin(), v.end());
      const size_t m = v.size() / 2;
      return v.size() % 2 ? static_cast<double>(v[m]) : 0.5 * (v[m - 1] + v[m]);
    };
    std::printf("%-11s %6d/%-2d %9.1f %11d %13.4f %13.1f %14.1f %10.1fx %13.3g\n", prism ? "thin-prism" : "rational",
                converged, kTrials, median(iterations), *std::max_element(iterations.begin(), iterations.end()),
                max_above, median(t_ours) * 1e6, median(t_cv) * 1e6, median(ratio), median(cv_above));
  }
  std::printf("converged = status ok; max_c2_above = the largest C2 of a converged default run above the tight run, "
              "in sigma^2; med_ratio = median over the trials of opencv_us / ours_us (ours with sd); cv_c2_above = "
              "median C2 of OpenCV's result above the tight run, in sigma^2 (inf: a point beyond its fold).\n");
}

void PrintSummary() {
  std::printf("\n== Summary (median thread CPU time of own timing loop, 1 core; 256 points per view, "
              "noise 0.2 px) ==\n");
  std::printf("%-14s %6s %12s %12s %8s %10s %10s %12s %12s\n", "set", "views", "ours_sd_us",
              "opencv_us", "ratio", "rms_ours", "rms_cv", "max_rel_diff", "max_diff/sd");
#ifdef EYEINHAND_HAVE_OPENCV
  struct Compared {
    const Set* set;
    CalibrationResult ours;
    CvResult cv;
  };
  std::vector<Compared> compared;  // the sets both solved, for the second table
#endif
  for (size_t i = 0; i < Sets().size(); ++i) {
    const Set& s = Sets()[i];
    const CalibrationResult ours = Ours(s, true);
    const int reps = s.views.size() > 100 ? 5 : 21;
    const double t_ours = MedianSeconds([&] { Ours(s, true); }, reps);
    std::printf("%-14s %6zu %12.1f", s.name.c_str(), s.views.size(), t_ours * 1e6);
    std::string note = ours.IsUsable() ? "" : "  ours: " + ours.message;
    if (ours.IsUsable() && !ours.nearly_undetermined.empty()) {
      note = "  ours: nearly undetermined:";
      for (const std::string& name : ours.nearly_undetermined) note += " " + name;
    }
#ifdef EYEINHAND_HAVE_OPENCV
    if (s.views.size() > 100) {
      std::printf(" %12s %8s %10.4f%s\n", "-", "-", ours.rms_px, note.c_str());
      continue;
    }
    CvResult cv = CvCalibrate(s);
    if (!cv.ok) {
      std::printf(" %12s %8s %10.4f %10s%s  opencv failed: %s\n", "-", "-", ours.rms_px, "-", note.c_str(),
                  cv.error.c_str());
      continue;
    }
    const double t_cv = MedianSeconds([&] { CvCalibrate(s); }, reps);
    const Camera cv_cam(s.truth.model(), s.truth.width(), s.truth.height(), cv.params);
    std::printf(" %12.1f %7.1fx %10.4f %10.4f", t_cv * 1e6, t_cv / t_ours, ours.rms_px, Rms(s, cv_cam, cv.poses));
    if (ours.IsUsable()) {  // the sd exist
      const ParamDiff d = MaxParamDiff(cv.params, ours.camera.params(), ours.stddev);
      std::printf(" %12.2e %12.2e%s\n", d.rel, d.z, note.c_str());
    } else {
      std::printf(" %12s %12s%s\n", "-", "-", note.c_str());
    }
    compared.push_back({&s, ours, std::move(cv)});
#else
    std::printf("%s  (OpenCV not found)\n", note.c_str());
#endif
  }
  std::printf("ratio = opencv_us / ours_sd_us (> 1: ours faster; ours computes the standard deviations, "
              "OpenCV's call does not); max_rel_diff and max_diff/sd over the free intrinsics; rms of "
              "OpenCV's result recomputed through our projection on the same points.\n");
#ifdef EYEINHAND_HAVE_OPENCV
  std::printf("\n== Same optimum (free intrinsics; rel = largest relative difference, sd = in units of our sd) ==\n");
  std::printf("%-14s %6s %16s %16s %18s %18s\n", "set", "views", "ours_default", "c2_cv-c2_ours",
              "cv_from_ours", "ours_from_cv");
  for (const Compared& c : compared) PrintSameOptimumRow(*c.set, c.ours, c.cv);
  std::printf("Against our result with the statistical stop off (tolerances 1e-15, 1000 iterations): ours_default = "
              "our default stop (0.01 sd); c2_cv-c2_ours = OpenCV's default result's C2 above it (px^2, through our "
              "projection); cv_from_ours = OpenCV started at that optimum (CALIB_USE_INTRINSIC_GUESS, 1000 "
              "iterations); ours_from_cv = ours started at OpenCV's result.\n");
#endif
  PrintRandomRational();
}

}  // namespace

int main(int argc, char** argv) {
  return eyeinhand::bench::RunBenchmarksThenSummary(argc, argv, PrintSummary);
}
