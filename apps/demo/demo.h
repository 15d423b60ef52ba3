// The whole of RR-0994 end to end on a simulated cell, through rendered images and detection
// (`eyeinhand demo`, docs/demo.md). An application of the library (apps/), not part of it: one
// function per stage (demo_zeros.cc, demo_camera.cc, demo_handeye.cc, demo_validation.cc).
//
//  1. Joint zeros (ch. 2): a simulated A.I.D. V5 cell (sim/robot_cell.h) whose true zeros differ
//     from the nominal ones; the three procedures (2.2), (2.3), (2.4)-(2.6) and the check of sec. 2.5
//     (robot/joint_zeros.h FindJointZeros). A second cell with the report-like construction defects
//     (axes not concurrent) shows the report's figure: q0_5 exact, ~1 px left for q0_2/q0_3.
//  2. Camera calibration (ch. 3): the 5 stage images of the 6 x 8 disk grid of the report's scene
//     (sim/rr0994_study.h) rendered with sensor noise, disks detected (DetectTargetView), one view of
//     240 points, CalibrateCamera (Lagrange + nonlinear (3.15)) iterated with the centroid-bias
//     correction (detect/centroid_bias.h).
//     With DemoTarget::kChessboard instead: a 9 x 6 chessboard seen in 12 views by a 640 x 480
//     camera with radial distortion (OpenCV model, k3 fixed), corners detected (DetectChessboardView),
//     a multi-view calibration; chessboard corners have no centroid bias, so raw = corrected.
//  3. Hand-eye (ch. 4): wrist rotations only (joints 4-6 about a central configuration), one rendered
//     image of the grid per pose, detection, EstimatePose with the calibrated camera (bias corrected),
//     base_from_wrist from the robot model with the identified zeros; Tsai-Lenz (4.9) and the joint
//     refinement on the image points.
//  4. Validation (ch. 5): ValidateChain (5.1) and the two-fold cross-validation.
//
//     (The chessboard path: the same wrist rotations, the board seen by its camera, EstimatePose.)
// Truth of the hand-eye stage: the camera is mounted at HandEyeStudyWristFromCam() on the TRUE wrist. The
// model's wrist frame differs from the true one by the zeros the camera cannot identify (q0_1 is a
// rotation of the base frame, absorbed by base_from_object; q0_6 a rotation about the flange,
// absorbed by wrist_from_cam), so the truth an estimate is compared with is the camera in the
// MODEL's wrist frame: wrist_from_cam_model = BaseFromWrist_model(q)^-1 BaseFromWrist_model'(q)
// HandEyeStudyWristFromCam(), model' = the model with the true q0_6 (independent of q).
//
// RunDemo never prints: progress lines go to DemoOptions::progress; every result is returned.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/detect/centroid_bias.h"
#include "eyeinhand/detect/target_view.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/handeye/validation.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/robot/joint_zeros.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/target/chessboard.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/status.h"
#include "eyeinhand/util/random.h"

