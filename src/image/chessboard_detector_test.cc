#include "eyeinhand/image/chessboard_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

struct Scene {
  double tilt_deg = 0, yaw_deg = 0, roll_deg = 0, k1 = 0, blur = 0, noise = 0, distance = 450;
  int width = 640, height = 480;
  ChessboardTarget target{6, 9, 25.0};
};

Camera SceneCamera(const Scene& s) {
  return Camera::OpenCv(0.95 * s.width, 0.95 * s.width, 0.5 * s.width - 3.3, 0.5 * s.height + 2.1, s.k1, 0, 0, 0, 0,
                        s.width, s.height);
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

}  // namespace
}  // namespace eyeinhand
