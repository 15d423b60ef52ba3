#include "eyeinhand/image/circles_asymmetric_detector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

// OpenCV's sample layout (boardSize 4 x 11) of 6 mm disks, spacing 15 mm, 640 x 480 camera at 0.45 m,
// rolled about the optical axis by `roll_deg` and tilted by `tilt_deg`.
struct Rendered {
  GrayImage image;
  std::vector<Eigen::Vector2d> truth;  // Project(centre), index order
};

Rendered Render(const AsymmetricCircleGridTarget& t, double tilt_deg, double roll_deg, double noise) {
  const Camera cam = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .width = 640,
                                     .height = 480});
  const Eigen::Vector3d centre((2 * (t.cols - 1) + 1) * t.spacing / 2, (t.rows - 1) * t.spacing / 2, 0);
  Rigid3 pose;
  // OpenCV's frame: z_o into the board, so the front view is the identity rotation.
  pose.rotation = RotationFromAxisAngle(Eigen::Vector3d(0, 0, 1), roll_deg * M_PI / 180) *
                  RotationFromAxisAngle(Eigen::Vector3d(1, 0.3, 0).normalized(), tilt_deg * M_PI / 180);
  pose.translation = Eigen::Vector3d(0, 0, 450) - pose.rotation * centre;
  std::vector<PlanarPolygon> disks;
  Rendered r;
  for (int k = 0; k < t.NumDisks(); ++k) {
    const Eigen::Vector3d c = t.Centre(k);
    PlanarPolygon p;
    p.level = 0.1;
    for (int v = 0; v < 128; ++v)
      p.vertices.emplace_back(c.x() + t.radius * std::cos(2 * M_PI * v / 128), c.y() + t.radius * std::sin(2 * M_PI * v / 128));
    disks.push_back(p);
    Eigen::Vector2d px;
    cam.Project(pose * c, &px);
    r.truth.push_back(px);
  }
  RenderOptions ro;
  ro.background = 0.85;
  ro.noise_sigma = noise;
  ro.blur_sigma_px = 0.7;
  PlanarRenderResult img = RenderPlanarPolygons(cam, pose, disks, ro);
  EXPECT_TRUE(img.IsUsable()) << img.message;
  r.image = img.image;
  return r;
}

TEST(CirclesAsymmetric, OpenCvLayout) {
  const AsymmetricCircleGridTarget t{11, 4, 15.0, 6.0};
  EXPECT_TRUE(t.IsValid());
  EXPECT_EQ(t.Centre(0), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(t.Centre(1), Eigen::Vector3d(30, 0, 0));
  EXPECT_EQ(t.Centre(4), Eigen::Vector3d(15, 15, 0));  // row 1 shifted by one spacing
  EXPECT_EQ(t.Centre(43), Eigen::Vector3d(90, 150, 0));  // row 10, j 3
  EXPECT_FALSE((AsymmetricCircleGridTarget{11, 4, 15.0, 11.0}).IsValid());
}

TEST(CirclesAsymmetric, LabelsOnRenderedGrids) {
  const AsymmetricCircleGridTarget t{11, 4, 15.0, 6.0};
  // 11 rows: no symmetry, so the labels follow the board even upside down.
  for (double roll : {0.0, 35.0, 180.0, -100.0})
    for (double tilt : {0.0, 40.0}) {
      const Rendered r = Render(t, tilt, roll, 2.0);
      const CirclesAsymmetricDetection d = DetectCirclesAsymmetric(r.image, t);
      ASSERT_TRUE(d.IsUsable()) << roll << " " << tilt << ": " << d.message;
      EXPECT_FALSE(d.symmetric_ambiguity);
      double worst = 0;
      for (int k = 0; k < t.NumDisks(); ++k) worst = std::max(worst, (d.centres[k] - r.truth[k]).norm());
      // A wrong label is >= 15 mm * 800 / 450 / sqrt 2 ~ 19 px away; the centroid's perspective bias
      // at 40 degrees is below 0.2 px for 6 mm disks.
      EXPECT_LT(worst, 0.3) << roll << " " << tilt;
    }
}

TEST(CirclesAsymmetric, EvenRowsAreSymmetricAndTheHintDecides) {
  const AsymmetricCircleGridTarget t{6, 4, 15.0, 6.0};
  const Rendered r = Render(t, 20.0, 180.0, 1.0);
  DiskDetectorOptions o;
  o.x_axis_hint = Eigen::Vector2d(-1, 0);  // the board is upside down: +x_o points left
  const CirclesAsymmetricDetection d = DetectCirclesAsymmetric(r.image, t, o);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_TRUE(d.symmetric_ambiguity);
  for (int k = 0; k < t.NumDisks(); ++k) EXPECT_LT((d.centres[k] - r.truth[k]).norm(), 0.3) << k;
  // With the default hint the other (180-degree) labelling comes out: disk k at the truth of N-1-k.
  const CirclesAsymmetricDetection e = DetectCirclesAsymmetric(r.image, t);
  ASSERT_TRUE(e.IsUsable());
  for (int k = 0; k < t.NumDisks(); ++k) EXPECT_LT((e.centres[k] - r.truth[t.NumDisks() - 1 - k]).norm(), 0.3) << k;
}

TEST(CirclesAsymmetric, IncompleteGridIsRefused) {
  const AsymmetricCircleGridTarget t{11, 4, 15.0, 6.0};
  const Rendered r = Render(t, 0.0, 0.0, 0.0);
  const CirclesAsymmetricDetection d = DetectCirclesAsymmetric(r.image, AsymmetricCircleGridTarget{11, 5, 15.0, 6.0});
  EXPECT_EQ(d.status, Status::kDegenerate);
  EXPECT_NE(d.message.find("found 44 disk-like blobs, the grid has 55"), std::string::npos) << d.message;
}

}  // namespace
}  // namespace eyeinhand
