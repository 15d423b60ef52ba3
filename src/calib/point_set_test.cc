#include "eyeinhand/calib/point_set.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>
#include <random>

#include "linear_test_scenes.h"

namespace eyeinhand {
namespace {

std::vector<PointObservation> Points(const std::vector<Eigen::Vector3d>& xs) {
  std::vector<PointObservation> out;
  for (const auto& x : xs) out.push_back({x, Eigen::Vector2d(1, 2)});
  return out;
}

TEST(AnalysePointSet, SingularValuesMatchDenseSvd) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 4 + trial * 7;
    std::vector<Eigen::Vector3d> xs;
    const Eigen::Vector3d scale(testing::Uniform(rng, 1, 100), testing::Uniform(rng, 1, 100),
                                testing::Uniform(rng, 0.01, 100));
    const Eigen::Matrix3d r = testing::RandomRotation(rng);
    const Eigen::Vector3d offset(testing::Uniform(rng, -1e3, 1e3), 0, 500);
    for (int i = 0; i < n; ++i)
      xs.push_back(r * Eigen::Vector3d(testing::Uniform(rng, -1, 1), testing::Uniform(rng, -1, 1),
                                       testing::Uniform(rng, -1, 1))
                           .cwiseProduct(scale) +
                   offset);
    const PointSetShape shape = AnalysePointSet(Points(xs));
    Eigen::MatrixX3d centred(n, 3);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& x : xs) centroid += x / n;
    for (int i = 0; i < n; ++i) centred.row(i) = (xs[i] - centroid).transpose();
    const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(centred, Eigen::ComputeThinV);
    EXPECT_EQ(shape.num_points, n);
    EXPECT_TRUE(shape.all_finite);
    EXPECT_FALSE(shape.coplanar);
    EXPECT_FALSE(shape.collinear);
    EXPECT_LE((shape.centroid - centroid).norm(), 1e-12 * (1 + centroid.norm()));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(shape.singular_values(k), svd.singularValues()(k), 1e-12 * svd.singularValues()(0));
    EXPECT_NEAR(std::abs(shape.normal.dot(svd.matrixV().col(2))), 1.0, 1e-9);
  }
}

TEST(AnalysePointSet, ExactlyPlanarSetsFarFromTheOriginAreCoplanar) {
  // A plane through (1e4, -2e4, 5e3) mm, tilted: the scatter matrix would only resolve s2 to
  // ~1e-8 s0; the QR keeps it at ~1e-16 s0, well below the 1e-9 threshold.
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d r = testing::RandomRotation(rng);
    const Eigen::Vector3d origin(1e4, -2e4, 5e3);
    std::vector<Eigen::Vector3d> xs;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 8; ++j) xs.push_back(origin + r * Eigen::Vector3d(32.0 * j, 32.0 * i, 0.0));
    const PointSetShape shape = AnalysePointSet(Points(xs));
    EXPECT_TRUE(shape.coplanar) << shape.singular_values.transpose();
    EXPECT_FALSE(shape.collinear);
    EXPECT_LE(shape.singular_values(2), 1e-12 * shape.singular_values(0));
    EXPECT_NEAR(std::abs(shape.normal.dot(r.col(2))), 1.0, 1e-12);
  }
}

TEST(AnalysePointSet, ThresholdsOfTheHeader) {
  std::vector<Eigen::Vector3d> xs;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 8; ++j) xs.push_back(Eigen::Vector3d(j, i, 0.0));
  // Out-of-plane spread 1e-7 of the in-plane one: not coplanar; 1e-11: coplanar.
  auto bumped = [&](double h) {
    auto ys = xs;
    for (size_t k = 0; k < ys.size(); ++k) ys[k].z() = (k % 2 ? h : -h);
    return AnalysePointSet(Points(ys));
  };
  EXPECT_FALSE(bumped(1e-6).coplanar);
  EXPECT_TRUE(bumped(1e-10).coplanar);
  // Collinear: along a line, with a tiny off-line wobble below the threshold.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.push_back(Eigen::Vector3d(1, 2, 3) * i + Eigen::Vector3d(7, 8, 9));
  PointSetShape shape = AnalysePointSet(Points(line));
  EXPECT_TRUE(shape.collinear);
  EXPECT_TRUE(shape.coplanar);
  line[3].x() += 1e-3;
  EXPECT_FALSE(AnalysePointSet(Points(line)).collinear);
  // One point, or all equal: collinear (nothing spans).
  EXPECT_TRUE(AnalysePointSet(Points({Eigen::Vector3d(1, 2, 3)})).collinear);
  EXPECT_TRUE(AnalysePointSet(Points({Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3)})).collinear);
  EXPECT_EQ(AnalysePointSet({}).num_points, 0);
}

TEST(AnalysePointSet, NonFiniteObjectOrImage) {
  auto pts = Points({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                     Eigen::Vector3d(0, 0, 1)});
  EXPECT_TRUE(AnalysePointSet(pts).all_finite);
  auto a = pts;
  a[2].object.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(AnalysePointSet(a).all_finite);
  auto b = pts;
  b[1].image.x() = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(AnalysePointSet(b).all_finite);
  EXPECT_EQ(AnalysePointSet(b).num_points, 4);
}

}  // namespace
}  // namespace eyeinhand
