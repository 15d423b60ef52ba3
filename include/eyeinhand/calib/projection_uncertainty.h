// How well a calibration knows where a point projects (after mrcal's projection uncertainty),
// intrinsics part: the covariance of the camera parameters propagated to the pixel of a point
// fixed in the camera frame,
//
//   Sigma_pixel = J Sigma_params J^T,   J = d pixel / d params at x = distance * ray(pixel),
//
// with Sigma_params = CalibrationResult::covariance (fixed parameters have zero variance). It is
// the spread, over re-calibrations from new noise, of the projection of that camera-frame point.
// The share of the poses (the camera frame itself moving with the views, which mrcal adds) is not
// included.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "eyeinhand/camera/camera.h"

namespace eyeinhand {

// The 2x2 covariance (px^2) of the projection of the point seen at `pixel` at `distance` (along
// the ray, object units); nullopt when the pixel has no ray, the distance is not positive or the
// covariance is not NumParams() x NumParams().
std::optional<Eigen::Matrix2d> ProjectionCovariance(const Camera& camera,
                                                    const Eigen::MatrixXd& param_covariance,
                                                    const Eigen::Vector2d& pixel, double distance);

}  // namespace eyeinhand