namespace eyeinhand {

// The calibration target of stages 2-4.
enum class DemoTarget {
  kDisks,       // the report's 6 x 8 disk grid on its 5-position stage, 256 x 256 camera
  kChessboard,  // a 9 x 6 (inner corners) chessboard of 25 mm squares, 640 x 480 camera
};

struct DemoOptions {
  Seed seed = 1;
  DemoTarget target = DemoTarget::kDisks;
  // Sensor noise of the rendered images, standard deviation in grey levels (8-bit).
  double image_noise = 2.0;
  // Gaussian noise (px, sd) on the image points of the ch. 2 cell (0: noise-free searches).
  double zeros_noise_px = 0.1;
  // Also run the ch. 2 procedures on a cell with the report-like defects (non-concurrent axes).
  bool defect_run = true;
  int handeye_poses = 8;              // wrist rotations (>= 6 for the cross-validation)
  double wrist_rotation_deg = 5.0;    // amplitude of the wrist rotations (joints 4, 5)
  double target_distance_mm = 750.0;  // camera to target centre at the central pose
  // Progress lines (one per stage and step); may be empty.
  std::function<void(const std::string&)> progress;
  bool IsValid(std::string* why = nullptr) const;
};

// One estimated quantity beside its truth and the report's figure.
struct DemoEstimate {
  std::string stage;  // "zeros", "camera", "handeye", "validation"
  std::string name;   // e.g. "q0_2", "fx", "wrist_from_cam.tz"
  std::string unit;   // "deg", "px", "mm", "1/px^2"
  double estimate = 0.0;
  double truth = 0.0;
  double sd = 0.0;          // predicted standard deviation (0: noise-free / not available)
  double tolerance = 0.0;   // |estimate - truth| allowed: 3 sd (+ numerical floor)
  bool checked = false;     // has a predicted uncertainty and is tested against the truth
  bool within = true;       // |estimate - truth| <= tolerance (true when not checked)
  std::string report;       // the report's figure, text ("" when none)
};

struct DemoZerosStage {
  JointVector nominal = JointVector::Zero();
  JointVector truth = JointVector::Zero();
  JointZeroReport report;       // the cell without defects: its zeros are used downstream
  bool has_defect_run = false;
  JointVector defect_truth = JointVector::Zero();
  JointZeroReport defect_report;  // report-like defects (non-concurrent wrist axes)
  RobotModel true_model;          // the true arm of the cell (true zeros)
  RobotModel identified_model;    // nominal with the identified zeros
  double seconds = 0.0;
};

struct DemoCameraStage {
  Camera true_camera;
  std::vector<View> raw_views;  // detected points: disks one view (the stages share the pose), chessboard one per image
  CalibrationOptions calibration_options;  // the model and fixed parameters used
  BiasCorrectedCalibration calibration;    // chessboard: corrected = raw, no correction rounds
  double raw_centroid_rms_px = 0.0;        // detected vs true projected point
  double corrected_centroid_rms_px = 0.0;  // after the final bias correction (chessboard: = raw)
  double seconds = 0.0;
  // Disks (DemoTarget::kDisks): the 5 stage images and their detections.
  Rigid3 true_cam_from_object;
  DiskGridTarget target;
  std::vector<RenderResult> images;       // one per stage position
  std::vector<ViewDetection> detections;  // one per image
  struct MissingDisk {
    int stage = 0, row = 0, col = 0;
  };
  std::vector<MissingDisk> missing;       // disks not detected (cut by the image border, or not found)
  // Chessboard (DemoTarget::kChessboard): one image and detection per board pose.
  ChessboardTarget board;
  std::vector<Rigid3> true_cam_from_board;
  std::vector<ChessboardRenderResult> board_images;
  std::vector<ChessboardViewDetection> board_detections;

  int NumImages() const { return static_cast<int>(images.size() + board_images.size()); }
  const GrayImage& Image(int k) const;  // k < NumImages(): disk stages, then board images
};

struct DemoHandEyeStage {
  Rigid3 true_wrist_from_cam;     // in the model's wrist frame (see the top of the file)
  Rigid3 mounted_wrist_from_cam;  // on the true wrist (HandEyeStudyWristFromCam)
  Rigid3 true_base_from_object;
  std::vector<JointVector> joints;   // readings of each pose
  std::vector<Rigid3> true_cam_from_object;
  std::vector<GrayImage> images;     // one rendered image per pose
  std::vector<View> views;           // its detected points (raw: before any bias correction)
  std::vector<BiasCorrectedPose> poses;    // chessboard: corrected = raw, no correction rounds
  std::vector<HandEyePose> handeye_poses;  // model base_from_wrist, estimated cam_from_object, points
  HandEyeResult tsai;
  HandEyeResult refined;
  // Covariance of wrist_from_cam (rotation left perturbation [rad], translation [mm]): the
  // refinement's (camera held exact) plus the calibrated camera's covariance propagated through
  // the pose + hand-eye chain (central differences); the sd the summary uses.
  Matrix6d camera_covariance = Matrix6d::Zero();
  Matrix6d total_covariance = Matrix6d::Zero();
  Eigen::Vector3d rotation_sd_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sd = Eigen::Vector3d::Zero();
  double seconds = 0.0;
};

struct DemoValidationStage {
  ChainValidation chain;
  CrossValidation cross;
  // Spread of the per-pose base_from_object predicted from the EstimatePose covariances.
  double predicted_rms_translation_mm = 0.0;
  double predicted_rms_rotation_deg = 0.0;
  double seconds = 0.0;
};

struct DemoResult : ResultStatus {
  std::string failed_stage;  // "" or the stage that failed ("zeros", "camera", "handeye", "validation")
  DemoZerosStage zeros;
  DemoCameraStage camera;
  DemoHandEyeStage handeye;
  DemoValidationStage validation;
  std::vector<DemoEstimate> estimates;  // the summary, in stage order
  bool all_within = false;              // every checked estimate within its tolerance
  double seconds = 0.0;
};

DemoResult RunDemo(const DemoOptions& options = {});

}  // namespace eyeinhand
