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
  std::printf("rms %.4f median sd %.4f\n", rms, d.median_sd_px);
  for (const auto& c : d.corners) { const auto& t = r.corners[c.row * 9 + c.col]; std::printf("%d %d ref %d err %.3f %.3f w %.2f sd %.4f\n", c.row, c.col, c.refined, c.px.x() - t.px.x(), c.px.y() - t.px.y(), c.edge_width, std::sqrt(c.covariance(0,0))); }
}

}  // namespace
}  // namespace eyeinhand
