// RunDemo (demo/demo.h): the four stages on the simulated cell, progress lines, failures by stage.
#include "demo/demo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace eyeinhand {
namespace {

TEST(Demo, AllStagesRunAndEveryCheckedEstimateIsWithinThreeSd) {
  DemoOptions o;
  std::vector<std::string> lines;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  const DemoResult r = RunDemo(o);
  ASSERT_TRUE(r.IsUsable()) << r.failed_stage << ": " << r.message;
  EXPECT_TRUE(r.all_within) << r.message;
  for (const char* tag : {"[1/4]", "[2/4]", "[3/4]", "[4/4]"})
    EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(tag, 0) == 0; }))
        << tag;
  int checked = 0;
  for (const DemoEstimate& e : r.estimates) checked += e.checked;
  EXPECT_EQ(checked, 17);

  // Ch. 2 with the default 0.1 px: every zero within 4 of its predicted sd (the 3-sd check above
  // is the demo's own); the defect cell leaves a discrepancy for (2.3) well above the noise
  // (RR-0994 sec. 2.5); the noise-free cell is the next test.
  for (int i = 1; i <= 4; ++i) {
    const double sd = std::sqrt(r.zeros.report.covariance(i, i));
    ASSERT_GT(sd, 0.0) << i;
    EXPECT_LE(std::abs(r.zeros.report.zeros[i] - r.zeros.truth[i]), 4.0 * sd) << i;
  }
  ASSERT_TRUE(r.zeros.has_defect_run);
  EXPECT_GT(r.zeros.defect_report.q23.discrepancy_max_px, 0.5);

  // Ch. 3: all 240 disks are inside the images (the nearest 6.5 px from the border, radius ~4.5 px)
  // and all are detected; those within 10 px of the border as accurately as the others: their
  // distance to the area centroid (the detector's own, noise-driven error) within 4 x the RMS of all
  // 240 (2-D Gaussian error: P(|e| > 4 RMS) = exp(-16); a partial background ring makes it at most
  // ~1.5x noisier, still < 1e-3 per disk).
  const DemoCameraStage& c = r.camera;
  ASSERT_EQ(c.raw_views.size(), 1u);
  EXPECT_EQ(c.raw_views[0].points.size(), 240u);
  EXPECT_TRUE(c.missing.empty());
  std::vector<std::pair<double, double>> err_margin;  // (error to the area centroid, centre's margin)
  for (size_t k = 0; k < c.images.size(); ++k)
    for (const RenderedDisk& d : c.images[k].disks) {
      EXPECT_TRUE(d.inside) << k << " " << d.row << " " << d.col;
      const double margin = std::min({d.centre_px.x(), d.centre_px.y(), 255.0 - d.centre_px.x(), 255.0 - d.centre_px.y()});
      for (const PointObservation& p : c.detections.at(k).view.points)
        if ((p.object - d.object).norm() < 1e-9) err_margin.emplace_back((p.image - d.centroid_px).norm(), margin);
    }
  ASSERT_EQ(err_margin.size(), 240u);
  double s2 = 0.0;
  for (const auto& [e, m] : err_margin) s2 += e * e;
  const double rms = std::sqrt(s2 / 240.0);
  EXPECT_LT(rms, 0.05);
  int near_border = 0;
  for (const auto& [e, m] : err_margin)
    if (m < 10.0) {
      ++near_border;
      EXPECT_LE(e, 4.0 * rms) << "margin " << m;
    }
  EXPECT_GE(near_border, 3);
  EXPECT_LT(c.corrected_centroid_rms_px, c.raw_centroid_rms_px);

  // Ch. 4: the calibrated camera's covariance only adds to the refinement's.
  const DemoHandEyeStage& h = r.handeye;
  ASSERT_EQ(h.handeye_poses.size(), 8u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(h.translation_sd[k], h.refined.translation_sd[k] * (1 - 1e-9)) << k;
    EXPECT_GE(h.rotation_sd_deg[k], h.refined.rotation_sd_deg[k] * (1 - 1e-9)) << k;
  }
  // Ch. 5: one chain entry per pose, both cross-validation folds.
  EXPECT_EQ(r.validation.chain.poses.size(), 8u);
  EXPECT_EQ(r.validation.cross.folds.size(), 2u);
}

