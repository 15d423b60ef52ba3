// From images of the disk target to calibration without the centroid bias.
//
// The detector (image/disk_detector.h) measures the centre of gravity of each disk's image, which is
// the area centroid of the projected disk, not the projection of the disk's centre: under
// perspective the image of a circle is an ellipse whose centre is displaced toward the vanishing
// line, and lens distortion displaces it further (Heikkila 2000, "Geometric camera calibration
// using circular control points", IEEE PAMI 22(10), eq. (9)-(12); OpenCV issue #7312). The bias
//
//   b_i(camera, pose) = AreaCentroid(Project(disk_i)) - Project(centre_i)   (image/disk_projection.h)
//
// grows with the disk's radius in pixels, the tilt of the target and the distortion (0.02-0.04 px
// RMS in the report's 256 x 256 setup, 0.1-0.2 px for strongly tilted targets). It is predicted with
// the current estimate of the camera and the pose and subtracted from the raw centroids; since the
// estimate itself came from biased points the two steps are iterated:
//
//   k = 0: calibrate on the raw centroids m_i
//   k > 0: m_i' = m_i - b_i(camera_k-1, pose_k-1); calibrate on m_i'
//   stop when the bias changes by less than tolerance_px (usually 2-3 iterations: b depends on the
//   model only to first order in its error).
//
// The detector's output as a View is in detect/target_view.h.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

// ---- bias prediction and correction ----
// Predicted bias of each point (object = disk centre in a plane z_o = const, radius `radius`).
// Points whose disk is not entirely in front of the camera get a zero bias.
std::vector<Eigen::Vector2d> PredictCentroidBias(const Camera& camera, const Rigid3& cam_from_object,
                                                 std::span<const PointObservation> points, double radius);

// raw - PredictCentroidBias(...), same names and order.
View CorrectCentroidBias(const View& raw, const Camera& camera, const Rigid3& cam_from_object,
                         double radius);

struct CentroidBiasOptions {
  double radius = 8.0;       // disk radius, object units
  int max_iterations = 5;    // correction rounds after the raw calibration
  double tolerance_px = 1e-4;  // stop when the largest change of a bias is below this
  bool IsValid(std::string* why = nullptr) const;
};

struct BiasCorrectedCalibration : ResultStatus {
  CalibrationResult raw;        // calibration on the raw centroids (k = 0)
  CalibrationResult corrected;  // final calibration on the corrected points
  std::vector<View> corrected_views;
  int iterations = 0;             // correction rounds done
  double max_bias_px = 0.0;       // largest predicted bias
  double rms_bias_px = 0.0;       // RMS predicted bias
  double last_change_px = 0.0;    // largest bias change in the last round
};

// CalibrateCamera iterated with the bias correction (see the top of this file).
BiasCorrectedCalibration CalibrateWithCentroidBias(const std::vector<View>& raw_views, int width,
                                                   int height, const CentroidBiasOptions& bias_options,
                                                   const CalibrationOptions& options = {});

struct BiasCorrectedPose : ResultStatus {
  PoseResult raw;
  PoseResult corrected;
  View corrected_view;
  int iterations = 0;
  double max_bias_px = 0.0;
  double rms_bias_px = 0.0;
  double last_change_px = 0.0;
};

// EstimatePose (known intrinsics) iterated with the bias correction.
BiasCorrectedPose EstimatePoseWithCentroidBias(const Camera& camera, const View& raw_view,
                                               const CentroidBiasOptions& bias_options,
                                               const PoseOptions& options = {});

}  // namespace eyeinhand
