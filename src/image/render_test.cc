#include "eyeinhand/image/render.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "eyeinhand/image/disk_projection.h"
#include "image_test_scenes.h"

namespace eyeinhand {
namespace {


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
  const DiskGridTarget target = DefaultDiskGridTarget();
  for (const Camera& cam : {Rr0994SimulationCamera(), Camera::Rr0994(400, 500, 121, 141, -4e-6, 256, 256)}) {
    const RenderResult r = RenderTarget(cam, CalibrationStudyCamFromObject(), target, 2, o);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const double bg = o.background * 65535.0;
    double worst = 0.0, worst_bias = 0.0, s2 = 0.0;
    for (const RenderedDisk& d : r.disks) {
      ASSERT_TRUE(d.inside);
      // Independent truth: 16384 boundary vertices.
      const ProjectedDisk ref = ProjectDisk(cam, CalibrationStudyCamFromObject(), d.object, target.radius, 16384);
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
  EXPECT_EQ(RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget(), 0, o).status, Status::kInvalidInput);
  EXPECT_EQ(RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget(), 7).status, Status::kInvalidInput);
  DiskGridTarget t = DefaultDiskGridTarget();
  t.radius = 20.0;  // disks overlap
  EXPECT_EQ(RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), t, 0).status, Status::kInvalidInput);
}

TEST(RenderTarget, NoiseIsSeededAndHasTheRequestedSigma) {
  RenderOptions o;
  o.noise_sigma = 3.0;
  o.seed = 42;
  const auto a = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget(), 0, o);
  const auto b = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget(), 0, o);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  RenderOptions clean = o;
  clean.noise_sigma = 0.0;
  const auto c = RenderTarget(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget(), 0, clean);
  double s2 = 0;
  for (size_t i = 0; i < a.image.pixels.size(); ++i) s2 += std::pow(a.image.pixels[i] - c.image.pixels[i], 2);
  const double sigma = std::sqrt(s2 / a.image.pixels.size());
  // 65536 samples: relative sd of the estimate ~ 1 / sqrt(2 * 65536) = 0.3%; rounding adds 1/12.
  EXPECT_NEAR(sigma, std::sqrt(9.0 + 1.0 / 6.0), 0.05);
}

// The report's geometry (pitch 32 mm from the object origin) puts some disks of stages 0 and 1
// outside the 256 x 256 image (e.g. stage 0, row 5, col 0 at u = -6 px); stages 2-4 are complete.
TEST(RenderStageImages, OneImagePerStage) {
  const auto images = RenderStageImages(Rr0994SimulationCamera(), CalibrationStudyCamFromObject(), DefaultDiskGridTarget());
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


// A chessboard seen by a pinhole camera: every square images to a quadrilateral (a homography),
// so the image's total darkness equals (background - black) times the summed areas of the
// projected squares, to the rounding of the grey levels.
Camera ChessCamera(double k1) { return Camera::OpenCv({.fx = 600, .fy = 600, .cx = 320, .cy = 240,
                                                       .k1 = k1, .width = 640, .height = 480}); }
Rigid3 ChessPose(double tilt_deg) {
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Matrix3d R =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.3 * tilt_deg * d2r, tilt_deg * d2r, 0.1), Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, 400) - R * Eigen::Vector3d(100, 62.5, 0));
}

