#include "eyeinhand/image/chessboard_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "eyeinhand/image/image_io.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

struct Scene {
  double tilt_deg = 0, yaw_deg = 0, roll_deg = 0, k1 = 0, blur = 0, noise = 0, distance = 450;
  int width = 640, height = 480;
  ChessboardTarget target{6, 9, 25.0};
};

Camera SceneCamera(const Scene& s) {
  return Camera::OpenCv({.fx = 0.95 * s.width, .fy = 0.95 * s.width, .cx = 0.5 * s.width - 3.3,
                         .cy = 0.5 * s.height + 2.1, .k1 = s.k1, .width = s.width,
                         .height = s.height});
}

Rigid3 ScenePose(const Scene& s) {
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Vector3d centre(0.5 * (s.target.cols - 1) * s.target.square, 0.5 * (s.target.rows - 1) * s.target.square, 0);
  const Eigen::Matrix3d R =
      Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, s.roll_deg * d2r), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(0, s.yaw_deg * d2r, 0), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(s.tilt_deg * d2r, 0, 0), Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, s.distance) - R * centre);
}

ChessboardRenderResult RenderScene(const Scene& s, uint64_t seed = 1) {
  RenderOptions o;
  o.background = 0.85;
  o.disk = 0.1;
  o.blur_sigma_px = s.blur;
  o.noise_sigma = s.noise;
  o.seed = seed;
  return RenderChessboard(SceneCamera(s), ScenePose(s), s.target, o);
}

double RmsError(const ChessboardDetection& d, const ChessboardRenderResult& r, int cols, int* mislabelled) {
  double s2 = 0;
  *mislabelled = 0;
  for (const auto& c : d.corners) {
    const auto& t = r.corners[c.row * cols + c.col];
    const double e = (c.px - t.px).norm();
    if (e > 2.0) ++*mislabelled;
    s2 += e * e;
  }
  return std::sqrt(s2 / std::max<size_t>(1, d.corners.size()));
}

TEST(ChessboardDetector, FindsAndLabelsAFrontalBoard) {
  Scene s;
  s.tilt_deg = 20;
  s.roll_deg = 10;
  const auto r = RenderScene(s);
  ASSERT_TRUE(r.IsUsable());
  const auto d = DetectChessboard(r.image, s.target);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_EQ(d.corners.size(), 54u);
  int bad = 0;
  const double rms = RmsError(d, r, s.target.cols, &bad);
  EXPECT_EQ(bad, 0);
  EXPECT_LT(rms, 0.02);
}


// The labels follow the board, not the image: turned upside down (roll 170 degrees) and seen at a
// steep tilt with barrel distortion, every corner keeps its (row, col).
TEST(ChessboardDetector, LabelsFollowTheBoardWhenItTurns) {
  for (double roll : {-60.0, 100.0, 170.0}) {
    Scene s;
    s.roll_deg = roll;
    s.tilt_deg = 40;
    s.k1 = -0.2;
    s.blur = 0.8;
    s.noise = 2;
    s.distance = 520;
    const auto r = RenderScene(s);
    ASSERT_TRUE(r.IsUsable());
    const auto d = DetectChessboard(r.image, s.target);
    ASSERT_TRUE(d.IsUsable()) << "roll " << roll << ": " << d.message;
    EXPECT_FALSE(d.ambiguous);
    int bad = 0;
    const double rms = RmsError(d, r, s.target.cols, &bad);
    EXPECT_EQ(bad, 0) << "roll " << roll;
    // Noise 2 grey levels on a 190-level step, blur 0.8 px: a few hundredths of a pixel.
    EXPECT_LT(rms, 0.05) << "roll " << roll;
  }
}

// rows + cols even: the half turn keeps the colours; the detector says so and still returns one
// of the two proper labellings (identity or half turn), never a mirror.
TEST(ChessboardDetector, ReportsTheHalfTurnAmbiguity) {
  Scene s;
  s.target = ChessboardTarget{6, 8, 25.0};
  s.roll_deg = 15;
  s.tilt_deg = 20;
  const auto r = RenderScene(s);
  const auto d = DetectChessboard(r.image, s.target);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_TRUE(d.ambiguous);
  EXPECT_EQ(d.labellings, 2);
  int same = 0, turned = 0;
  for (const auto& c : d.corners) {
    same += (c.px - r.corners[c.row * 8 + c.col].px).norm() < 0.5;
    turned += (c.px - r.corners[(5 - c.row) * 8 + (7 - c.col)].px).norm() < 0.5;
  }
  EXPECT_TRUE(same == 48 || turned == 48) << same << " " << turned;
}

