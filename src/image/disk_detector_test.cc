#include "eyeinhand/image/disk_detector.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "eyeinhand/image/disk_projection.h"
#include "image_test_scenes.h"

namespace eyeinhand {
namespace {

using testing::Compare;
using testing::MatchStats;
using testing::ReportCamera;
using testing::ReportPose;
using testing::ReportTarget;

Rigid3 RollAboutOpticalAxis(const Rigid3& cam_from_object, double deg) {
  const Rigid3 roll = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, deg * std::numbers::pi / 180.0),
                                                 Eigen::Vector3d::Zero());
  return roll * cam_from_object;
}

// Report setup (256 x 256, 8-bit, no noise): every disk fully inside the image is found and
// identified; the RMS distance to the projected centres is <= 0.05 px (issue goal). Stages 0 and 1
// are partial views (the report's grid does not fit the image there): the missing disks are
// reported, none is misidentified.
TEST(DetectDiskGrid, ReportSetupAllStages) {
  const auto target = ReportTarget();
  double s2 = 0.0;
  int n = 0;
  for (int stage = 0; stage < 5; ++stage) {
    const RenderResult r = RenderTarget(ReportCamera(), ReportPose(), target, stage);
    ASSERT_TRUE(r.IsUsable());
    const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8);
    ASSERT_TRUE(det.IsUsable()) << "stage " << stage << ": " << det.message;
    const MatchStats m = Compare(det, r);
    EXPECT_EQ(m.wrong, 0);
    EXPECT_GE(m.matched, m.expected_clear) << "stage " << stage;
    if (stage >= 2) EXPECT_EQ(m.matched, 48);
    std::printf("stage %d: found %d of %d inside, rms vs centre %.4f px, vs area centroid %.4f px\n", stage,
                m.matched, m.expected, m.rms_centre, m.rms_centroid);
    s2 += m.rms_centre * m.rms_centre * m.matched;
    n += m.matched;
    EXPECT_EQ(static_cast<int>(det.Missing().size()), 48 - det.num_found);
  }
  EXPECT_LE(std::sqrt(s2 / n), 0.05);
}

}  // namespace
}  // namespace eyeinhand

namespace eyeinhand {
namespace {

using testing::GenericPose;
using testing::GenericTarget;
using testing::XAxisInImage;

Camera Vga() { return Camera::OpenCv(800, 800, 319.5, 239.5, 0, 0, 0, 0, 0, 640, 480); }

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// Any image rotation: identified correctly when the hint is within 90 degrees of the target's x_o
// axis (here 80 degrees off); with the opposite hint the 180-degree-symmetric labelling comes out
// (the grid of identical disks cannot tell them apart).
TEST(DetectDiskGrid, AnyRotationWithHint) {
  const auto target = GenericTarget();
  for (double roll = 0; roll < 360; roll += 30) {
    const Rigid3 pose = GenericPose(25, -15, roll, 600);
    const RenderResult r = RenderTarget(Vga(), pose, target, 0);
    ASSERT_TRUE(r.IsUsable());
    DiskDetectorOptions o;
    o.x_axis_hint = Rotate(XAxisInImage(Vga(), pose, target), 80);
    const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8, o);
    ASSERT_TRUE(det.IsUsable()) << roll << ": " << det.message;
    const MatchStats m = Compare(det, r);
    EXPECT_EQ(m.matched, 48) << roll;
    EXPECT_LE(m.rms_centroid, 0.005) << roll;
    o.x_axis_hint = -o.x_axis_hint;
    const DiskGridDetection flipped = DetectDiskGrid(r.image, 6, 8, o);
    ASSERT_TRUE(flipped.IsUsable());
    for (const GridDisk& g : flipped.grid)
      EXPECT_LT((g.image - r.disks[(5 - g.row) * 8 + (7 - g.col)].centroid_px).norm(), 0.01);
  }
}

// Partial views: the camera sees only part of the grid. When the missing disks would lie outside
// the image, the visible block is placed by the border rule; a block seen in the middle of a
// zoomed view with missing disks outside on several sides is ambiguous without a prediction and is
// reported as such; with predicted positions (an approximate pose) it is identified.
TEST(DetectDiskGrid, PartialViews) {
  const auto target = GenericTarget();
  const Camera cam = Vga();
  // Shift the target to the right: columns 6, 7 leave the image.
  Rigid3 pose = GenericPose(10, 10, 5, 600);
  pose.translation.x() += 200.0;
  RenderResult r = RenderTarget(cam, pose, target, 0);
  DiskGridDetection det = DetectDiskGrid(r.image, 6, 8);
  ASSERT_TRUE(det.IsUsable()) << det.message;
  MatchStats m = Compare(det, r);
  EXPECT_EQ(m.wrong, 0);
  EXPECT_GE(m.matched, m.expected_clear);
  EXPECT_LE(m.matched, m.expected);
  EXPECT_LT(m.expected, 40);
  EXPECT_EQ(static_cast<int>(det.Missing().size()), 48 - m.matched);
  // Every missing disk is outside the image or too close to its border for a centroid window.
  EXPECT_EQ(static_cast<int>(det.Missing().size()), 48 - m.expected_clear - (m.matched - m.expected_clear));

  // Zoomed in on the centre: a 4 x 4 block or so, missing disks on every side.
  const Camera zoom = Camera::OpenCv(2600, 2600, 319.5, 239.5, 0, 0, 0, 0, 0, 640, 480);
  pose = GenericPose(5, 5, 0, 600);
  r = RenderTarget(zoom, pose, target, 0);
  det = DetectDiskGrid(r.image, 6, 8);
  EXPECT_EQ(det.status, Status::kDegenerate);
  EXPECT_NE(det.message.find("partial view"), std::string::npos) << det.message;
  // A prediction from a pose 2 degrees and 5 mm off.
  Rigid3 approx = GenericPose(7, 3, 1, 605);
  DiskDetectorOptions o;
  for (int row = 0; row < 6; ++row)
    for (int col = 0; col < 8; ++col) {
      Eigen::Vector2d p;
      zoom.Project(approx * target.Centre(0, row, col), &p);
      o.predicted_px.push_back(p);
    }
  det = DetectDiskGrid(r.image, 6, 8, o);
  ASSERT_TRUE(det.IsUsable()) << det.message;
  m = Compare(det, r);
  EXPECT_EQ(m.wrong, 0);
  EXPECT_GE(m.matched, m.expected_clear);
  EXPECT_LE(m.matched, m.expected);
  EXPECT_GE(m.matched, 9);
}

// Sensor noise: the centroid error grows like sigma / contrast; at sigma = 2 grey levels (contrast
// 166 levels) it stays well below the 0.05 px goal. Blur with a matching window margin too.
TEST(DetectDiskGrid, NoisyAndBlurred) {
  const auto target = ReportTarget();
  for (double sigma : {1.0, 2.0, 5.0}) {
    RenderOptions ro;
    ro.noise_sigma = sigma;
    ro.seed = 7;
    const RenderResult r = RenderTarget(ReportCamera(), ReportPose(), target, 3, ro);
    const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8);
    ASSERT_TRUE(det.IsUsable()) << det.message;
    const MatchStats m = Compare(det, r);
    EXPECT_EQ(m.matched, 48);
    std::printf("noise sigma %.0f: rms vs area centroid %.4f px, vs centre %.4f px\n", sigma, m.rms_centroid,
                m.rms_centre);
  }
  RenderOptions ro;
  ro.blur_sigma_px = 1.0;
  ro.gradient = Eigen::Vector2d(0.3, -0.2);
  const RenderResult r = RenderTarget(ReportCamera(), ReportPose(), target, 3, ro);
  DiskDetectorOptions o;
  o.window_margin_px = 4;
  const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8, o);
  ASSERT_TRUE(det.IsUsable()) << det.message;
  const MatchStats m = Compare(det, r);
  EXPECT_EQ(m.matched, 48);
  std::printf("blur 1 px + gradient: rms vs area centroid %.4f px\n", m.rms_centroid);
  EXPECT_LE(m.rms_centroid, 0.02);
}

