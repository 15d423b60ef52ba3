// Disk detection speed and accuracy: eyeinhand::DetectDiskGrid against OpenCV's
// cv::findCirclesGrid (symmetric grid, default SimpleBlobDetector) on the same rendered images,
// side by side in one run.
//
//   build/bench/image_benchmark [--benchmark_filter=...]
//
// Scenes: 1280 x 1024, 8-bit, 6 x 8 disks (pitch 20 mm, radius 6 mm, ~14-20 px radius in the image),
// OpenCV camera with barrel distortion (k1 = -0.1), three target poses (tilt/yaw/roll), sensor noise
// sigma 0 and 2 grey levels. After the timed benchmarks the program prints, per scene, the RMS
// distance of each method's points to the true projected disk centres (eyeinhand raw and with the
// bias correction of detect/centroid_bias.h using the true model), the median time of each method
// over 200 runs and the speed ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "bench_main.h"
#include "opencv_image.h"
#include "eyeinhand/detect/centroid_bias.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/disk_projection.h"
#include "eyeinhand/image/render.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

using namespace eyeinhand;

struct Scene {
  const char* name;
  Camera camera;
  Rigid3 pose;
  DiskGridTarget target;
  RenderResult render;
};

Rigid3 Pose(const DiskGridTarget& t, double tilt, double yaw, double roll, double distance) {
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Vector3d centre(3.5 * t.pitch, 2.5 * t.pitch, 0.0);
  const Eigen::Matrix3d R = Rigid3::FromRotationVector({0, 0, roll * d2r}, Eigen::Vector3d::Zero()).rotation *
                            Rigid3::FromRotationVector({0, yaw * d2r, 0}, Eigen::Vector3d::Zero()).rotation *
                            Rigid3::FromRotationVector({tilt * d2r, 0, 0}, Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, distance) - R * centre);
}

std::vector<Scene>& Scenes() {
  static std::vector<Scene> scenes = [] {
    std::vector<Scene> s;
    DiskGridTarget t;
    t.pitch = 20.0;
    t.radius = 6.0;
    const Camera cam = Camera::OpenCv({.fx = 1500, .fy = 1500, .cx = 640, .cy = 512, .k1 = -0.1,
                                       .width = 1280, .height = 1024});
    struct Def {
      const char* name;
      double tilt, yaw, roll, noise;
    };
    for (const Def& d : {Def{"frontal", 0, 0, 0, 0}, Def{"tilted", 35, 20, 15, 0}, Def{"tilted_noise2", 35, 20, 15, 2},
                         Def{"steep_noise2", 55, -10, 40, 2}}) {
      RenderOptions ro;
      ro.noise_sigma = d.noise;
      ro.seed = 11;
      const Rigid3 pose = Pose(t, d.tilt, d.yaw, d.roll, 450);
      s.push_back({d.name, cam, pose, t, RenderTarget(cam, pose, t, 0, ro)});
    }
    return s;
  }();
  return scenes;
}

void BM_DetectDiskGrid(benchmark::State& state) {
  const Scene& s = Scenes()[state.range(0)];
  int found = 0;
  for (auto _ : state) {
    const DiskGridDetection d = DetectDiskGrid(s.render.image, 6, 8);
    found = d.num_found;
    benchmark::DoNotOptimize(d.grid.data());
  }
  state.counters["found"] = found;
  state.SetLabel(s.name);
}
BENCHMARK(BM_DetectDiskGrid)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

#ifdef EYEINHAND_HAVE_OPENCV

void BM_OpenCvFindCirclesGrid(benchmark::State& state) {
  const Scene& s = Scenes()[state.range(0)];
  const cv::Mat m = bench::ToMat(s.render.image);
  bool ok = false;
  for (auto _ : state) {
    std::vector<cv::Point2f> centres;
    ok = cv::findCirclesGrid(m, cv::Size(8, 6), centres, cv::CALIB_CB_SYMMETRIC_GRID);
    benchmark::DoNotOptimize(centres.data());
  }
  state.counters["found"] = ok ? 48 : 0;
  state.SetLabel(s.name);
}
BENCHMARK(BM_OpenCvFindCirclesGrid)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
#endif

