#include "eyeinhand/calib/projection_uncertainty.h"

#include <cmath>

namespace eyeinhand {

std::optional<Eigen::Matrix2d> ProjectionCovariance(const Camera& camera,
                                                    const Eigen::MatrixXd& param_covariance,
                                                    const Eigen::Vector2d& pixel, double distance) {
  const int n = camera.NumParams();
  if (param_covariance.rows() != n || param_covariance.cols() != n || !(distance > 0.0) ||
      !std::isfinite(distance))
    return std::nullopt;
  const std::optional<Eigen::Vector3d> ray = camera.RayFromImage(pixel);
  if (!ray) return std::nullopt;
  Eigen::Vector2d projected;
  Eigen::Matrix<double, 2, Eigen::Dynamic> J(2, n);
  if (!camera.Project(distance * *ray, &projected, nullptr, &J)) return std::nullopt;
  return Eigen::Matrix2d(J * param_covariance * J.transpose());
}

}  // namespace eyeinhand
