#include "eyeinhand/calib/projection_diff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

const Camera kCamera(CameraModelId::kOpenCv, 640, 480,
                     {520, 522, 318, 243, -0.25, 0.1, 0.001, -0.0005, 0, 0});

// A grid of pixels and A's rays through them, rotated: A is the camera whose frame is B's rotated
// by a_from_b, so B sees A's ray u at b_from_a u. The fit recovers that rotation and leaves no
// difference (to the inverse's 1e-10 px).
TEST(CompareProjectionsOnRays, RecoversTheRotationBetweenTwoFramesOfOneCamera) {
  for (const Eigen::Vector3d& rotation_vector :
       {Eigen::Vector3d(0.01, -0.02, 0.015), Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(-0.05, 0.03, 0)}) {
    const Eigen::Matrix3d b_from_a = RotationFromVector(rotation_vector);
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> rays;
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 16; ++c) {
        // Pixels whose rotated ray stays inside B's image.
        const Eigen::Vector2d q(60 + 520.0 * c / 15, 50 + 380.0 * r / 11);
        const std::optional<Eigen::Vector3d> ray_b = kCamera.RayFromImage(q);
        ASSERT_TRUE(ray_b.has_value());
        pixels.push_back(q);
        rays.push_back(b_from_a.transpose() * *ray_b);
      }
    const ProjectionDiff fitted = CompareProjectionsOnRays(pixels, rays, kCamera);
    ASSERT_TRUE(fitted.IsUsable()) << fitted.message;
    EXPECT_EQ(fitted.num_valid, 192);
    EXPECT_LT(fitted.worst_px, 1e-8);
    EXPECT_LT(AngleBetween(fitted.b_from_a, b_from_a), 1e-11);
    EXPECT_NEAR(fitted.rotation_deg, rotation_vector.norm() * 180 / std::numbers::pi, 1e-9);
    // Without the fit the difference is that of the rotation: about f * angle.
    ProjectionDiffOptions no_fit;
    no_fit.fit_rotation = false;
    const ProjectionDiff raw = CompareProjectionsOnRays(pixels, rays, kCamera, no_fit);
    ASSERT_TRUE(raw.IsUsable());
    EXPECT_GT(raw.median_px, 0.3 * 520 * rotation_vector.norm());
    EXPECT_EQ(raw.rotation_deg, 0.0);
  }
}

// B = A with another k1: without the fit each pixel's difference is the direct one,
// | B(m_A(q)) - q | with m_A(q) A's normalised coordinates of q; with the fit the RMS can only be
// lower, the rotation is small and the worst pixel is a corner.
TEST(CompareProjections, ChangedK1GivesTheDirectDifference) {
  std::vector<double> p = kCamera.params();
  p[4] += 0.01;
  const Camera b(CameraModelId::kOpenCv, 640, 480, p);
  ProjectionDiffOptions options;
  options.cols = 17;
  options.fit_rotation = false;
  const ProjectionDiff raw = CompareProjections(kCamera, b, options);
  ASSERT_TRUE(raw.IsUsable()) << raw.message;
  EXPECT_EQ(raw.cols, 17);
  EXPECT_EQ(raw.rows, 13);  // 17 * 480 / 640 = 12.75
  ASSERT_EQ(raw.pixels.size(), 17u * 13u);
  EXPECT_EQ(raw.pixels.back(), Eigen::Vector2d(639, 479));
  double sum2 = 0.0;
  Eigen::Vector2d mean_shift = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < raw.pixels.size(); ++k) {
    const Eigen::Vector2d m = *kCamera.NormalizedFromImage(raw.pixels[k]);
    const Eigen::Vector2d shift = b.ImageFromNormalized(m) - raw.pixels[k];
    EXPECT_NEAR(raw.diff_px[k], shift.norm(), 1e-8) << raw.pixels[k].transpose();
    sum2 += shift.squaredNorm();
    mean_shift += shift / raw.pixels.size();
  }
  EXPECT_NEAR(raw.rms_px, std::sqrt(sum2 / raw.pixels.size()), 1e-9);
  // A k1 change moves the corners most: r^2 (1 + ...) * f * 0.01 at r^2 ~ 0.6.
  EXPECT_TRUE(raw.worst_pixel.x() == 0 || raw.worst_pixel.x() == 639);
  EXPECT_TRUE(raw.worst_pixel.y() == 0 || raw.worst_pixel.y() == 479);
  EXPECT_GT(raw.worst_px, 1.0);

  options.fit_rotation = true;
  const ProjectionDiff fitted = CompareProjections(kCamera, b, options);
  ASSERT_TRUE(fitted.IsUsable()) << fitted.message;
  EXPECT_LE(fitted.rms_px, raw.rms_px + 1e-12);
  // A radial change is nearly symmetric about the principal point (within 5 px of the grid's
  // centre): what a rotation absorbs is about the mean shift of the field (a rotation about x or y
  // shifts the image by f * angle; about z it turns it, which a radial field does not).
  std::printf("k1 + 0.01: rms %.4f px unfitted, %.4f fitted; rotation %.3g deg, mean shift %.3g px\n",
              raw.rms_px, fitted.rms_px, fitted.rotation_deg, mean_shift.norm());
  EXPECT_LT(fitted.rotation_deg * std::numbers::pi / 180 * 520, 2 * mean_shift.norm() + 1e-9);
}

TEST(CompareProjections, RefusesWhatItCannotCompare) {
  const Camera other_size(CameraModelId::kOpenCv, 800, 600, kCamera.params());
  const ProjectionDiff d = CompareProjections(kCamera, other_size);
  EXPECT_EQ(d.status, Status::kInvalidInput);
  EXPECT_NE(d.message.find("different image sizes"), std::string::npos) << d.message;
  ProjectionDiffOptions bad;
  bad.cols = 1;
  EXPECT_FALSE(bad.IsValid());
  EXPECT_EQ(CompareProjections(kCamera, kCamera, bad).status, Status::kInvalidInput);
  bad = {};
  bad.rows = 1;
  EXPECT_FALSE(bad.IsValid());
  // Identical cameras: no difference, no rotation.
  const ProjectionDiff same = CompareProjections(kCamera, kCamera);
  ASSERT_TRUE(same.IsUsable());
  EXPECT_LT(same.worst_px, 1e-8);
  EXPECT_LT(same.rotation_deg, 1e-9);
}

}  // namespace
}  // namespace eyeinhand
