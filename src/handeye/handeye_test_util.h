// Synthetic hand-eye scenes for the handeye tests (header only, test use).
#pragma once

#include <random>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/testing/random.h"

namespace eyeinhand::handeye_test {

using testing::RandomRotation;  // uniform on SO(3), optionally with a bounded angle
using testing::RandomUnitVector;

struct Scene {
  Rigid3 wrist_from_cam, base_from_object;
  std::vector<HandEyePose> poses;
  Camera camera;
};

// A planar 7 x 5 grid of points, pitch 40 (object frame, z = 0), centred at the origin.
inline std::vector<Eigen::Vector3d> TargetPoints() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) pts.emplace_back(40.0 * (i - 3), 40.0 * (j - 2), 0.0);
  return pts;
}

inline Camera TestCamera() { return Camera::Rr0994(800.0, 800.0, 320.0, 240.0, 0.0, 640, 480); }

// Camera poses looking at the target from 500-700 mm with view rotations up to `max_view_deg` about
// random axes; wrist poses follow from the chain. General motions (robot translations too).
inline Scene MakeViewingScene(std::mt19937& rng, int n, double max_view_deg = 35.0,
                              bool with_points = true) {
  Scene s;
  s.camera = TestCamera();
  s.wrist_from_cam = Rigid3(RandomRotation(rng), Eigen::Vector3d(20.0, -40.0, 120.0));
  s.base_from_object = Rigid3(RandomRotation(rng), Eigen::Vector3d(600.0, 200.0, -100.0));
  std::uniform_real_distribution<double> d(500.0, 700.0), off(-30.0, 30.0);
  const auto target = TargetPoints();
  for (int i = 0; i < n; ++i) {
    // Object seen from the camera: rotation up to max_view_deg, centre on the optical axis.
    const Eigen::Matrix3d r = RotationFromVector(RandomUnitVector(rng) * RadFromDeg(max_view_deg) *
                                                 std::uniform_real_distribution<double>(0.3, 1.0)(rng));
    const Rigid3 cam_from_object(r, Eigen::Vector3d(off(rng), off(rng), d(rng)));
    HandEyePose p;
    p.name = "p" + std::to_string(i);
    p.cam_from_object = cam_from_object;
    p.base_from_wrist = s.base_from_object * cam_from_object.Inverse() * s.wrist_from_cam.Inverse();
    if (with_points)
      for (const auto& x : target) {
        Eigen::Vector2d px;
        s.camera.Project(cam_from_object * x, &px);
        p.points.push_back({x, px});
      }
    s.poses.push_back(p);
  }
  return s;
}

// Random wrist poses anywhere (relative rotations over the whole range up to 180 degrees).
inline Scene MakeRandomScene(std::mt19937& rng, int n) {
  Scene s;
  s.camera = TestCamera();
  s.wrist_from_cam = Rigid3(RandomRotation(rng), 100.0 * RandomUnitVector(rng));
  s.base_from_object = Rigid3(RandomRotation(rng), Eigen::Vector3d(500.0, 0.0, 300.0));
  std::uniform_real_distribution<double> u(-300.0, 300.0);
  for (int i = 0; i < n; ++i) {
    HandEyePose p;
    p.name = "p" + std::to_string(i);
    p.base_from_wrist = Rigid3(RandomRotation(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)));
    p.cam_from_object = (p.base_from_wrist * s.wrist_from_cam).Inverse() * s.base_from_object;
    s.poses.push_back(p);
  }
  return s;
}

// Recomputes cam_from_object of every pose from its wrist pose (after editing base_from_wrist).
inline void CloseChain(Scene* s) {
  for (HandEyePose& p : s->poses)
    p.cam_from_object = (p.base_from_wrist * s->wrist_from_cam).Inverse() * s->base_from_object;
}

inline Rigid3 Perturb(const Rigid3& t, double rot_sd_rad, double trans_sd, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng)), d(n(rng), n(rng), n(rng));
  return Rigid3(RotationFromVector(rot_sd_rad * w) * t.rotation, t.translation + trans_sd * d);
}

// Noise on the poses: robot (base frame) and camera (camera frame), sd per component.
inline void AddPoseNoise(Scene* s, double robot_rot_deg, double robot_trans, double cam_rot_deg,
                         double cam_trans, std::mt19937& rng) {
  for (HandEyePose& p : s->poses) {
    p.base_from_wrist = Perturb(p.base_from_wrist, RadFromDeg(robot_rot_deg), robot_trans, rng);
    p.cam_from_object = Perturb(*p.cam_from_object, RadFromDeg(cam_rot_deg), cam_trans, rng);
  }
}

inline void AddPixelNoise(Scene* s, double sd_px, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, sd_px);
  for (HandEyePose& p : s->poses)
    for (PointObservation& o : p.points) o.image += Eigen::Vector2d(n(rng), n(rng));
}

inline double RotErrDeg(const Rigid3& a, const Rigid3& b) { return DegFromRad(RotationDistance(a, b)); }
inline double TransErr(const Rigid3& a, const Rigid3& b) { return TranslationDistance(a, b); }

}  // namespace eyeinhand::handeye_test
