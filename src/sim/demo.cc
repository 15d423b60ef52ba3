// RR-0994 end to end on a simulated cell (sim/demo.h, docs/demo.md).
#include "eyeinhand/sim/demo.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/camera_uncertainty.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/sim/handeye_sim.h"
#include "eyeinhand/sim/robot_cell.h"
#include "eyeinhand/sim/rr0994_study.h"

namespace eyeinhand {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// Numerical floor of a noise-free check: the searches of ch. 2 stop at 1e-9 rad windows, the
// least-squares fits at relative steps of 1e-10.
constexpr double kZeroFloorDeg = 1e-6;
constexpr double kSigmas = 3.0;

DemoEstimate Estimate(const std::string& stage, const std::string& name, const std::string& unit,
                      double estimate, double truth, double sd, double floor, const std::string& report,
                      bool checked = true, double error = std::nan("")) {
  DemoEstimate e;
  e.stage = stage;
  e.name = name;
  e.unit = unit;
  e.estimate = estimate;
  e.truth = truth;
  e.sd = sd;
  e.report = report;
  e.checked = checked;
  e.tolerance = kSigmas * sd + floor;
  if (std::isnan(error)) error = estimate - truth;
  e.within = !checked || (std::isfinite(error) && std::abs(error) <= e.tolerance);
  return e;
}

// Index of the rendered disk whose centre is `object` (row-major, one stage).
int DiskIndex(const DiskGridTarget& target, const Eigen::Vector3d& object) {
  const int col = static_cast<int>(std::lround((object.x() - target.origin.x()) / target.pitch));
  const int row = static_cast<int>(std::lround((object.y() - target.origin.y()) / target.pitch));
  if (row < 0 || row >= target.rows || col < 0 || col >= target.cols) return -1;
  return row * target.cols + col;
}

// RMS distance of a view's image points to the true projected centres of one rendered stage.
void AccumulateCentreError(const DiskGridTarget& target, const RenderResult& render,
                           std::span<const PointObservation> points, double* sum_sq, int* n) {
  for (const PointObservation& p : points) {
    const int k = DiskIndex(target, p.object);
    if (k < 0) continue;
    *sum_sq += (p.image - render.disks[k].centre_px).squaredNorm();
    ++*n;
  }
}

std::string StageOf(const DiskGridTarget& target, double z) {
  for (size_t k = 0; k < target.stage_z.size(); ++k)
    if (std::abs(target.stage_z[k] - z) < 1e-9) return std::to_string(k);
  return "?";
}

}  // namespace

bool DemoOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(image_noise >= 0.0) || image_noise > 50.0) return fail("image_noise must be in [0, 50] grey levels");
  if (!(zeros_noise_px >= 0.0) || zeros_noise_px > 5.0) return fail("zeros_noise_px must be in [0, 5] px");
  if (handeye_poses < 6 || handeye_poses > 8)
    return fail("handeye_poses must be in [6, 8] (the demo's wrist-rotation set; >= 6 for the cross-validation)");
  if (!(wrist_rotation_deg >= 1.0) || wrist_rotation_deg > 8.0)
    return fail("wrist_rotation_deg must be in [1, 8] (the grid must stay in the 256x256 image)");
  if (!(target_distance_mm >= 400.0) || target_distance_mm > 2000.0)
    return fail("target_distance_mm must be in [400, 2000]");
  return true;
}

