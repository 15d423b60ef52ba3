#include "eyeinhand/geometry/rigid3.h"

#include <Eigen/LU>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {

Rigid3 Rigid3::FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                  const Eigen::Vector3d& translation) {
  return {RotationFromVector(rotation_vector), translation};
}

Rigid3 Rigid3::FromMatrix(const Eigen::Matrix4d& m) {
  return {m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>()};
}

Rigid3 Rigid3::FromMatrix(const Eigen::Matrix<double, 3, 4>& m) {
  return {m.leftCols<3>(), m.col(3)};
}

Eigen::Matrix4d Rigid3::ToMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3::ToMatrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m << rotation, translation;
  return m;
}

Eigen::Vector3d Rigid3::RotationVector() const { return VectorFromRotation(rotation); }

double RotationDistance(const Rigid3& a, const Rigid3& b) {
  return AngleBetween(a.rotation, b.rotation);
}

double TranslationDistance(const Rigid3& a, const Rigid3& b) {
  return (a.translation - b.translation).norm();
}

bool IsRigid(const Eigen::Matrix3d& r, double tolerance) {
  if (!r.allFinite()) return false;
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tolerance) return false;
  return r.determinant() > 0.0;
}

}  // namespace eyeinhand
