// Synthetic hand-eye scenes for the handeye tests (header only, test use).
#pragma once

#include <Eigen/Cholesky>
#include <optional>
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

// Pose `i` as the camera sees the target: the object rotated up to `max_view_deg` about a random
// axis, its origin at distance `depth` along the optical axis, offset by `off` across it; with its
// projected target points when `with_points`. base_from_wrist is left to the caller's chain.
inline HandEyePose RandomViewPose(std::mt19937& rng, int i, double max_view_deg,
                                  std::uniform_real_distribution<double>& depth,
                                  std::uniform_real_distribution<double>& off, const Camera& camera,
                                  const std::vector<Eigen::Vector3d>& target, bool with_points) {
  const Eigen::Matrix3d r = RotationFromVector(RandomUnitVector(rng) * RadFromDeg(max_view_deg) *
                                               std::uniform_real_distribution<double>(0.3, 1.0)(rng));
  const Rigid3 cam_from_object(r, Eigen::Vector3d(off(rng), off(rng), depth(rng)));
  HandEyePose p;
  p.name = "p" + std::to_string(i);
  p.cam_from_object = cam_from_object;
  if (with_points)
    for (const auto& x : target) {
      Eigen::Vector2d px;
      camera.Project(cam_from_object * x, &px);
      p.points.push_back({x, px});
    }
  return p;
}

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
    HandEyePose p = RandomViewPose(rng, i, max_view_deg, d, off, s.camera, target, with_points);
    p.base_from_wrist = s.base_from_object * p.cam_from_object->Inverse() * s.wrist_from_cam.Inverse();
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

// Noise conventions of measured poses (robot noise always in the flange frame: A <- A Exp(d)).
enum class CameraNoise {
  kAboutTarget,  // R_B <- Exp(n) R_B, T_B <- T_B + d (the target rotates about its origin)
  kAboutCamera,  // B <- Exp(n) B: rotation about the camera centre, then T_B <- T_B + d
};

struct NoiseSpec {
  double robot_rot_deg = 0.0, robot_trans = 0.0, cam_rot_deg = 0.0, cam_trans = 0.0;
  CameraNoise camera = CameraNoise::kAboutTarget;
  // An anisotropic robot rotation error about the flange origin, sd per axis of the base frame
  // (R_A <- Exp(n) R_A): e.g. a deflection under gravity, about the horizontal axes.
  Eigen::Vector3d robot_rot_base_deg = Eigen::Vector3d::Zero();
};

inline Rigid3 PerturbRight(const Rigid3& t, double rot_sd_rad, double trans_sd, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng)), d(n(rng), n(rng), n(rng));
  return t * Rigid3(RotationFromVector(rot_sd_rad * w), trans_sd * d);
}

// `robot` is the measured robot pose (base_from_wrist as the user gives it) of each pose.
inline void AddNoise(std::vector<HandEyePose>* poses, const NoiseSpec& n, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (HandEyePose& p : *poses) {
    p.base_from_wrist = PerturbRight(p.base_from_wrist, RadFromDeg(n.robot_rot_deg), n.robot_trans, rng);
    if (!n.robot_rot_base_deg.isZero()) {
      const Eigen::Vector3d a(g(rng), g(rng), g(rng));
      p.base_from_wrist.rotation =
          RotationFromVector(RadFromDeg(1.0) * n.robot_rot_base_deg.cwiseProduct(a)) * p.base_from_wrist.rotation;
    }
    const Eigen::Vector3d w(g(rng), g(rng), g(rng)), d(g(rng), g(rng), g(rng));
    const Eigen::Matrix3d e = RotationFromVector(RadFromDeg(n.cam_rot_deg) * w);
    Rigid3& b = *p.cam_from_object;
    const Eigen::Vector3d t = n.camera == CameraNoise::kAboutCamera ? Eigen::Vector3d(e * b.translation)
                                                                      : b.translation;
    b = Rigid3(e * b.rotation, t + n.cam_trans * d);
  }
}

// Eye-to-hand: camera fixed at base_from_cam, target on the gripper at wrist_from_object; target
// poses in the camera as in MakeViewingScene. wrist_from_cam / base_from_object of the Scene hold
// base_from_cam / wrist_from_object (the chain form's X and Z).
inline Scene MakeEyeToHandScene(std::mt19937& rng, int n, double max_view_deg = 35.0, bool with_points = true) {
  Scene s;
  s.camera = TestCamera();
  s.wrist_from_cam = Rigid3(RandomRotation(rng), Eigen::Vector3d(900.0, 100.0, 700.0));  // base_from_cam
  s.base_from_object = Rigid3(RandomRotation(rng), Eigen::Vector3d(10.0, -20.0, 90.0));  // wrist_from_object
  std::uniform_real_distribution<double> d(600.0, 900.0), off(-40.0, 40.0);
  const auto target = TargetPoints();
  for (int i = 0; i < n; ++i) {
    HandEyePose p = RandomViewPose(rng, i, max_view_deg, d, off, s.camera, target, with_points);
    p.base_from_wrist = s.wrist_from_cam * *p.cam_from_object * s.base_from_object.Inverse();
    s.poses.push_back(p);
  }
  return s;
}

// Error of an estimate of X against the truth in (rotation left perturbation, translation).
inline Vector6d PoseError(const Rigid3& estimate, const Rigid3& truth) {
  Vector6d e;
  e.head<3>() = VectorFromRotation(estimate.rotation * truth.rotation.transpose());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

inline void AddPixelNoise(Scene* s, double sd_px, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, sd_px);
  for (HandEyePose& p : s->poses)
    for (PointObservation& o : p.points) o.image += Eigen::Vector2d(n(rng), n(rng));
}

// Maximum-likelihood cam_from_object from one view's pixels (Gauss-Newton on the reprojection error,
// left perturbation Exp(w) R, t + v), started at `start` (e.g. the true pose: the test needs the local
// minimum, not a global pose solver, and handeye may not link calib). nullopt when it does not converge.
inline std::optional<Rigid3> PoseFromPoints(const Camera& camera, const std::vector<PointObservation>& points,
                                            const Rigid3& start) {
  Rigid3 x = start;
  for (int it = 0; it < 30; ++it) {
    Matrix6d n = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (const PointObservation& o : points) {
      const Eigen::Vector3d pc = x * o.object;
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> jp;
      if (!camera.Project(pc, &px, &jp)) return std::nullopt;
      Eigen::Matrix<double, 3, 6> dp;
      dp << -Skew(pc - x.translation), Eigen::Matrix3d::Identity();
      const Eigen::Matrix<double, 2, 6> j = jp * dp;
      n += j.transpose() * j;
      g += j.transpose() * (o.image - px);
    }
    const Vector6d d = n.ldlt().solve(g);
    if (!d.allFinite()) return std::nullopt;
    x.rotation = RotationFromVector(d.head<3>()) * x.rotation;
    x.translation += d.tail<3>();
    if (d.norm() < 1e-12) return x;
  }
  return x;
}

inline double RotErrDeg(const Rigid3& a, const Rigid3& b) { return DegFromRad(RotationDistance(a, b)); }
inline double TransErr(const Rigid3& a, const Rigid3& b) { return TranslationDistance(a, b); }

}  // namespace eyeinhand::handeye_test
