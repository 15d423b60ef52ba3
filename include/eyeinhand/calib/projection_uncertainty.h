// How well a calibration knows where a point projects (after mrcal's projection uncertainty).
//
// A calibration estimates the camera parameters c and the poses cam_from_object_j of the N views;
// the camera frame itself is only known through those poses. The point seen at `pixel` at
// `distance` is therefore fixed where the views put it, as mrcal does: with the calibration's
// estimates, x = distance * ray(pixel) in the camera frame is x_j = object_from_cam_j x in each
// view's object frame. A calibration from new noise (parameters c', poses R'_j, t'_j) puts it at
// the mean of the views' images of those object points and projects it with its own parameters,
//
//   x' = (1/N) sum_j (R'_j x_j + t'_j),        pixel' = project(c', x').
//
// To first order, with the rotation vectors v_j of the poses,
//
//   d pixel' = J_c dc + sum_j J_x (1/N) [ -Skew(R_j x_j) J_l(v_j)   I ] dp_j = J_c dc + sum_j J_j dp_j,
//
// J_c = d pixel / d c and J_x = d pixel / d x at (c, x). The joint covariance of (c, p_1..p_N) is
// the calibration's full sigma^2 (J^T J)^-1 (its Schur form: CalibrationResult::covariance = Sigma_c,
// and per view dp_j = A_j dc + e_j with e_j independent of covariance C_j,
// ViewCalibration::pose_from_params and pose_covariance_given_params), so
//
//   Sigma_pixel = M Sigma_c M^T + sum_j J_j C_j J_j^T,      M = J_c + sum_j J_j A_j.
//
// At an infinite distance x is a direction: the translations drop out (R_j x_j only). With one
// view the point is fixed in that view's object frame. Without the poses (the intrinsics-only
// overload) it is J_c Sigma_c J_c^T, the spread of the projection of a point fixed in the camera
// frame, which ignores that the camera frame moves with the poses.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

// Intrinsics only: J_c Sigma_c J_c^T at x = distance * ray(pixel) (a point fixed in the camera
// frame); nullopt when the pixel has no ray, the distance is not positive or the covariance is not
// NumParams() x NumParams().
std::optional<Eigen::Matrix2d> ProjectionCovariance(const Camera& camera,
                                                    const Eigen::MatrixXd& param_covariance,
                                                    const Eigen::Vector2d& pixel, double distance);

// Intrinsics and poses (the header's equation), for a usable calibration with its covariance;
// distance > 0, +infinity allowed. nullopt when the pixel has no ray, the point does not project
// or the calibration carries no covariance.
std::optional<Eigen::Matrix2d> ProjectionCovariance(const CalibrationResult& calibration,
                                                    const Eigen::Vector2d& pixel, double distance);

// The projection sd over the image: a cols x rows grid of pixels from (0, 0) to (width - 1,
// height - 1), evenly spaced, row by row; per pixel the sd in its worst direction, sqrt of the
// largest eigenvalue of Sigma_pixel (NaN where the pixel has no ray).
struct ProjectionUncertaintyGrid : ResultStatus {
  double distance = 0.0;
  int cols = 0;
  int rows = 0;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> sd_px;
  // Over the pixels that have a value.
  double median_sd_px = 0.0;
  double worst_sd_px = 0.0;
  Eigen::Vector2d worst_pixel = Eigen::Vector2d::Zero();
};

// cols, rows >= 2 and at most 1000 (rows 0: in the image's aspect ratio, as ProjectionDiffOptions);
// distance > 0 (or +infinity).
ProjectionUncertaintyGrid ProjectionUncertaintyOverImage(const CalibrationResult& calibration,
                                                         double distance, int cols, int rows);

// The distance the calibration saw its points at: the median over the views of the distance
// from the camera to the centroid of the view's object points (0 without views).
double MedianViewDistance(const CalibrationResult& calibration, std::span<const View> views);

}  // namespace eyeinhand
