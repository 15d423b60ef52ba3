// Uncertainty of wrist_from_cam due to the camera's intrinsics.
//
// CalibrateHandEye's covariance (kRefine) holds the camera exact. A calibrated camera carries its
// own error, common to every pose (a focal length error scales every depth), so it does not average
// out over the poses. To first order
//
//   Cov(X) = Cov(X | camera) + J Cov(camera) J^T,   J = d(rotation left perturbation, translation of X) / d params,
//
// J by central differences: for each camera parameter k with sd_k > 0 the poses are re-estimated
// with the camera moved by +-sd_k (the caller's pose estimator: EstimatePose, with the centroid-bias
// correction or not) and the hand-eye calibration repeated; column k = (X(+) - X(-)) / (2 sd_k),
// the rotation part log(R(+) R(-)^T) / (2 sd_k).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

// Re-estimates cam_from_object (and the points, when a correction changes them) of every pose with
// `camera`; `poses` holds the poses to update, in input order. Returns false when a pose fails.
using HandEyePoseEstimator = std::function<bool(const Camera& camera, std::vector<HandEyePose>* poses)>;

struct CameraUncertaintyResult : ResultStatus {
  Eigen::MatrixXd jacobian;            // 6 x NumParams (zero columns for parameters with sd 0)
  Matrix6d covariance = Matrix6d::Zero();  // J Cov(camera) J^T
};

// J Cov(camera) J^T for the hand-eye calibration CalibrateHandEye(poses, options, &camera) (see the
// top of the file). camera_covariance is NumParams x NumParams (CalibrationResult::covariance).
CameraUncertaintyResult PropagateCameraUncertainty(std::span<const HandEyePose> poses, const Camera& camera,
                                                   const Eigen::MatrixXd& camera_covariance,
                                                   const HandEyePoseEstimator& estimate_poses,
                                                   const HandEyeOptions& options = {});

}  // namespace eyeinhand