DemoResult RunDemo(const DemoOptions& options) {
  const auto t_all = Clock::now();
  DemoResult result;
  auto progress = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  auto fail = [&](const std::string& stage, Status status, const std::string& message) {
    result.status = status;
    result.failed_stage = stage;
    result.message = message;
    result.seconds = SecondsSince(t_all);
    return result;
  };
  std::string why;
  if (!options.IsValid(&why)) return fail("options", Status::kInvalidInput, why);
  const unsigned seed = static_cast<unsigned>(options.seed);

  // ---------------------------------------------------------------- 1. joint zeros (ch. 2)
  {
    const auto t0 = Clock::now();
    progress("[1/4] joint zeros (ch. 2): simulated A.I.D. V5 cell, wrist camera, procedures (2.2), (2.3), (2.4)-(2.6)");
    DemoZerosStage& s = result.zeros;
    RobotCellOptions co;
    co.noise_sigma_px = options.zeros_noise_px;
    co.seed = seed;
    SimulatedRobotCell cell(co);
    s.nominal = cell.nominal().Zeros();
    s.truth = cell.TrueZeros();
    s.report = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
    if (s.report.status != Status::kOk)
      return fail("zeros", s.report.status, "FindJointZeros: " + s.report.message);
    s.true_model = cell.true_robot();
    s.identified_model = cell.nominal();
    s.identified_model.SetZeros(s.report.zeros);
    progress(Format("      q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px left; %d moves, %d images",
                    s.report.q5.discrepancy_max_px, s.report.q23.discrepancy_max_px,
                    s.report.q4.discrepancy_max_px, s.report.moves, s.report.images));
    if (options.defect_run) {
      RobotCellOptions cd = co;
      cd.defects = RobotDefects::ReportLike();
      SimulatedRobotCell defect_cell(cd);
      s.defect_truth = defect_cell.TrueZeros();
      s.defect_report = FindJointZeros(defect_cell, defect_cell.nominal(), DefaultCheckPose(defect_cell.nominal()));
      s.has_defect_run = true;
      if (s.defect_report.status != Status::kOk)
        return fail("zeros", s.defect_report.status, "FindJointZeros (defect cell): " + s.defect_report.message);
      progress(Format("      with non-concurrent axes (report-like defects): q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px left",
                      s.defect_report.q5.discrepancy_max_px, s.defect_report.q23.discrepancy_max_px,
                      s.defect_report.q4.discrepancy_max_px));
    }
    const ZeroSearchResult* searches[] = {&s.report.q23, &s.report.q4, &s.report.q5};
    const char* report_figures[kNumJoints] = {"", "~1 px left (axes not concurrent)", "~1 px left (axes not concurrent)",
                                              "", "exact (0 px)", ""};
    for (int i = 1; i <= 4; ++i) {
      double sd = 0.0;
      for (const ZeroSearchResult* r : searches)
        for (size_t k = 0; k < r->joints.size(); ++k)
          if (r->joints[k] == i) sd = r->predicted_sd[k];
      // Noise-free cell: the parabola's sd is rounding noise (1e-16 deg); the tolerance is the
      // search's numerical floor alone.
      if (options.zeros_noise_px == 0.0) sd = 0.0;
      result.estimates.push_back(Estimate("zeros", "q0_" + std::to_string(i + 1), "deg", DegFromRad(s.report.zeros[i]),
                                          DegFromRad(s.truth[i]), DegFromRad(sd), kZeroFloorDeg, report_figures[i]));
    }
    s.seconds = SecondsSince(t0);
  }

  // ---------------------------------------------------------------- 2. camera calibration (ch. 3)
  const Rr0994Scene scene = DefaultRr0994Scene();
  CentroidBiasOptions bias_options;
  bias_options.radius = scene.target.radius;
  {
    const auto t0 = Clock::now();
    DemoCameraStage& s = result.camera;
    s.true_camera = scene.camera;
    s.true_cam_from_object = scene.cam_from_object;
    s.target = scene.target;
    progress(Format("[2/4] camera calibration (ch. 3): rendering the %zu stage images of the %dx%d grid (%dx%d, noise %.3g grey levels)",
                    scene.target.stage_z.size(), scene.target.rows, scene.target.cols, scene.camera.width(),
                    scene.camera.height(), options.image_noise));
    RenderOptions ro;
    ro.noise_sigma = options.image_noise;
    ro.seed = options.seed;
    s.images = RenderStageImages(scene.camera, scene.cam_from_object, scene.target, ro);
    s.raw_view.name = "stages";
    for (size_t k = 0; k < s.images.size(); ++k) {
      const RenderResult& img = s.images[k];
      if (!img.IsUsable()) return fail("camera", img.status, "RenderTarget stage " + std::to_string(k) + ": " + img.message);
      s.detections.push_back(DetectTargetView(img.image, scene.target, static_cast<int>(k), "stage" + std::to_string(k)));
      const ViewDetection& d = s.detections.back();
      if (!d.IsUsable())
        return fail("camera", d.status, "DetectTargetView stage " + std::to_string(k) + ": " + d.message);
      // Disks the detector rejects (cut by the image border: their centroid would be biased) are
      // reported and left out, never guessed. The report's scene has none: its 3 disks of stage 0
      // nearest the border lie 6.5-7.7 px from it (~3 px of background beside them) and are measured.
      for (const auto& [row, col] : d.missing) s.missing.push_back({static_cast<int>(k), row, col});
      for (const PointObservation& p : d.view.points) s.raw_view.points.push_back(p);
    }
    if (s.raw_view.points.size() < 0.9 * scene.target.DisksPerPlane() * s.images.size())
      return fail("camera", Status::kDegenerate,
                  Format("only %zu of %zu disks detected", s.raw_view.points.size(),
                         scene.target.DisksPerPlane() * s.images.size()));
    progress(Format("      detected %zu of %zu disks in %zu images (%zu cut by the border, rejected and left out); one view: "
                    "the stage positions share the pose",
                    s.raw_view.points.size(), scene.target.DisksPerPlane() * s.images.size(), s.images.size(),
                    s.missing.size()));
    CalibrationOptions copt;  // rr0994 model: Lagrange (3.6)-(3.14), then (3.15)
    s.calibration = CalibrateWithCentroidBias({s.raw_view}, scene.camera.width(), scene.camera.height(), bias_options, copt);
    if (!s.calibration.IsUsable())
      return fail("camera", s.calibration.status, "CalibrateWithCentroidBias: " + s.calibration.message);
    const CalibrationResult& c = s.calibration.corrected;
    // Centroid errors against the true projected centres (raw detection, final correction).
    double raw_sq = 0.0, cor_sq = 0.0;
    int raw_n = 0, cor_n = 0;
    for (size_t k = 0; k < s.images.size(); ++k) {
      std::vector<PointObservation> stage_raw, stage_cor;
      for (const PointObservation& p : s.raw_view.points)
        if (StageOf(scene.target, p.object.z()) == std::to_string(k)) stage_raw.push_back(p);
      for (const PointObservation& p : s.calibration.corrected_views.at(0).points)
        if (StageOf(scene.target, p.object.z()) == std::to_string(k)) stage_cor.push_back(p);
      AccumulateCentreError(scene.target, s.images[k], stage_raw, &raw_sq, &raw_n);
      AccumulateCentreError(scene.target, s.images[k], stage_cor, &cor_sq, &cor_n);
    }
    s.raw_centroid_rms_px = std::sqrt(raw_sq / std::max(1, raw_n));
    s.corrected_centroid_rms_px = std::sqrt(cor_sq / std::max(1, cor_n));
    progress(Format("      raw C2 %.4g px^2, bias-corrected C2 %.4g px^2 on %d points (%d correction rounds, bias RMS %.3g px); "
                    "centre error vs truth %.4f -> %.4f px RMS",
                    s.calibration.raw.c2, c.c2, c.num_points, s.calibration.iterations, s.calibration.rms_bias_px,
                    s.raw_centroid_rms_px, s.corrected_centroid_rms_px));
    const char* names[] = {"fx", "fy", "cx", "cy", "kd"};
    const char* units[] = {"px", "px", "px", "px", "1/px^2"};
    const char* report[] = {"Fx=387 (camera 1)", "Fy=578", "Xc=120", "Yc=153", "Kd=-4e-7"};
    for (int p = 0; p < 5; ++p)
      result.estimates.push_back(Estimate("camera", names[p], units[p], c.camera.params()[p], scene.camera.params()[p],
                                          c.stddev.at(p), 0.0, report[p]));
    result.estimates.push_back(Estimate("camera", "C2", "px^2", c.c2, 0.0, 0.0, 0.0, "C2=30.5 on 240 points", false));
    s.seconds = SecondsSince(t0);
  }
  const Camera& camera = result.camera.calibration.corrected.camera;

  // ---------------------------------------------------------------- 3. hand-eye (ch. 4)
  {
    const auto t0 = Clock::now();
    DemoHandEyeStage& s = result.handeye;
    const RobotModel& true_robot = result.zeros.true_model;
    const RobotModel& model = result.zeros.identified_model;
    progress(Format("[3/4] hand-eye (ch. 4): %d wrist rotations (joints 4-6, +-%.3g deg), one image each, pose by (3.16) + bias correction",
                    options.handeye_poses, options.wrist_rotation_deg));
    // Central configuration (readings): the arm bent, the wrist not singular (q5 away from q0_5).
    JointVector q_c = true_robot.Zeros();
    q_c += Eigen::Matrix<double, 6, 1>(0.0, RadFromDeg(20.0), RadFromDeg(-35.0), 0.0, RadFromDeg(30.0), 0.0);
    const double a = RadFromDeg(options.wrist_rotation_deg);
    const std::vector<Eigen::Vector3d> deltas = {{0, 0, 0},  {a, 0, 0},  {-a, 0, 0},         {0, a, 0},
                                                 {0, -a, 0}, {0, 0, 3 * a}, {a, a, -3 * a},  {-a, a, 2 * a}};
    s.mounted_wrist_from_cam = HandEyeStudyWristFromCam();
    // The grid (stage 0) seen tilted at target_distance_mm from the camera at q_c.
    const Eigen::Vector3d centre = scene.target.Centre(0, 0, 0) +
                                   Eigen::Vector3d((scene.target.cols - 1) * 0.5 * scene.target.pitch,
                                                   (scene.target.rows - 1) * 0.5 * scene.target.pitch, 0.0);
    const Eigen::Matrix3d r_c = AxisRotation(Eigen::Vector3d::UnitX(), RadFromDeg(15.0)) *
                                AxisRotation(Eigen::Vector3d::UnitY(), RadFromDeg(-10.0)) *
                                AxisRotation(Eigen::Vector3d::UnitZ(), RadFromDeg(5.0));
    const Rigid3 cam_from_object_c{r_c, Eigen::Vector3d(0.0, 0.0, options.target_distance_mm) - r_c * centre};
    s.true_base_from_object = true_robot.BaseFromWrist(q_c) * s.mounted_wrist_from_cam * cam_from_object_c;
    // The truth in the model's wrist frame: the mounting composed with the joint-6 zero offset
    // (true q0_6 - nominal q0_6, a rotation about the flange axis the camera cannot tell from the
    // mounting); the q0_1 offset is a rotation of the base frame, absorbed by base_from_object.
    RobotModel model_true_q06 = model;
    {
      JointVector z = model.Zeros();
      z[5] = true_robot.Zeros()[5];
      model_true_q06.SetZeros(z);
    }
    s.true_wrist_from_cam = model.BaseFromWrist(q_c).Inverse() * model_true_q06.BaseFromWrist(q_c) * s.mounted_wrist_from_cam;
    DiskGridTarget plane = scene.target;
    plane.stage_z = {0.0};
    RenderOptions ro;
    ro.noise_sigma = options.image_noise;
    for (int i = 0; i < options.handeye_poses; ++i) {
      JointVector q = q_c;
      q.tail<3>() += deltas[i];
      s.joints.push_back(q);
      const Rigid3 c_true = (true_robot.BaseFromWrist(q) * s.mounted_wrist_from_cam).Inverse() * s.true_base_from_object;
      s.true_cam_from_object.push_back(c_true);
      ro.seed = options.seed + 100 + i;
      s.images.push_back(RenderTarget(scene.camera, c_true, plane, 0, ro));
      const RenderResult& img = s.images.back();
      const std::string name = "pose" + std::to_string(i + 1);
      if (!img.IsUsable()) return fail("handeye", img.status, "RenderTarget " + name + ": " + img.message);
      for (const RenderedDisk& d : img.disks)
        if (!d.inside)
          return fail("handeye", Status::kDegenerate,
                      Format("%s: disk (%d, %d) leaves the image (lower the wrist rotation)", name.c_str(), d.row, d.col));
      s.detections.push_back(DetectTargetView(img.image, plane, 0, name));
      const ViewDetection& d = s.detections.back();
      if (!d.IsUsable()) return fail("handeye", d.status, "DetectTargetView " + name + ": " + d.message);
      if (!d.missing.empty())
        return fail("handeye", Status::kDegenerate, Format("%s: %zu disks not detected", name.c_str(), d.missing.size()));
      s.poses.push_back(EstimatePoseWithCentroidBias(camera, d.view, bias_options));
      const BiasCorrectedPose& p = s.poses.back();
      if (!p.IsUsable()) return fail("handeye", p.status, "EstimatePoseWithCentroidBias " + name + ": " + p.message);
      HandEyePose hp;
      hp.name = name;
      hp.base_from_wrist = model.BaseFromWrist(q);
      hp.cam_from_object = p.corrected.cam_from_object;
      hp.points = p.corrected_view.points;
      s.handeye_poses.push_back(hp);
    }
    HandEyeOptions tsai_options;
    tsai_options.method = HandEyeMethod::kTsai;
    s.tsai = CalibrateHandEye(s.handeye_poses, tsai_options, &camera);
    if (!s.tsai.IsUsable()) return fail("handeye", s.tsai.status, "CalibrateHandEye (tsai): " + s.tsai.message);
    HandEyeOptions refine_options;  // kRefine on the image points
    s.refined = CalibrateHandEye(s.handeye_poses, refine_options, &camera);
    if (!s.refined.IsUsable()) return fail("handeye", s.refined.status, "CalibrateHandEye (refine): " + s.refined.message);
    if (!s.refined.has_covariance)
      return fail("handeye", Status::kDegenerate, "CalibrateHandEye (refine): no covariance");
    // The refinement's covariance treats the camera as exact; the calibrated camera carries its own
    // error, common to every pose: propagated through the whole pose + hand-eye chain
    // (handeye/camera_uncertainty.h), each pose re-estimated with the bias correction.
    {
      HandEyePoseEstimator estimate_poses = [&](const Camera& cam, std::vector<HandEyePose>* hp) {
        for (size_t i = 0; i < hp->size(); ++i) {
          const BiasCorrectedPose p = EstimatePoseWithCentroidBias(cam, s.detections[i].view, bias_options);
          if (!p.IsUsable()) return false;
          (*hp)[i].cam_from_object = p.corrected.cam_from_object;
          (*hp)[i].points = p.corrected_view.points;
        }
        return true;
      };
      HandEyeOptions o;
      o.detect_outliers = false;
      const CameraUncertaintyResult u = PropagateCameraUncertainty(
          s.handeye_poses, camera, result.camera.calibration.corrected.covariance, estimate_poses, o);
      if (!u.IsUsable()) return fail("handeye", u.status, "PropagateCameraUncertainty: " + u.message);
      s.camera_covariance = u.covariance;
      s.total_covariance = s.refined.covariance + u.covariance;
      for (int k = 0; k < 3; ++k) {
        s.rotation_sd_deg[k] = DegFromRad(std::sqrt(s.total_covariance(k, k)));
        s.translation_sd[k] = std::sqrt(s.total_covariance(3 + k, 3 + k));
      }
    }
    const Rigid3& x = s.refined.wrist_from_cam;
    const Rigid3& xt = s.true_wrist_from_cam;
    progress(Format("      Tsai-Lenz: %.4f deg, T = (%.2f, %.2f, %.2f) mm; refined on %zu x %zu points: %.4f deg, "
                    "T = (%.2f, %.2f, %.2f) mm, %.3g px RMS",
                    DegFromRad(AxisAngleFromRotation(s.tsai.wrist_from_cam.rotation).angle),
                    s.tsai.wrist_from_cam.translation.x(), s.tsai.wrist_from_cam.translation.y(),
                    s.tsai.wrist_from_cam.translation.z(), s.handeye_poses.size(),
                    s.handeye_poses[0].points.size(), DegFromRad(AxisAngleFromRotation(x.rotation).angle),
                    x.translation.x(), x.translation.y(), x.translation.z(), s.refined.rms_px));
    // Rotation: components of the rotation vector; the check uses the left perturbation
    // log(R_est R_true^T), the covariance's parameterisation.
    const Eigen::Vector3d v_est = VectorFromRotation(x.rotation), v_true = VectorFromRotation(xt.rotation);
    const Eigen::Vector3d dv = VectorFromRotation(x.rotation * xt.rotation.transpose());
    const char* axes[] = {"x", "y", "z"};
    const char* report_t[] = {"0", "-8", "189"};
    for (int k = 0; k < 3; ++k)
      result.estimates.push_back(Estimate("handeye", std::string("wrist_from_cam.r") + axes[k], "deg",
                                          DegFromRad(v_est[k]), DegFromRad(v_true[k]), s.rotation_sd_deg[k],
                                          0.0, k == 0 ? "|r| = 1.98 deg" : "", true, DegFromRad(dv[k])));
    for (int k = 0; k < 3; ++k)
      result.estimates.push_back(Estimate("handeye", std::string("wrist_from_cam.t") + axes[k], "mm", x.translation[k],
                                          xt.translation[k], s.translation_sd[k], 0.0, report_t[k]));
    result.estimates.push_back(Estimate("handeye", "wrist_from_cam.angle", "deg", DegFromRad(AxisAngleFromRotation(x.rotation).angle),
                                        DegFromRad(AxisAngleFromRotation(xt.rotation).angle), 0.0, 0.0, "1.98", false));
    const Rigid3& xs = s.tsai.wrist_from_cam;
    result.estimates.push_back(Estimate("handeye", "tsai.rotation_error", "deg", DegFromRad(AngleBetween(xs.rotation, xt.rotation)),
                                        0.0, 0.0, 0.0, "Tsai-Lenz (4.9), no covariance", false));
    result.estimates.push_back(Estimate("handeye", "tsai.translation_error", "mm", (xs.translation - xt.translation).norm(),
                                        0.0, 0.0, 0.0, "", false));
    s.seconds = SecondsSince(t0);
  }

  // ---------------------------------------------------------------- 4. validation (ch. 5)
  {
    const auto t0 = Clock::now();
    DemoValidationStage& s = result.validation;
    const DemoHandEyeStage& h = result.handeye;
    progress("[4/4] validation (ch. 5): M_r^o = M_r^p(i) M_p^c M_c^o(i) for every pose (5.1), two-fold cross-validation");
    s.chain = ValidateChain(h.handeye_poses, h.refined.wrist_from_cam, &camera);
    if (!s.chain.IsUsable()) return fail("validation", s.chain.status, "ValidateChain: " + s.chain.message);
    s.cross = CrossValidateHandEye(h.handeye_poses, HandEyeOptions{}, &camera);
    if (!s.cross.IsUsable()) return fail("validation", s.cross.status, "CrossValidateHandEye: " + s.cross.message);
    // Predicted spread of base_from_object over the poses: the translation of base_from_object is
    // B X t_c (the object origin), its rotation B X R_c, so each pose scatters by its EstimatePose
    // covariance (robot and hand-eye errors are common to all poses or much smaller); the distance
    // to the mean of n poses has (n - 1) / n of that variance.
    double var_t = 0.0, var_r = 0.0;
    for (const BiasCorrectedPose& p : h.poses) {
      var_t += p.corrected.stddev.tail<3>().squaredNorm();
      var_r += p.corrected.stddev.head<3>().squaredNorm();
    }
    const double n = static_cast<double>(h.poses.size());
    s.predicted_rms_translation_mm = std::sqrt(var_t / n * (n - 1) / n);
    s.predicted_rms_rotation_deg = DegFromRad(std::sqrt(var_r / n * (n - 1) / n));
    progress(Format("      chain: RMS %.3g mm / %.3g deg (max %.3g mm / %.3g deg); cross-validation: %.3g px RMS",
                    s.chain.rms_translation, s.chain.rms_rotation_deg, s.chain.max_translation,
                    s.chain.max_rotation_deg, s.cross.rms_px));
    // RMS distances against the predicted RMS (the row's "sd"): within 3x.
    result.estimates.push_back(Estimate("validation", "chain.rms_translation", "mm", s.chain.rms_translation, 0.0,
                                        s.predicted_rms_translation_mm, 0.0, "1-3 mm (real cell)"));
    result.estimates.push_back(Estimate("validation", "chain.rms_rotation", "deg", s.chain.rms_rotation_deg, 0.0,
                                        s.predicted_rms_rotation_deg, 0.0, "0.2 deg (real cell)"));
    result.estimates.push_back(Estimate("validation", "cross.rms_px", "px", s.cross.rms_px,
                                        result.camera.calibration.corrected.sigma_px, 0.0, 0.0,
                                        "truth column: calibration sigma", false));
    s.seconds = SecondsSince(t0);
  }

  result.all_within = true;
  for (const DemoEstimate& e : result.estimates) result.all_within = result.all_within && e.within;
  result.status = Status::kOk;
  result.seconds = SecondsSince(t_all);
  if (!result.all_within) {
    std::ostringstream os;
    os << "outside 3 sd:";
    for (const DemoEstimate& e : result.estimates)
      if (!e.within) os << " " << e.stage << "/" << e.name;
    result.message = os.str();
  }
  return result;
}

}  // namespace eyeinhand
