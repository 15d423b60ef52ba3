#include "eyeinhand/geometry/homography_dlt.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace eyeinhand {
namespace {

Eigen::Vector2d Map(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  return (H * p.homogeneous()).hnormalized();
}

// Noise-free correspondences under random homographies (perspective terms up to 1e-3 on a
// 0..500 plane, pixels over a 640 x 480 image): the DLT recovers H up to scale, to rounding
// (the points are reproduced to 1e-8 px).
TEST(HomographyDlt, RecoversRandomHomographiesExactly) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 500.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d H;
    H << 1.0 + 0.3 * u(rng), 0.3 * u(rng), 300 + 50 * u(rng), 0.3 * u(rng), 1.0 + 0.3 * u(rng),
        200 + 50 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng), 1.0;
    const int n = 4 + trial % 20;
    std::vector<Eigen::Vector2d> from, to;
    for (int i = 0; i < n; ++i) {
      from.emplace_back(pos(rng), pos(rng));
      to.push_back(Map(H, from.back()));
    }
    Eigen::Matrix3d est;
    ASSERT_TRUE(EstimateHomographyDlt(from, to, &est)) << trial;
    for (int i = 0; i < n; ++i) EXPECT_LT((Map(est, from[i]) - to[i]).norm(), 1e-8) << trial;
    const Eigen::Vector2d probe(pos(rng), pos(rng));
    EXPECT_LT((Map(est, probe) - Map(H, probe)).norm(), 1e-7) << trial;
  }
}

TEST(HomographyDlt, DegenerateInputIsRefused) {
  Eigen::Matrix3d H;
  // Collinear plane points: a line does not determine a homography.
  std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {5, 5}};
  std::vector<Eigen::Vector2d> img = {{10, 0}, {11, 2}, {12, 4}, {13, 6}, {15, 10}};
  EXPECT_FALSE(EstimateHomographyDlt(line, img, &H));
  // Three points, and coincident points.
  std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_FALSE(EstimateHomographyDlt(three, three, &H));
  std::vector<Eigen::Vector2d> same(5, Eigen::Vector2d(1, 2));
  EXPECT_FALSE(EstimateHomographyDlt(same, img, &H));
  Eigen::Matrix3d T;
  EXPECT_FALSE(HartleyNormalization(same, &T));
  // Normalisation: centroid to 0, mean distance sqrt(2).
  ASSERT_TRUE(HartleyNormalization(img, &T));
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double d = 0;
  for (const auto& p : img) c += Map(T, p) / img.size();
  for (const auto& p : img) d += Map(T, p).norm() / img.size();
  EXPECT_LT(c.norm(), 1e-12);
  EXPECT_NEAR(d, std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace eyeinhand