template <typename F>
double MedianMs(F&& f, int runs = 200) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + runs / 2, t.end());
  return t[runs / 2];
}

void PrintComparison() {
  std::printf("\nRMS px to the true projected centres (and, in parentheses, to the area centroids = each\n"
              "detector's own error without the perspective bias); median ms of 200 / 50 runs\n");
  std::printf("%-14s %6s %18s %12s %18s %10s %10s %8s\n", "scene", "found", "ours_raw_px", "ours_corr_px",
              "opencv_px", "ours_ms", "opencv_ms", "speedup");
  for (const Scene& s : Scenes()) {
    const DiskGridDetection d = DetectDiskGrid(s.render.image, 6, 8);
    double s2 = 0, s2c = 0, s2a = 0;
    int n = 0;
    for (const GridDisk& g : d.grid) {
      if (!g.found) continue;
      const RenderedDisk& t = s.render.disks[g.row * 8 + g.col];
      const ProjectedDisk pd = ProjectDisk(s.camera, s.pose, t.object, s.target.radius);
      s2 += (g.image - t.centre_px).squaredNorm();
      s2c += (g.image - pd.bias_px() - t.centre_px).squaredNorm();
      s2a += (g.image - t.centroid_px).squaredNorm();
      ++n;
    }
    const double ours_ms = MedianMs([&] { benchmark::DoNotOptimize(DetectDiskGrid(s.render.image, 6, 8).num_found); });
    double cv_rms = NAN, cv_ms = NAN, cv_rms_a = NAN;
    int cv_found = 0;
#ifdef EYEINHAND_HAVE_OPENCV
    const cv::Mat m = bench::ToMat(s.render.image);
    std::vector<cv::Point2f> c;
    if (cv::findCirclesGrid(m, cv::Size(8, 6), c, cv::CALIB_CB_SYMMETRIC_GRID) && c.size() == 48) {
      cv_found = 48;
      // OpenCV's order depends on the grid's orientation (and the 180-degree symmetry): compare each
      // point with the nearest true centre (the disks are > 40 px apart, so this is the right one).
      double s2cv = 0, s2cva = 0;
      for (const auto& q : c) {
        double best = 1e300;
        const RenderedDisk* nearest = nullptr;
        for (const RenderedDisk& t : s.render.disks) {
          const double e = (Eigen::Vector2d(q.x, q.y) - t.centre_px).squaredNorm();
          if (e < best) {
            best = e;
            nearest = &t;
          }
        }
        s2cv += best;
        s2cva += (Eigen::Vector2d(q.x, q.y) - nearest->centroid_px).squaredNorm();
      }
      cv_rms = std::sqrt(s2cv / 48);
      cv_rms_a = std::sqrt(s2cva / 48);
    }
    cv_ms = MedianMs([&] {
      std::vector<cv::Point2f> cc;
      cv::findCirclesGrid(m, cv::Size(8, 6), cc, cv::CALIB_CB_SYMMETRIC_GRID);
    }, 50);
#endif
    std::printf("%-14s %2d/%-3d %8.4f (%.4f) %12.4f %8.4f (%.4f) %10.3f %10.3f %7.1fx  (opencv found %d)\n", s.name,
                n, 48, std::sqrt(s2 / n), std::sqrt(s2a / n), std::sqrt(s2c / n), cv_rms, cv_rms_a, ours_ms, cv_ms,
                cv_ms / ours_ms, cv_found);
  }
}

}  // namespace

int main(int argc, char** argv) {
  return eyeinhand::bench::RunBenchmarksThenSummary(argc, argv, PrintComparison);
}
