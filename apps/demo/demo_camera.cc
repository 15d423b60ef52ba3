// Stage 2 of the demo (demo.h): camera calibration, RR-0994 ch. 3. Disks: the report's 5 stage
// images, one view, CalibrateWithCentroidBias. Chessboard: 12 views of the board, one view each,
// CalibrateCamera with the OpenCV model.
#include <algorithm>
#include <cmath>
#include <span>

#include "demo/demo_internal.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/robot/robot_model.h"

namespace eyeinhand::demo_internal {
namespace {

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

Status RunDiskCameraStage(const StageContext& ctx, DemoResult* result) {
  const auto t0 = Clock::now();
  DemoCameraStage& s = result->camera;
  s.true_camera = ctx.scene.camera;
  s.true_cam_from_object = ctx.scene.cam_from_object;
  s.target = ctx.scene.target;
  ctx.progress(Format("[2/4] camera calibration (ch. 3): rendering the %zu stage images of the %dx%d grid (%dx%d, noise %.3g grey levels)",
                  ctx.scene.target.stage_z.size(), ctx.scene.target.rows, ctx.scene.target.cols, ctx.scene.camera.width(),
                  ctx.scene.camera.height(), ctx.options.image_noise));
  RenderOptions ro;
  ro.noise_sigma = ctx.options.image_noise;
  ro.seed = ctx.options.seed;
  s.images = RenderStageImages(ctx.scene.camera, ctx.scene.cam_from_object, ctx.scene.target, ro);
  View raw_view;
raw_view.name = "stages";
  for (size_t k = 0; k < s.images.size(); ++k) {
    const RenderResult& img = s.images[k];
    if (!img.IsUsable()) return Fail(result, img.status, "RenderTarget stage " + std::to_string(k) + ": " + img.message);
    s.detections.push_back(DetectTargetView(img.image, ctx.scene.target, static_cast<int>(k), "stage" + std::to_string(k)));
    const ViewDetection& d = s.detections.back();
    if (!d.IsUsable())
      return Fail(result, d.status, "DetectTargetView stage " + std::to_string(k) + ": " + d.message);
    // Disks the detector rejects (cut by the image border: their centroid would be biased) are
    // reported and left out, never guessed. The report's scene has none: its 3 disks of stage 0
    // nearest the border lie 6.5-7.7 px from it (~3 px of background beside them) and are measured.
    for (const auto& [row, col] : d.missing) s.missing.push_back({static_cast<int>(k), row, col});
    for (const PointObservation& p : d.view.points) raw_view.points.push_back(p);
  }
  if (raw_view.points.size() < 0.9 * ctx.scene.target.DisksPerPlane() * s.images.size())
    return Fail(result, Status::kDegenerate,
                Format("only %zu of %zu disks detected", raw_view.points.size(),
                       ctx.scene.target.DisksPerPlane() * s.images.size()));
  ctx.progress(Format("      detected %zu of %zu disks in %zu images (%zu cut by the border, rejected and left out); one view: "
                  "the stage positions share the pose",
                  raw_view.points.size(), ctx.scene.target.DisksPerPlane() * s.images.size(), s.images.size(),
                  s.missing.size()));
  CalibrationOptions& copt = s.calibration_options;  // rr0994 model: Lagrange (3.6)-(3.14), then (3.15)
  s.raw_views = {raw_view};
s.calibration = CalibrateWithCentroidBias(s.raw_views, ctx.scene.camera.width(), ctx.scene.camera.height(), ctx.bias_options, copt);
  if (!s.calibration.IsUsable())
    return Fail(result, s.calibration.status, "CalibrateWithCentroidBias: " + s.calibration.message);
  const CalibrationResult& c = s.calibration.corrected;
  // Centroid errors against the true projected centres (raw detection, final correction).
  double raw_sq = 0.0, cor_sq = 0.0;
  int raw_n = 0, cor_n = 0;
  for (size_t k = 0; k < s.images.size(); ++k) {
    std::vector<PointObservation> stage_raw, stage_cor;
    for (const PointObservation& p : raw_view.points)
      if (StageOf(ctx.scene.target, p.object.z()) == std::to_string(k)) stage_raw.push_back(p);
    for (const PointObservation& p : s.calibration.corrected_views.at(0).points)
      if (StageOf(ctx.scene.target, p.object.z()) == std::to_string(k)) stage_cor.push_back(p);
    AccumulateCentreError(ctx.scene.target, s.images[k], stage_raw, &raw_sq, &raw_n);
    AccumulateCentreError(ctx.scene.target, s.images[k], stage_cor, &cor_sq, &cor_n);
  }
  s.raw_centroid_rms_px = std::sqrt(raw_sq / std::max(1, raw_n));
  s.corrected_centroid_rms_px = std::sqrt(cor_sq / std::max(1, cor_n));
  ctx.progress(Format("      raw C2 %.4g px^2, bias-corrected C2 %.4g px^2 on %d points (%d correction rounds, bias RMS %.3g px); "
                  "centre error vs truth %.4f -> %.4f px RMS",
                  s.calibration.raw.c2, c.c2, c.num_points, s.calibration.iterations, s.calibration.rms_bias_px,
                  s.raw_centroid_rms_px, s.corrected_centroid_rms_px));
  const char* names[] = {"fx", "fy", "cx", "cy", "kd"};
  const char* units[] = {"px", "px", "px", "px", "1/px^2"};
  const char* report[] = {"Fx=387 (camera 1)", "Fy=578", "Xc=120", "Yc=153", "Kd=-4e-7"};
  for (int p = 0; p < 5; ++p)
    result->estimates.push_back(Estimate("camera", names[p], units[p], c.camera.params()[p], ctx.scene.camera.params()[p],
                                        c.stddev.at(p), 0.0, report[p]));
  result->estimates.push_back(Estimate("camera", "C2", "px^2", c.c2, 0.0, 0.0, 0.0, "C2=30.5 on 240 points", false));
  s.seconds = SecondsSince(t0);
  return Status::kOk;
}

// The chessboard's poses in front of the camera: tilts to 35 deg about both board axes, turns about
// the optical axis, distances 480-650 mm, the board moved over the image (its centre's offset from
// the principal point, px). The whole board, its outer squares included, stays inside the image.
struct BoardView {
  double rx_deg, ry_deg, rz_deg, distance_mm, u_px, v_px;
};
constexpr BoardView kBoardViews[] = {
    {0, 0, 0, 520, 0, 0},        {35, 0, 5, 560, 0, -20},      {-35, 0, -5, 560, 0, 20},
    {0, 35, 10, 560, -30, 0},    {0, -35, -10, 560, 30, 0},    {25, 25, 20, 600, -60, -50},
    {-25, 25, -20, 600, 60, -50}, {25, -25, 30, 600, -60, 50},  {-25, -25, -30, 600, 60, 50},
    {15, -10, 90, 520, 0, 0},    {10, 20, 45, 650, 110, 70},   {-20, -15, -45, 650, -110, -70}};

Rigid3 BoardPose(const ChessboardTarget& board, const Camera& camera, const BoardView& v) {
  const Eigen::Vector3d centre((board.cols - 1) * 0.5 * board.square, (board.rows - 1) * 0.5 * board.square, 0.0);
  const Eigen::Matrix3d r = AxisRotation(Eigen::Vector3d::UnitZ(), RadFromDeg(v.rz_deg)) *
                            AxisRotation(Eigen::Vector3d::UnitX(), RadFromDeg(v.rx_deg)) *
                            AxisRotation(Eigen::Vector3d::UnitY(), RadFromDeg(v.ry_deg));
  const double fx = camera.params()[0], fy = camera.params()[1];
  const Eigen::Vector3d p(v.u_px * v.distance_mm / fx, v.v_px * v.distance_mm / fy, v.distance_mm);
  return {r, p - r * centre};
}

Status RunChessboardCameraStage(const StageContext& ctx, DemoResult* result) {
  const auto t0 = Clock::now();
  DemoCameraStage& s = result->camera;
  s.true_camera = ctx.board_camera;
  s.board = ctx.board;
  const int n_views = static_cast<int>(std::size(kBoardViews));
  ctx.progress(Format("[2/4] camera calibration (ch. 3): rendering %d views of the %dx%d chessboard (%dx%d, noise %.3g grey levels)",
                      n_views, ctx.board.rows, ctx.board.cols, ctx.board_camera.width(), ctx.board_camera.height(),
                      ctx.options.image_noise));
  RenderOptions ro;
  ro.noise_sigma = ctx.options.image_noise;
  double err_sq = 0.0;
  int err_n = 0;
  for (int k = 0; k < n_views; ++k) {
    const std::string name = "board" + std::to_string(k + 1);
    s.true_cam_from_board.push_back(BoardPose(ctx.board, ctx.board_camera, kBoardViews[k]));
    ro.seed = ctx.options.seed + k;
    s.board_images.push_back(RenderChessboard(ctx.board_camera, s.true_cam_from_board.back(), ctx.board, ro));
    const ChessboardRenderResult& img = s.board_images.back();
    if (!img.IsUsable()) return Fail(result, img.status, "RenderChessboard " + name + ": " + img.message);
    s.board_detections.push_back(DetectChessboardView(img.image, ctx.board, name));
    const ChessboardViewDetection& d = s.board_detections.back();
    if (!d.IsUsable()) return Fail(result, d.status, "DetectChessboardView " + name + ": " + d.message);
    if (static_cast<int>(d.view.points.size()) != ctx.board.NumCorners())
      return Fail(result, Status::kDegenerate,
                  Format("%s: %zu of %d corners detected", name.c_str(), d.view.points.size(), ctx.board.NumCorners()));
    for (size_t i = 0; i < d.view.points.size(); ++i) {
      const RenderedCorner& truth = img.corners[d.detection.corners[i].row * ctx.board.cols + d.detection.corners[i].col];
      err_sq += (d.view.points[i].image - truth.px).squaredNorm();
      ++err_n;
    }
    s.raw_views.push_back(d.view);
  }
  s.raw_centroid_rms_px = s.corrected_centroid_rms_px = std::sqrt(err_sq / std::max(1, err_n));
  CalibrationOptions& copt = s.calibration_options;
  copt.model = CameraModelId::kOpenCv;
  copt.fixed = {{"k3", 0.0}};
  BiasCorrectedCalibration& bc = s.calibration;
  bc.raw = CalibrateCamera(s.raw_views, ctx.board_camera.width(), ctx.board_camera.height(), copt);
  bc.status = bc.raw.status;
  bc.message = bc.raw.message;
  if (!bc.raw.IsUsable()) return Fail(result, bc.status, "CalibrateCamera: " + bc.message);
  bc.corrected = bc.raw;  // corners have no centroid bias
  bc.corrected_views = s.raw_views;
  const CalibrationResult& c = bc.corrected;
  ctx.progress(Format("      detected %d corners in %d images; C2 %.4g px^2 on %d points; corner error vs truth %.4f px RMS",
                      err_n, n_views, c.c2, c.num_points, s.raw_centroid_rms_px));
  const std::span<const std::string_view> names = c.camera.ParamNames();
  for (size_t p = 0; p < names.size(); ++p) {
    if (!(c.stddev.at(p) > 0.0)) continue;  // held fixed
    const bool pixels = p < 4;
    result->estimates.push_back(Estimate("camera", std::string(names[p]), pixels ? "px" : "", c.camera.params()[p],
                                         ctx.board_camera.params()[p], c.stddev.at(p), 0.0, ""));
  }
  result->estimates.push_back(Estimate("camera", "C2", "px^2", c.c2, 0.0, 0.0, 0.0, "", false));
  s.seconds = SecondsSince(t0);
  return Status::kOk;
}

}  // namespace

Status RunCameraStage(const StageContext& ctx, DemoResult* result) {
  return ctx.options.target == DemoTarget::kChessboard ? RunChessboardCameraStage(ctx, result)
                                                       : RunDiskCameraStage(ctx, result);
}

}  // namespace eyeinhand::demo_internal
