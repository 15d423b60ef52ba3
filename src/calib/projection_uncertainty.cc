#include "eyeinhand/calib/projection_uncertainty.h"

#include "calib_internal.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "eyeinhand/geometry/rotation.h"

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

std::optional<Eigen::Matrix2d> ProjectionCovariance(const CalibrationResult& calibration,
                                                    const Eigen::Vector2d& pixel, double distance) {
  const Camera& camera = calibration.camera;
  const int n = camera.NumParams();
  const auto& views = calibration.views;
  if (calibration.covariance.rows() != n || calibration.covariance.cols() != n || views.empty() ||
      !(distance > 0.0))
    return std::nullopt;
  for (const ViewCalibration& v : views)
    if (v.pose_from_params.cols() != n) return std::nullopt;
  const std::optional<Eigen::Vector3d> ray = camera.RayFromImage(pixel);
  if (!ray) return std::nullopt;
  const bool at_infinity = std::isinf(distance);
  // Projection is scale-invariant: a direction projects as any point along it.
  const Eigen::Vector3d x = at_infinity ? *ray : Eigen::Vector3d(distance * *ray);
  Eigen::Vector2d projected;
  Eigen::Matrix<double, 2, 3> J_x;
  Eigen::Matrix<double, 2, Eigen::Dynamic> J_c(2, n);
  if (!camera.Project(x, &projected, &J_x, &J_c)) return std::nullopt;
  const double inv_n = 1.0 / static_cast<double>(views.size());
  Eigen::Matrix<double, 2, Eigen::Dynamic> M = J_c;
  Eigen::Matrix2d independent = Eigen::Matrix2d::Zero();
  for (const ViewCalibration& v : views) {
    // R_j x_j = x - t_j (a point), or x (a direction: the view's translation does not move it).
    const Eigen::Vector3d rotated = at_infinity ? x : Eigen::Vector3d(x - v.cam_from_object.translation);
    Eigen::Matrix<double, 2, 6> J_j;
    J_j.leftCols<3>() = -inv_n * J_x * Skew(rotated) * LeftJacobianSO3(v.cam_from_object.RotationVector());
    if (at_infinity)
      J_j.rightCols<3>().setZero();
    else
      J_j.rightCols<3>() = inv_n * J_x;
    M.noalias() += J_j * v.pose_from_params;
    independent.noalias() += J_j * v.pose_covariance_given_params * J_j.transpose();
  }
  return Eigen::Matrix2d(M * calibration.covariance * M.transpose() + independent);
}

ProjectionUncertaintyGrid ProjectionUncertaintyOverImage(const CalibrationResult& calibration,
                                                         double distance, int cols, int rows) {
  ProjectionUncertaintyGrid grid;
  if (rows == 0) rows = internal::ImageGridRows(cols, calibration.camera.width(), calibration.camera.height());
  if (cols < 2 || rows < 2 || cols > 1000 || rows > 1000) {
    grid.message = "the grid needs 2 to 1000 columns and rows";
    return grid;
  }
  if (!(distance > 0.0)) {
    grid.message = "the distance must be positive (or infinite)";
    return grid;
  }
  const int n = calibration.camera.NumParams();
  if (!calibration.IsUsable() || calibration.covariance.rows() != n || calibration.views.empty()) {
    grid.message = "the calibration has no covariance";
    return grid;
  }
  grid.distance = distance;
  grid.cols = cols;
  grid.rows = rows;
  const double w = calibration.camera.width() - 1.0, h = calibration.camera.height() - 1.0;
  std::vector<double> valid;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d pixel(w * c / (cols - 1), h * r / (rows - 1));
      grid.pixels.push_back(pixel);
      const std::optional<Eigen::Matrix2d> cov = ProjectionCovariance(calibration, pixel, distance);
      double sd = std::numeric_limits<double>::quiet_NaN();
      if (cov) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(*cov, Eigen::EigenvaluesOnly);
        sd = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
        valid.push_back(sd);
        if (sd > grid.worst_sd_px) {
          grid.worst_sd_px = sd;
          grid.worst_pixel = pixel;
        }
      }
      grid.sd_px.push_back(sd);
    }
  if (valid.empty()) {
    grid.status = Status::kDegenerate;
    grid.message = "no pixel of the grid has a ray";
    return grid;
  }
  std::sort(valid.begin(), valid.end());
  const size_t m = valid.size();
  grid.median_sd_px = m % 2 == 1 ? valid[m / 2] : 0.5 * (valid[m / 2 - 1] + valid[m / 2]);
  grid.status = Status::kOk;
  return grid;
}

double MedianViewDistance(const CalibrationResult& calibration, std::span<const View> views) {
  std::vector<double> d;
  for (size_t j = 0; j < views.size() && j < calibration.views.size(); ++j) {
    if (views[j].points.empty()) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const PointObservation& p : views[j].points) centroid += p.object;
    centroid /= static_cast<double>(views[j].points.size());
    d.push_back((calibration.views[j].cam_from_object * centroid).norm());
  }
  if (d.empty()) return 0.0;
  std::sort(d.begin(), d.end());
  const size_t m = d.size();
  return m % 2 == 1 ? d[m / 2] : 0.5 * (d[m / 2 - 1] + d[m / 2]);
}

}  // namespace eyeinhand