// A partial view is refused by default and accepted with allow_partial when two borders show.
TEST(ChessboardDetector, PartialViewsNeedTheOption) {
  Scene s;
  s.distance = 300;  // the board overflows the image on one side
  s.tilt_deg = 10;
  const Camera cam = SceneCamera(s);
  Rigid3 pose = ScenePose(s);
  pose.translation.x() += 90;  // 7 or 8 of the 9 columns of corners stay in the image
  RenderOptions o;
  o.background = 0.85;
  o.disk = 0.1;
  o.blur_sigma_px = 0.7;
  const auto r = RenderChessboard(cam, pose, s.target, o);
  ASSERT_TRUE(r.IsUsable());
  int inside = 0;
  for (const auto& c : r.corners) inside += c.inside;
  ASSERT_LT(inside, 54);
  ASSERT_GT(inside, 20);
  const auto full = DetectChessboard(r.image, s.target);
  EXPECT_FALSE(full.IsUsable());
  ChessboardDetectorOptions opt;
  opt.allow_partial = true;
  const auto part = DetectChessboard(r.image, s.target, opt);
  ASSERT_TRUE(part.IsUsable()) << part.message;
  EXPECT_TRUE(part.partial);
  int bad = 0;
  RmsError(part, r, s.target.cols, &bad);
  EXPECT_EQ(bad, 0);
}

// Position noise of a corner from its two edges (a bound the tests scale, not a fit to the code):
// an edge of contrast C blurred to a Gaussian profile of sd w gives, per unit length, Fisher
// information C^2 / (2 sqrt(pi) w sigma^2) on its normal offset (sigma: pixel noise). The window's
// Gaussian weight (sd ~ 4 px here) leaves an effective length of about 2 sqrt(pi) 4 px per line;
// two roughly perpendicular lines give the corner's 2-D RMS sqrt(2) times one line's sd. The pixel
// box adds 1/12 px^2 to the blur variance.
double CornerNoiseRms(double noise, double contrast, double blur) {
  const double w = std::sqrt(blur * blur + 1.0 / 12.0);
  const double length = 2.0 * std::sqrt(std::numbers::pi) * 4.0;
  const double var = noise * noise * 2.0 * std::sqrt(std::numbers::pi) * w / (contrast * contrast * length);
  return std::sqrt(2.0 * var);
}

// Image-space orientation of the labelling: x_o (along the columns) turned to y_o (along the rows)
// must turn like the image's x to y (z_o away from the viewer), i.e. a positive cross product.
double LabelOrientation(const ChessboardDetection& d) {
  const ChessboardCorner *o = nullptr, *x = nullptr, *y = nullptr;
  for (const auto& c : d.corners) {
    if (c.row == d.corners.front().row && c.col == d.corners.front().col) o = &c;
  }
  for (const auto& c : d.corners) {
    if (c.row == o->row && c.col == o->col + 1) x = &c;
    if (c.row == o->row + 1 && c.col == o->col) y = &c;
  }
  if (!x || !y) return 0.0;
  const Eigen::Vector2d a = x->px - o->px, b = y->px - o->px;
  return a.x() * b.y() - a.y() * b.x();
}

GrayImage MirrorX(const GrayImage& g) {
  GrayImage m(g.width, g.height, g.max_value);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) m(x, y) = g(g.width - 1 - x, y);
  return m;
}

