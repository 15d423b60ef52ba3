// Stage 3 of the demo (demo.h): hand-eye, RR-0994 ch. 4. Wrist rotations about a central
// configuration, one rendered image of the target per pose, its pose with the calibrated camera,
// base_from_wrist from the robot model with the identified zeros; Tsai-Lenz (4.9) and the joint
// refinement on the image points; the calibrated camera's covariance propagated.
#include <cmath>
#include <utility>

#include "demo/demo_internal.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/camera_uncertainty.h"
#include "eyeinhand/sim/handeye_sim.h"

namespace eyeinhand::demo_internal {
namespace {

// One pose's image and its detected points (raw), or why not.
struct PoseObservation {
  Status status = Status::kOk;
  std::string message;
  GrayImage image;
  View view;
};

// The disk grid at stage 0: every disk must be inside the image and detected.
PoseObservation ObserveDisks(const StageContext& ctx, const Rigid3& cam_from_object, const std::string& name,
                             const RenderOptions& ro) {
  DiskGridTarget plane = ctx.scene.target;
  plane.stage_z = {0.0};
  PoseObservation o;
  RenderResult img = RenderTarget(ctx.scene.camera, cam_from_object, plane, 0, ro);
  if (!img.IsUsable()) return {img.status, "RenderTarget " + name + ": " + img.message, {}, {}};
  for (const RenderedDisk& d : img.disks)
    if (!d.inside)
      return {Status::kDegenerate,
              Format("%s: disk (%d, %d) leaves the image (lower the wrist rotation)", name.c_str(), d.row, d.col), {}, {}};
  ViewDetection d = DetectTargetView(img.image, plane, 0, name);
  if (!d.IsUsable()) return {d.status, "DetectTargetView " + name + ": " + d.message, {}, {}};
  if (!d.missing.empty())
    return {Status::kDegenerate, Format("%s: %zu disks not detected", name.c_str(), d.missing.size()), {}, {}};
  o.image = std::move(img.image);
  o.view = std::move(d.view);
  return o;
}

// The chessboard: every inner corner inside the image and detected.
PoseObservation ObserveBoard(const StageContext& ctx, const Rigid3& cam_from_object, const std::string& name,
                             const RenderOptions& ro) {
  PoseObservation o;
  ChessboardRenderResult img = RenderChessboard(ctx.board_camera, cam_from_object, ctx.board, ro);
  if (!img.IsUsable()) return {img.status, "RenderChessboard " + name + ": " + img.message, {}, {}};
  for (const RenderedCorner& c : img.corners)
    if (!c.inside)
      return {Status::kDegenerate,
              Format("%s: corner (%d, %d) leaves the image (lower the wrist rotation)", name.c_str(), c.row, c.col), {}, {}};
  ChessboardViewDetection d = DetectChessboardView(img.image, ctx.board, name);
  if (!d.IsUsable()) return {d.status, "DetectChessboardView " + name + ": " + d.message, {}, {}};
  if (static_cast<int>(d.view.points.size()) != ctx.board.NumCorners())
    return {Status::kDegenerate,
            Format("%s: %zu of %d corners detected", name.c_str(), d.view.points.size(), ctx.board.NumCorners()), {}, {}};
  o.image = std::move(img.image);
  o.view = std::move(d.view);
  return o;
}

// The pose of one view with a given camera: disks with the centroid-bias correction, chessboard
// corners as detected (no bias: corrected = raw).
BiasCorrectedPose EstimateViewPose(const StageContext& ctx, const Camera& camera, const View& view) {
  if (ctx.options.target == DemoTarget::kDisks) return EstimatePoseWithCentroidBias(camera, view, ctx.bias_options);
  BiasCorrectedPose p;
  p.raw = EstimatePose(camera, view.points);
  p.status = p.raw.status;
  p.message = p.raw.message;
  p.corrected = p.raw;
  p.corrected_view = view;
  return p;
}

}  // namespace

Status RunHandEyeStage(const StageContext& ctx, DemoResult* result) {
  const auto t0 = Clock::now();
  const DemoOptions& options = ctx.options;
  const bool disks = options.target == DemoTarget::kDisks;
  DemoHandEyeStage& s = result->handeye;
  const RobotModel& true_robot = result->zeros.true_model;
  const RobotModel& model = result->zeros.identified_model;
  const Camera& camera = result->camera.calibration.corrected.camera;
  ctx.progress(Format("[3/4] hand-eye (ch. 4): %d wrist rotations (joints 4-6, +-%.3g deg), one image each, pose by (3.16)%s",
                      options.handeye_poses, options.wrist_rotation_deg, disks ? " + bias correction" : ""));
  // Central configuration (readings): the arm bent, the wrist not singular (q5 away from q0_5).
  JointVector q_c = true_robot.Zeros();
  q_c += Eigen::Matrix<double, 6, 1>(0.0, RadFromDeg(20.0), RadFromDeg(-35.0), 0.0, RadFromDeg(30.0), 0.0);
  const double a = RadFromDeg(options.wrist_rotation_deg);
  const std::vector<Eigen::Vector3d> deltas = {{0, 0, 0},  {a, 0, 0},  {-a, 0, 0},         {0, a, 0},
                                               {0, -a, 0}, {0, 0, 3 * a}, {a, a, -3 * a},  {-a, a, 2 * a}};
  s.mounted_wrist_from_cam = HandEyeStudyWristFromCam();
  // The target seen tilted at target_distance_mm from the camera at q_c.
  const Eigen::Vector3d centre =
      disks ? Eigen::Vector3d(ctx.scene.target.Centre(0, 0, 0) +
                              Eigen::Vector3d((ctx.scene.target.cols - 1) * 0.5 * ctx.scene.target.pitch,
                                              (ctx.scene.target.rows - 1) * 0.5 * ctx.scene.target.pitch, 0.0))
            : Eigen::Vector3d((ctx.board.cols - 1) * 0.5 * ctx.board.square, (ctx.board.rows - 1) * 0.5 * ctx.board.square,
                              0.0);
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
  RenderOptions ro;
  ro.noise_sigma = options.image_noise;
  for (int i = 0; i < options.handeye_poses; ++i) {
    JointVector q = q_c;
    q.tail<3>() += deltas[i];
    s.joints.push_back(q);
    const Rigid3 c_true = (true_robot.BaseFromWrist(q) * s.mounted_wrist_from_cam).Inverse() * s.true_base_from_object;
    s.true_cam_from_object.push_back(c_true);
    ro.seed = options.seed + 100 + i;
    const std::string name = "pose" + std::to_string(i + 1);
    PoseObservation o = disks ? ObserveDisks(ctx, c_true, name, ro) : ObserveBoard(ctx, c_true, name, ro);
    if (o.status != Status::kOk) return Fail(result, o.status, o.message);
    s.images.push_back(std::move(o.image));
    s.views.push_back(std::move(o.view));
    s.poses.push_back(EstimateViewPose(ctx, camera, s.views.back()));
    const BiasCorrectedPose& p = s.poses.back();
    if (!p.IsUsable()) return Fail(result, p.status, "EstimatePose " + name + ": " + p.message);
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
  if (!s.tsai.IsUsable()) return Fail(result, s.tsai.status, "CalibrateHandEye (tsai): " + s.tsai.message);
  HandEyeOptions refine_options;  // kRefine on the image points
  s.refined = CalibrateHandEye(s.handeye_poses, refine_options, &camera);
  if (!s.refined.IsUsable()) return Fail(result, s.refined.status, "CalibrateHandEye (refine): " + s.refined.message);
  if (!s.refined.has_covariance) return Fail(result, Status::kDegenerate, "CalibrateHandEye (refine): no covariance");
  // The refinement's covariance treats the camera as exact; the calibrated camera carries its own
  // error, common to every pose: propagated through the whole pose + hand-eye chain
  // (handeye/camera_uncertainty.h), each pose re-estimated the same way.
  {
    HandEyePoseEstimator estimate_poses = [&](const Camera& cam, std::vector<HandEyePose>* hp) {
      for (size_t i = 0; i < hp->size(); ++i) {
        const BiasCorrectedPose p = EstimateViewPose(ctx, cam, s.views[i]);
        if (!p.IsUsable()) return false;
        (*hp)[i].cam_from_object = p.corrected.cam_from_object;
        (*hp)[i].points = p.corrected_view.points;
      }
      return true;
    };
    HandEyeOptions o;
    o.detect_outliers = false;
    const CameraUncertaintyResult u = PropagateCameraUncertainty(
        s.handeye_poses, camera, result->camera.calibration.corrected.covariance, estimate_poses, o);
    if (!u.IsUsable()) return Fail(result, u.status, "PropagateCameraUncertainty: " + u.message);
    s.camera_covariance = u.covariance;
    s.total_covariance = s.refined.covariance + u.covariance;
    for (int k = 0; k < 3; ++k) {
      s.rotation_sd_deg[k] = DegFromRad(std::sqrt(s.total_covariance(k, k)));
      s.translation_sd[k] = std::sqrt(s.total_covariance(3 + k, 3 + k));
    }
  }
  const Rigid3& x = s.refined.wrist_from_cam;
  const Rigid3& xt = s.true_wrist_from_cam;
  ctx.progress(Format("      Tsai-Lenz: %.4f deg, T = (%.2f, %.2f, %.2f) mm; refined on %zu x %zu points: %.4f deg, "
                  "T = (%.2f, %.2f, %.2f) mm, %.3g px RMS",
                  DegFromRad(AxisAngleFromRotation(s.tsai.wrist_from_cam.rotation).angle),
                  s.tsai.wrist_from_cam.translation.x(), s.tsai.wrist_from_cam.translation.y(),
                  s.tsai.wrist_from_cam.translation.z(), s.handeye_poses.size(),
                  s.handeye_poses[0].points.size(), DegFromRad(AxisAngleFromRotation(x.rotation).angle),
                  x.translation.x(), x.translation.y(), x.translation.z(), s.refined.rms_px.value_or(0.0)));
  // Rotation: components of the rotation vector; the check uses the left perturbation
  // log(R_est R_true^T), the covariance's parameterisation.
  const Eigen::Vector3d v_est = VectorFromRotation(x.rotation), v_true = VectorFromRotation(xt.rotation);
  const Eigen::Vector3d dv = VectorFromRotation(x.rotation * xt.rotation.transpose());
  const char* axes[] = {"x", "y", "z"};
  const char* report_t[] = {"0", "-8", "189"};
  for (int k = 0; k < 3; ++k)
    result->estimates.push_back(Estimate("handeye", std::string("wrist_from_cam.r") + axes[k], "deg",
                                        DegFromRad(v_est[k]), DegFromRad(v_true[k]), s.rotation_sd_deg[k],
                                        0.0, disks && k == 0 ? "|r| = 1.98 deg" : "", true, DegFromRad(dv[k])));
  for (int k = 0; k < 3; ++k)
    result->estimates.push_back(Estimate("handeye", std::string("wrist_from_cam.t") + axes[k], "mm", x.translation[k],
                                        xt.translation[k], s.translation_sd[k], 0.0, disks ? report_t[k] : ""));
  result->estimates.push_back(Estimate("handeye", "wrist_from_cam.angle", "deg", DegFromRad(AxisAngleFromRotation(x.rotation).angle),
                                      DegFromRad(AxisAngleFromRotation(xt.rotation).angle), 0.0, 0.0, disks ? "1.98" : "", false));
  const Rigid3& xs = s.tsai.wrist_from_cam;
  result->estimates.push_back(Estimate("handeye", "tsai.rotation_error", "deg", DegFromRad(AngleBetween(xs.rotation, xt.rotation)),
                                      0.0, 0.0, 0.0, "Tsai-Lenz (4.9), no covariance", false));
  result->estimates.push_back(Estimate("handeye", "tsai.translation_error", "mm", (xs.translation - xt.translation).norm(),
                                      0.0, 0.0, 0.0, "", false));
  s.seconds = SecondsSince(t0);
  return Status::kOk;
}

}  // namespace eyeinhand::demo_internal
