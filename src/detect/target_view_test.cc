#include "eyeinhand/detect/target_view.h"

#include <gtest/gtest.h>

#include "eyeinhand/image/disk_projection.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

DiskGridTarget TwoStageTarget() {
  DiskGridTarget t;
  t.pitch = 20.0;
  t.radius = 6.0;
  t.stage_z = {0.0, 40.0};
  return t;
}

// The grid seen from 400 mm, slightly tilted, at stage position 1 (z_o = 40).
Rigid3 Pose(const DiskGridTarget& t) {
  const Eigen::Matrix3d R = Rigid3::FromRotationVector({0.2, -0.1, 0.3}, Eigen::Vector3d::Zero()).rotation;
  const Eigen::Vector3d centre(3.5 * t.pitch, 2.5 * t.pitch, t.stage_z[1]);
  return Rigid3(R, Eigen::Vector3d(0, 0, 400) - R * centre);
}

// Every disk is found and labelled: its object point is the disk centre of the requested stage
// position, its pixel the rendered disk's area centroid (the detector measures centroids; the
// noise-free detector's own error is ~0.002 px, render_test), here within 0.02 px.
TEST(DetectTargetView, LabelsEveryDiskWithItsCentreAtTheStage) {
  const DiskGridTarget t = TwoStageTarget();
  const Camera cam = Camera::Rr0994(800, 800, 320, 240, 0.0, 640, 480);
  const Rigid3 pose = Pose(t);
  const RenderResult r = RenderTarget(cam, pose, t, 1);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  DiskDetectorOptions o;
  o.predicted_px = PredictedGridPixels(cam, pose, t, 1);
  const ViewDetection d = DetectTargetView(r.image, t, 1, "stage1", o);
  ASSERT_TRUE(d.IsUsable()) << d.message;
  EXPECT_EQ(d.view.name, "stage1");
  EXPECT_TRUE(d.missing.empty());
  ASSERT_EQ(d.view.points.size(), static_cast<size_t>(t.DisksPerPlane()));
  for (int row = 0; row < t.rows; ++row)
    for (int col = 0; col < t.cols; ++col) {
      const int i = row * t.cols + col;
      const PointObservation& p = d.view.points[i];
      EXPECT_EQ(p.object, t.Centre(1, row, col)) << row << "," << col;
      EXPECT_LE((p.image - r.disks[i].centroid_px).norm(), 0.02) << row << "," << col;
    }
}

TEST(DetectTargetView, StageOutOfRangeIsInvalidInput) {
  const DiskGridTarget t = TwoStageTarget();
  const ViewDetection d = DetectTargetView(GrayImage(), t, 2, "x");
  EXPECT_EQ(d.status, Status::kInvalidInput);
  EXPECT_NE(d.message.find("stage 2 out of range"), std::string::npos) << d.message;
  EXPECT_TRUE(d.view.points.empty());
}

}  // namespace
}  // namespace eyeinhand
