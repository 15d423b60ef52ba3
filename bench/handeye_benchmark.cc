// Hand-eye benchmark: eyeinhand side by side with OpenCV 4.6 cv::calibrateHandEye (its 5 methods)
// in one run.
//
// Part 1, accuracy: random problems (src/handeye/handeye_test_util.h scenes: 10 stations, target
// 500-900 mm from the camera, view rotations up to 40 degrees) under each noise convention:
//   about-camera  robot 0.05 deg / 0.1 mm (flange frame), camera Exp(n) * cam_from_object 0.1 deg / 0.5 mm
//   about-target  the same with the camera rotation about the target origin
//   robot-dom     robot 0.2 deg / 1 mm, camera 0.02 deg / 0.05 mm (about the target)
//   points        robot 0.1 deg / 0.5 mm, 0.3 px on 35 points per image (camera poses from the points)
//   joint-noise   (eye-in-hand) robot noise from 0.02 degree joint noise through a Franka Panda
//                 (SimulateHandEyeJointNoise), camera 0.05 deg / 0.2 mm about the target
// eye-in-hand and eye-to-hand (OpenCV gets inverted robot poses for eye-to-hand, its documented
// use). Printed: median rotation / translation error of X over the trials, per method, and the
// ratio best OpenCV / eyeinhand default ("refine", every noise level estimated).
// Part 2, time (median of repeated calls, CPU time of the thread) for 10, 100, 1,000, 10,000 poses, pose-only,
// about-camera noise; and the points refinement of 10 poses x 54 corners.
//
// Run: handeye_benchmark [trials [max_poses]]   (a plain main(); trials 0: timing only; max_poses:
// the largest pose count timed, default 10000, e.g. 10 under a profiler).
// OpenCV is timed up to 1,000 poses (it solves on all pairs).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "../src/handeye/handeye_test_util.h"
#include "bench_timing.h"
#include "opencv_handeye.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/sim/handeye_sim.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#endif

using namespace eyeinhand;
using namespace eyeinhand::handeye_test;

