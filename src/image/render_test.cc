#include "eyeinhand/image/render.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "eyeinhand/image/disk_projection.h"
#include "image_test_scenes.h"

namespace eyeinhand {
namespace {

using testing::ReportCamera;
using testing::ReportPose;
using testing::ReportTarget;

double Sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// Exact reference: the polygon clipped to each pixel's square (Sutherland-Hodgman), then Green.
std::vector<Eigen::Vector2d> ClipHalf(const std::vector<Eigen::Vector2d>& in, int axis, double bound, bool below) {
  std::vector<Eigen::Vector2d> out;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d a = in[i], b = in[(i + 1) % in.size()];
    const bool ia = below ? a[axis] <= bound : a[axis] >= bound, ib = below ? b[axis] <= bound : b[axis] >= bound;
    if (ia) out.push_back(a);
    if (ia != ib) {
      Eigen::Vector2d p = a + (bound - a[axis]) / (b[axis] - a[axis]) * (b - a);
      p[axis] = bound;
      out.push_back(p);
    }
  }
  return out;
}

TEST(PolygonCoverage, IsTheExactAreaInsideEachPixel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int w = 16, h = 16;
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Eigen::Vector2d> poly;
    const int n = 3 + trial % 20;
    const double cx = 5 + 6 * U(rng), cy = 5 + 6 * U(rng);
    for (int i = 0; i < n; ++i) {  // star-shaped, random radii, one orientation or the other
      const double t = (trial % 2 ? 1 : -1) * 2 * std::numbers::pi * i / n, r = 1 + 4 * U(rng);
      poly.emplace_back(cx + r * std::cos(t), cy + r * std::sin(t));
    }
    std::vector<double> cov(w * h, 0.0);
    AccumulatePolygonCoverage(poly, w, h, &cov);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        auto p = ClipHalf(ClipHalf(ClipHalf(ClipHalf(poly, 0, x - 0.5, false), 0, x + 0.5, true), 1, y - 0.5, false),
                          1, y + 0.5, true);
        const double a = p.size() >= 3 ? std::abs(ComputePolygonMoments(p).area) : 0.0;
        worst = std::max(worst, std::abs(a - cov[y * w + x]));
      }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(PolygonCoverage, ClipsAtTheImageBorder) {
  const int w = 10, h = 10;
  // A square [-5, 4.5] x [3.5, 20]: inside the image [-0.5, 9.5]^2 it covers [-0.5, 4.5] x [3.5, 9.5].
  const std::vector<Eigen::Vector2d> sq = {{-5, 3.5}, {4.5, 3.5}, {4.5, 20}, {-5, 20}};
  std::vector<double> cov(w * h, 0.0);
  AccumulatePolygonCoverage(sq, w, h, &cov);
  EXPECT_NEAR(Sum(cov), 5.0 * 6.0, 1e-9);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_NEAR(cov[y * w + x], (x <= 4 && y >= 4) ? 1.0 : 0.0, 1e-12);
}

// The rendering is exact (previous tests), so what remains between the intensity-weighted centroid
// of a rendered disk and the area centroid of its projected region is the sampling itself: a pixel
// integrates the region over its square but the centroid weights it at the pixel's centre (an
// error of order 1e-3 px for disks of 5-7 px radius, "pixel locking"), plus the 16-bit rounding
// (~1e-5 px). It must stay far below the detection goal (0.05 px RMS; 0.01 px after bias
// correction): asserted <= 0.005 px worst, 0.0025 px RMS.
TEST(RenderTarget, RenderedCentroidIsTheAreaCentroid) {
  RenderOptions o;
  o.bit_depth = 16;
  const DiskGridTarget target = ReportTarget();
  for (const Camera& cam : {ReportCamera(), Camera::Rr0994(400, 500, 121, 141, -4e-6, 256, 256)}) {
    const RenderResult r = RenderTarget(cam, ReportPose(), target, 2, o);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const double bg = o.background * 65535.0;
    double worst = 0.0, worst_bias = 0.0, s2 = 0.0;
    for (const RenderedDisk& d : r.disks) {
      ASSERT_TRUE(d.inside);
      // Independent truth: 16384 boundary vertices.
      const ProjectedDisk ref = ProjectDisk(cam, ReportPose(), d.object, target.radius, 16384);
      EXPECT_LT((ref.centroid_px - d.centroid_px).norm(), 1e-6);
      EXPECT_LT((d.centre_px - ref.centre_px).norm(), 1e-12);
      // A circular window of radius 11 px: the disks have radius <= 7 px here and the nearest
      // neighbour's edge is >= 20.6 - 6.6 = 14 px away (stage 2).
      double sw = 0, sx = 0, sy = 0;
      const int r_px = 11;
      for (int y = int(d.centre_px.y()) - r_px; y <= int(d.centre_px.y()) + r_px; ++y)
        for (int x = int(d.centre_px.x()) - r_px; x <= int(d.centre_px.x()) + r_px; ++x) {
          if (std::hypot(x - d.centre_px.x(), y - d.centre_px.y()) > r_px) continue;
          const double wgt = bg - r.image(x, y);
          sw += wgt;
          sx += wgt * x;
          sy += wgt * y;
        }
      const Eigen::Vector2d c(sx / sw, sy / sw);
      const double e = (c - d.centroid_px).norm();
      worst = std::max(worst, e);
      s2 += e * e;
      worst_bias = std::max(worst_bias, (d.centroid_px - d.centre_px).norm());
      EXPECT_NEAR(sw / ((o.background - o.disk) * 65535.0), d.area_px, 1e-3 * d.area_px);
    }
    EXPECT_LT(worst, 0.005);
    EXPECT_LT(std::sqrt(s2 / r.disks.size()), 0.0025);
    // The perspective bias itself is larger than the sampling error.
    EXPECT_GT(worst_bias, 5 * worst);
  }
}

TEST(RenderTarget, RejectsBadOptionsAndStages) {
  RenderOptions o;
  o.bit_depth = 12;
  EXPECT_EQ(RenderTarget(ReportCamera(), ReportPose(), ReportTarget(), 0, o).status, Status::kInvalidInput);
  EXPECT_EQ(RenderTarget(ReportCamera(), ReportPose(), ReportTarget(), 7).status, Status::kInvalidInput);
  DiskGridTarget t = ReportTarget();
  t.radius = 20.0;  // disks overlap
  EXPECT_EQ(RenderTarget(ReportCamera(), ReportPose(), t, 0).status, Status::kInvalidInput);
}

TEST(RenderTarget, NoiseIsSeededAndHasTheRequestedSigma) {
  RenderOptions o;
  o.noise_sigma = 3.0;
  o.seed = 42;
  const auto a = RenderTarget(ReportCamera(), ReportPose(), ReportTarget(), 0, o);
  const auto b = RenderTarget(ReportCamera(), ReportPose(), ReportTarget(), 0, o);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  RenderOptions clean = o;
  clean.noise_sigma = 0.0;
  const auto c = RenderTarget(ReportCamera(), ReportPose(), ReportTarget(), 0, clean);
  double s2 = 0;
  for (size_t i = 0; i < a.image.pixels.size(); ++i) s2 += std::pow(a.image.pixels[i] - c.image.pixels[i], 2);
  const double sigma = std::sqrt(s2 / a.image.pixels.size());
  // 65536 samples: relative sd of the estimate ~ 1 / sqrt(2 * 65536) = 0.3%; rounding adds 1/12.
  EXPECT_NEAR(sigma, std::sqrt(9.0 + 1.0 / 6.0), 0.05);
}

// The report's geometry (pitch 32 mm from the object origin) puts some disks of stages 0 and 1
// outside the 256 x 256 image (e.g. stage 0, row 5, col 0 at u = -6 px); stages 2-4 are complete.
TEST(RenderStageImages, OneImagePerStage) {
  const auto images = RenderStageImages(ReportCamera(), ReportPose(), ReportTarget());
  ASSERT_EQ(images.size(), 5u);
  for (const auto& r : images) {
    ASSERT_TRUE(r.IsUsable());
    EXPECT_EQ(r.image.width, 256);
    EXPECT_EQ(r.image.height, 256);
    int inside = 0;
    for (const auto& d : r.disks) inside += d.inside;
    if (r.disks[0].stage >= 2) EXPECT_EQ(inside, 48);
    else EXPECT_LT(inside, 48);
  }
}

}  // namespace
}  // namespace eyeinhand
