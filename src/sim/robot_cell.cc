#include "eyeinhand/sim/robot_cell.h"

#include <Eigen/Geometry>
#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

RobotDefects RobotDefects::ReportLike() {
  RobotDefects d;
  d.axis4_offset = 0.4;
  d.axis5_offset = 0.3;
  d.d_l1 = 0.1;
  d.d_l2 = -0.1;
  d.d_l3 = 0.05;
  return d;
}

RobotModel ApplyDefects(const RobotModel& model, const RobotDefects& defects) {
  RobotModel m = model;
  auto add = [&](int joint, const Eigen::Vector3d& dt) {
    Rigid3 t = m.joint(joint).prev_from_joint_rest;
    t.translation += dt;
    m.SetPrevFromJointRest(joint, t);
  };
  // Link lengths: along the nominal translation of joints 2, 3, 4 (L1, L2, L3 for the aid-v5).
  const double dl[3] = {defects.d_l1, defects.d_l2, defects.d_l3};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d t = model.joint(k + 1).prev_from_joint_rest.translation;
    if (dl[k] != 0.0 && t.norm() > 0.0) add(k + 1, dl[k] * t.normalized());
  }
  // Axis 4 displaced along axis 3's direction, expressed in frame 3 (joint 3's local axis).
  if (defects.axis4_offset != 0.0) add(3, defects.axis4_offset * model.joint(2).axis);
  // Axis 5 displaced along the common normal n = z4 x z5 (in frame 4); axis 6 brought back onto
  // axis 4 at theta_5 = 0 by the opposite translation expressed in frame 5.
  if (defects.axis5_offset != 0.0) {
    const Rigid3& f5 = model.joint(4).prev_from_joint_rest;
    const Eigen::Vector3d z4 = model.joint(3).axis;
    const Eigen::Vector3d z5_in4 = f5.rotation * model.joint(4).axis;
    Eigen::Vector3d n = z4.cross(z5_in4);
    if (n.norm() > 1e-9) {
      n = defects.axis5_offset * n.normalized();
      add(4, n);
      add(5, -(f5.rotation.transpose() * n));
    }
  }
  return m;
}

JointVector RobotCellOptions::DefaultTrueOffsets() {
  JointVector d;
  d << 0.6, -1.2, 0.8, 1.5, -0.9, 0.7;
  return d * (kPi / 180.0);
}

bool RobotCellOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!true_offsets.allFinite()) return fail("true offsets must be finite");
  std::string cam_why;
  if (!camera.IsValid(&cam_why)) return fail("camera: " + cam_why);
  if (!(noise_sigma_px >= 0.0) || !std::isfinite(noise_sigma_px)) return fail("noise must be >= 0");
  if (!default_scene && scene_points.size() < 4) return fail("the scene needs >= 4 points");
  for (double v : {defects.axis4_offset, defects.axis5_offset, defects.d_l1, defects.d_l2, defects.d_l3})
    if (!std::isfinite(v) || std::abs(v) > 50.0) return fail("defects must be finite and below 50 mm");
  return true;
}

SimulatedRobotCell::SimulatedRobotCell(RobotCellOptions options)
    : options_(std::move(options)), rng_(options_.seed) {
  std::string why;
  EYEINHAND_CHECK(options_.IsValid(&why), why);
  true_robot_ = ApplyDefects(options_.nominal, options_.defects);
  true_robot_.SetZeros(options_.nominal.Zeros() + options_.true_offsets);
  if (options_.default_scene) {
    // Four disk centres of a 2x2 grid (pitch 60 mm), two diagonal ones on a plane 60 mm nearer the
    // camera: non-coplanar, as RR-0994 sec. 2.2 asks. 300 mm beyond the camera of the arm standing
    // straight up (nominal zeros), centred on the optical axis.
    DiskGridTarget grid;
    grid.rows = 2;
    grid.cols = 2;
    grid.pitch = 60.0;
    grid.radius = 10.0;
    grid.origin = Eigen::Vector2d(-30.0, -30.0);
    grid.stage_z = {0.0, -60.0};
    options_.scene_points = {grid.Centre(0, 0, 0), grid.Centre(1, 0, 1), grid.Centre(0, 1, 1), grid.Centre(1, 1, 0)};
    const Rigid3 base_from_cam = options_.nominal.BaseFromWrist(options_.nominal.Zeros()) * options_.wrist_from_cam;
    options_.base_from_object = base_from_cam * Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 300));
  }
}

Rigid3 SimulatedRobotCell::CamFromObject(const JointVector& q) const {
  return (true_robot_.BaseFromWrist(q) * options_.wrist_from_cam).Inverse() * options_.base_from_object;
}

bool SimulatedRobotCell::ProjectAt(const JointVector& q, std::vector<Eigen::Vector2d>* pixels) const {
  const Rigid3 cam_from_object = CamFromObject(q);
  pixels->clear();
  for (const Eigen::Vector3d& x : options_.scene_points) {
    Eigen::Vector2d px;
    if (!options_.camera.Project(cam_from_object * x, &px)) return false;
    pixels->push_back(px);
  }
  return true;
}

CameraObservation SimulatedRobotCell::MoveAndObserve(const JointVector& q) {
  ++moves_;
  return Observe(q);
}

CameraObservation SimulatedRobotCell::ObserveAgain(const JointVector& q) { return Observe(q); }

