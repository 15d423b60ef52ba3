#include "eyeinhand/detect/centroid_bias.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "eyeinhand/detect/target_view.h"
#include "eyeinhand/image/disk_projection.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

DiskGridTarget Target() {
  DiskGridTarget t;
  t.pitch = 20.0;
  t.radius = 7.0;
  return t;
}

// Target centred on the optical axis at `distance`, tilted about x_o then y_o, rolled.
Rigid3 Pose(double tilt_deg, double yaw_deg, double roll_deg, double distance) {
  const DiskGridTarget t = Target();
  const Eigen::Vector3d centre(3.5 * t.pitch, 2.5 * t.pitch, 0.0);
  const Eigen::Matrix3d R =
      Rigid3::FromRotationVector({0, 0, roll_deg * kDeg}, Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector({0, yaw_deg * kDeg, 0}, Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector({tilt_deg * kDeg, 0, 0}, Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, distance) - R * centre);
}

// A camera with visible radial distortion (kd r^2 = -0.02 at 320 px).
Camera TrueCamera() { return Camera::Rr0994(800, 820, 330, 230, -2e-7, 640, 480); }

double RmsToCentres(const View& v, const Camera& cam, const Rigid3& pose) {
  double s2 = 0;
  for (const auto& p : v.points) {
    Eigen::Vector2d q;
    cam.Project(pose * p.object, &q);
    s2 += (p.image - q).squaredNorm();
  }
  return std::sqrt(s2 / v.points.size());
}

View Detect(const Camera& cam, const Rigid3& pose, const std::string& name, double noise = 0.0, int seed = 1) {
  RenderOptions ro;
  ro.noise_sigma = noise;
  ro.seed = seed;
  const RenderResult r = RenderTarget(cam, pose, Target(), 0, ro);
  EXPECT_TRUE(r.IsUsable()) << r.message;
  DiskDetectorOptions o;
  o.predicted_px = PredictedGridPixels(cam, pose, Target(), 0);
  const ViewDetection d = DetectTargetView(r.image, Target(), 0, name, o);
  EXPECT_TRUE(d.IsUsable()) << d.message;
  EXPECT_EQ(d.view.points.size(), 48u);
  return d.view;
}

// Open loop, the true model: on a strongly tilted target (60 degrees) the raw centroids are off the
// projected centres by ~0.1 px RMS; subtracting the predicted bias leaves the detector's own error
// (sampling + 8-bit rounding, ~0.002 px; render_test), asserted <= 0.01 px.
TEST(CentroidBias, PredictedBiasExplainsTheRawError) {
  const Camera cam = TrueCamera();
  const Rigid3 pose = Pose(60, 15, 20, 450);
  const View raw = Detect(cam, pose, "tilted");
  const View corrected = CorrectCentroidBias(raw, cam, pose, Target().radius);
  const double e_raw = RmsToCentres(raw, cam, pose), e_cor = RmsToCentres(corrected, cam, pose);
  std::printf("tilt 60: raw %.4f px, corrected %.4f px RMS\n", e_raw, e_cor);
  EXPECT_GT(e_raw, 0.05);
  EXPECT_LE(e_cor, 0.01);
}

// Closed loop: five strongly tilted views, calibration iterated with the correction, starting from
// the raw centroids only. The corrected points end within 0.01 px RMS of the true projected
// centres, and the intrinsics move toward the truth.
TEST(CentroidBias, IteratedWithCalibration) {
  const Camera cam = TrueCamera();
  const std::vector<Rigid3> poses = {Pose(55, 0, 0, 450), Pose(-50, 20, 30, 470), Pose(10, 55, -20, 460),
                                     Pose(-20, -55, 60, 440), Pose(45, 40, 100, 480)};
  std::vector<View> raw;
  for (size_t i = 0; i < poses.size(); ++i) raw.push_back(Detect(cam, poses[i], "v" + std::to_string(i)));
  CentroidBiasOptions bo;
  bo.radius = Target().radius;
  const BiasCorrectedCalibration r = CalibrateWithCentroidBias(raw, 640, 480, bo);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_LE(r.iterations, 4);
  double s2_raw = 0, s2_cor = 0;
  int n = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t k = 0; k < raw[i].points.size(); ++k) {
      Eigen::Vector2d q;
      cam.Project(poses[i] * raw[i].points[k].object, &q);
      s2_raw += (raw[i].points[k].image - q).squaredNorm();
      s2_cor += (r.corrected_views[i].points[k].image - q).squaredNorm();
      ++n;
    }
  }
  const double e_raw = std::sqrt(s2_raw / n), e_cor = std::sqrt(s2_cor / n);
  std::printf("5 tilted views: raw %.4f px, corrected %.4f px RMS; rounds %d; bias max %.3f px\n", e_raw, e_cor,
              r.iterations, r.max_bias_px);
  EXPECT_GT(e_raw, 0.05);
  EXPECT_LE(e_cor, 0.01);
  // Residuals: the raw fit absorbs part of the bias into the model but not all of it.
  EXPECT_LT(r.corrected.rms_px, r.raw.rms_px);
  double d_raw = 0, d_cor = 0;
  for (int p = 0; p < 4; ++p) {
    d_raw += std::abs(r.raw.camera.params()[p] - cam.params()[p]);
    d_cor += std::abs(r.corrected.camera.params()[p] - cam.params()[p]);
  }
  std::printf("sum |fx, fy, cx, cy error|: raw %.4f, corrected %.4f px; kd raw %.3g corrected %.3g (true %.3g)\n",
              d_raw, d_cor, r.raw.camera.params()[4], r.corrected.camera.params()[4], cam.params()[4]);
  EXPECT_LT(d_cor, d_raw);
}