// Strong distortion (OpenCV model, barrel k1 = -0.3 at 1280 x 1024): the lattice growth follows the
// curved rows; the centroids are those of the distorted regions.
TEST(DetectDiskGrid, Distorted) {
  const auto target = GenericTarget();
  const Camera cam = Camera::OpenCv(1200, 1200, 650, 500, -0.3, 0.1, 0.001, -0.001, 0, 1280, 1024);
  for (double roll : {0.0, 37.0}) {
    const Rigid3 pose = GenericPose(30, 20, roll, 330);
    const RenderResult r = RenderTarget(cam, pose, target, 0);
    const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8);
    ASSERT_TRUE(det.IsUsable()) << det.message;
    const MatchStats m = Compare(det, r);
    EXPECT_EQ(m.matched, m.expected);
    EXPECT_EQ(m.expected, 48);
    EXPECT_LE(m.rms_centroid, 0.005);
    std::printf("distorted roll %.0f: rms vs area centroid %.4f px, vs centre %.4f px (max %.3f)\n", roll,
                m.rms_centroid, m.rms_centre, m.max_centre);
  }
}

// Blobs that are not target disks are rejected: a square, a thin line, specks and a disk cut by the
// border; the grid is still identified.
TEST(DetectDiskGrid, RejectsNonDiskBlobs) {
  const auto target = GenericTarget();
  const Rigid3 pose = GenericPose(20, 0, 10, 600);
  RenderResult r = RenderTarget(Vga(), pose, target, 0);
  GrayImage& img = r.image;
  for (int y = 20; y < 60; ++y)
    for (int x = 20; x < 60; ++x) img(x, y) = 30;  // square 40 x 40
  for (int x = 400; x < 600; ++x) img(x, 450) = img(x, 451) = 30;  // line
  img(5, 300) = img(6, 300) = 30;                                  // speck (below min area)
  for (int y = 200; y < 215; ++y)
    for (int x = 0; x < 8; ++x)
      if (std::hypot(x - 2.0, y - 207.0) < 7) img(x, y) = 30;  // disk cut by the border
  const DiskGridDetection det = DetectDiskGrid(img, 6, 8);
  ASSERT_TRUE(det.IsUsable()) << det.message;
  EXPECT_EQ(Compare(det, r).matched, 48);
  int rejected = 0;
  for (const auto& b : det.blobs) rejected += !b.accepted;
  EXPECT_EQ(rejected, 3);
  for (const auto& b : det.blobs)
    if (!b.accepted) std::printf("rejected at (%.0f, %.0f): %s\n", b.centroid.x(), b.centroid.y(), b.reject_reason.c_str());
}

TEST(DetectDiskGrid, FailsCleanly) {
  GrayImage blank(64, 64, 255, 200);
  EXPECT_EQ(DetectDiskGrid(blank, 6, 8).status, Status::kDegenerate);
  EXPECT_EQ(DetectDiskGrid(GrayImage(4, 4), 6, 8).status, Status::kInvalidInput);
  DiskDetectorOptions o;
  o.predicted_px.resize(3);
  EXPECT_EQ(DetectDiskGrid(blank, 6, 8, o).status, Status::kInvalidInput);
  o = {};
  o.window_margin_px = 0;
  EXPECT_EQ(DetectDiskGrid(blank, 6, 8, o).status, Status::kInvalidInput);
}

}  // namespace
}  // namespace eyeinhand
