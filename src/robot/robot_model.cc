#include "eyeinhand/robot/robot_model.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& u, double angle) {
  // RR-0994 eq. (1.5).
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d r = (1.0 - c) * (u * u.transpose());
  r.diagonal().array() += c;
  r(0, 1) -= s * u.z();
  r(1, 0) += s * u.z();
  r(0, 2) += s * u.y();
  r(2, 0) -= s * u.y();
  r(1, 2) -= s * u.x();
  r(2, 1) += s * u.x();
  return r;
}

double WrapAngle(double a) {
  // Within one turn of (-pi, pi]: what remainder returns (a -+ 2 pi is exact there), without libm.
  if (a > -kPi && a <= kPi) return a;
  if (a > kPi && a < 3.0 * kPi) return a - 2.0 * kPi;
  if (a <= -kPi && a > -3.0 * kPi) return a + 2.0 * kPi;
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

RobotModel::RobotModel(std::string name, std::vector<Joint> joints, Rigid3 last_from_wrist)
    : name_(std::move(name)), joints_(std::move(joints)), last_from_wrist_(last_from_wrist) {
  EYEINHAND_CHECK(!joints_.empty() && static_cast<int>(joints_.size()) <= kMaxJoints,
                  "a robot has 1 to " << kMaxJoints << " joints, got " << joints_.size());
  for (auto& j : joints_) {
    EYEINHAND_CHECK(j.axis.allFinite() && j.axis.norm() > 1e-12, "joint '" << j.name << "': zero axis");
    j.axis.normalize();
    const Eigen::Matrix3d& r = j.prev_from_joint_rest.rotation;
    EYEINHAND_CHECK(r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                        r.determinant() > 0.0,
                    "joint '" << j.name << "': fixed rotation is not a rotation");
  }
  Prepare();
}

void RobotModel::Prepare() {
  const int n = num_joints();
  axis_index_.assign(n, -1);
  axis_sign_.assign(n, 1.0);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double a = joints_[i].axis[k];
      if (std::abs(std::abs(a) - 1.0) < 1e-15) {
        axis_index_[i] = k;
        axis_sign_[i] = a > 0 ? 1.0 : -1.0;
      }
    }
  }
  last_is_identity_ = last_from_wrist_.rotation.isIdentity(0.0) && last_from_wrist_.translation.isZero(0.0);
}

bool RobotModel::Is6R() const {
  if (num_joints() != kNumJoints) return false;
  for (const auto& j : joints_)
    if (j.type != JointType::kRevolute) return false;
  return true;
}

JointValues RobotModel::Zeros() const {
  JointValues z(num_joints());
  for (int i = 0; i < num_joints(); ++i) z[i] = joints_[i].zero;
  return z;
}

void RobotModel::SetZeros(const Eigen::Ref<const Eigen::VectorXd>& q0) {
  EYEINHAND_CHECK(q0.size() == num_joints(), "expected " << num_joints() << " zeros, got " << q0.size());
  for (int i = 0; i < num_joints(); ++i) joints_[i].zero = q0[i];
}

void RobotModel::SetPrevFromJointRest(int i, const Rigid3& t) {
  EYEINHAND_CHECK(i >= 0 && i < num_joints(), "joint index " << i);
  joints_[i].prev_from_joint_rest = t;
}

namespace {

// fixed * Rot(axis, theta) without forming the general rotation when the axis is a coordinate axis.
inline void ComposeRevolute(const Rigid3& fixed, int axis_index, double sign, const Eigen::Vector3d& axis,
                            double theta, Rigid3* out) {
  out->translation = fixed.translation;
  if (axis_index < 0) {
    out->rotation = fixed.rotation * AxisRotation(axis, theta);
    return;
  }
  const double c = std::cos(theta), s = sign * std::sin(theta);
  const int a = (axis_index + 1) % 3, b = (axis_index + 2) % 3;
  // Rotation about e_k: columns a, b rotate in their plane, column k stays.
  out->rotation.col(axis_index) = fixed.rotation.col(axis_index);
  const Eigen::Vector3d ca = fixed.rotation.col(a), cb = fixed.rotation.col(b);
  out->rotation.col(a) = c * ca + s * cb;
  out->rotation.col(b) = c * cb - s * ca;
}

// fixed * joint motion (rotation or translation along the axis by x).
inline void ComposeJoint(const Rigid3& fixed, const Joint& joint, int axis_index, double sign, double x,
                         Rigid3* out) {
  if (joint.type == JointType::kPrismatic) {
    out->rotation = fixed.rotation;
    out->translation = fixed.translation + fixed.rotation * (joint.axis * x);
    return;
  }
  ComposeRevolute(fixed, axis_index, sign, joint.axis, x, out);
}

}  // namespace

