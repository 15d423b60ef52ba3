// The shared test helper include/eyeinhand/testing/random.h: its rotations are uniform on SO(3).
#include "eyeinhand/testing/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// Kolmogorov-Smirnov distance of the sample to the CDF.
template <typename Cdf>
double KsDistance(std::vector<double> x, Cdf cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - i / n, (i + 1) / n - f});
  }
  return d;
}

// 1.95 / sqrt(n): the KS test's critical value at the 0.1 % level (a fixed seed: the test is
// deterministic; a non-uniform sampler such as normalised quaternions from a cube lies far beyond).
constexpr int kDraws = 20000;
const double kKsCritical = 1.95 / std::sqrt(static_cast<double>(kDraws));

TEST(RandomRotation, AngleHasTheHaarDensity) {
  std::mt19937 rng(11);
  std::vector<double> angles;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::Matrix3d r = testing::RandomRotation(rng);
    ASSERT_LE((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    ASSERT_NEAR(r.determinant(), 1.0, 1e-12);
    const AxisAngle aa = AxisAngleFromRotation(r);
    angles.push_back(aa.angle);
    axis_sum += aa.axis;
  }
  EXPECT_LE(KsDistance(angles, [](double t) { return (t - std::sin(t)) / kPi; }), kKsCritical);
  // Axis uniform on the sphere: the mean of n unit vectors has sd 1 / sqrt(3 n) per component.
  EXPECT_LE((axis_sum / kDraws).cwiseAbs().maxCoeff(), 4.0 / std::sqrt(3.0 * kDraws));
}

TEST(RandomRotation, BoundedAngleIsTheHaarDensityRestricted) {
  std::mt19937 rng(12);
  for (double a : {0.3, 1.0, 2.5}) {
    std::vector<double> angles;
    for (int i = 0; i < kDraws; ++i) angles.push_back(AxisAngleFromRotation(testing::RandomRotation(rng, a)).angle);
    EXPECT_LE(*std::max_element(angles.begin(), angles.end()), a + 1e-12) << a;
    EXPECT_LE(KsDistance(angles, [a](double t) { return (t - std::sin(t)) / (a - std::sin(a)); }), kKsCritical) << a;
  }
}

TEST(RandomUnitVector, UniformOnTheSphere) {
  std::mt19937 rng(13);
  std::vector<double> z;
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::Vector3d v = testing::RandomUnitVector(rng);
    ASSERT_NEAR(v.norm(), 1.0, 1e-12);
    z.push_back(v.z());
  }
  // Archimedes: z is uniform on [-1, 1].
  EXPECT_LE(KsDistance(z, [](double t) { return 0.5 * (t + 1.0); }), kKsCritical);
}

}  // namespace
}  // namespace eyeinhand
