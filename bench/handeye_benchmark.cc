// Hand-eye benchmark: eyeinhand's solvers side by side with OpenCV 4.6 cv::calibrateHandEye (all 5
// methods) and cv::calibrateRobotWorldHandEye (both methods) on identical synthetic data.
//
// Data (eyeinhand::SimulateHandEye, kGeneral): 10 poses, each rotated from the previous one by a
// uniform angle in [10, 40] (resp. [60, 90]) degrees about a random axis; wrist positions in a 400 mm
// box; noise robot 0.05 deg / 0.1 mm (base frame), camera 0.1 deg / 0.5 mm (camera frame), Gaussian
// sd per component. 200 trials per setting. Printed: median rotation / translation error of
// wrist_from_cam, failures (rotation error > 1 degree), median time per call, and the ratios.
//
// Run: handeye_benchmark [trials]   (a plain main(); Google Benchmark is linked but not needed)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/sim/handeye_sim.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#endif

using namespace eyeinhand;

namespace {

constexpr double kRobotRotDeg = 0.05, kRobotTrans = 0.1, kCamRotDeg = 0.1, kCamTrans = 0.5;

using Solver = std::function<bool(const std::vector<HandEyePose>&, Rigid3*)>;

struct Stats {
  std::vector<double> rot, trans, time_us;
  int failures = 0;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <typename F>
double TimeUs(F&& f) {
  // Median of 5 batches of repeated calls.
  std::vector<double> t;
  for (int b = 0; b < 5; ++b) {
    const int reps = 20;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) f();
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / reps);
  }
  return Median(t);
}

Solver Ours(HandEyeMethod m) {
  return [m](const std::vector<HandEyePose>& poses, Rigid3* x) {
    HandEyeOptions o;
    o.method = m;
    o.detect_outliers = false;
    o.robot_rotation_sd_deg = kRobotRotDeg;
    o.robot_translation_sd = kRobotTrans;
    o.camera_rotation_sd_deg = kCamRotDeg;
    o.camera_translation_sd = kCamTrans;
    HandEyeResult r;
    switch (m) {
      case HandEyeMethod::kTsai: r = SolveTsaiLenz(poses, o); break;
      case HandEyeMethod::kParkMartin: r = SolveParkMartin(poses, o); break;
      case HandEyeMethod::kDaniilidis: r = SolveDaniilidis(poses, o); break;
      case HandEyeMethod::kShah: r = SolveShah(poses, o); break;
      default: r = CalibrateHandEye(poses, o); break;
    }
    *x = r.wrist_from_cam;
    return r.IsUsable();
  };
}

#ifdef EYEINHAND_HAVE_OPENCV
cv::Mat ToCv(const Eigen::Matrix3d& r) {
  cv::Mat m;
  cv::eigen2cv(r, m);
  return m;
}
cv::Mat ToCv(const Eigen::Vector3d& t) {
  cv::Mat m;
  cv::eigen2cv(t, m);
  return m;
}
Rigid3 FromCv(const cv::Mat& r, const cv::Mat& t) {
  Eigen::Matrix3d rr;
  Eigen::Vector3d tt;
  cv::cv2eigen(r, rr);
  cv::cv2eigen(t, tt);
  return Rigid3(rr, tt);
}

Solver OpenCvHandEye(cv::HandEyeCalibrationMethod method) {
  return [method](const std::vector<HandEyePose>& poses, Rigid3* x) {
    std::vector<cv::Mat> rg, tg, rc, tc;
    for (const HandEyePose& p : poses) {
      rg.push_back(ToCv(p.base_from_wrist.rotation));  // gripper2base
      tg.push_back(ToCv(p.base_from_wrist.translation));
      rc.push_back(ToCv(p.cam_from_object->rotation));  // target2cam
      tc.push_back(ToCv(p.cam_from_object->translation));
    }
    cv::Mat r, t;
    try {
      cv::calibrateHandEye(rg, tg, rc, tc, r, t, method);
    } catch (const cv::Exception&) {
      return false;
    }
    *x = FromCv(r, t);  // cam2gripper = wrist_from_cam
    return IsRigid(x->rotation, 1e-6) && x->translation.allFinite();
  };
}

Solver OpenCvRobotWorld(cv::RobotWorldHandEyeCalibrationMethod method) {
  return [method](const std::vector<HandEyePose>& poses, Rigid3* x) {
    std::vector<cv::Mat> rw, tw, rb, tb;
    for (const HandEyePose& p : poses) {
      rw.push_back(ToCv(p.cam_from_object->rotation));  // world2cam, world = target
      tw.push_back(ToCv(p.cam_from_object->translation));
      const Rigid3 wrist_from_base = p.base_from_wrist.Inverse();  // base2gripper
      rb.push_back(ToCv(wrist_from_base.rotation));
      tb.push_back(ToCv(wrist_from_base.translation));
    }
    cv::Mat r_bw, t_bw, r_gc, t_gc;
    try {
      cv::calibrateRobotWorldHandEye(rw, tw, rb, tb, r_bw, t_bw, r_gc, t_gc, method);
    } catch (const cv::Exception&) {
      return false;
    }
    *x = FromCv(r_gc, t_gc).Inverse();  // gripper2cam = cam_from_wrist
    return IsRigid(x->rotation, 1e-6) && x->translation.allFinite();
  };
}
#endif

