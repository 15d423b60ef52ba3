#include "eyeinhand/image/aprilgrid_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/image/render_aprilgrid.h"

namespace eyeinhand {
namespace {

// A 6 x 6 Kalibr grid (tagSize 30 mm, spacing 0.3) seen by a 640 x 480 camera from 0.45 m; the
// board is tilted by `tilt_deg` about an axis in its plane.
struct Scene {
  Camera camera = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .width = 640,
                                  .height = 480});
  AprilGridTarget target{6, 6, 0.03, 0.3};
  Rigid3 cam_from_object;
};

Scene MakeScene(double tilt_deg, double k1 = 0.0, Eigen::Vector2d shift = Eigen::Vector2d::Zero()) {
  Scene s;
  s.camera = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .k1 = k1, .width = 640,
                             .height = 480});
  const double width = 6 * 0.03 + 5 * 0.009;  // board extent
  // Frontal: x_o right, y_o up the image, z_o towards the camera.
  const Eigen::Matrix3d frontal = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d tilt = RotationFromAxisAngle(Eigen::Vector3d(1, 0.4, 0).normalized(), tilt_deg * M_PI / 180);
  s.cam_from_object.rotation = tilt * frontal;
  const Eigen::Vector3d centre(0.5 * width, 0.5 * width, 0);
  s.cam_from_object.translation = Eigen::Vector3d(shift.x(), shift.y(), 0.45) - s.cam_from_object.rotation * centre;
  return s;
}

struct Errors {
  double rms_refined = 0, rms_apriltag = 0, max_refined = 0;
  Eigen::Vector2d mean_raw = Eigen::Vector2d::Zero();
  int n = 0;
};

// Every corner found is compared with the truth of the corner its label names.
Errors Compare(const AprilGridDetection& d, const AprilGridRenderResult& truth) {
  Errors e;
  for (const AprilGridCorner& c : d.corners) {
    const Eigen::Vector2d t = truth.corner_px[c.index];
    e.rms_refined += (c.pixel - t).squaredNorm();
    e.rms_apriltag += (c.apriltag_px - t).squaredNorm();
    e.max_refined = std::max(e.max_refined, (c.pixel - t).norm());
    e.mean_raw += c.apriltag_px - t;
    ++e.n;
  }
  if (e.n) {
    e.rms_refined = std::sqrt(e.rms_refined / e.n);
    e.rms_apriltag = std::sqrt(e.rms_apriltag / e.n);
    e.mean_raw /= e.n;
  }
  return e;
}

