// Rigid transforms named by frames.
//
// `a_from_b` maps coordinates in frame b to coordinates in frame a: x_in_a = a_from_b * x_in_b.
// It is the report's M_a^b (RR-0994 eq. 1.1): the pose of frame b in frame a, with rotation R_a^b
// (columns = b's axes in a) and translation T_a^b (b's origin in a). Examples:
//   cam_from_object   = M_c^o   (extrinsics, RR-0994 eq. 3.5)
//   base_from_wrist   = M_r^p   (forward kinematics, eq. 2.1)
//   wrist_from_cam    = M_p^c   (hand-eye, ch. 4)
//   base_from_object  = M_r^o   (the constant of eq. 1.8)
// Composition (1.2): a_from_b * b_from_c = a_from_c.   Inverse (1.3): b_from_a = a_from_b.Inverse().
#pragma once

#include <Eigen/Core>

namespace eyeinhand {

// The one 6-vector and 6x6 matrix type of the library: perturbations of a rigid motion (rotation
// vector, translation) and their covariances, six joint values and theirs.
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Rigid3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}

  // From a rotation vector (radians, t U) and a translation.
  static Rigid3 FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                   const Eigen::Vector3d& translation);
  // From a 4x4 (or top 3x4) homogeneous matrix; the rotation block is used as is.
  static Rigid3 FromMatrix(const Eigen::Matrix4d& m);
  static Rigid3 FromMatrix(const Eigen::Matrix<double, 3, 4>& m);

  Eigen::Matrix4d ToMatrix() const;
  Eigen::Matrix<double, 3, 4> ToMatrix3x4() const;
  Eigen::Vector3d RotationVector() const;  // radians

  // RR-0994 eq. (1.3): [R^T | -R^T T].
  Rigid3 Inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  // RR-0994 eq. (1.2).
  Rigid3 operator*(const Rigid3& b) const {
    return {rotation * b.rotation, rotation * b.translation + translation};
  }
};

// Rotation angle (radians) and translation distance between two transforms of the same frames.
double RotationDistance(const Rigid3& a, const Rigid3& b);
double TranslationDistance(const Rigid3& a, const Rigid3& b);

// True when the rotation block is orthonormal with det +1 to `tolerance` and all entries finite.
bool IsRigid(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);

}  // namespace eyeinhand
