#include "eyeinhand/calib/point_set.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "calib_internal.h"

namespace eyeinhand {
namespace internal {

bool CentredPointSvd(std::span<const PointObservation> points, Eigen::Vector3d* centroid,
                     Eigen::Vector3d* singular_values, Eigen::Matrix3d* right_vectors) {
  if (points.empty()) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const PointObservation& p : points) {
    if (!p.object.allFinite()) return false;
    c += p.object;
  }
  c /= static_cast<double>(points.size());
  // R of the QR factorisation of the centred N x 3 matrix, by Householder reflections on blocks of
  // kBatch rows stacked under the current R (fixed size, no heap): R^T R = sum q q^T but, unlike
  // the scatter matrix, R carries the small singular values to full absolute precision.
  constexpr int kBatch = 16;
  Eigen::Matrix<double, 3 + kBatch, 3> w = Eigen::Matrix<double, 3 + kBatch, 3>::Zero();
  int rows = 3;
  auto reduce = [&]() {
    for (int j = 0; j < 3; ++j) {
      double norm2 = 0.0;
      for (int i = j; i < rows; ++i) norm2 += w(i, j) * w(i, j);
      if (norm2 == 0.0) continue;
      const double x0 = w(j, j);
      const double alpha = x0 > 0.0 ? -std::sqrt(norm2) : std::sqrt(norm2);
      // v = (x0 - alpha, w(j+1.., j)); |v|^2 = norm2 - 2 alpha x0 + alpha^2 = 2 (norm2 - alpha x0).
      const double v0 = x0 - alpha;
      const double inv_half_beta = 1.0 / (norm2 - alpha * x0);
      for (int k = j + 1; k < 3; ++k) {
        double dot = v0 * w(j, k);
        for (int i = j + 1; i < rows; ++i) dot += w(i, j) * w(i, k);
        const double f = dot * inv_half_beta;
        w(j, k) -= f * v0;
        for (int i = j + 1; i < rows; ++i) w(i, k) -= f * w(i, j);
      }
      w(j, j) = alpha;
      for (int i = j + 1; i < rows; ++i) w(i, j) = 0.0;
    }
    rows = 3;
  };
  for (const PointObservation& p : points) {
    w.row(rows++) = (p.object - c).transpose();
    if (rows == 3 + kBatch) reduce();
  }
  if (rows > 3) reduce();
  const Eigen::Matrix3d r = w.topRows<3>();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullV);
  Eigen::Matrix3d v = svd.matrixV();
  if (v.determinant() < 0.0) v.col(2) = -v.col(2);
  *centroid = c;
  *singular_values = svd.singularValues();
  *right_vectors = v;
  return true;
}

}  // namespace internal

PointSetShape AnalysePointSet(std::span<const PointObservation> points) {
  PointSetShape shape;
  shape.num_points = static_cast<int>(points.size());
  for (const PointObservation& p : points) {
    if (!p.object.allFinite() || !p.image.allFinite()) {
      shape.all_finite = false;
      return shape;  // geometry not computed
    }
  }
  if (points.empty()) return shape;
  Eigen::Matrix3d v;
  internal::CentredPointSvd(points, &shape.centroid, &shape.singular_values, &v);
  const Eigen::Vector3d& s = shape.singular_values;
  shape.collinear = s(1) <= 1e-9 * s(0);
  shape.coplanar = s(2) <= 1e-9 * s(0);
  shape.normal = v.col(2);
  return shape;
}

}  // namespace eyeinhand