namespace {

using Solver = std::function<bool(const Scene&, HandEyeMount, Rigid3*)>;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median CPU time of this thread per call (us) over 5 batches of `reps` calls: on a shared machine
// the CPU time is what one free core would take.
template <typename F>
double TimeUs(F&& f, int reps) {
  std::vector<double> t;
  for (int b = 0; b < 5; ++b) {
    const double t0 = bench::ThreadCpuSeconds();
    for (int r = 0; r < reps; ++r) f();
    t.push_back(1e6 * (bench::ThreadCpuSeconds() - t0) / reps);
  }
  return Median(t);
}

Solver Ours(HandEyeMethod m) {
  return [m](const Scene& s, HandEyeMount mount, Rigid3* x) {
    HandEyeOptions o;
    o.method = m;
    o.mount = mount;
    o.detect_outliers = false;
    const bool points = m == HandEyeMethod::kRefine && !s.poses.front().points.empty();
    const HandEyeResult r = CalibrateHandEye(s.poses, o, points ? &s.camera : nullptr);
    *x = r.wrist_from_cam;
    return r.IsUsable();
  };
}

#ifdef EYEINHAND_HAVE_OPENCV
Solver OpenCv(cv::HandEyeCalibrationMethod method) {
  return [method](const Scene& s, HandEyeMount mount, Rigid3* x) {
    return bench::OpenCvHandEye(s.poses, method, mount, x);
  };
}
#endif

struct Entry {
  std::string name;
  Solver solve;
  bool opencv = false;
};

std::vector<Entry> Entries() {
  std::vector<Entry> e = {{"eyeinhand refine", Ours(HandEyeMethod::kRefine)},
                          {"eyeinhand tsai", Ours(HandEyeMethod::kTsai)},
                          {"eyeinhand park", Ours(HandEyeMethod::kParkMartin)},
                          {"eyeinhand daniilidis", Ours(HandEyeMethod::kDaniilidis)},
                          {"eyeinhand shah", Ours(HandEyeMethod::kShah)}};
#ifdef EYEINHAND_HAVE_OPENCV
  for (const auto& m : bench::kOpenCvHandEyeMethods) e.push_back({m.name, OpenCv(m.method), true});
#endif
  return e;
}

struct Setting {
  const char* name;
  NoiseSpec noise;
  bool points;
};

Scene MakeScene(std::mt19937& rng, HandEyeMount mount, int n, bool points) {
  return mount == HandEyeMount::kEyeToHand ? MakeEyeToHandScene(rng, n, 40.0, points)
                                           : MakeViewingScene(rng, n, 40.0, points);
}

// Appends each entry's rotation (deg) and translation errors on `s` (180 deg / 1e9 on failure).
void AddErrors(const std::vector<Entry>& entries, const Scene& s, HandEyeMount mount,
               std::vector<std::vector<double>>* rot, std::vector<std::vector<double>>* tr) {
  for (size_t e = 0; e < entries.size(); ++e) {
    Rigid3 x;
    const bool ok = entries[e].solve(s, mount, &x);
    (*rot)[e].push_back(ok ? RotErrDeg(x, s.wrist_from_cam) : 180.0);
    (*tr)[e].push_back(ok ? TransErr(x, s.wrist_from_cam) : 1e9);
  }
}

// One table row: the median errors per entry, then the best OpenCV method over ours (entry 0).
void PrintRow(const std::string& mount, const char* setting, const std::vector<Entry>& entries,
              const std::vector<std::vector<double>>& rot, const std::vector<std::vector<double>>& tr) {
  std::printf("%-12s %-12s", mount.c_str(), setting);
  double best_rot = 1e9, best_tr = 1e9;
  for (size_t e = 0; e < entries.size(); ++e) {
    std::printf(" %11.4f / %6.3f", Median(rot[e]), Median(tr[e]));
    if (entries[e].opencv) {
      best_rot = std::min(best_rot, Median(rot[e]));
      best_tr = std::min(best_tr, Median(tr[e]));
    }
  }
  if (best_rot < 1e9) std::printf(" %6.2f / %5.2f", best_rot / Median(rot[0]), best_tr / Median(tr[0]));
  std::printf("\n");
}

void Accuracy(int trials) {
  const Setting settings[] = {
      {"about-camera", {0.05, 0.1, 0.1, 0.5, CameraNoise::kAboutCamera}, false},
      {"about-target", {0.05, 0.1, 0.1, 0.5, CameraNoise::kAboutTarget}, false},
      {"robot-dom", {0.2, 1.0, 0.02, 0.05, CameraNoise::kAboutTarget}, false},
      {"points", {0.1, 0.5, 0.0, 0.0, CameraNoise::kAboutTarget}, true},
  };
  const std::vector<Entry> entries = Entries();
  std::printf("part 1: median errors of X over %d trials (deg / mm); ratio = best OpenCV / eyeinhand refine\n",
              trials);
  std::printf("%-12s %-12s", "mount", "noise");
  for (const Entry& e : entries) std::printf(" %20s", e.name.c_str());
  std::printf(" %14s\n", "ratio rot/tr");
  for (HandEyeMount mount : {HandEyeMount::kEyeInHand, HandEyeMount::kEyeToHand}) {
    for (const Setting& st : settings) {
      std::vector<std::vector<double>> rot(entries.size()), tr(entries.size());
      std::mt19937 rng(2024);
      for (int t = 0; t < trials; ++t) {
        Scene s = MakeScene(rng, mount, 10, st.points);
        AddNoise(&s.poses, st.noise, rng);
        if (st.points) {
          AddPixelNoise(&s, 0.3, rng);
          for (HandEyePose& p : s.poses) p.cam_from_object = EstimatePose(s.camera, p.points).cam_from_object;
        }
        AddErrors(entries, s, mount, &rot, &tr);
      }
      PrintRow(std::string(HandEyeMountName(mount)), st.name, entries, rot, tr);
    }
  }
  // Robot noise from the joints: Franka Panda (7 joints) about its ready pose, joints +-20 degrees,
  // joint readings 0.02 degree sd; camera 0.05 deg / 0.2 mm about the target (sim/handeye_sim.h).
  const RobotModel panda = RobotModel::FrankaPanda();
  HandEyeJointNoiseOptions jo;
  jo.q_nominal.resize(7);
  jo.q_nominal << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  std::vector<std::vector<double>> rot(entries.size()), tr(entries.size());
  std::mt19937 rng(2024);
  for (int t = 0; t < trials; ++t) {
    jo.wrist_from_cam = Rigid3(RandomRotation(rng, RadFromDeg(30.0)), Eigen::Vector3d(30, -50, 80));
    const HandEyeSimScene sim = SimulateHandEyeJointNoise(panda, jo, rng);
    Scene s;
    s.wrist_from_cam = sim.wrist_from_cam;
    s.poses = sim.poses;
    AddErrors(entries, s, HandEyeMount::kEyeInHand, &rot, &tr);
  }
  PrintRow("eye-in-hand", "joint-noise", entries, rot, tr);
}

void Timing(int max_poses) {
  std::printf("\npart 2: time per call (us), pose-only, about-camera noise\n");
  std::printf("%8s %14s %14s %14s %14s %14s %14s\n", "poses", "refine", "tsai", "park", "shah", "opencv TSAI",
              "opencv PARK");
  const NoiseSpec noise{0.05, 0.1, 0.1, 0.5, CameraNoise::kAboutCamera};
  for (int n : {10, 100, 1000, 10000}) {
    if (n > max_poses) break;
    std::mt19937 rng(7);
    Scene s = MakeViewingScene(rng, n, 40.0, false);
    AddNoise(&s.poses, noise, rng);
    const int reps = n <= 10 ? 200 : n <= 100 ? 20 : n <= 1000 ? 3 : 1;
    Rigid3 x;
    std::printf("%8d", n);
    for (HandEyeMethod m : {HandEyeMethod::kRefine, HandEyeMethod::kTsai, HandEyeMethod::kParkMartin,
                            HandEyeMethod::kShah}) {
      const Solver f = Ours(m);
      std::printf(" %14.1f", TimeUs([&] { f(s, HandEyeMount::kEyeInHand, &x); }, reps));
    }
#ifdef EYEINHAND_HAVE_OPENCV
    // OpenCV forms all n (n - 1) / 2 pairs: 10,000 poses are 5e7 pairs, not timed.
    for (cv::HandEyeCalibrationMethod m : {cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK}) {
      const Solver f = OpenCv(m);
      if (n > 1000)
        std::printf(" %14s", "(n^2 pairs)");
      else
        std::printf(" %14.1f", TimeUs([&] { f(s, HandEyeMount::kEyeInHand, &x); }, n <= 100 ? reps : 1));
    }
#endif
    std::printf("\n");
  }
}

// Points: 10 poses x 54 corners (a 9 x 6 grid, pitch 25).
void TimingPoints() {
  std::mt19937 rng(8);
  Scene s = MakeViewingScene(rng, 10, 35.0, false);
  for (HandEyePose& p : s.poses) {
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 6; ++j) {
        const Eigen::Vector3d xo(25.0 * (i - 4), 25.0 * (j - 2.5), 0.0);
        Eigen::Vector2d px;
        s.camera.Project(*p.cam_from_object * xo, &px);
        p.points.push_back({xo, px});
      }
  }
  AddNoise(&s.poses, {0.1, 0.5, 0.0, 0.0, CameraNoise::kAboutTarget}, rng);
  AddPixelNoise(&s, 0.3, rng);
  for (HandEyePose& p : s.poses) p.cam_from_object = EstimatePose(s.camera, p.points).cam_from_object;
  Rigid3 x;
  const Solver f = Ours(HandEyeMethod::kRefine);
  std::printf("points refinement, 10 poses x 54 corners (errors in variables, variances estimated): %.1f us\n",
              TimeUs([&] { f(s, HandEyeMount::kEyeInHand, &x); }, 20));
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 100;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
#ifndef EYEINHAND_HAVE_OPENCV
  std::printf("(OpenCV not found: eyeinhand only)\n");
#endif
  if (trials > 0) Accuracy(trials);
  Timing(argc > 2 ? std::atoi(argv[2]) : 10000);
  TimingPoints();
  return 0;
}