struct Entry {
  std::string name;
  Solver solve;
};

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 200;
  std::vector<Entry> entries = {
      {"eyeinhand tsai", Ours(HandEyeMethod::kTsai)},
      {"eyeinhand park", Ours(HandEyeMethod::kParkMartin)},
      {"eyeinhand daniilidis", Ours(HandEyeMethod::kDaniilidis)},
      {"eyeinhand shah", Ours(HandEyeMethod::kShah)},
      {"eyeinhand refine", Ours(HandEyeMethod::kRefine)},
  };
#ifdef EYEINHAND_HAVE_OPENCV
  entries.push_back({"opencv TSAI", OpenCvHandEye(cv::CALIB_HAND_EYE_TSAI)});
  entries.push_back({"opencv PARK", OpenCvHandEye(cv::CALIB_HAND_EYE_PARK)});
  entries.push_back({"opencv HORAUD", OpenCvHandEye(cv::CALIB_HAND_EYE_HORAUD)});
  entries.push_back({"opencv ANDREFF", OpenCvHandEye(cv::CALIB_HAND_EYE_ANDREFF)});
  entries.push_back({"opencv DANIILIDIS", OpenCvHandEye(cv::CALIB_HAND_EYE_DANIILIDIS)});
  entries.push_back({"opencv RW SHAH", OpenCvRobotWorld(cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH)});
  entries.push_back({"opencv RW LI", OpenCvRobotWorld(cv::CALIB_ROBOT_WORLD_HAND_EYE_LI)});
#else
  std::printf("(OpenCV not found: eyeinhand only)\n");
#endif
  const std::pair<double, double> settings[] = {{10.0, 40.0}, {60.0, 90.0}};
  for (const auto& [lo, hi] : settings) {
    std::vector<Stats> stats(entries.size());
    for (int t = 0; t < trials; ++t) {
      HandEyeSimOptions o;
      o.num_poses = 10;
      o.min_rotation_deg = lo;
      o.max_rotation_deg = hi;
      o.robot_rotation_sd_deg = kRobotRotDeg;
      o.robot_translation_sd = kRobotTrans;
      o.camera_rotation_sd_deg = kCamRotDeg;
      o.camera_translation_sd = kCamTrans;
      o.seed = 1000 + t;
      // A random wrist_from_cam per trial (the report's one is nearly the identity).
      o.wrist_from_cam = Rigid3(RotationFromVector(Eigen::Vector3d(0.3 * t - 25.0, 1.0, 0.5).normalized() *
                                                   RadFromDeg(20.0 + (t * 37) % 150)),
                                Eigen::Vector3d(10.0, -50.0, 120.0));
      const HandEyeSimScene s = SimulateHandEye(o);
      for (size_t e = 0; e < entries.size(); ++e) {
        Rigid3 x;
        const bool ok = entries[e].solve(s.poses, &x);
        const double rot = ok ? DegFromRad(RotationDistance(x, s.wrist_from_cam)) : 180.0;
        const double trans = ok ? TranslationDistance(x, s.wrist_from_cam) : 1e9;
        stats[e].rot.push_back(rot);
        stats[e].trans.push_back(trans);
        if (!(rot <= 1.0)) ++stats[e].failures;
        if (t < 20) stats[e].time_us.push_back(TimeUs([&] { entries[e].solve(s.poses, &x); }));
      }
    }
    std::printf("\nrelative rotations %.0f-%.0f deg, 10 poses, %d trials; noise robot %.2f deg / %.1f mm, camera %.1f deg / %.1f mm\n",
                lo, hi, trials, kRobotRotDeg, kRobotTrans, kCamRotDeg, kCamTrans);
    std::printf("%-22s %14s %14s %9s %12s\n", "method", "median rot deg", "median tr mm", "failures", "time us");
    for (size_t e = 0; e < entries.size(); ++e)
      std::printf("%-22s %14.4f %14.3f %5d/%-3d %12.1f\n", entries[e].name.c_str(), Median(stats[e].rot),
                  Median(stats[e].trans), stats[e].failures, trials, Median(stats[e].time_us));
    const size_t refine = 4;
    std::printf("ratios (opencv / eyeinhand refine, median errors):");
    for (size_t e = 5; e < entries.size(); ++e)
      std::printf(" %s rot %.2fx tr %.2fx;", entries[e].name.c_str() + 7,
                  Median(stats[e].rot) / Median(stats[refine].rot), Median(stats[e].trans) / Median(stats[refine].trans));
    std::printf("\n");
    if (entries.size() > 5)
      std::printf("speed: opencv TSAI %.1f us / eyeinhand tsai %.1f us = %.1fx\n", Median(stats[5].time_us),
                  Median(stats[0].time_us), Median(stats[5].time_us) / Median(stats[0].time_us));
  }
  return 0;
}
