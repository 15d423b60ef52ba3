// Every solver on inputs swept toward its degeneracy: the points of a view squeezed onto a line,
// one view, hand-eye poses whose rotations shrink to a single repeated pose, a target shrunk to a
// point. At each step the result is either usable with finite numbers, or not usable with a status
// and a reason; at the degenerate end it is never usable. NaN or Inf never reach a usable result.
#include <gtest/gtest.h>

#include <cmath>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/sim/handeye_sim.h"
#include "eyeinhand/sim/rr0994_study.h"

namespace eyeinhand {
namespace {

bool Finite(const Rigid3& t) { return t.rotation.allFinite() && t.translation.allFinite(); }
bool Finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The report's scene with the object points scaled by `sx`, `sy` (and z by `sz`) about the target's
// first point, re-projected exactly: sy -> 0 puts every point on a line (in each stage plane).
std::vector<PointObservation> Squeezed(double sx, double sy, double sz) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  std::vector<PointObservation> pts = scene.ExactObservations();
  const Eigen::Vector3d o = pts[0].object;
  for (PointObservation& p : pts) {
    const Eigen::Vector3d d = p.object - o;
    p.object = o + Eigen::Vector3d(sx * d.x(), sy * d.y(), sz * d.z());
    Eigen::Vector2d px;
    scene.camera.Project(scene.cam_from_object * p.object, &px);
    p.image = px + Eigen::Vector2d(0.01 * std::sin(7.0 * p.object.x()), 0.01 * std::cos(5.0 * p.object.y()));
  }
  return pts;
}

void ExpectStatusOrFinite(const CalibrationResult& r, double t) {
  if (r.IsUsable()) {
    EXPECT_TRUE(Finite(r.camera.params())) << "t " << t;
    for (const auto& v : r.views) EXPECT_TRUE(Finite(v.cam_from_object)) << "t " << t;
    for (double s : r.stddev) EXPECT_TRUE(std::isfinite(s)) << "t " << t;
  } else {
    EXPECT_NE(r.status, Status::kOk);
    EXPECT_FALSE(r.message.empty()) << "t " << t;
  }
}

TEST(DegeneracySweep, CalibrationTowardCollinearPoints) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  for (double t : {1.0, 0.1, 1e-2, 1e-4, 1e-8, 0.0}) {
    const std::vector<View> views = {View{"v", Squeezed(1.0, t, t)}};
    CalibrationOptions o;
    const CalibrationResult r = CalibrateCamera(views, scene.camera.width(), scene.camera.height(), o);
    ExpectStatusOrFinite(r, t);
    if (t == 0.0) EXPECT_FALSE(r.IsUsable()) << "collinear points must not calibrate";
    const LinearCalibrationResult lin = CalibrateLinear(views[0].points, scene.camera.width(), scene.camera.height());
    if (lin.IsUsable()) {
      EXPECT_TRUE(Finite(lin.camera.params()) && Finite(lin.cam_from_object)) << "t " << t;
    } else {
      EXPECT_FALSE(lin.message.empty());
    }
    if (t == 0.0) EXPECT_FALSE(lin.IsUsable());
  }
}

TEST(DegeneracySweep, PoseTowardAPointTarget) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  for (double t : {1.0, 1e-2, 1e-4, 1e-6, 0.0}) {
    const std::vector<PointObservation> pts = Squeezed(t, t, t);
    const PoseResult p = EstimatePose(scene.camera, pts);
    if (p.IsUsable()) {
      EXPECT_TRUE(Finite(p.cam_from_object)) << "t " << t;
      EXPECT_TRUE(std::isfinite(p.rms_px)) << "t " << t;
      for (int k = 0; k < 6; ++k) EXPECT_TRUE(std::isfinite(p.stddev[k])) << "t " << t;
    } else {
      EXPECT_FALSE(p.message.empty()) << "t " << t;
    }
    if (t == 0.0) EXPECT_FALSE(p.IsUsable()) << "a zero-length target has no pose";
  }
}

TEST(DegeneracySweep, HandEyeTowardOneRepeatedPose) {
  for (double amplitude : {30.0, 5.0, 1.0, 0.0}) {
    HandEyeSimOptions o;
    o.num_poses = 8;
    o.min_rotation_deg = amplitude > 0.0 ? amplitude * 0.3 : 10.0;
    o.max_rotation_deg = amplitude > 0.0 ? amplitude : 30.0;
    const HandEyeSimScene s = SimulateHandEye(o);
    std::vector<HandEyePose> poses = s.poses;
    if (amplitude == 0.0)
      for (HandEyePose& p : poses) {
        p.base_from_wrist = poses[0].base_from_wrist;
        p.cam_from_object = poses[0].cam_from_object;
      }
    for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                            HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
      HandEyeOptions ho;
      ho.method = m;
      HandEyeResult r;
      EXPECT_NO_THROW(r = CalibrateHandEye(poses, ho));
      SCOPED_TRACE(std::string(HandEyeMethodName(m)) + " amplitude " + std::to_string(amplitude));
      if (r.IsUsable()) {
        EXPECT_TRUE(Finite(r.wrist_from_cam));
        EXPECT_TRUE(r.rotation_sd_deg.allFinite() && r.translation_sd.allFinite());
      } else {
        EXPECT_FALSE(r.message.empty());
      }
      if (amplitude == 0.0) EXPECT_FALSE(r.IsUsable()) << "one repeated pose determines nothing";
    }
  }
}

TEST(DegeneracySweep, SingleViewAndTooFewPoses) {
  HandEyeSimOptions o;
  o.num_poses = 8;
  const HandEyeSimScene s = SimulateHandEye(o);
  for (size_t n : {size_t{2}, size_t{1}, size_t{0}}) {
    const std::vector<HandEyePose> poses(s.poses.begin(), s.poses.begin() + n);
    HandEyeResult r;
    EXPECT_NO_THROW(r = CalibrateHandEye(poses));
    EXPECT_FALSE(r.IsUsable()) << n << " poses";
    EXPECT_FALSE(r.message.empty());
  }
  const Rr0994Scene scene = DefaultRr0994Scene();
  const std::vector<View> none;
  CalibrationResult r;
  EXPECT_NO_THROW(r = CalibrateCamera(none, scene.camera.width(), scene.camera.height(), CalibrationOptions{}));
  EXPECT_FALSE(r.IsUsable());
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace eyeinhand
