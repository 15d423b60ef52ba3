// Chessboard corners: eyeinhand::DetectChessboard against OpenCV's cv::findChessboardCorners +
// cv::cornerSubPix and cv::findChessboardCornersSB (CALIB_CB_ACCURACY) on identical images, one
// thread.
//
//   build/bench/chessboard_benchmark                      timed benchmarks (640x480, 1280x1024)
//   build/bench/chessboard_benchmark --study [--ours-only] accuracy sweep on rendered boards
//   build/bench/chessboard_benchmark --real DIR PATTERN ROWS COLS SQUARE
//                                                         boards found on a real image set and the
//                                                         calibration RMS from each method's corners
//
// Rendered scenes (image/render.h, exact area coverage): a 9 x 6 inner-corner board, square 25 mm,
// OpenCV camera (f = 0.95 width), every combination of blur sigma {0, 0.75, 1.5} px, noise sigma
// {0, 2, 5} grey levels, tilt {0, 30, 55} degrees (with a yaw of tilt/3 and a roll of 10 degrees)
// and k1 {0, -0.15, -0.3}; images whose corners are not all inside are skipped. Error: per image
// RMS distance of the corners to the true projections (OpenCV's corners are matched to the nearest
// true corner, ours by their labels, which are checked), then the median over the images found.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "opencv_image.h"
#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/image/render.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

using namespace eyeinhand;

struct SceneDef {
  double blur, noise, tilt, k1;
  int width, height;
};

const ChessboardTarget kBoard{6, 9, 25.0};

Camera SceneCamera(const SceneDef& s) {
  return Camera::OpenCv({.fx = 0.95 * s.width, .fy = 0.95 * s.width, .cx = 0.5 * s.width - 3.3,
                         .cy = 0.5 * s.height + 2.1, .k1 = s.k1, .width = s.width,
                         .height = s.height});
}

Rigid3 ScenePose(const SceneDef& s, double distance) {
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Vector3d centre(0.5 * (kBoard.cols - 1) * kBoard.square, 0.5 * (kBoard.rows - 1) * kBoard.square, 0);
  const Eigen::Matrix3d R =
      Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, 10 * d2r), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(0, s.tilt / 3 * d2r, 0), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(s.tilt * d2r, 0, 0), Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, distance) - R * centre);
}

ChessboardRenderResult RenderScene(const SceneDef& s, uint64_t seed) {
  RenderOptions o;
  o.background = 0.85;
  o.disk = 0.12;
  o.blur_sigma_px = s.blur;
  o.noise_sigma = s.noise;
  o.seed = seed;
  // Board about 60 % of the image width.
  const double distance = 0.95 * s.width * (kBoard.cols + 1) * kBoard.square / (0.6 * s.width);
  return RenderChessboard(SceneCamera(s), ScenePose(s, distance), kBoard, o);
}

double OursRms(const ChessboardDetection& d, const ChessboardRenderResult& r, bool* labels_ok) {
  double s2 = 0;
  *labels_ok = d.corners.size() == r.corners.size();
  for (const auto& c : d.corners) {
    const auto& t = r.corners[c.row * kBoard.cols + c.col];
    const double e2 = (c.px - t.px).squaredNorm();
    if (e2 > 1.0) *labels_ok = false;
    s2 += e2;
  }
  return std::sqrt(s2 / std::max<size_t>(1, d.corners.size()));
}

template <class F>
double MedianMs(int reps, F&& f) {
  std::vector<double> t;
  for (int k = 0; k < reps; ++k) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

#ifdef EYEINHAND_HAVE_OPENCV

GrayImage FromMat(const cv::Mat& m) {
  GrayImage g(m.cols, m.rows, 255);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) g(x, y) = m.at<uint8_t>(y, x);
  return g;
}

const cv::Size kPattern(kBoard.cols, kBoard.rows);

