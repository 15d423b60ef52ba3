// AprilGrid corners: eyeinhand::DetectAprilGrid (apriltag + our edge-model refinement), apriltag's own
// corners (refine = false), and OpenCV 4.6's cv::aruco::detectMarkers with DICT_APRILTAG_36h11
// (corner refinement SUBPIX, and APRILTAG) on the same rendered images, single thread, side by side.
//
//   build/bench/aprilgrid_benchmark [--benchmark_filter=...]
//
// Scenes: 640 x 480, 8-bit, Kalibr grid 6 x 6 of 30 mm tags (spacing 0.3) at 0.45 m (tags ~50 px),
// f = 800 px, tilts 0 / 30 / 50 degrees, blur sigma 0 / 1 px, noise sd 2 grey levels, and one scene
// with barrel distortion k1 = -0.3. After the timed benchmarks the program prints per scene each
// method's corners found and RMS distance to the projected truth. aruco's corner order differs from
// apriltag's: each aruco marker is matched to its tag's truth under the best of the 8 corner
// orderings (4 rotations x 2 directions; generous to aruco).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "opencv_image.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/image/aprilgrid_detector.h"
#include "eyeinhand/image/render_aprilgrid.h"

#ifdef EYEINHAND_HAVE_OPENCV_ARUCO
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

using namespace eyeinhand;

struct Scene {
  std::string name;
  AprilGridTarget target{6, 6, 0.03, 0.3};
  AprilGridRenderResult render;
};

std::vector<Scene>& Scenes() {
  static std::vector<Scene> scenes = [] {
    std::vector<Scene> out;
    struct Def {
      double tilt, blur, k1;
    };
    for (const Def& d : {Def{0, 0, 0}, Def{0, 1, 0}, Def{30, 0, 0}, Def{30, 1, 0}, Def{50, 0, 0}, Def{50, 1, 0},
                         Def{20, 0.7, -0.3}}) {
      Scene s;
      char name[64];
      std::snprintf(name, sizeof(name), "tilt%02.0f_blur%.1f_k1%+.1f", d.tilt, d.blur, d.k1);
      s.name = name;
      const Camera cam = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .k1 = d.k1,
                                         .width = 640, .height = 480});
      const double width = 6 * 0.03 + 5 * 0.009;
      const Eigen::Matrix3d frontal = Eigen::Vector3d(1, -1, -1).asDiagonal();
      Rigid3 pose;
      pose.rotation = RotationFromAxisAngle(Eigen::Vector3d(1, 0.4, 0).normalized(), d.tilt * M_PI / 180) * frontal;
      pose.translation = Eigen::Vector3d(0, 0, 0.45) - pose.rotation * Eigen::Vector3d(0.5 * width, 0.5 * width, 0);
      RenderOptions ro;
      ro.background = 0.85;
      ro.disk = 0.1;
      ro.blur_sigma_px = d.blur;
      ro.noise_sigma = 2.0;
      s.render = RenderAprilGrid(cam, pose, s.target, ro);
      out.push_back(std::move(s));
    }
    return out;
  }();
  return scenes;
}

struct Score {
  int found = 0;
  double rms = 0;
};

Score ScoreOurs(const Scene& s, bool refine) {
  AprilGridDetectorOptions o;
  o.refine = refine;
  const AprilGridDetection d = DetectAprilGrid(s.render.image, s.target, o);
  Score r;
  for (const AprilGridCorner& c : d.corners) {
    r.rms += (c.pixel - s.render.corner_px[c.index]).squaredNorm();
    ++r.found;
  }
  r.rms = r.found ? std::sqrt(r.rms / r.found) : NAN;
  return r;
}

void BM_Ours_AprilGrid(benchmark::State& state) {
  const Scene& s = Scenes()[state.range(0)];
  for (auto _ : state) benchmark::DoNotOptimize(DetectAprilGrid(s.render.image, s.target));
  state.SetLabel(s.name);
}
BENCHMARK(BM_Ours_AprilGrid)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

void BM_Apriltag_Unrefined(benchmark::State& state) {
  const Scene& s = Scenes()[state.range(0)];
  AprilGridDetectorOptions o;
  o.refine = false;
  for (auto _ : state) benchmark::DoNotOptimize(DetectAprilGrid(s.render.image, s.target, o));
  state.SetLabel(s.name);
}
BENCHMARK(BM_Apriltag_Unrefined)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

#ifdef EYEINHAND_HAVE_OPENCV_ARUCO

Score ScoreAruco(const Scene& s, int refinement) {
  const cv::Mat m = bench::ToMat(s.render.image);
  cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::Ptr<cv::aruco::DetectorParameters> p = cv::aruco::DetectorParameters::create();
  p->cornerRefinementMethod = refinement;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(m, dict, corners, ids, p);
  Score r;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0 || ids[i] >= s.target.NumTags()) continue;
    double best = 1e300;
    for (int dir : {1, 3})  // aruco's corners run clockwise on screen, apriltag's counter-clockwise
      for (int rot = 0; rot < 4; ++rot) {
        double e = 0;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d t = s.render.corner_px[s.target.CornerIndex(ids[i], k)];
          const cv::Point2f& c = corners[i][(rot + dir * k) % 4];
          e += (Eigen::Vector2d(c.x, c.y) - t).squaredNorm();
        }
        best = std::min(best, e);
      }
    r.rms += best;
    r.found += 4;
  }
  r.rms = r.found ? std::sqrt(r.rms / r.found) : NAN;
  return r;
}

void BM_OpenCv_Aruco36h11(benchmark::State& state) {
  const Scene& s = Scenes()[state.range(0)];
  const cv::Mat m = bench::ToMat(s.render.image);
  cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::Ptr<cv::aruco::DetectorParameters> p = cv::aruco::DetectorParameters::create();
  p->cornerRefinementMethod = static_cast<int>(state.range(1));
  for (auto _ : state) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(m, dict, corners, ids, p);
    benchmark::DoNotOptimize(corners);
  }
  state.SetLabel(s.name + (state.range(1) == cv::aruco::CORNER_REFINE_SUBPIX ? " subpix" : " apriltag"));
}
BENCHMARK(BM_OpenCv_Aruco36h11)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 6, 1),
                   {cv::aruco::CORNER_REFINE_SUBPIX, cv::aruco::CORNER_REFINE_APRILTAG}})
    ->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
#ifdef EYEINHAND_HAVE_OPENCV_ARUCO
  cv::setNumThreads(1);
#endif
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  std::printf("\nCorner RMS to truth (px), corners found of 144:\n%-24s %16s %16s", "scene", "ours", "apriltag");
#ifdef EYEINHAND_HAVE_OPENCV_ARUCO
  std::printf(" %16s %16s", "aruco subpix", "aruco apriltag");
#endif
  std::printf("\n");
  for (const Scene& s : Scenes()) {
    const Score a = ScoreOurs(s, true), b = ScoreOurs(s, false);
    std::printf("%-24s %9.4f (%3d) %9.4f (%3d)", s.name.c_str(), a.rms, a.found, b.rms, b.found);
#ifdef EYEINHAND_HAVE_OPENCV_ARUCO
    const Score c = ScoreAruco(s, cv::aruco::CORNER_REFINE_SUBPIX), d = ScoreAruco(s, cv::aruco::CORNER_REFINE_APRILTAG);
    std::printf(" %9.4f (%3d) %9.4f (%3d)", c.rms, c.found, d.rms, d.found);
#endif
    std::printf("\n");
  }
  benchmark::Shutdown();
  return 0;
}
