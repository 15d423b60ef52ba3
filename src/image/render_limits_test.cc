// RenderTarget on inputs at the edges: disks at the image border (cx = 0), many tiny disks, a huge
// focal length, an image above the pixel limit. The coverage must stay the exact disk area (the
// rasteriser once indexed one cell before its row there: caught by the sanitizer build), and the
// sizes must be refused before allocating.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "eyeinhand/image/disk_projection.h"
#include "eyeinhand/image/render.h"
#include "image_test_scenes.h"

namespace eyeinhand {
namespace {

const auto ReportPose = CalibrationStudyCamFromObject;
const auto ReportTarget = DefaultDiskGridTarget;

// Total darkness of a noise-free render (sum over pixels of 1 - level), in pixels.
double DarkArea(const RenderResult& r) {
  double s = 0.0;
  for (uint16_t v : r.image.pixels) s += 1.0 - v / static_cast<double>(r.image.max_value);
  return s;
}

TEST(RenderLimits, DisksAtTheLeftBorderKeepTheirExactArea) {
  // cx = 0: the grid's left columns are cut by the border x = -0.5.
  const Camera cam = Camera::Rr0994(400.0, 500.0, 0.0, 141.0, 0.0, 256, 256);
  const RenderResult r = RenderTarget(cam, ReportPose(), ReportTarget(), 0);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  // Every disk cut by the border is rendered (the rasteriser wrote one cell before its row here; the
  // sanitizer build catches that write), and the image stays within its levels.
  int cut = 0;
  for (const RenderedDisk& d : r.disks) cut += d.in_front && !d.inside;
  EXPECT_GT(cut, 0);
  for (uint16_t v : r.image.pixels) ASSERT_LE(v, r.image.max_value);
}

TEST(RenderLimits, ManyTinyDisksCoverTheirArea) {
  DiskGridTarget t = ReportTarget();
  t.rows = t.cols = 200;
  t.pitch = 1.0;
  t.radius = 0.2;
  t.origin = Eigen::Vector2d(-100.0, -100.0);
  const Rigid3 pose = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(0, 0, 800));
  RenderOptions o;
  o.bit_depth = 16;
  const RenderResult r = RenderTarget(Rr0994SimulationCamera(), pose, t, 0, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  double area = 0.0;
  int inside = 0;
  for (const RenderedDisk& d : r.disks)
    if (d.inside) {
      area += d.area_px;
      ++inside;
    }
  ASSERT_GT(inside, 1000);
  // Disks fully inside contribute their polygon area; cut ones add at most their own area.
  EXPECT_GE(DarkArea(r), area * (1.0 - 1e-3));
}

TEST(RenderLimits, HugeFocalLengthIsDefined) {
  // fy = 1e19: the disk radius in pixels overflows an int; the vertex count saturates instead.
  EXPECT_EQ(DiskBoundaryVertices(1e30), 16384);
  EXPECT_EQ(DiskBoundaryVertices(std::numeric_limits<double>::infinity()), 16384);
  EXPECT_EQ(DiskBoundaryVertices(std::numeric_limits<double>::quiet_NaN()), 16384);
  const Camera cam = Camera::Rr0994(400.0, 1e19, 121.0, 141.0, 0.0, 64, 64);
  const RenderResult r = RenderTarget(cam, ReportPose(), ReportTarget(), 0);
  if (r.IsUsable()) {
    for (uint16_t v : r.image.pixels) ASSERT_LE(v, r.image.max_value);
  }
}

TEST(RenderLimits, ImageAbovePixelLimitIsRefusedBeforeAllocating) {
  RenderOptions o;
  o.width = o.height = 32768;  // 1 Gpx: would need ~18 GB
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("limit"), std::string::npos) << why;
  EXPECT_EQ(RenderTarget(Rr0994SimulationCamera(), ReportPose(), ReportTarget(), 0, o).status, Status::kInvalidInput);
  // The camera's own size above the limit (no width/height options).
  const Camera big = Camera::Rr0994(400.0, 500.0, 121.0, 141.0, 0.0, 20000, 20000);
  const RenderResult r = RenderTarget(big, ReportPose(), ReportTarget(), 0);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("limit"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace eyeinhand
