#include "eyeinhand/image/disk_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "eyeinhand/image/disk_projection.h"
#include "image_test_scenes.h"

namespace eyeinhand {
namespace {

using testing::Compare;
using testing::MatchStats;

Rigid3 RollAboutOpticalAxis(const Rigid3& cam_from_object, double deg) {
  const Rigid3 roll = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, deg * std::numbers::pi / 180.0),
                                                 Eigen::Vector3d::Zero());
  return roll * cam_from_object;
}

// Report setup (256 x 256, 8-bit, no noise): every disk fully inside the image (with a pixel of
// background beside it, the renderer's `inside`) is found and identified, also those a few px from
// the border; the RMS distance to the projected centres is <= 0.05 px (issue goal). Stages 0 and 1
// are partial views (the report's grid does not fit the image there): the missing disks are
// reported, none is misidentified.
TEST(DetectDiskGrid, ReportSetupAllStages) {
  const auto target = DefaultDiskGridTarget();
  double s2 = 0.0;
  int n = 0;
  for (int stage = 0; stage < 5; ++stage) {
    const RenderResult r = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), target, stage);
    ASSERT_TRUE(r.IsUsable());
    const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8);
    ASSERT_TRUE(det.IsUsable()) << "stage " << stage << ": " << det.message;
    const MatchStats m = Compare(det, r);
    EXPECT_EQ(m.wrong, 0);
    EXPECT_GE(m.matched, m.expected_clear) << "stage " << stage;
    EXPECT_EQ(m.matched, m.expected) << "stage " << stage;  // near the border too (1 px of background)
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

Camera Vga() { return Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .width = 640,
                                      .height = 480}); }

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
  for (const auto& [row, col] : det.Missing())
    EXPECT_FALSE(testing::ClearOfBorder(r.disks[row * 8 + col], cam.width(), cam.height()))
        << "disk (" << row << ", " << col << ") is clear of the border but missing";

  // Zoomed in on the centre: a 4 x 4 block or so, missing disks on every side.
  const Camera zoom = Camera::OpenCv({.fx = 2600, .fy = 2600, .cx = 319.5, .cy = 239.5,
                                      .width = 640, .height = 480});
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
  const auto target = DefaultDiskGridTarget();
  for (double sigma : {1.0, 2.0, 5.0}) {
    RenderOptions ro;
    ro.noise_sigma = sigma;
    ro.seed = 7;
    const RenderResult r = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), target, 3, ro);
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
  const RenderResult r = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), target, 3, ro);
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
  const Camera cam = Camera::OpenCv({.fx = 1200, .fy = 1200, .cx = 650, .cy = 500, .k1 = -0.3,
                                     .k2 = 0.1, .p1 = 0.001, .p2 = -0.001, .width = 1280,
                                     .height = 1024});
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