bool OpenCvClassic(const cv::Mat& m, std::vector<cv::Point2f>* c, cv::Size pattern = kPattern) {
  if (!cv::findChessboardCorners(m, pattern, *c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(m, *c, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
  return true;
}

bool OpenCvSB(const cv::Mat& m, std::vector<cv::Point2f>* c, cv::Size pattern = kPattern) {
  return cv::findChessboardCornersSB(m, pattern, *c, cv::CALIB_CB_ACCURACY);
}

// RMS to the nearest true corner.
double NearestRms(const std::vector<cv::Point2f>& c, const ChessboardRenderResult& r) {
  double s2 = 0;
  for (const auto& p : c) {
    double best = 1e30;
    for (const auto& t : r.corners) best = std::min(best, (Eigen::Vector2d(p.x, p.y) - t.px).squaredNorm());
    s2 += best;
  }
  return std::sqrt(s2 / std::max<size_t>(1, c.size()));
}
#endif

int Study(bool ours_only) {
#ifdef EYEINHAND_HAVE_OPENCV
  cv::setNumThreads(1);
#endif
  std::vector<SceneDef> defs;
  for (double blur : {0.0, 0.75, 1.5})
    for (double noise : {0.0, 2.0, 5.0})
      for (double tilt : {0.0, 30.0, 55.0})
        for (double k1 : {0.0, -0.15, -0.3}) defs.push_back({blur, noise, tilt, k1, 640, 480});
  struct Acc {
    std::vector<double> rms, ms;
    int found = 0, labels_ok = 0;
  } ours, classic, sb;
  int n = 0, skipped = 0;
  std::printf("%5s %5s %5s %6s | %8s %8s %8s | %6s %6s %6s (ms)\n", "blur", "noise", "tilt", "k1", "ours", "classic", "SB",
              "ours", "classic", "SB");
  for (size_t k = 0; k < defs.size(); ++k) {
    const SceneDef& s = defs[k];
    const auto r = RenderScene(s, 100 + k);
    bool all_inside = r.IsUsable();
    for (const auto& c : r.corners) all_inside = all_inside && c.inside;
    if (!all_inside) {
      ++skipped;
      continue;
    }
    ++n;
    ChessboardDetection d;
    const double t_ours = MedianMs(5, [&] { d = DetectChessboard(r.image, kBoard); });
    double e_ours = NAN, e_cl = NAN, e_sb = NAN;
    if (d.IsUsable()) {
      bool ok = false;
      e_ours = OursRms(d, r, &ok);
      ++ours.found;
      ours.labels_ok += ok;
      ours.rms.push_back(e_ours);
    }
    ours.ms.push_back(t_ours);
    double t_cl = NAN, t_sb = NAN;
#ifdef EYEINHAND_HAVE_OPENCV
    if (!ours_only) {
      const cv::Mat m = bench::ToMat(r.image);
      std::vector<cv::Point2f> c1, c2;
      bool f1 = false, f2 = false;
      t_cl = MedianMs(3, [&] { f1 = OpenCvClassic(m, &c1); });
      t_sb = MedianMs(1, [&] { f2 = OpenCvSB(m, &c2); });
      if (f1 && c1.size() == r.corners.size()) {
        e_cl = NearestRms(c1, r);
        ++classic.found;
        classic.rms.push_back(e_cl);
      }
      if (f2 && c2.size() == r.corners.size()) {
        e_sb = NearestRms(c2, r);
        ++sb.found;
        sb.rms.push_back(e_sb);
      }
      classic.ms.push_back(t_cl);
      sb.ms.push_back(t_sb);
    }
#endif
    std::printf("%5.2f %5.1f %5.0f %6.2f | %8.4f %8.4f %8.4f | %6.2f %6.2f %6.1f%s\n", s.blur, s.noise, s.tilt, s.k1, e_ours,
                e_cl, e_sb, t_ours, t_cl, t_sb, d.IsUsable() ? "" : ("  ours: " + d.message).c_str());
  }
  std::printf("\n%d images (%d skipped: corners outside the image)\n", n, skipped);
  std::printf("%-28s %8s %8s %10s %10s\n", "method", "found", "labels", "median RMS", "median ms");
  std::printf("%-28s %5d/%-2d %5d    %10.4f %10.2f\n", "eyeinhand", ours.found, n, ours.labels_ok, Median(ours.rms), Median(ours.ms));
  std::printf("%-28s %5d/%-2d %8s %10.4f %10.2f\n", "findChessboardCorners+subpix", classic.found, n, "-", Median(classic.rms),
              Median(classic.ms));
  std::printf("%-28s %5d/%-2d %8s %10.4f %10.2f\n", "findChessboardCornersSB(ACC)", sb.found, n, "-", Median(sb.rms), Median(sb.ms));
  // On the images every method found.
  return 0;
}

#ifdef EYEINHAND_HAVE_OPENCV
int Real(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: --real DIR PATTERN ROWS COLS SQUARE (PATTERN: a glob like '*.jpg')\n");
    return 2;
  }
  cv::setNumThreads(1);
  const std::string dir = argv[2], pattern = argv[3];
  const ChessboardTarget t{std::atoi(argv[4]), std::atoi(argv[5]), std::atof(argv[6])};
  std::vector<cv::String> files;
  cv::glob(dir + "/" + pattern, files, false);
  std::sort(files.begin(), files.end());
  const cv::Size pat(t.cols, t.rows);
  std::vector<cv::Point3f> obj;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) obj.emplace_back(c * t.square, r * t.square, 0.f);
  std::vector<std::vector<cv::Point3f>> o_ours, o_cl, o_sb, o_both;
  std::vector<std::vector<cv::Point2f>> i_ours, i_cl, i_sb, b_ours, b_cl;
  cv::Size size;
  int n_ours = 0, n_cl = 0, n_sb = 0;
  std::vector<double> ms_ours, ms_cl, ms_sb;
  for (const auto& f : files) {
    const cv::Mat m = cv::imread(f, cv::IMREAD_GRAYSCALE);
    if (m.empty()) continue;
    size = m.size();
    const GrayImage g = FromMat(m);
    ChessboardDetection d;
    ms_ours.push_back(MedianMs(3, [&] { d = DetectChessboard(g, t); }));
    std::vector<cv::Point2f> c1, c2, co;
    bool f1 = false, f2 = false;
    ms_cl.push_back(MedianMs(1, [&] { f1 = OpenCvClassic(m, &c1, pat); }));
    ms_sb.push_back(MedianMs(1, [&] { f2 = OpenCvSB(m, &c2, pat); }));
    if (d.IsUsable()) {
      ++n_ours;
      for (const auto& c : d.corners) co.emplace_back(c.px.x(), c.px.y());
      o_ours.push_back(obj);
      i_ours.push_back(co);
    }
    if (f1) {
      ++n_cl;
      o_cl.push_back(obj);
      i_cl.push_back(c1);
    }
    if (f2) {
      ++n_sb;
      o_sb.push_back(obj);
      i_sb.push_back(c2);
    }
    if (d.IsUsable() && f1) {
      o_both.push_back(obj);
      b_ours.push_back(co);
      b_cl.push_back(c1);
    }
    std::printf("%-60s ours %-5s (%.2f ms, median sd %.3f px%s)  classic %-5s (%.1f ms)  SB %-5s (%.1f ms)%s%s\n", f.c_str(),
                d.IsUsable() ? "found" : "no", ms_ours.back(), d.median_sd_px, d.ambiguous ? ", ambiguous" : "",
                f1 ? "found" : "no", ms_cl.back(), f2 ? "found" : "no", ms_sb.back(), d.IsUsable() ? "" : "  ",
                d.IsUsable() ? "" : d.message.c_str());
  }
  auto calib = [&](const std::vector<std::vector<cv::Point3f>>& o, const std::vector<std::vector<cv::Point2f>>& i) {
    if (o.size() < 3) return static_cast<double>(NAN);
    cv::Mat K, D;
    std::vector<cv::Mat> rv, tv;
    return cv::calibrateCamera(o, i, size, K, D, rv, tv);
  };
  std::printf("\nboards found: ours %d/%zu, classic %d/%zu, SB %d/%zu; median ms: ours %.2f, classic %.1f, SB %.1f\n", n_ours,
              files.size(), n_cl, files.size(), n_sb, files.size(), Median(ms_ours), Median(ms_cl), Median(ms_sb));
  std::printf("cv::calibrateCamera RMS (k1 k2 p1 p2 k3): ours %.4f px (%zu views), classic %.4f px (%zu), SB %.4f px (%zu)\n",
              calib(o_ours, i_ours), i_ours.size(), calib(o_cl, i_cl), i_cl.size(), calib(o_sb, i_sb), i_sb.size());
  std::printf("same views (both found, %zu): ours %.4f px, classic %.4f px\n", b_ours.size(), calib(o_both, b_ours),
              calib(o_both, b_cl));
  return 0;
}
#endif

// Timed benchmarks.
const ChessboardRenderResult& Timed(int width) {
  static const ChessboardRenderResult a = RenderScene({0.75, 2.0, 30.0, -0.15, 640, 480}, 7);
  static const ChessboardRenderResult b = RenderScene({0.75, 2.0, 30.0, -0.15, 1280, 1024}, 7);
  return width == 640 ? a : b;
}

void BM_Ours(benchmark::State& st) {
  const auto& r = Timed(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    auto d = DetectChessboard(r.image, kBoard);
    if (!d.IsUsable()) st.SkipWithError(d.message.c_str());
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_Ours)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

#ifdef EYEINHAND_HAVE_OPENCV
void BM_OpenCvClassicSubPix(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Mat m = bench::ToMat(Timed(static_cast<int>(st.range(0))).image);
  for (auto _ : st) {
    std::vector<cv::Point2f> c;
    if (!OpenCvClassic(m, &c)) st.SkipWithError("not found");
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_OpenCvClassicSubPix)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

void BM_OpenCvSBAccuracy(benchmark::State& st) {
  cv::setNumThreads(1);
  const cv::Mat m = bench::ToMat(Timed(static_cast<int>(st.range(0))).image);
  for (auto _ : st) {
    std::vector<cv::Point2f> c;
    if (!OpenCvSB(m, &c)) st.SkipWithError("not found");
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_OpenCvSBAccuracy)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--study") == 0)
    return Study(argc > 2 && std::strcmp(argv[2], "--ours-only") == 0);
#ifdef EYEINHAND_HAVE_OPENCV
  if (argc > 1 && std::strcmp(argv[1], "--real") == 0) return Real(argc, argv);
#endif
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