Rigid3 RobotModel::PrevFromJoint(int i, double q_i) const {
  Rigid3 out;
  ComposeJoint(joints_[i].prev_from_joint_rest, joints_[i], axis_index_[i], axis_sign_[i], q_i - joints_[i].zero,
               &out);
  return out;
}

Rigid3 RobotModel::BaseFromWrist(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const int n = num_joints();
  EYEINHAND_CHECK(q.size() == n, "expected " << n << " joint values, got " << q.size());
  Rigid3 acc;
  ComposeJoint(joints_[0].prev_from_joint_rest, joints_[0], axis_index_[0], axis_sign_[0], q[0] - joints_[0].zero,
               &acc);
  for (int i = 1; i < n; ++i) {
    // acc * fixed_i * motion_i  ==  ComposeJoint(acc * fixed_i)
    const Rigid3 f = acc * joints_[i].prev_from_joint_rest;
    ComposeJoint(f, joints_[i], axis_index_[i], axis_sign_[i], q[i] - joints_[i].zero, &acc);
  }
  if (last_is_identity_) return acc;
  return acc * last_from_wrist_;
}

void RobotModel::Frames(const Eigen::Ref<const Eigen::VectorXd>& q, JointFrames* frames) const {
  const int n = num_joints();
  EYEINHAND_CHECK(q.size() == n, "expected " << n << " joint values, got " << q.size());
  frames->resize(n + 1);
  (*frames)[0] = Rigid3();
  for (int i = 0; i < n; ++i) {
    const Rigid3 f = (*frames)[i] * joints_[i].prev_from_joint_rest;
    ComposeJoint(f, joints_[i], axis_index_[i], axis_sign_[i], q[i] - joints_[i].zero, &(*frames)[i + 1]);
  }
}

JacobianN RobotModel::GeometricJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const int n = num_joints();
  JointFrames frames;
  Frames(q, &frames);
  const Eigen::Vector3d o = (frames[n] * last_from_wrist_).translation;
  JacobianN J(6, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w = frames[i + 1].rotation * joints_[i].axis;
    if (joints_[i].type == JointType::kPrismatic) {
      J.col(i) << w, Eigen::Vector3d::Zero();
    } else {
      J.col(i) << w.cross(o - frames[i + 1].translation), w;
    }
  }
  return J;
}

namespace {

Rigid3 Rot(int axis, double angle) {
  Rigid3 r;
  r.rotation = AxisRotation(Eigen::Vector3d::Unit(axis), angle);
  return r;
}
Rigid3 Trans(double x, double y, double z) { return Rigid3(Eigen::Matrix3d::Identity(), {x, y, z}); }

Rigid3 FromRows(std::initializer_list<double> rows) {
  Eigen::Matrix<double, 3, 4> m;
  auto it = rows.begin();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = *it++;
  return Rigid3::FromMatrix(m);
}

}  // namespace

RobotModel RobotModel::AidV5(double l1, double l2, double l3) {
  // RR-0994 eq. (2.1): each printed matrix is [R_fixed | t] * Rot(axis, q_i - q0_i), with R_fixed and
  // t read at q_i = q0_i. M_1^2 turns about -z (its x column is (-sin, 0, cos)); the others about +z.
  std::vector<Joint> j(kNumJoints);
  j[0] = {"q1", Rigid3(), Eigen::Vector3d::UnitZ(), 0.0};
  j[1] = {"q2", FromRows({0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, l1}), -Eigen::Vector3d::UnitZ(), 0.0};
  j[2] = {"q3", Trans(l2, 0, 0), Eigen::Vector3d::UnitZ(), 0.0};
  j[3] = {"q4", FromRows({0, 0, 1, l3, 1, 0, 0, 0, 0, 1, 0, 0}), Eigen::Vector3d::UnitZ(), 0.0};
  j[4] = {"q5", FromRows({0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0}), Eigen::Vector3d::UnitZ(), 0.0};
  j[5] = {"q6", FromRows({0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0}), Eigen::Vector3d::UnitZ(), 0.0};
  return RobotModel("aid-v5", std::move(j));
}