// Disks close to the image border (the demo's stage 0 has disks 7.5 px from it): the centroid
// window is clipped to the image, the background plane fitted to the part of the ring inside, and a
// disk is rejected only when its image (with its blur) reaches the border. A frontal grid (disks of
// radius 8 px, 640 x 480) is moved so that its first or last column or row, or both (a corner), goes
// from 4 px outside the image to 7 px inside (edge distance e = distance of the disk's edge from the
// image's edge).
// Sharp images: every disk with e >= 1 px (a full pixel of background beside it: the renderer's
// `inside`) is found, within 0.005 px of its area centroid (as the interior disks) and within the
// 0.05 px goal of its centre; every disk partly outside the image (e < 0) is missing, never guessed.
// Noise sd 2: the same disks are found (a noise pixel alone does not reject: the false rejection
// probability is ~1e-4 per disk), within 0.02 px (6 sd of the noise centroid error, ~0.003 px at this
// size and contrast). Blur 1 px (window margin 4): found disks within the blur test's 0.02 px; the
// blur's tail reaches ~3 px, so disks with e >= 4 px must be found.
TEST(DetectDiskGrid, DisksNearTheBorder) {
  const auto target = GenericTarget();
  const Camera cam = Vga();
  const double f = 800.0, z = 600.0, r_px = f * target.radius / z;  // frontal: circles of radius 8 px
  struct Case {
    const char* name;
    double noise, blur;
    int margin;
    double tol_centroid, must_find_e;
  };
  const Case cases[] = {{"sharp", 0.0, 0.0, 3, 0.005, 1.0}, {"noise 2", 2.0, 0.0, 3, 0.02, 1.0},
                        {"blur 1", 0.0, 1.0, 4, 0.02, 4.0}};
  for (const Case& c : cases) {
    double s2_border = 0.0, max_border = 0.0;
    int n_border = 0, n_cut = 0, n_rejected_inside = 0;
    for (int side = 0; side < 6; ++side) {  // 0 left, 1 right, 2 top, 3 bottom, 4 top-left, 5 bottom-right
      for (double e : {-4.0, -1.0, -0.3, 0.2, 0.6, 1.0, 1.5, 2.5, 4.0, 7.0}) {
        // Centre of the outermost column / row at distance r + e from the image edge (-0.5 or
        // size - 0.5), through a translation parallel to the image plane (frontal: exact).
        Rigid3 pose = GenericPose(0, 0, 0, z);
        Eigen::Vector2d first, last;
        cam.Project(pose * target.Centre(0, 0, 0), &first);
        cam.Project(pose * target.Centre(0, target.rows - 1, target.cols - 1), &last);
        const double d = r_px + e;
        Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
        if (side == 0 || side == 4) shift_px.x() = (-0.5 + d) - first.x();
        if (side == 1 || side == 5) shift_px.x() = (cam.width() - 0.5 - d) - last.x();
        if (side == 2 || side == 4) shift_px.y() = (-0.5 + d) - first.y();
        if (side == 3 || side == 5) shift_px.y() = (cam.height() - 0.5 - d) - last.y();
        pose.translation.head<2>() += shift_px * (z / f);
        RenderOptions ro;
        ro.noise_sigma = c.noise;
        ro.blur_sigma_px = c.blur;
        ro.seed = 100 + side;
        const RenderResult r = RenderTarget(cam, pose, target, 0, ro);
        ASSERT_TRUE(r.IsUsable());
        DiskDetectorOptions o;
        o.window_margin_px = c.margin;
        const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8, o);
        ASSERT_TRUE(det.IsUsable()) << c.name << " side " << side << " e " << e << ": " << det.message;
        EXPECT_EQ(Compare(det, r).wrong, 0);
        for (const GridDisk& g : det.grid) {
          const RenderedDisk& t = r.disks[g.row * 8 + g.col];
          const bool on_side = ((side == 0 || side == 4) && g.col == 0) || ((side == 1 || side == 5) && g.col == 7) ||
                               ((side == 2 || side == 4) && g.row == 0) || ((side == 3 || side == 5) && g.row == 5);
          const double edge = std::min({t.centre_px.x() + 0.5, t.centre_px.y() + 0.5, cam.width() - 0.5 - t.centre_px.x(),
                                        cam.height() - 0.5 - t.centre_px.y()}) - r_px;
          if (edge < 0.0) {
            ++n_cut;
            EXPECT_FALSE(g.found) << c.name << " side " << side << " e " << e << ": a cut disk was measured";
            continue;
          }
          if (!g.found) {
            n_rejected_inside += on_side;
            EXPECT_LT(edge, c.must_find_e) << c.name << " side " << side << " e " << e << " (" << g.row << ", " << g.col << ")";
            if (c.blur == 0.0) EXPECT_FALSE(t.inside) << c.name << " side " << side << " e " << e;
            continue;
          }
          const double err = (g.image - t.centroid_px).norm();
          EXPECT_LE(err, c.tol_centroid) << c.name << " side " << side << " e " << e << " (" << g.row << ", " << g.col << ")";
          EXPECT_LE((g.image - t.centre_px).norm(), 0.05) << c.name << " side " << side << " e " << e;
          if (on_side && edge < 8.0) {
            s2_border += err * err;
            max_border = std::max(max_border, err);
            ++n_border;
          }
        }
        for (const DetectedBlob& b : det.blobs)
          if (!b.accepted)
            EXPECT_EQ(b.reject_reason.rfind("cut by the image border", 0), 0u) << c.name << ": " << b.reject_reason;
        EXPECT_EQ(static_cast<int>(det.Missing().size()), 48 - det.num_found);
      }
    }
    EXPECT_GT(n_border, 50) << c.name;
    EXPECT_GT(n_cut, 50) << c.name;
    std::printf("%s: %d disks < 8 px from the border found, RMS %.4f px (max %.4f) to the area centroid; "
                "%d cut disks missing; %d inside near the border rejected\n",
                c.name, n_border, std::sqrt(s2_border / std::max(1, n_border)), max_border, n_cut, n_rejected_inside);
  }
}

// Bright disks on a dark ground, 16-bit samples and a width that is not a multiple of 64 (the row
// masks' scalar tail): the same detection as dark 8-bit disks, every disk found, within 0.005 px of
// the area centroids (the render test's sampling residue is ~0.003 px).
TEST(DetectDiskGrid, BrightSixteenBitOddWidth) {
  const auto target = GenericTarget();
  const Camera cam = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 300.0, .cy = 239.5, .width = 601,
                                     .height = 480});
  const Rigid3 pose = GenericPose(20, -10, 5, 600);
  for (bool bright : {false, true})
    for (int bits : {8, 16}) {
      RenderOptions ro;
      ro.bit_depth = bits;
      if (bright) std::swap(ro.background, ro.disk);
      const RenderResult r = RenderTarget(cam, pose, target, 0, ro);
      ASSERT_TRUE(r.IsUsable());
      DiskDetectorOptions o;
      o.dark_disks = !bright;
      const DiskGridDetection det = DetectDiskGrid(r.image, 6, 8, o);
      ASSERT_TRUE(det.IsUsable()) << det.message;
      const MatchStats m = Compare(det, r);
      EXPECT_EQ(m.matched, 48) << bright << " " << bits;
      EXPECT_LE(m.rms_centroid, 0.005) << bright << " " << bits;
      // The wrong polarity sees one large region (the ground), no grid.
      o.dark_disks = bright;
      const DiskGridDetection wrong = DetectDiskGrid(r.image, 6, 8, o);
      EXPECT_EQ(wrong.status, Status::kDegenerate) << bright << " " << bits;
      EXPECT_EQ(wrong.num_found, 0);
    }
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
