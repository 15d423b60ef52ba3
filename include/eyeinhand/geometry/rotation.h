// Rotations: (U, theta) <-> matrix, rotation vectors, projection onto SO(3).
//
// RR-0994 eq. (1.5):  R = cos(t) I + (1 - cos(t)) U U^T + sin(t) As(U),   As(U) = Skew(U)
// RR-0994 eq. (1.6):  cos(t) = (R11 + R22 + R33 - 1) / 2      (the OCR prints a product: misprint)
// RR-0994 eq. (1.7):  sin(t) As(U) = (R - R^T) / 2,  t >= 0
// The rotation vector is T = t U (the report lists it in degrees; this library uses radians, the
// CLI prints degrees where a field name says so).
//
// The conversions here are accurate to machine precision over the whole range t in [0, pi]:
// near t = 0 they use Taylor expansions, near t = pi the axis is read from the symmetric part
// (R + R^T) instead of (1.7), whose sin(t) vanishes there.
#pragma once

#include <Eigen/Core>

namespace eyeinhand {

struct AxisAngle {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit vector U
  double angle = 0.0;                               // t in [0, pi], radians
};

// As(U) of RR-0994 (1.5): Skew(a) * b == a.cross(b).
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

// RR-0994 eq. (1.5). `axis` need not be normalised (it is normalised here; must be non-zero).
Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& axis, double angle);

// RR-0994 eqs. (1.6)-(1.7), robust near 0 and pi. For the identity the axis is UnitZ.
// At exactly t = pi, U and -U are the same rotation; the sign returned has its largest |component|
// positive.
AxisAngle AxisAngleFromRotation(const Eigen::Matrix3d& rotation);

// Rotation vector T = t U  ->  matrix (exponential map). Any length (wraps modulo 2 pi).
Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& rotation_vector);

// Matrix -> rotation vector t U with t in [0, pi] (logarithm).
Eigen::Vector3d VectorFromRotation(const Eigen::Matrix3d& rotation);

// Nearest rotation in the Frobenius norm (polar decomposition via SVD, det = +1 enforced).
// Used to make the linear estimates of RR-0994 (3.14) and (3.16) orthonormal.
Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& near_rotation);

// Left Jacobian of SO(3): RotationFromVector(v + dv) ~= RotationFromVector(J_l(v) dv) *
// RotationFromVector(v) for small dv. Hence d(R(v) x)/dv = -Skew(R(v) x) J_l(v).
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& rotation_vector);
Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& rotation_vector);

// Angle of R_a^T R_b in radians, in [0, pi].
double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegFromRad(double rad) { return rad * (180.0 / kPi); }
constexpr double RadFromDeg(double deg) { return deg * (kPi / 180.0); }

}  // namespace eyeinhand