// Every roll of the board in the image plane, frontal and steep views, with and without barrel
// distortion: all corners found, each with its own label (within 0.5 px of its true projection),
// the labelling proper, the error within three times the noise bound plus the model's floor
// (0.045 px: for a sharp edge at 45 degrees the pixel's footprint across the edge is a triangle,
// which the model's unit box along the normal only matches in its variance; the residual is then
// not smooth at the pixel scale and the grid sums do not cancel exactly; this floor is measured on
// noiseless sharp renders, not derived). The mirrored image (no real view of the board gives it)
// still gets a proper labelling.
TEST(ChessboardDetector, LabelsAndHandednessOverRollsTiltsAndDistortion) {
  struct Cond {
    double tilt, yaw, k1, blur, noise, distance;
  };
  const Cond conds[] = {{0, 0, -0.15, 0.3, 2, 450}, {50, 15, -0.3, 1.2, 3, 520}};
  for (const auto& cd : conds)
    for (double roll = 0; roll < 360; roll += 45) {
      Scene s;
      s.roll_deg = roll;
      s.tilt_deg = cd.tilt;
      s.yaw_deg = cd.yaw;
      s.k1 = cd.k1;
      s.blur = cd.blur;
      s.noise = cd.noise;
      s.distance = cd.distance;
      const auto r = RenderScene(s, 7 + static_cast<uint64_t>(roll));
      ASSERT_TRUE(r.IsUsable());
      bool all_inside = true;
      for (const auto& c : r.corners) all_inside = all_inside && c.inside;
      ASSERT_TRUE(all_inside) << "roll " << roll;
      const auto d = DetectChessboard(r.image, s.target);
      ASSERT_TRUE(d.IsUsable()) << "roll " << roll << " tilt " << cd.tilt << ": " << d.message;
      ASSERT_EQ(d.corners.size(), 54u);
      EXPECT_FALSE(d.ambiguous);
      int bad = 0;
      const double rms = RmsError(d, r, s.target.cols, &bad);
      EXPECT_EQ(bad, 0) << "roll " << roll << " tilt " << cd.tilt;
      const double bound = 3.0 * CornerNoiseRms(cd.noise, 0.75 * 255, cd.blur) + 0.045;
      EXPECT_LT(rms, bound) << "roll " << roll << " tilt " << cd.tilt;
      EXPECT_GT(LabelOrientation(d), 0.0) << "roll " << roll;
      const auto m = DetectChessboard(MirrorX(r.image), s.target);
      ASSERT_TRUE(m.IsUsable()) << "mirrored, roll " << roll << ": " << m.message;
      EXPECT_GT(LabelOrientation(m), 0.0) << "mirrored, roll " << roll;
    }
}

// A board filling 60 % of a 640 x 480 image, sharp and frontal: the grid also grows onto the
// L-shaped outer corners along one side, and the board-sized window that holds the most corners
// must be kept (trimming the other axis loses rows of true corners).
TEST(ChessboardDetector, KeepsTheBoardWindowOfAnOvergrownGrid) {
  for (uint64_t seed : {111u, 125u, 177u}) {
    Scene s;
    s.roll_deg = 10;
    s.noise = 2;
    s.k1 = -0.15;
    s.distance = 0.95 * 640 * 10 * 25.0 / (0.6 * 640);
    const auto r = RenderScene(s, seed);
    ASSERT_TRUE(r.IsUsable());
    const auto d = DetectChessboard(r.image, s.target);
    ASSERT_TRUE(d.IsUsable()) << "seed " << seed << ": " << d.message;
    int bad = 0;
    RmsError(d, r, s.target.cols, &bad);
    EXPECT_EQ(bad, 0);
  }
}

// The public real sets (../shared/data; skipped when absent): every board that either OpenCV
// method finds is found whole (ViSP/OpenCV left 13, Bouguet 20, Franka 8), with a proper labelling
// and corner uncertainties of a small fraction of a pixel.
TEST(ChessboardDetector, RealSetsAreFoundWhole) {
  struct Set {
    const char* dir;
    const char* prefix;
    const char* ext;
    int count;
    ChessboardTarget target;
  };
  const Set sets[] = {{"visp_intrinsic_chessboard", "chessboard-", ".jpg", 13, {6, 9, 0.025}},
                      {"bouguet_calib_example", "Image", ".tif", 20, {12, 13, 0.030}},
                      {"visp_handeye_eye_in_hand_franka", "franka_image-", ".png", 8, {6, 9, 0.0236}}};
  for (const Set& set : sets) {
    const std::filesystem::path dir = std::filesystem::path(EYEINHAND_SHARED_DATA_DIR) / set.dir;
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
    for (int i = 1; i <= set.count; ++i) {
      std::string name = std::to_string(i);
      if (set.count == 13 && i < 10) name = "0" + name;
      const std::filesystem::path file = dir / (set.prefix + name + set.ext);
      const ImageReadResult img = ReadImage(file.string());
      ASSERT_TRUE(img.IsUsable()) << img.message;
      const ChessboardDetection d = DetectChessboard(img.image, set.target);
      ASSERT_TRUE(d.IsUsable()) << file << ": " << d.message;
      EXPECT_EQ(static_cast<int>(d.corners.size()), set.target.NumCorners()) << file;
      EXPECT_FALSE(d.ambiguous) << file;
      EXPECT_GT(LabelOrientation(d), 0.0) << file;
      EXPECT_LT(d.median_sd_px, 0.2) << file;
    }
  }
}

}  // namespace
}  // namespace eyeinhand
