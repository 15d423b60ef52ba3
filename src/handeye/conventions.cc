// Convention checks: the usual input mistakes tried on an inconsistent chain (handeye.h).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "handeye_internal.h"

namespace eyeinhand {

namespace {

// Chain spread of Shah's solution: RMS rotation (deg) and RMS translation relative to the mean
// robot translation (scale free, so that m vs mm can be compared).
bool Spread(std::span<const HandEyePose> poses, const HandEyeOptions& options, double* rot_deg, double* trans,
            double* rel) {
  HandEyeOptions o = options;
  o.method = HandEyeMethod::kShah;
  const HandEyeResult r = SolveShah(poses, o);
  if (!r.IsUsable()) return false;
  const std::vector<HandEyePose> chain = ChainFormPoses(poses, options.mount);
  double sr = 0.0, st = 0.0, scale = 0.0;
  for (const HandEyePose& p : chain) {
    const Rigid3 w = p.base_from_wrist * r.wrist_from_cam * *p.cam_from_object;
    sr += std::pow(DegFromRad(RotationDistance(w, r.base_from_object)), 2);
    st += std::pow(TranslationDistance(w, r.base_from_object), 2);
    scale += p.base_from_wrist.translation.norm();
  }
  const double n = static_cast<double>(poses.size());
  *rot_deg = std::sqrt(sr / n);
  *trans = std::sqrt(st / n);
  *rel = *trans / std::max(scale / n, 1e-300);
  return true;
}

}  // namespace

ConventionCheck CheckConventions(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  ConventionCheck c;
  for (const HandEyePose& p : poses)
    if (!p.cam_from_object) return c;
  if (poses.size() < 4) return c;
  double rel = 0.0;
  if (!Spread(poses, options, &c.rotation_deg, &c.translation, &rel)) return c;
  // Consistent enough: nothing to look for (real cells reach ~0.5 degree, ~1% of the motion).
  c.inconsistent = c.rotation_deg > 2.0 || rel > 0.05;
  if (!c.inconsistent) return c;
  struct Variant {
    const char* what;
    const char* option;
    HandEyeInputFix fix;
  };
  std::vector<Variant> variants = {
      {"base_from_wrist looks inverted (wrist_from_base given, or the other mount)", "--invert-robot-poses",
       {.invert_robot = true}},
      {"cam_from_object looks inverted (object_from_cam given, or the other mount)", "--invert-camera-poses",
       {.invert_camera = true}},
      {"both pose lists look inverted", "--invert-robot-poses --invert-camera-poses",
       {.invert_robot = true, .invert_camera = true}},
      {"the robot rotation blocks look transposed", "--transpose-robot-rotations", {.transpose_robot = true}},
      {"the camera rotation blocks look transposed", "--transpose-camera-rotations", {.transpose_camera = true}},
      {"the robot translations look 1000x too small (m vs mm)", "--robot-scale 1000", {.robot_scale = 1000.0}},
      {"the robot translations look 1000x too large (mm vs m)", "--robot-scale 0.001", {.robot_scale = 0.001}},
      {"the robot quaternions look stored x y z w and read as w x y z", "--robot-quaternions-misread xyzw",
       {.robot_quaternion = QuaternionMisread::kXyzwReadAsWxyz}},
      {"the robot quaternions look stored w x y z and read as x y z w", "--robot-quaternions-misread wxyz",
       {.robot_quaternion = QuaternionMisread::kWxyzReadAsXyzw}},
      {"the camera quaternions look stored x y z w and read as w x y z", "--camera-quaternions-misread xyzw",
       {.camera_quaternion = QuaternionMisread::kXyzwReadAsWxyz}},
      {"the camera quaternions look stored w x y z and read as x y z w", "--camera-quaternions-misread wxyz",
       {.camera_quaternion = QuaternionMisread::kWxyzReadAsXyzw}},
  };
  // Score: the larger of the two figures over its consistent limit (<= 1: consistent).
  const double given = std::max(c.rotation_deg / 2.0, rel / 0.05);
  double best = 1e300, best_r = 0.0, best_t = 0.0;
  std::string alternatives;
  for (const Variant& v : variants) {
    const std::vector<HandEyePose> fixed = ApplyInputFix(poses, v.fix);
    double r = 0.0, t = 0.0, rl = 0.0;
    if (!Spread(fixed, options, &r, &t, &rl)) continue;
    const double score = std::max(r / 2.0, rl / 0.05);
    // A fit: consistent, and 5x better than as given.
    if (!(score <= 1.0 && score <= given / 5.0)) continue;
    if (best < 1e300 && std::abs(r - best_r) <= 0.02 * best_r && std::abs(t - best_t) <= 0.02 * best_t) {
      // Inverting either list of a chain gives the same spread to noise (the other chain form).
      alternatives += std::string(" (or ") + v.option + ": the same spread)";
      continue;
    }
    if (score > best) continue;
    best = score;
    best_r = r;
    best_t = t;
    alternatives.clear();
    std::ostringstream msg;
    msg.precision(3);
    msg << v.what << ": chain " << t << " / " << r << " deg if so, " << c.translation << " / " << c.rotation_deg
        << " deg as given; pass " << v.option;
    c.likely_fix = v.fix;
    c.message = msg.str();
  }
  c.message += alternatives;
  return c;
}

Eigen::Matrix3d RereadQuaternion(const Eigen::Matrix3d& as_read, QuaternionMisread misread) {
  if (misread == QuaternionMisread::kNone) return as_read;
  const Eigen::Quaterniond q(as_read);  // (w, x, y, z) as read; the sign of q does not matter
  Eigen::Quaterniond stored;
  if (misread == QuaternionMisread::kXyzwReadAsWxyz)
    stored = Eigen::Quaterniond(q.z(), q.w(), q.x(), q.y());  // file [x y z w] = read [w x y z]
  else
    stored = Eigen::Quaterniond(q.x(), q.y(), q.z(), q.w());  // file [w x y z] = read [x y z w]
  return stored.normalized().toRotationMatrix();
}

std::vector<HandEyePose> ApplyInputFix(std::span<const HandEyePose> poses, const HandEyeInputFix& fix) {
  std::vector<HandEyePose> out(poses.begin(), poses.end());
  for (HandEyePose& p : out) {
    p.base_from_wrist.rotation = RereadQuaternion(p.base_from_wrist.rotation, fix.robot_quaternion);
    if (p.cam_from_object)
      p.cam_from_object->rotation = RereadQuaternion(p.cam_from_object->rotation, fix.camera_quaternion);
    if (fix.transpose_robot) p.base_from_wrist.rotation.transposeInPlace();
    if (fix.robot_scale != 1.0) p.base_from_wrist.translation *= fix.robot_scale;
    if (fix.invert_robot) p.base_from_wrist = p.base_from_wrist.Inverse();
    if (p.cam_from_object) {
      if (fix.transpose_camera) p.cam_from_object->rotation.transposeInPlace();
      if (fix.invert_camera) p.cam_from_object = p.cam_from_object->Inverse();
    }
  }
  return out;
}

}  // namespace eyeinhand