RobotModel RobotModel::FromStandardDh(std::string name, const std::vector<DhRow>& rows) {
  // Chain: prod_i Rz(q_i + off_i) A_i with A_i = Tz(d_i) Tx(a_i) Rx(alpha_i). Joint i's fixed part
  // is A_{i-1} Rz(off_i) (A_0 = I), the final A_n is last_from_wrist. A prismatic joint's Tz(q_i)
  // commutes with Tz(d_i), so it sits at the same place with the same fixed part.
  EYEINHAND_CHECK(!rows.empty() && static_cast<int>(rows.size()) <= kMaxJoints, "DH table of " << rows.size() << " rows");
  const int n = static_cast<int>(rows.size());
  std::vector<Joint> j(n);
  Rigid3 prev_a;
  for (int i = 0; i < n; ++i) {
    j[i].name = "q" + std::to_string(i + 1);
    j[i].prev_from_joint_rest = prev_a * Rot(2, rows[i].theta_offset);
    j[i].axis = Eigen::Vector3d::UnitZ();
    j[i].type = rows[i].type;
    prev_a = Trans(0, 0, rows[i].d) * Trans(rows[i].a, 0, 0) * Rot(0, rows[i].alpha);
  }
  return RobotModel(std::move(name), std::move(j), prev_a);
}

RobotModel RobotModel::FromModifiedDh(std::string name, const std::vector<DhRow>& rows,
                                      const Rigid3& last_from_wrist) {
  // T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i + off_i) Tz(d_i) = [Rx Tx Tz(d_i) Rz(off_i)] Rz(q_i);
  // prismatic: [Rx Tx Rz(off_i) Tz(d_i)] Tz(q_i) (Tz and Rz commute).
  EYEINHAND_CHECK(!rows.empty() && static_cast<int>(rows.size()) <= kMaxJoints, "DH table of " << rows.size() << " rows");
  const int n = static_cast<int>(rows.size());
  std::vector<Joint> j(n);
  for (int i = 0; i < n; ++i) {
    j[i].name = "q" + std::to_string(i + 1);
    j[i].prev_from_joint_rest = Rot(0, rows[i].alpha) * Trans(rows[i].a, 0, 0) *
                                Trans(0, 0, rows[i].d) * Rot(2, rows[i].theta_offset);
    j[i].axis = Eigen::Vector3d::UnitZ();
    j[i].type = rows[i].type;
  }
  return RobotModel(std::move(name), std::move(j), last_from_wrist);
}

RobotModel RobotModel::KukaKr6R900() {
  // KUKA KR 6 R900 sixx (KR AGILUS), dimensions of the KUKA datasheet (mm): base to axis 2 400 up and
  // 25 forward, upper arm 455, forearm offset 35, forearm 420, flange 80 (docs/robot.md). The offsets
  // make q = 0 the usual "arm forward, forearm horizontal" pose of the DH literature.
  const double h = kPi / 2;
  std::vector<DhRow> rows = {{{25.0, -h, 400.0, 0.0},
                              {455.0, 0.0, 0.0, -h},
                              {35.0, -h, 0.0, 0.0},
                              {0.0, h, 420.0, 0.0},
                              {0.0, -h, 0.0, 0.0},
                              {0.0, 0.0, 80.0, 0.0}}};
  return FromStandardDh("kuka-kr6-r900", rows);
}

RobotModel RobotModel::FrankaPanda() {
  // Franka Emika Panda: the modified (Craig) DH table of the Franka Control Interface documentation
  // ("Robot and interface specifications", Denavit-Hartenberg parameters), converted to mm; the
  // flange is Tz(107) after joint 7 (docs/robot.md). At q = 0 the flange is at (88, 0, 926) with
  // its z axis pointing down.
  const double h = kPi / 2;
  const std::vector<DhRow> rows = {{0.0, 0.0, 333.0, 0.0},  {0.0, -h, 0.0, 0.0},   {0.0, h, 316.0, 0.0},
                                   {82.5, h, 0.0, 0.0},     {-82.5, -h, 384.0, 0.0}, {0.0, h, 0.0, 0.0},
                                   {88.0, h, 0.0, 0.0}};
  return FromModifiedDh("franka-panda", rows, Trans(0, 0, 107.0));
}

std::optional<RobotModel> RobotModel::Preset(std::string_view name) {
  if (name == "aid-v5") return AidV5();
  if (name == "kuka-kr6-r900") return KukaKr6R900();
  if (name == "franka-panda") return FrankaPanda();
  return std::nullopt;
}

std::vector<std::string> RobotModel::PresetNames() { return {"aid-v5", "kuka-kr6-r900", "franka-panda"}; }

}  // namespace eyeinhand