TEST(AprilGridTarget, KalibrNumberingAndCoordinates) {
  const AprilGridTarget t{2, 3, 0.1, 0.25};
  EXPECT_TRUE(t.IsValid());
  EXPECT_EQ(t.NumCorners(), 24);
  // Tag 4 = row 1, column 1: corners b, b+1, b+7, b+6 with b = 2*1*6 + 2*1 = 14.
  EXPECT_EQ(t.CornerIndex(4, 0), 14);
  EXPECT_EQ(t.CornerIndex(4, 1), 15);
  EXPECT_EQ(t.CornerIndex(4, 2), 21);
  EXPECT_EQ(t.CornerIndex(4, 3), 20);
  // Corner 14 = grid (r 2, c 2): x = 1 * 1.25 * 0.1, y = 1 * 1.25 * 0.1.
  EXPECT_NEAR((t.Corner(14) - Eigen::Vector3d(0.125, 0.125, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.Corner(21) - Eigen::Vector3d(0.225, 0.225, 0)).norm(), 0, 1e-15);
  std::string why;
  EXPECT_FALSE((AprilGridTarget{30, 20, 0.1, 0.3}).IsValid(&why));
  EXPECT_NE(why.find("587"), std::string::npos);
  EXPECT_FALSE((AprilGridTarget{2, 2, 0.1, 0.0}).IsValid());
}

TEST(AprilGridDetector, LabelsAndAccuracyOnRenderedGrids) {
  for (double tilt : {0.0, 30.0, 50.0}) {
    for (double blur : {0.0, 1.0}) {
      for (double noise : {0.0, 2.0}) {
        const Scene s = MakeScene(tilt);
        RenderOptions ro;
        ro.background = 0.85;
        ro.disk = 0.1;
        ro.blur_sigma_px = blur;
        ro.noise_sigma = noise;
        const AprilGridRenderResult truth = RenderAprilGrid(s.camera, s.cam_from_object, s.target, ro);
        ASSERT_TRUE(truth.IsUsable()) << truth.message;
        const AprilGridDetection d = DetectAprilGrid(truth.image, s.target);
        ASSERT_TRUE(d.IsUsable()) << d.message;
        const std::string what = "tilt " + std::to_string(tilt) + " blur " + std::to_string(blur) + " noise " +
                                 std::to_string(noise);
        EXPECT_EQ(d.tag_ids.size(), 36u) << what;
        EXPECT_TRUE(d.rejected_ids.empty()) << what;
        EXPECT_EQ(d.corners.size(), 144u) << what;
        const Errors e = Compare(d, truth);
        // Labels: a wrong label would put a corner at least one tag gap (0.009 m, > 10 px) off.
        EXPECT_LT(e.max_refined, 0.5) << what;
        // The edge-model fit at least halves apriltag's corner error, and stays below 0.06 px (the
        // residue at blur 1 is the corner's blur reaching into the bands; noise 2 adds ~0.01 px).
        EXPECT_LT(e.rms_refined, 0.5 * e.rms_apriltag) << what;
        EXPECT_LT(e.rms_refined, 0.06) << what;
        std::printf("%-36s apriltag %.4f px  refined %.4f px  max %.4f\n", what.c_str(), e.rms_apriltag,
                    e.rms_refined, e.max_refined);
      }
    }
  }
}

TEST(AprilGridDetector, StrongBarrelDistortion) {
  // k1 = -0.3: the edges curve; the half-edge fits keep the corners within the same bounds.
  const Scene s = MakeScene(20.0, -0.3);
  RenderOptions ro;
  ro.background = 0.85;
  ro.disk = 0.1;
  ro.blur_sigma_px = 0.7;
  ro.noise_sigma = 2.0;
  const AprilGridRenderResult truth = RenderAprilGrid(s.camera, s.cam_from_object, s.target, ro);
  ASSERT_TRUE(truth.IsUsable()) << truth.message;
  const AprilGridDetection d = DetectAprilGrid(truth.image, s.target);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_EQ(d.corners.size(), 144u);
  const Errors e = Compare(d, truth);
  EXPECT_LT(e.max_refined, 0.5);
  EXPECT_LT(e.rms_refined, 0.5 * e.rms_apriltag);
  EXPECT_LT(e.rms_refined, 0.06);
}

TEST(AprilGridDetector, ApriltagPixelOffset) {
  // Sharp noise-free frontal grid: apriltag's corners, shifted by kApriltagPixelOffset into our
  // convention, have no mean offset left (a wrong convention would leave 0.5 px in x and y).
  const Scene s = MakeScene(0.0);
  RenderOptions ro;
  ro.background = 0.85;
  ro.disk = 0.1;
  const AprilGridRenderResult truth = RenderAprilGrid(s.camera, s.cam_from_object, s.target, ro);
  const Errors e = Compare(DetectAprilGrid(truth.image, s.target), truth);
  EXPECT_LT(e.mean_raw.norm(), 0.15) << e.mean_raw.transpose();
}

TEST(AprilGridDetector, PartialViewAndOcclusionKeepTrueLabels) {
  // Shifted so that part of the grid leaves the image, and a grey patch covers two tags.
  const Scene s = MakeScene(20.0, 0.0, Eigen::Vector2d(0.11, 0.05));
  RenderOptions ro;
  ro.background = 0.85;
  ro.disk = 0.1;
  ro.noise_sigma = 1.0;
  AprilGridRenderResult truth = RenderAprilGrid(s.camera, s.cam_from_object, s.target, ro);
  ASSERT_TRUE(truth.IsUsable());
  // Cover tag 0's centre region with a flat patch.
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero();
  for (int k = 0; k < 4; ++k) c0 += 0.25 * truth.corner_px[s.target.CornerIndex(0, k)];
  for (int y = static_cast<int>(c0.y()) - 12; y <= static_cast<int>(c0.y()) + 12; ++y)
    for (int x = static_cast<int>(c0.x()) - 12; x <= static_cast<int>(c0.x()) + 12; ++x)
      if (x >= 0 && y >= 0 && x < truth.image.width && y < truth.image.height) truth.image(x, y) = 128;
  const AprilGridDetection d = DetectAprilGrid(truth.image, s.target);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_EQ(std::count(d.tag_ids.begin(), d.tag_ids.end(), 0), 0);
  int inside = 0;
  for (bool b : truth.corner_inside) inside += b;
  EXPECT_LT(static_cast<int>(d.corners.size()), inside);  // the occluded tag and cut tags are missing
  EXPECT_GT(d.corners.size(), 40u);
  const Errors e = Compare(d, truth);
  EXPECT_LT(e.max_refined, 0.5);
  for (const AprilGridCorner& c : d.corners) EXPECT_TRUE(truth.corner_inside[c.index]) << c.index;
}

TEST(AprilGridDetector, StrayTagsAndBadInput) {
  const Scene s = MakeScene(10.0);
  RenderOptions ro;
  const AprilGridRenderResult truth = RenderAprilGrid(s.camera, s.cam_from_object, s.target, ro);
  // Seen through a smaller grid definition (3 x 3 = ids 0..8): the other ids are stray tags.
  const AprilGridDetection d = DetectAprilGrid(truth.image, AprilGridTarget{3, 3, 0.03, 0.3});
  ASSERT_TRUE(d.IsUsable());
  EXPECT_EQ(d.tag_ids.size(), 9u);
  EXPECT_EQ(d.rejected_ids.size(), 27u);
  const AprilGridDetection blank = DetectAprilGrid(GrayImage(64, 64, 255, 200), s.target);
  EXPECT_EQ(blank.status, Status::kDegenerate);
  EXPECT_NE(blank.message.find("no tag of the AprilGrid found"), std::string::npos);
  AprilGridDetectorOptions bad;
  bad.quad_decimate = 0.5;
  EXPECT_EQ(DetectAprilGrid(truth.image, s.target, bad).status, Status::kInvalidInput);
}

TEST(AprilGridDetector, RealEyeToHandSet) {
  // ViSP's eye-to-hand images: one tag36h11 of 48 mm on the gripper, id 10. As an AprilGrid of one
  // row of 11 tags, its corners are those of tag 10 (x_o offset 10 * 1.3 * 48 mm, the same in every view).
  const std::filesystem::path dir = std::filesystem::path(EYEINHAND_SHARED_DATA_DIR) / "visp_handeye_eye_to_hand_franka";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  const AprilGridTarget target{1, 11, 0.048, 0.3};
  for (int i = 1; i <= 8; ++i) {
    const ImageReadResult img = ReadImage((dir / ("franka_image-" + std::to_string(i) + ".png")).string());
    ASSERT_TRUE(img.IsUsable()) << img.message;
    const AprilGridDetection d = DetectAprilGrid(img.image, target);
    ASSERT_TRUE(d.IsUsable()) << i << ": " << d.message;
    EXPECT_EQ(d.tag_ids, std::vector<int>{10}) << i;
    ASSERT_EQ(d.corners.size(), 4u) << i;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(d.corners[k].index, target.CornerIndex(10, d.corners[k].k));
      EXPECT_LT((d.corners[k].pixel - d.corners[k].apriltag_px).norm(), 1.0) << i;
      EXPECT_LT(d.corners[k].edge_sd_px, 0.05) << i;
    }
    // Corners in apriltag's order bottom-left, bottom-right, top-right, top-left wind the same way
    // as the object's (x_o, y_o): the image of a right-handed labelling seen from the front.
    const Eigen::Vector2d a = d.corners[1].pixel - d.corners[0].pixel, b = d.corners[3].pixel - d.corners[0].pixel;
    EXPECT_LT(a.x() * b.y() - a.y() * b.x(), 0) << i;  // y down: counter-clockwise on screen
  }
}

}  // namespace
}  // namespace eyeinhand