// Pose only (RR-0994 (3.16)) with known intrinsics.
TEST(CentroidBias, PoseOnly) {
  const Camera cam = TrueCamera();
  const Rigid3 pose = Pose(60, 15, 20, 450);
  const View raw = Detect(cam, pose, "tilted");
  CentroidBiasOptions bo;
  bo.radius = Target().radius;
  const BiasCorrectedPose r = EstimatePoseWithCentroidBias(cam, raw, bo);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_LE(RmsToCentres(r.corrected_view, cam, pose), 0.01);
  EXPECT_LT(TranslationDistance(r.corrected.cam_from_object, pose), TranslationDistance(r.raw.cam_from_object, pose));
}

// The accuracy table of docs/image.md: RMS distance of the detected points to the true projected
// centres, raw and after subtracting the bias predicted with the true model, for the report's
// 256 x 256 setup (5 stage images, disks fully inside) and the 60-degree tilted view, at several
// sensor noise levels (grey levels; the contrast is 166 levels). Asserted: the goals without noise,
// and that the correction never makes things worse beyond the noise.
TEST(CentroidBias, AccuracyTable) {
  const Camera report_cam = Camera::Rr0994(400, 500, 121, 141, 0, 256, 256);
  const Rigid3 report_pose =
      Rigid3::FromRotationVector(Eigen::Vector3d(14.912, 16.920, 31.362) * kDeg, {-100, -120, 500});
  DiskGridTarget report_target;
  report_target.stage_z = {0, 50, 100, 150, 200};
  std::printf("%-22s %6s %8s %12s %12s\n", "scene", "noise", "points", "raw_px", "corrected_px");
  for (double noise : {0.0, 1.0, 2.0, 5.0}) {
    for (int scene = 0; scene < 2; ++scene) {
      const Camera cam = scene == 0 ? report_cam : TrueCamera();
      const Rigid3 pose = scene == 0 ? report_pose : Pose(60, 15, 20, 450);
      const DiskGridTarget target = scene == 0 ? report_target : Target();
      double s2r = 0, s2c = 0;
      int n = 0;
      for (int stage = 0; stage < static_cast<int>(target.stage_z.size()); ++stage) {
        RenderOptions ro;
        ro.noise_sigma = noise;
        ro.seed = 100 + stage;
        const RenderResult r = RenderTarget(cam, pose, target, stage, ro);
        DiskDetectorOptions o;
        o.predicted_px = PredictedGridPixels(cam, pose, target, stage);
        const ViewDetection d = DetectTargetView(r.image, target, stage, "v", o);
        ASSERT_TRUE(d.IsUsable()) << d.message;
        const View c = CorrectCentroidBias(d.view, cam, pose, target.radius);
        for (size_t i = 0; i < c.points.size(); ++i) {
          Eigen::Vector2d q;
          cam.Project(pose * c.points[i].object, &q);
          s2r += (d.view.points[i].image - q).squaredNorm();
          s2c += (c.points[i].image - q).squaredNorm();
          ++n;
        }
      }
      const double raw = std::sqrt(s2r / n), cor = std::sqrt(s2c / n);
      std::printf("%-22s %6.1f %8d %12.4f %12.4f\n", scene == 0 ? "report 256x256" : "tilted 60 deg 640x480",
                  noise, n, raw, cor);
      if (noise == 0.0) {
        if (scene == 0) EXPECT_LE(raw, 0.05);  // goal on the report's setup
        else EXPECT_GT(raw, 0.05);             // the tilted view needs the correction
        EXPECT_LE(cor, 0.01);
      }
      EXPECT_LE(cor, raw + 0.002);
    }
  }
}

TEST(CentroidBias, BadOptions) {
  CentroidBiasOptions bo;
  bo.radius = -1;
  EXPECT_EQ(CalibrateWithCentroidBias({}, 640, 480, bo).status, Status::kInvalidInput);
  EXPECT_EQ(DetectTargetView(GrayImage(64, 64), Target(), 3, "x").status, Status::kInvalidInput);
}

}  // namespace
}  // namespace eyeinhand
