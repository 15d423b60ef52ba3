#include "eyeinhand/handeye/camera_uncertainty.h"

#include <cmath>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {

CameraUncertaintyResult PropagateCameraUncertainty(std::span<const HandEyePose> poses, const Camera& camera,
                                                   const Eigen::MatrixXd& camera_covariance,
                                                   const HandEyePoseEstimator& estimate_poses,
                                                   const HandEyeOptions& options) {
  CameraUncertaintyResult out;
  const int np = camera.NumParams();
  if (camera_covariance.rows() != np || camera_covariance.cols() != np) {
    out.message = "camera covariance is " + std::to_string(camera_covariance.rows()) + " x " +
                  std::to_string(camera_covariance.cols()) + ", expected " + std::to_string(np) + " x " +
                  std::to_string(np) + " (one row per camera parameter)";
    return out;
  }
  if (!camera_covariance.allFinite()) {
    out.message = "camera covariance has a non-finite entry";
    return out;
  }
  if (!estimate_poses) {
    out.message = "no pose estimator";
    return out;
  }
  std::string why;
  if (!options.IsValid(&why)) {
    out.message = "hand-eye options: " + why;
    return out;
  }
  auto solve_with = [&](const Camera& cam, Rigid3* x, std::string* message) -> bool {
    std::vector<HandEyePose> moved(poses.begin(), poses.end());
    if (!estimate_poses(cam, &moved) || moved.size() != poses.size()) {
      *message = "the pose estimator failed with the camera moved by 1 sd";
      return false;
    }
    const HandEyeResult r = CalibrateHandEye(moved, options, &cam);
    if (!r.IsUsable()) {
      *message = "hand-eye with the camera moved by 1 sd: " + r.message;
      return false;
    }
    *x = r.wrist_from_cam;
    return true;
  };
  out.jacobian = Eigen::MatrixXd::Zero(6, np);
  for (int k = 0; k < np; ++k) {
    const double h = std::sqrt(camera_covariance(k, k));
    if (!(h > 0.0)) continue;
    Camera plus = camera, minus = camera;
    plus.mutable_params()[k] += h;
    minus.mutable_params()[k] -= h;
    Rigid3 xp, xm;
    if (!solve_with(plus, &xp, &out.message) || !solve_with(minus, &xm, &out.message)) {
      out.status = Status::kNoConvergence;
      return out;
    }
    out.jacobian.block<3, 1>(0, k) = VectorFromRotation(xp.rotation * xm.rotation.transpose()) / (2.0 * h);
    out.jacobian.block<3, 1>(3, k) = (xp.translation - xm.translation) / (2.0 * h);
  }
  out.covariance = out.jacobian * camera_covariance * out.jacobian.transpose();
  out.status = Status::kOk;
  return out;
}

}  // namespace eyeinhand
