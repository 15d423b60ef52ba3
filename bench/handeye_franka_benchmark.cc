// Hand-eye on real data: ViSP's Franka eye-in-hand set (8 chessboard images, robot poses, the
// intrinsics ViSP used; ../shared/data/INDEX.md section 11), leave-one-out. For each image, every
// method is solved on the other 7 stations and predicts the held-out image's 54 corners:
// cam_from_object = (base_from_wrist * wrist_from_cam)^-1 * base_from_object, base_from_object the
// method's own (eyeinhand refine, shah) or the mean chain over the 7 training stations (the other
// closed forms and OpenCV's, which return X only); refine also with the isotropic robot rotation
// model (the default selects its model from the data). Printed: RMS of the predicted corners against the
// detected ones over the 8 held-out images, and the median image RMS. Then the uncertainty: the
// jackknife sd of X over the 8 leave-one-out refine solutions, sqrt((n-1)/n sum (x_i - mean)^2),
// against the sd refine reports on all 8 stations, and the two estimates it is the larger of (the
// noise model's and the per-station sandwich).
//
// Part 1b, the same check on simulated data of this geometry under the noise model fitted to it:
// each trial keeps the 8 robot poses, X and Z estimated, draws pixel noise and robot errors at the
// estimated sds (rotation per base axis when refine selected that model), and repeats the leave-one-out. Printed: the mean e^T C^-1 e / 6 of
// the error of X for the model-based and the reported covariance, per rotation axis the RMS over the
// trials of the error, of the sds and of the jackknife sd, and the share of trials whose jackknife /
// model-sd ratio (geometric mean of the three rotation axes) is at least the real data's.
// Part 2, ViSP's 2018 pose pairs (INDEX.md section 13, 8 stations, poses only): the same
// leave-one-out, predicting the held-out station's target pose cam_from_object; printed: the RMS and
// median over the stations of its rotation (deg) and translation (mm) errors.
// Part 3, MoveIt's 50 real eye-to-hand samples (section 15) with --mount eye-to-hand: every
// method's base_from_cam against MoveIt's reference (translation printed to 1 mm, XYZ Euler
// angles to 1 mrad).
//
// Run: handeye_franka_benchmark [DATA_DIR]   (default ../shared/data, from the repository root).
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numeric>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "opencv_handeye.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/pose_formats.h"

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#endif

using namespace eyeinhand;

