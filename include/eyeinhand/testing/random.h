// Random draws for tests and benchmarks (header only): uniform rotations and directions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

namespace eyeinhand::testing {

// A direction uniform on the unit sphere: three independent standard normals, normalised.
inline Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v;
  do v = Eigen::Vector3d(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-12);
  return v.normalized();
}

// A rotation uniform on SO(3) (Haar measure): a unit quaternion uniform on the 3-sphere, i.e. four
// independent standard normals, normalised. Its angle t has the density (1 - cos t) / pi on [0, pi].
inline Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q;
  do q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng));
  while (q.norm() < 1e-12);
  return q.normalized().toRotationMatrix();
}

// The uniform rotation conditioned on an angle <= max_angle (radians): the angle drawn from
// (1 - cos t) restricted to [0, max_angle] by inverting its CDF (t - sin t) / (a - sin a), the axis
// uniform. max_angle >= pi gives RandomRotation(rng).
inline Eigen::Matrix3d RandomRotation(std::mt19937& rng, double max_angle) {
  constexpr double kPi = std::numbers::pi;
  if (max_angle >= kPi) return RandomRotation(rng);
  if (!(max_angle > 0.0)) return Eigen::Matrix3d::Identity();
  const double target = std::uniform_real_distribution<double>(0.0, 1.0)(rng) * (max_angle - std::sin(max_angle));
  double lo = 0.0, hi = max_angle;  // t - sin t is increasing
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mid - std::sin(mid) < target ? lo : hi) = mid;
  }
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  return Eigen::AngleAxisd(0.5 * (lo + hi), axis).toRotationMatrix();
}

}  // namespace eyeinhand::testing
