#include "eyeinhand/geometry/rotation.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// Rotation angle in [0, pi] and sin(angle) * axis = Vee(R - R^T) / 2, from (1.6)-(1.7) through atan2
// so that the angle is accurate at both ends of the range.
double AngleOf(const Eigen::Matrix3d& r, Eigen::Vector3d* sin_axis) {
  *sin_axis = 0.5 * Vee(r);
  const double cos_angle = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);  // RR-0994 eq. (1.6)
  return std::atan2(sin_axis->norm(), cos_angle);
}

}  // namespace

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return s;
}

Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& axis, double angle) {
  const double norm = axis.norm();
  EYEINHAND_CHECK(norm > 0.0 && std::isfinite(norm), "rotation axis must be non-zero and finite");
  const Eigen::Vector3d u = axis / norm;
  const double c = std::cos(angle), s = std::sin(angle);
  // RR-0994 eq. (1.5)
  return c * Eigen::Matrix3d::Identity() + (1.0 - c) * u * u.transpose() + s * Skew(u);
}

AxisAngle AxisAngleFromRotation(const Eigen::Matrix3d& r) {
  Eigen::Vector3d sin_axis;
  const double angle = AngleOf(r, &sin_axis);
  AxisAngle out;
  out.angle = angle;
  const double s = sin_axis.norm();
  if (angle < 0.5 * kPi) {
    // (1.7): sin(t) U = Vee(R - R^T)/2, well conditioned away from pi.
    if (s > 0.0) out.axis = sin_axis / s;
    return out;
  }
  // Near pi: (R + R^T)/2 = cos(t) I + (1 - cos(t)) U U^T; read U from its largest column.
  const double c = std::cos(angle);
  const Eigen::Matrix3d uut = (0.5 * (r + r.transpose()) - c * Eigen::Matrix3d::Identity()) / (1.0 - c);
  int k = 0;
  uut.diagonal().maxCoeff(&k);
  Eigen::Vector3d u = uut.col(k) / std::sqrt(std::max(uut(k, k), 1e-300));
  u.normalize();
  if (s > 1e-12 * (1.0 + angle)) {
    if (u.dot(sin_axis) < 0.0) u = -u;  // the sign is carried by the antisymmetric part
  } else {
    int j = 0;
    u.cwiseAbs().maxCoeff(&j);
    if (u(j) < 0.0) u = -u;
  }
  out.axis = u;
  return out;
}

Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& v) {
  const double t2 = v.squaredNorm();
  const Eigen::Matrix3d k = Skew(v);
  double a, b;  // R = I + a K + b K^2, a = sin(t)/t, b = (1 - cos(t))/t^2
  if (t2 < 1e-8) {
    a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

Eigen::Vector3d VectorFromRotation(const Eigen::Matrix3d& r) {
  Eigen::Vector3d sin_axis;
  const double angle = AngleOf(r, &sin_axis);
  if (angle < 1e-4) {
    // t / sin(t) = 1 + t^2/6 + 7 t^4 / 360
    const double t2 = angle * angle;
    return (1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0) * sin_axis;
  }
  const AxisAngle aa = AxisAngleFromRotation(r);
  return aa.angle * aa.axis;
}

Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& v) {
  const double t2 = v.squaredNorm();
  const Eigen::Matrix3d k = Skew(v);
  double a, b;  // J = I + a K + b K^2, a = (1 - cos t)/t^2, b = (t - sin t)/t^3
  if (t2 < 1e-8) {
    a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& v) {
  const double t2 = v.squaredNorm();
  const Eigen::Matrix3d k = Skew(v);
  double b;  // J^-1 = I - K/2 + b K^2, b = 1/t^2 - (1 + cos t) / (2 t sin t)
  if (t2 < 1e-6) {
    b = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    const double t = std::sqrt(t2);
    b = 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * k + b * k * k;
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  Eigen::Vector3d sin_axis;
  return AngleOf(a.transpose() * b, &sin_axis);
}

}  // namespace eyeinhand