namespace {

// X and Z of a method solved on `poses`; false on failure.
using Solver = std::function<bool(const std::vector<HandEyePose>&, const Camera&, Rigid3*, Rigid3*)>;

Rigid3 MeanChain(const std::vector<HandEyePose>& poses, const Rigid3& x) {
  std::vector<Rigid3> chain;
  for (const HandEyePose& p : poses) chain.push_back(p.base_from_wrist * x * *p.cam_from_object);
  return MeanRigid(chain);
}

Solver Ours(HandEyeMethod m, HandEyeMount mount = HandEyeMount::kEyeInHand,
            HandEyeRobotRotationModel model = HandEyeRobotRotationModel::kSelect) {
  return [m, mount, model](const std::vector<HandEyePose>& poses, const Camera& camera, Rigid3* x, Rigid3* z) {
    HandEyeOptions o;
    o.method = m;
    o.mount = mount;
    o.detect_outliers = false;
    o.robot_rotation_model = model;
    const HandEyeResult r = CalibrateHandEye(poses, o, m == HandEyeMethod::kRefine ? &camera : nullptr);
    *x = r.wrist_from_cam;
    *z = r.base_from_object;
    return r.IsUsable();
  };
}

#ifdef EYEINHAND_HAVE_OPENCV
Solver OpenCv(cv::HandEyeCalibrationMethod method, HandEyeMount mount = HandEyeMount::kEyeInHand) {
  return [method, mount](const std::vector<HandEyePose>& poses, const Camera&, Rigid3* x, Rigid3* z) {
    if (!bench::OpenCvHandEye(poses, method, mount, x)) return false;
    if (mount == HandEyeMount::kEyeInHand) *z = MeanChain(poses, *x);
    return true;
  };
}
#endif

Solver ClosedForm(HandEyeMethod m, HandEyeMount mount = HandEyeMount::kEyeInHand) {
  const Solver ours = Ours(m, mount);
  return [ours, m, mount](const std::vector<HandEyePose>& poses, const Camera& camera, Rigid3* x, Rigid3* z) {
    if (!ours(poses, camera, x, z)) return false;
    if (m != HandEyeMethod::kShah && mount == HandEyeMount::kEyeInHand) *z = MeanChain(poses, *x);
    return true;
  };
}

struct Entry {
  const char* name;
  Solver solve;
};

// Every method of both libraries: eyeinhand's default and closed forms, OpenCV's five.
std::vector<Entry> Entries(HandEyeMount mount) {
  std::vector<Entry> entries = {{"eyeinhand refine", Ours(HandEyeMethod::kRefine, mount)},
                                {"eyeinhand tsai", ClosedForm(HandEyeMethod::kTsai, mount)},
                                {"eyeinhand park", ClosedForm(HandEyeMethod::kParkMartin, mount)},
                                {"eyeinhand daniilidis", ClosedForm(HandEyeMethod::kDaniilidis, mount)},
                                {"eyeinhand shah", ClosedForm(HandEyeMethod::kShah, mount)}};
#ifdef EYEINHAND_HAVE_OPENCV
  for (const auto& m : bench::kOpenCvHandEyeMethods) entries.push_back({m.name, OpenCv(m.method, mount)});
#endif
  return entries;
}

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Jackknife sds of the leave-one-out solutions xs, sqrt((n-1)/n sum (x_i - mean)^2): rotation (deg,
// about the mean rotation) and translation.
void JackknifeSd(std::span<const Rigid3> xs, Eigen::Vector3d* jk_r, Eigen::Vector3d* jk_t) {
  const double n = static_cast<double>(xs.size());
  const Rigid3 mean_x = MeanRigid(xs);
  Eigen::Vector3d var_t = Eigen::Vector3d::Zero(), var_r = Eigen::Vector3d::Zero();
  for (const Rigid3& x : xs) {
    var_t += (x.translation - mean_x.translation).cwiseAbs2();
    var_r += VectorFromRotation(x.rotation * mean_x.rotation.transpose()).cwiseAbs2();
  }
  const double f = (n - 1.0) / n;
  *jk_t = (f * var_t).cwiseSqrt();
  *jk_r = (f * var_r).cwiseSqrt() * DegFromRad(1.0);
}

// Leave-one-out refine solutions and their jackknife sds.
bool Jackknife(const std::vector<HandEyePose>& poses, const Camera& camera, Eigen::Vector3d* jk_r,
               Eigen::Vector3d* jk_t) {
  const int n = static_cast<int>(poses.size());
  HandEyeOptions o;
  o.detect_outliers = false;
  std::vector<Rigid3> xs;
  for (int i = 0; i < n; ++i) {
    std::vector<HandEyePose> train;
    for (int j = 0; j < n; ++j)
      if (j != i) train.push_back(poses[j]);
    const HandEyeResult r = CalibrateHandEye(train, o, &camera);
    if (!r.IsUsable()) return false;
    xs.push_back(r.wrist_from_cam);
  }
  JackknifeSd(xs, jk_r, jk_t);
  return true;
}

Eigen::Vector3d RotationSdDeg(const Matrix6d& c) { return c.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt() * DegFromRad(1.0); }

void SimulateFitted(const std::vector<HandEyePose>& poses, const Camera& camera, const HandEyeResult& fit,
                    double real_ratio, int trials) {
  std::mt19937 rng(12345);
  std::normal_distribution<double> nd;
  auto nv = [&]() { return Eigen::Vector3d(nd(rng), nd(rng), nd(rng)); };
  HandEyeOptions o;
  o.detect_outliers = false;
  const Rigid3 x0 = fit.wrist_from_cam, z0 = fit.base_from_object;
  double chi2_model = 0.0, chi2_reported = 0.0;
  int used = 0, above = 0;
  Eigen::Vector3d err2 = Eigen::Vector3d::Zero(), model2 = err2, reported2 = err2, jk2 = err2;
  for (int t = 0; t < trials; ++t) {
    std::vector<HandEyePose> sim = poses;
    for (HandEyePose& p : sim) {
      const Rigid3 cam_from_object = (p.base_from_wrist * x0).Inverse() * z0;
      for (PointObservation& ob : p.points) {
        Eigen::Vector2d px;
        camera.Project(cam_from_object * ob.object, &px);
        ob.image = px + *fit.noise.pixel * Eigen::Vector2d(nd(rng), nd(rng));
      }
      const Eigen::Vector3d rot_sd = fit.noise.robot_rotation_base_axes.value_or(
          Eigen::Vector3d::Constant(fit.noise.robot_rotation));
      p.base_from_wrist.rotation = RotationFromVector(rot_sd.cwiseProduct(nv())) * p.base_from_wrist.rotation;
      p.base_from_wrist.translation += fit.noise.robot_translation * nv();
      const PoseResult pr = EstimatePose(camera, p.points);
      if (pr.IsUsable()) p.cam_from_object = pr.cam_from_object;
    }
    const HandEyeResult r = CalibrateHandEye(sim, o, &camera);
    Eigen::Vector3d jk_r, jk_t;
    if (!r.IsUsable() || !r.has_covariance || !Jackknife(sim, camera, &jk_r, &jk_t)) continue;
    ++used;
    Vector6d e;
    e.head<3>() = VectorFromRotation(r.wrist_from_cam.rotation * x0.rotation.transpose());
    e.tail<3>() = r.wrist_from_cam.translation - x0.translation;
    chi2_model += e.dot(r.model_covariance.ldlt().solve(e));
    chi2_reported += e.dot(r.covariance.ldlt().solve(e));
    err2 += (e.head<3>() * DegFromRad(1.0)).cwiseAbs2();
    const Eigen::Vector3d m = RotationSdDeg(r.model_covariance);
    model2 += m.cwiseAbs2();
    reported2 += RotationSdDeg(r.covariance).cwiseAbs2();
    jk2 += jk_r.cwiseAbs2();
    above += std::cbrt(jk_r.cwiseQuotient(m).prod()) >= real_ratio;
  }
  if (used == 0) return;
  std::printf("\nsimulated at the fitted noise (%d of %d trials): mean e^T C^-1 e / 6 model %.3f, reported %.3f\n", used,
              trials, chi2_model / used / 6.0, chi2_reported / used / 6.0);
  auto rms = [used](const Eigen::Vector3d& s2) { return (s2 / used).cwiseSqrt(); };
  const Eigen::Vector3d a = rms(err2), b = rms(model2), c = rms(reported2), d = rms(jk2);
  std::printf("%-28s %10s %10s %10s\n", "RMS over the trials", "rx deg", "ry deg", "rz deg");
  std::printf("%-28s %10.4f %10.4f %10.4f\n", "error of X", a.x(), a.y(), a.z());
  std::printf("%-28s %10.4f %10.4f %10.4f\n", "noise-model sd", b.x(), b.y(), b.z());
  std::printf("%-28s %10.4f %10.4f %10.4f\n", "reported sd", c.x(), c.y(), c.z());
  std::printf("%-28s %10.4f %10.4f %10.4f\n", "jackknife sd", d.x(), d.y(), d.z());
  std::printf("trials with a jackknife / noise-model rotation sd ratio >= the real data's %.3f: %.1f%%\n", real_ratio,
              100.0 * above / used);
}

// Paired comparison of a method with the default over the held-out stations: d_i = (its squared
// error) - (the default's) at station i; the mean of d is the difference of the mean squares, and
// t = mean / (sd / sqrt(n)) says whether it is more than the stations' scatter (|t| < 2: not
// distinguishable with these stations; positive: the method predicts worse). Empty for the default
// itself and for a method whose errors equal the default's at every station.
std::string PairedT(const std::vector<double>& sq, const std::vector<double>& sq_default) {
  if (sq.size() != sq_default.size() || sq.size() < 2 || sq == sq_default) return "";
  const double n = static_cast<double>(sq.size());
  double mean = 0.0, m2 = 0.0;
  for (size_t i = 0; i < sq.size(); ++i) mean += (sq[i] - sq_default[i]) / n;
  for (size_t i = 0; i < sq.size(); ++i) m2 += std::pow(sq[i] - sq_default[i] - mean, 2);
  const double se = std::sqrt(m2 / (n - 1) / n);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f", se > 0.0 ? mean / se : 0.0);
  return buf;
}

// Part 2: ViSP 2018 pose pairs, leave-one-out prediction of each station's target pose.
int Visp2018(const std::filesystem::path& data) {
  const std::filesystem::path dir = data / "visp_handeye_2018_poses";
  std::vector<HandEyePose> poses;
  for (int i = 1; i <= 8; ++i) {
    HandEyePose p;
    p.name = "pose" + std::to_string(i);
    p.base_from_wrist = ReadVispPoseYaml((dir / ("pose_fPe_" + std::to_string(i) + ".yaml")).string(), 1000.0);
    p.cam_from_object = ReadVispPoseYaml((dir / ("pose_cPo_" + std::to_string(i) + ".yaml")).string(), 1000.0);
    poses.push_back(p);
  }
  const int n = static_cast<int>(poses.size());
  std::printf("\nViSP 2018 pose pairs: leave-one-out prediction of the held-out target pose, %d stations\n", n);
  std::printf("%-22s %12s %12s %12s %12s %8s %8s\n", "method", "RMS deg", "median deg", "RMS mm", "median mm", "t deg",
              "t mm");
  const Camera none;
  std::vector<Entry> entries = Entries(HandEyeMount::kEyeInHand);
  // The default selects the robot rotation model; the two models forced, for comparison.
  entries.insert(entries.begin() + 1, {{"  refine, isotropic", Ours(HandEyeMethod::kRefine, HandEyeMount::kEyeInHand,
                                                                    HandEyeRobotRotationModel::kIsotropic)},
                                       {"  refine, vertical", Ours(HandEyeMethod::kRefine, HandEyeMount::kEyeInHand,
                                                                   HandEyeRobotRotationModel::kVerticalSeparate)}});
  std::vector<double> rot_default, trans_default;  // squared errors of the default, per station
  for (const Entry& e : entries) {
    std::vector<double> rot, trans;
    for (int i = 0; i < n; ++i) {
      std::vector<HandEyePose> train;
      for (int j = 0; j < n; ++j)
        if (j != i) train.push_back(poses[j]);
      Rigid3 x, z;
      if (!e.solve(train, none, &x, &z)) break;
      const Rigid3 predicted = (poses[i].base_from_wrist * x).Inverse() * z;
      rot.push_back(DegFromRad(RotationDistance(predicted, *poses[i].cam_from_object)));
      trans.push_back(TranslationDistance(predicted, *poses[i].cam_from_object));
    }
    if (static_cast<int>(rot.size()) != n) {
      std::printf("%-22s %12s\n", e.name, "failed");
      continue;
    }
    std::vector<double> rot2, trans2;
    for (int i = 0; i < n; ++i) {
      rot2.push_back(rot[i] * rot[i]);
      trans2.push_back(trans[i] * trans[i]);
    }
    const double sr = std::accumulate(rot2.begin(), rot2.end(), 0.0);
    const double st = std::accumulate(trans2.begin(), trans2.end(), 0.0);
    if (rot_default.empty()) {
      rot_default = rot2;
      trans_default = trans2;
    }
    std::printf("%-22s %12.4f %12.4f %12.3f %12.3f %8s %8s\n", e.name, std::sqrt(sr / n), MedianOf(rot), std::sqrt(st / n),
                MedianOf(trans), PairedT(rot2, rot_default).c_str(), PairedT(trans2, trans_default).c_str());
  }
  return 0;
}

// Part 3: MoveIt's eye-to-hand samples against MoveIt's reference base_from_cam.
int MoveitEyeToHand(const std::filesystem::path& data) {
  const auto samples = ReadMoveitPoseSamples((data / "moveit_calibration_pose_samples" / "pose_samples.json").string(), 1000.0);
  std::vector<HandEyePose> poses;
  for (size_t i = 0; i < samples.size(); ++i) {
    HandEyePose p;
    p.name = "s" + std::to_string(i);
    p.base_from_wrist = samples[i].first;   // eef_wrt_world
    p.cam_from_object = samples[i].second;  // obj_wrt_sensor
    poses.push_back(p);
  }
  const Eigen::Vector3d t_ref(659.0, -249.0, 830.0);
  const Eigen::Matrix3d r_ref = (Eigen::AngleAxisd(0.230, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(-2.540, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(1.950, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  std::printf("\nMoveIt eye-to-hand samples (%zu), --mount eye-to-hand: base_from_cam against MoveIt's reference\n",
              poses.size());
  std::printf("%-22s %12s %12s\n", "method", "mm", "deg");
  const Camera none;
  for (const Entry& e : Entries(HandEyeMount::kEyeToHand)) {
    Rigid3 x, z;
    if (!e.solve(poses, none, &x, &z)) {
      std::printf("%-22s %12s\n", e.name, "failed");
      continue;
    }
    std::printf("%-22s %12.2f %12.3f\n", e.name, (x.translation - t_ref).norm(),
                DegFromRad(AngleBetween(x.rotation, r_ref)));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir =
      std::filesystem::path(argc > 1 ? argv[1] : "../shared/data") / "visp_handeye_eye_in_hand_franka";
  if (!std::filesystem::exists(dir)) {
    std::printf("%s: not found (the data sets of ../shared/data)\n", dir.string().c_str());
    return 2;
  }
  const Camera camera = ReadCameraFile((dir / "franka_camera.xml").string());
  const ChessboardTarget target{6, 9, 23.6};  // mm (chessboard-data.txt: 0.0236 m)
  std::vector<HandEyePose> poses;
  for (int i = 1; i <= 8; ++i) {
    const std::string k = std::to_string(i);
    const ImageReadResult img = ReadImage((dir / ("franka_image-" + k + ".png")).string());
    if (!img.IsUsable()) {
      std::printf("image %d: %s\n", i, img.message.c_str());
      return 2;
    }
    const ChessboardDetection d = DetectChessboard(img.image, target);
    if (!d.IsUsable() || static_cast<int>(d.corners.size()) != target.NumCorners()) {
      std::printf("image %d: chessboard not found whole: %s\n", i, d.message.c_str());
      return 3;
    }
    HandEyePose p;
    p.name = "franka_image-" + k;
    for (const ChessboardCorner& c : d.corners) p.points.push_back({target.Corner(c.row, c.col), c.px});
    p.base_from_wrist = ReadVispPoseYaml((dir / ("franka_pose_rPe_" + k + ".yaml")).string(), 1000.0);
    const PoseResult pr = EstimatePose(camera, p.points);
    if (!pr.IsUsable()) {
      std::printf("image %d: pose: %s\n", i, pr.message.c_str());
      return 3;
    }
    p.cam_from_object = pr.cam_from_object;
    poses.push_back(p);
  }

  std::vector<Entry> entries = Entries(HandEyeMount::kEyeInHand);
  // The default's robot rotation model is selected by the data; the isotropic one for comparison.
  entries.insert(entries.begin() + 1, {"  refine, isotropic", Ours(HandEyeMethod::kRefine, HandEyeMount::kEyeInHand,
                                                                   HandEyeRobotRotationModel::kIsotropic)});
#ifndef EYEINHAND_HAVE_OPENCV
  std::printf("(OpenCV not found: eyeinhand only)\n");
#endif
  const int n = static_cast<int>(poses.size());
  std::printf("leave-one-out corner prediction, %d stations x %d corners (px)\n", n, target.NumCorners());
  std::printf("%-22s %10s %12s %10s %8s\n", "method", "RMS", "median img", "worst img", "t");
  std::vector<Rigid3> loo_refine;
  std::vector<double> ms_default;  // mean square per held-out image of the default
  for (const Entry& e : entries) {
    double s2 = 0.0;
    int count = 0;
    std::vector<double> ms;  // mean square per held-out image
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      std::vector<HandEyePose> train;
      for (int j = 0; j < n; ++j)
        if (j != i) train.push_back(poses[j]);
      Rigid3 x, z;
      if (!e.solve(train, camera, &x, &z)) {
        ok = false;
        break;
      }
      if (e.name == entries.front().name) loo_refine.push_back(x);
      const Rigid3 cam_from_object = (poses[i].base_from_wrist * x).Inverse() * z;
      double si = 0.0;
      for (const PointObservation& o : poses[i].points) {
        Eigen::Vector2d px;
        if (!camera.Project(cam_from_object * o.object, &px)) px = Eigen::Vector2d(1e9, 1e9);
        si += (px - o.image).squaredNorm();
      }
      s2 += si;
      count += static_cast<int>(poses[i].points.size());
      ms.push_back(si / poses[i].points.size());
    }
    if (!ok) {
      std::printf("%-22s %10s\n", e.name, "failed");
      continue;
    }
    std::vector<double> sorted;  // RMS per held-out image
    for (double m : ms) sorted.push_back(std::sqrt(m));
    std::sort(sorted.begin(), sorted.end());
    if (ms_default.empty()) ms_default = ms;
    std::printf("%-22s %10.3f %12.3f %10.3f %8s\n", e.name, std::sqrt(s2 / count),
                0.5 * (sorted[n / 2 - 1] + sorted[n / 2]), sorted.back(), PairedT(ms, ms_default).c_str());
  }

  // Uncertainty: reported sd on all stations vs the jackknife sd of the leave-one-out solutions.
  HandEyeOptions o;
  o.detect_outliers = false;
  const HandEyeResult full = CalibrateHandEye(poses, o, &camera);
  if (!full.IsUsable() || static_cast<int>(loo_refine.size()) != n) {
    std::printf("refine on all stations: %s\n", full.message.c_str());
    return 3;
  }
  Eigen::Vector3d jk_r, jk_t;
  JackknifeSd(loo_refine, &jk_r, &jk_t);
  std::printf("\nrefine on all %d stations: %s\n", n, full.message.c_str());
  // ViSP's published eMc (INDEX.md section 11), m and theta-u.
  const Rigid3 visp = Rigid3::FromRotationVector(Eigen::Vector3d(0.001783530191, 0.009173747947, 1.581782359),
                                                 Eigen::Vector3d(57.71519632, -33.92488515, -42.27690244));
  std::printf("wrist_from_cam translation (%.2f %.2f %.2f) mm; ViSP's published result %.2f mm / %.3f deg away\n",
              full.wrist_from_cam.translation.x(), full.wrist_from_cam.translation.y(),
              full.wrist_from_cam.translation.z(), TranslationDistance(full.wrist_from_cam, visp),
              DegFromRad(RotationDistance(full.wrist_from_cam, visp)));
  std::printf("%-28s %8s %8s %8s %10s %10s %10s\n", "sd", "tx mm", "ty mm", "tz mm", "rx deg", "ry deg", "rz deg");
  auto print_sd = [](const char* what, const Matrix6d& c) {
    const Vector6d sd = c.diagonal().cwiseMax(0.0).cwiseSqrt();
    std::printf("%-28s %8.3f %8.3f %8.3f %10.4f %10.4f %10.4f\n", what, sd(3), sd(4), sd(5), DegFromRad(sd(0)),
                DegFromRad(sd(1)), DegFromRad(sd(2)));
  };
  print_sd("reported (all stations)", full.covariance);
  print_sd("  noise model", full.model_covariance);
  if (full.has_robust_covariance) print_sd("  sandwich (per station)", full.robust_covariance);
  std::printf("%-28s %8.3f %8.3f %8.3f %10.4f %10.4f %10.4f\n", "jackknife (leave-one-out)", jk_t.x(), jk_t.y(),
              jk_t.z(), jk_r.x(), jk_r.y(), jk_r.z());
  // Chain residual rotation of each station, Log(R of base_from_wrist X cam_from_object Z^-1), in the
  // base frame: RMS per axis.
  Eigen::Vector3d chain2 = Eigen::Vector3d::Zero();
  for (const HandEyePose& p : poses)
    chain2 += VectorFromRotation((p.base_from_wrist * full.wrist_from_cam * *p.cam_from_object *
                                  full.base_from_object.Inverse())
                                     .rotation)
                  .cwiseAbs2() /
              n;
  const Eigen::Vector3d chain_rms = chain2.cwiseSqrt() * DegFromRad(1.0);
  std::printf("chain residual rotation, RMS about the base axes x y z: %.3f %.3f %.3f deg\n", chain_rms.x(),
              chain_rms.y(), chain_rms.z());
  const double real_ratio = std::cbrt(jk_r.cwiseQuotient(RotationSdDeg(full.model_covariance)).prod());
  SimulateFitted(poses, camera, full, real_ratio, 200);
  const std::filesystem::path data = dir.parent_path();
  if (const int rc = Visp2018(data); rc != 0) return rc;
  return MoveitEyeToHand(data);
}
