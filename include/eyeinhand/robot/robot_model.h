// A serial 6R robot arm described as data, and its forward kinematics.
//
// Each joint i (1..6) is a fixed transform `prev_from_joint_rest` (the pose of joint frame i in
// frame i-1 when the joint is at its zero) followed by a rotation about the joint's local unit axis
// `axis` by theta_i = q_i - q0_i, q_i the joint reading (encoder) and q0_i its zero:
//
//   M_{i-1}^i(q_i) = prev_from_joint_rest_i * Rot(axis_i, q_i - q0_i)
//   base_from_wrist = M_r^p = M_0^6 = M_0^1 M_1^2 ... M_5^6 * last_from_wrist     RR-0994 eq. (2.1)
//
// `last_from_wrist` (the flange/tool transform after the last joint) is the identity for the
// A.I.D. V5 of RR-0994 and holds the final Tz(d6) Tx(a6) Rx(alpha6) block of a standard-DH table.
//
// Presets (docs/robot.md has the sources and the reasons for the lengths):
//   "aid-v5": the six matrices of RR-0994 (2.1) exactly as printed: at q = q0 the arm stands
//             straight up, M_0^6 = [I | (0, 0, L1 + L2 + L3)].
//   "kuka-kr6-r900": KUKA KR 6 R900 sixx (KR AGILUS), standard DH from its datasheet dimensions.
// Standard and modified (Craig) DH tables are accepted as input forms (FromStandardDh/FromModifiedDh)
// and converted to this form exactly.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eyeinhand/geometry/rigid3.h"

namespace eyeinhand {

constexpr int kNumJoints = 6;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;  // radians
using JointFrames = std::array<Rigid3, kNumJoints + 1>;     // base_from_joint_i, i = 0..6 (0: base)
using Jacobian6 = Eigen::Matrix<double, 6, kNumJoints>;

struct RevoluteJoint {
  std::string name;
  Rigid3 prev_from_joint_rest;                          // frame i in frame i-1 at theta_i = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();      // unit, in frame i
  double zero = 0.0;                                    // q0_i, radians
};

// One row of a DH table (lengths in the user's unit, angles in radians).
struct DhRow {
  double a = 0.0;
  double alpha = 0.0;
  double d = 0.0;
  double theta_offset = 0.0;  // theta_i = q_i + theta_offset
};

class RobotModel {
 public:
  RobotModel() = default;
  // joints.size() must be kNumJoints, each axis non-zero (normalised here); checked (caller bug).
  RobotModel(std::string name, std::vector<RevoluteJoint> joints, Rigid3 last_from_wrist = {});

  // RR-0994 eq. (2.1) with lengths L1, L2, L3 (mm). Defaults: docs/robot.md.
  static RobotModel AidV5(double l1 = 500.0, double l2 = 450.0, double l3 = 400.0);
  // KUKA KR 6 R900 sixx, standard DH (mm), docs/robot.md.
  static RobotModel KukaKr6R900();
  // Standard DH: T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
  static RobotModel FromStandardDh(std::string name, const std::array<DhRow, kNumJoints>& rows);
  // Modified DH (Craig): T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i + offset_i) Tz(d_i); row i holds
  // (a_{i-1}, alpha_{i-1}, d_i, offset_i).
  static RobotModel FromModifiedDh(std::string name, const std::array<DhRow, kNumJoints>& rows);
  // "aid-v5" or "kuka-kr6-r900"; nullopt otherwise.
  static std::optional<RobotModel> Preset(std::string_view name);
  static std::vector<std::string> PresetNames();

  const std::string& name() const { return name_; }
  const std::vector<RevoluteJoint>& joints() const { return joints_; }
  const RevoluteJoint& joint(int i) const { return joints_[i]; }
  const Rigid3& last_from_wrist() const { return last_from_wrist_; }
  JointVector Zeros() const;
  void SetZeros(const JointVector& q0);
  // Replaces joint i's fixed transform (used to model construction defects and length changes).
  void SetPrevFromJointRest(int i, const Rigid3& t);
  void SetLastFromWrist(const Rigid3& t) { last_from_wrist_ = t; }

  // Joint i's transform M_{i-1}^i at reading q_i.
  Rigid3 PrevFromJoint(int i, double q_i) const;
  // base_from_wrist = M_0^6 (RR-0994 (2.1)); fixed-size, no heap.
  Rigid3 BaseFromWrist(const JointVector& q) const;
  // base_from_joint_i for i = 0..6 (frames[6] is joint 6's frame, before last_from_wrist).
  void Frames(const JointVector& q, JointFrames* frames) const;
  // Geometric Jacobian of the wrist frame in the base frame: rows (v; omega) with v the velocity of
  // the wrist origin: column i = (w_i x (o_wrist - p_i); w_i), w_i, p_i the joint axis in base.
  Jacobian6 GeometricJacobian(const JointVector& q) const;

 private:
  void Prepare();
  std::string name_;
  std::vector<RevoluteJoint> joints_;
  Rigid3 last_from_wrist_;
  bool last_is_identity_ = true;
  // Per joint: which coordinate axis (0, 1, 2) with sign, or -1 for a general axis (fast path).
  std::array<int, kNumJoints> axis_index_{};
  std::array<double, kNumJoints> axis_sign_{};
};

// Rotation about a unit axis (RR-0994 (1.5)).
Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& unit_axis, double angle);
// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

}  // namespace eyeinhand