// The ch. 2 cell without pixel noise (a separate run: the stages downstream are the same).
TEST(Demo, NoiseFreeZerosAreExactAndTheDefectShowsInTwoThreeOnly) {
  DemoOptions o;
  o.zeros_noise_px = 0.0;
  const DemoResult exact = RunDemo(o);
  ASSERT_TRUE(exact.IsUsable()) << exact.failed_stage << ": " << exact.message;
  EXPECT_TRUE(exact.all_within) << exact.message;
  // Noise-free cell: the three procedures recover the zeros to the search tolerance; the defect
  // cell leaves a discrepancy for (2.3) only (q0_5 stays exact).
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(exact.zeros.report.zeros[i], exact.zeros.truth[i], 1e-8) << i;
  ASSERT_TRUE(exact.zeros.has_defect_run);
  EXPECT_LT(exact.zeros.defect_report.q5.discrepancy_max_px, 1e-6);
  EXPECT_GT(exact.zeros.defect_report.q23.discrepancy_max_px, 0.1);

}

// The chessboard path: 12 board views through the corner detector, a multi-view calibration with
// the OpenCV model, the same hand-eye and validation stages.
TEST(Demo, ChessboardPathRunsEveryStageAndEveryCheckedEstimateIsWithinThreeSd) {
  DemoOptions o;
  o.target = DemoTarget::kChessboard;
  o.defect_run = false;
  const DemoResult r = RunDemo(o);
  ASSERT_TRUE(r.IsUsable()) << r.failed_stage << ": " << r.message;
  EXPECT_TRUE(r.all_within) << r.message;
  const DemoCameraStage& c = r.camera;
  ASSERT_EQ(c.raw_views.size(), 12u);
  for (const View& v : c.raw_views) EXPECT_EQ(v.points.size(), 54u) << v.name;
  EXPECT_EQ(c.calibration.corrected.camera.model(), CameraModelId::kOpenCv);
  // Every free camera parameter (fx, fy, cx, cy, k1, k2, p1, p2), the zeros q0_2..q0_5, the
  // hand-eye rotation and translation, the two chain RMS rows.
  int checked = 0, camera_rows = 0;
  for (const DemoEstimate& e : r.estimates) {
    checked += e.checked;
    camera_rows += e.checked && e.stage == "camera";
  }
  EXPECT_EQ(camera_rows, 8);
  EXPECT_EQ(checked, 20);
  // The fitted noise is the corners' true error: sigma_px^2 = C2 / (2N - p) estimates the variance
  // of one coordinate, the RMS distance to the truth sqrt(2) times its sd. With 1296 residuals the
  // relative sd of sigma is 2 %, of the RMS over 648 corners another 2 %: within 12 % (4 sd of the
  // difference).
  ASSERT_GT(c.raw_centroid_rms_px, 0.0);
  EXPECT_NEAR(std::sqrt(2.0) * c.calibration.corrected.sigma_px / c.raw_centroid_rms_px, 1.0, 0.12);
  ASSERT_EQ(r.handeye.views.size(), 8u);
  for (const View& v : r.handeye.views) EXPECT_EQ(v.points.size(), 54u) << v.name;
}

TEST(Demo, InvalidOptionsFailBeforeAnyStage) {
  DemoOptions o;
  o.handeye_poses = 3;
  int calls = 0;
  o.progress = [&](const std::string&) { ++calls; };
  const DemoResult r = RunDemo(o);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_EQ(r.failed_stage, "options");
  EXPECT_EQ(calls, 0);
}

TEST(Demo, BrokenStageIsNamed) {
  DemoOptions o;
  o.defect_run = false;
  o.target_distance_mm = 400.0;  // the grid leaves the image under 8 deg wrist rotations
  o.wrist_rotation_deg = 8.0;
  const DemoResult r = RunDemo(o);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_EQ(r.failed_stage, "handeye");
  EXPECT_NE(r.message.find("leaves the image"), std::string::npos) << r.message;
  EXPECT_TRUE(r.camera.calibration.IsUsable());  // the stages before it completed
}

}  // namespace
}  // namespace eyeinhand