CameraObservation SimulatedRobotCell::Observe(const JointVector& q) {
  ++images_;
  CameraObservation obs;
  if (!q.allFinite()) {
    obs.message = "joint readings not finite";
    return obs;
  }
  if (!ProjectAt(q, &obs.points)) {
    obs.message = "a scene point is behind the camera";
    obs.points.clear();
    return obs;
  }
  std::normal_distribution<double> noise(0.0, 1.0);
  const double w = options_.camera.width(), h = options_.camera.height();
  for (Eigen::Vector2d& p : obs.points) {
    if (options_.noise_sigma_px > 0.0) {
      p.x() += options_.noise_sigma_px * noise(rng_);
      p.y() += options_.noise_sigma_px * noise(rng_);
    }
    if (options_.require_in_image && (p.x() < -0.5 || p.y() < -0.5 || p.x() > w - 0.5 || p.y() > h - 0.5)) {
      obs.message = "a scene point is outside the image";
      obs.points.clear();
      return obs;
    }
  }
  obs.ok = true;
  return obs;
}

Rigid3 DefaultCheckPose(const RobotModel& nominal) {
  Rigid3 pose = nominal.BaseFromWrist(nominal.Zeros());
  const double height = pose.translation.norm();
  pose.translation = Eigen::Vector3d(40.0, 30.0, 0.89 * height);
  pose.rotation = AxisRotation(Eigen::Vector3d::UnitX(), RadFromDeg(3.0)) *
                  AxisRotation(Eigen::Vector3d::UnitY(), RadFromDeg(-2.0)) * pose.rotation;
  return pose;
}

std::vector<JointVector> RandomVisibleConfigurations(const SimulatedRobotCell& cell, int n, Seed seed,
                                                     double spread_rad) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const RobotModel& nominal = cell.nominal();
  const InverseKinematicsResult ik_setup = InverseKinematics::Create(nominal);
  EYEINHAND_CHECK(ik_setup.IsUsable(), "the nominal robot has no closed-form inverse: " << ik_setup.message);
  const InverseKinematics& ik = *ik_setup.solver;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& x : cell.scene_points()) centre += cell.base_from_object() * x;
  centre /= static_cast<double>(cell.scene_points().size());
  const Rigid3 straight = nominal.BaseFromWrist(nominal.Zeros()) * cell.options().wrist_from_cam;
  const Eigen::Vector3d view0 = straight.rotation.col(2);
  const double distance0 = (centre - straight.translation).norm();
  std::vector<JointVector> out;
  const Camera& cam = cell.options().camera;
  for (int tries = 0; tries < 200 * n && static_cast<int>(out.size()) < n; ++tries) {
    // A viewing direction within spread of the straight-up one, a distance, a roll.
    const double tilt = spread_rad * std::sqrt(uni(rng)), azimuth = 2 * kPi * uni(rng);
    const Eigen::Vector3d perp = view0.unitOrthogonal();
    const Eigen::Vector3d axis = AxisRotation(view0, azimuth) * perp;
    const Eigen::Vector3d z = AxisRotation(axis, tilt) * view0;
    const double dist = distance0 * (0.8 + 0.5 * uni(rng));
    const Eigen::Vector3d x0 = z.unitOrthogonal();
    const Eigen::Matrix3d r_roll = AxisRotation(z, 2 * kPi * uni(rng));
    Eigen::Matrix3d rc;
    rc.col(0) = r_roll * x0;
    rc.col(2) = z;
    rc.col(1) = z.cross(rc.col(0));
    const Rigid3 base_from_cam(rc, centre - dist * z);
    const Rigid3 base_from_wrist = base_from_cam * cell.options().wrist_from_cam.Inverse();
    IkOptions opt;
    opt.hint_q1 = 2 * kPi * uni(rng) - kPi;
    const IkResult r = ik.Solve(base_from_wrist, opt);
    if (r.status != Status::kOk) continue;
    const JointVector q = r.solutions[std::min(r.num_solutions - 1, static_cast<int>(uni(rng) * r.num_solutions))].q;
    std::vector<Eigen::Vector2d> px;
    if (!cell.ProjectAt(q, &px)) continue;
    bool inside = true;
    for (const auto& p : px)
      inside &= p.x() >= 5 && p.y() >= 5 && p.x() <= cam.width() - 6 && p.y() <= cam.height() - 6;
    if (inside) out.push_back(q);
  }
  return out;
}

IdentificationProblem SimulateIdentificationProblem(SimulatedRobotCell& cell, int n, Seed seed,
                                                    double initial_error_deg, double initial_error_mm) {
  IdentificationProblem p;
  p.robot = cell.nominal();
  p.camera = cell.options().camera;
  p.object_points = cell.scene_points();
  std::mt19937 rng(seed ^ 0x9e3779b9u);
  std::normal_distribution<double> g(0.0, 1.0);
  auto perturb = [&](const Rigid3& t) {
    const Eigen::Vector3d dr(g(rng), g(rng), g(rng)), dt(g(rng), g(rng), g(rng));
    return Rigid3(RotationFromVector(RadFromDeg(initial_error_deg) * dr.normalized()) * t.rotation,
                  t.translation + initial_error_mm * dt.normalized());
  };
  p.wrist_from_cam = perturb(cell.options().wrist_from_cam);
  p.base_from_object = perturb(cell.base_from_object());
  for (const JointVector& q : RandomVisibleConfigurations(cell, n, seed)) {
    const CameraObservation obs = cell.MoveAndObserve(q);
    if (!obs.ok) continue;
    IdentificationConfiguration c;
    c.q = q;
    for (const auto& px : obs.points) c.image_points.emplace_back(px);
    p.configurations.push_back(std::move(c));
  }
  return p;
}

}  // namespace eyeinhand