TEST(RenderChessboard, DarknessIsTheProjectedSquaresArea) {
  ChessboardTarget t;
  t.rows = 6;
  t.cols = 9;
  t.square = 25;
  RenderOptions o;
  o.background = 0.9;
  o.disk = 0.1;
  o.bit_depth = 16;
  const Camera cam = ChessCamera(0.0);
  const Rigid3 pose = ChessPose(35);
  const auto r = RenderChessboard(cam, pose, t, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  double area = 0;
  for (const auto& p : ChessboardPolygons(t, 0.1)) {
    std::vector<Eigen::Vector2d> q;
    for (const auto& v : p.vertices) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.Project(pose * Eigen::Vector3d(v.x(), v.y(), 0), &px));
      q.push_back(px);
    }
    area += std::abs(ComputePolygonMoments(q).area);
  }
  double dark = 0;
  for (uint16_t v : r.image.pixels) dark += 0.9 - v / 65535.0;
  // Rounding: at most 0.5 / 65535 per pixel, 640 * 480 pixels.
  EXPECT_NEAR(dark / 0.8, area, 0.5 / 65535.0 * 640 * 480 / 0.8);
  EXPECT_GT(area, 1000.0);
  // Truth: corners inside, the square diagonally outside corner (0, 0) is black.
  ASSERT_EQ(r.corners.size(), 54u);
  for (const auto& c : r.corners) EXPECT_TRUE(c.inside);
  Eigen::Vector2d px;
  cam.Project(pose * Eigen::Vector3d(-12.5, -12.5, 0), &px);
  EXPECT_LT(r.image(std::lround(px.x()), std::lround(px.y())), 0.11 * 65535);
  cam.Project(pose * Eigen::Vector3d(12.5, -12.5, 0), &px);
  EXPECT_GT(r.image(std::lround(px.x()), std::lround(px.y())), 0.89 * 65535);
}

// Under strong distortion the edges are curves: the image equals a reference rendered with a
// chord tolerance 100 times finer to well under one grey level (16-bit levels).
TEST(RenderChessboard, CurvedEdgesUnderDistortion) {
  ChessboardTarget t;
  RenderOptions o;
  o.bit_depth = 16;
  o.max_chord_error_px = 1e-3;
  const Camera cam = ChessCamera(-0.3);
  const auto a = RenderChessboard(cam, ChessPose(20), t, o);
  o.max_chord_error_px = 1e-5;
  const auto b = RenderChessboard(cam, ChessPose(20), t, o);
  ASSERT_TRUE(a.IsUsable() && b.IsUsable());
  int worst = 0;
  for (size_t i = 0; i < a.image.pixels.size(); ++i)
    worst = std::max(worst, std::abs(a.image.pixels[i] - b.image.pixels[i]));
  // Area error per pixel <= edge length in the pixel (<= 1.5) x chord error 1e-3 -> 1.5e-3 of the
  // contrast (0.65 of 65535) = 64 levels.
  EXPECT_LE(worst, 64);
  // And the curvature is real: straight edges between projected vertices differ by far more.
  o.max_chord_error_px = 1e3;
  const auto c = RenderChessboard(cam, ChessPose(20), t, o);
  int worst_straight = 0;
  for (size_t i = 0; i < a.image.pixels.size(); ++i)
    worst_straight = std::max(worst_straight, std::abs(c.image.pixels[i] - b.image.pixels[i]));
  EXPECT_GT(worst_straight, 20 * 64);
}

// A board almost in the camera's centre plane: its squares project to coordinates near 1e12 px,
// which do not fit an int (the bounding box was converted before it was clamped to the image, and
// the square covering the whole image was dropped). The black square under the principal point
// covers every pixel.
TEST(RenderChessboard, ASquareProjectingFarBeyondTheImageStillCoversIt) {
  ChessboardTarget t;
  RenderOptions o;
  o.background = 0.9;
  o.disk = 0.1;
  o.bit_depth = 16;
  const Camera cam = ChessCamera(0.0);
  // The square [-25, 0] x [-25, 0] (black, as in the test above) centred on the optical axis at z = 1e-8.
  const Rigid3 pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(12.5, 12.5, 1e-8));
  const auto r = RenderChessboard(cam, pose, t, o);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const auto [lo, hi] = std::minmax_element(r.image.pixels.begin(), r.image.pixels.end());
  EXPECT_LE(*hi, std::lround(0.1 * 65535) + 1);
  EXPECT_GE(*lo, std::lround(0.1 * 65535) - 1);
}

TEST(RenderChessboard, RefusesBadInput) {
  ChessboardTarget t;
  t.rows = 1;
  EXPECT_FALSE(RenderChessboard(ChessCamera(0), ChessPose(0), t).IsUsable());
  t.rows = 6;
  const Rigid3 behind(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -100));
  const auto r = RenderChessboard(ChessCamera(0), behind, t);
  EXPECT_FALSE(r.IsUsable());
  EXPECT_NE(r.message.find("in front"), std::string::npos);
}

}  // namespace
}  // namespace eyeinhand
