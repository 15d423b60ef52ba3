// A serial robot arm of n joints (revolute or prismatic) described as data, and its forward
// kinematics and geometric Jacobian.
//
// Each joint i (1..n) is a fixed transform `prev_from_joint_rest` (the pose of joint frame i in
// frame i-1 when the joint is at its zero) followed by the joint's motion along its local unit axis
// `axis` by x_i = q_i - q0_i, q_i the joint reading (encoder) and q0_i its zero:
//
//   revolute:  M_{i-1}^i(q_i) = prev_from_joint_rest_i * Rot(axis_i, x_i)         (x_i in radians)
//   prismatic: M_{i-1}^i(q_i) = prev_from_joint_rest_i * Trans(axis_i * x_i)      (x_i in length units)
//   base_from_wrist = M_0^1 M_1^2 ... M_{n-1}^n * last_from_wrist                RR-0994 eq. (2.1)
//
// `last_from_wrist` (the flange/tool transform after the last joint) is the identity for the
// A.I.D. V5 of RR-0994 and holds the final Tz(d_n) Tx(a_n) Rx(alpha_n) block of a standard-DH table.
//
// Presets (docs/robot.md has the sources and the reasons for the lengths; lengths in mm):
//   "aid-v5": the six matrices of RR-0994 (2.1) exactly as printed: at q = q0 the arm stands
//             straight up, M_0^6 = [I | (0, 0, L1 + L2 + L3)].
//   "kuka-kr6-r900": KUKA KR 6 R900 sixx (KR AGILUS), standard DH from its datasheet dimensions.
//   "franka-panda": Franka Emika Panda (7 joints), the modified-DH table Franka publishes, to the flange.
// Standard and modified (Craig) DH tables are accepted as input forms (FromStandardDh/FromModifiedDh)
// and converted to this form exactly. The RR-0994 procedures (joint zeros, closed-form inverse
// kinematics) are for 6R arms; JointVector is their fixed-size joint vector.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eyeinhand/geometry/rigid3.h"

namespace eyeinhand {

constexpr int kNumJoints = 6;                              // joints of the 6R procedures
constexpr int kMaxJoints = 64;                             // largest arm a RobotModel accepts
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;  // 6R joint readings (radians)
using JointValues = Eigen::VectorXd;                       // n joint readings (radians / length units)
using JointFrames = std::vector<Rigid3>;                   // base_from_joint_i, i = 0..n (0: base)
using Jacobian6 = Eigen::Matrix<double, 6, kNumJoints>;
using JacobianN = Eigen::Matrix<double, 6, Eigen::Dynamic>;

enum class JointType { kRevolute, kPrismatic };

struct Joint {
  std::string name;
  Rigid3 prev_from_joint_rest;                          // frame i in frame i-1 at x_i = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();      // unit, in frame i
  double zero = 0.0;                                    // q0_i, radians (revolute) or length units
  JointType type = JointType::kRevolute;
};

// One row of a DH table (lengths in the user's unit, angles in radians). For a prismatic joint the
// reading adds to d (d_i + q_i) and theta_offset is the joint's fixed angle.
struct DhRow {
  double a = 0.0;
  double alpha = 0.0;
  double d = 0.0;
  double theta_offset = 0.0;  // theta_i = q_i + theta_offset (revolute)
  JointType type = JointType::kRevolute;
};

class RobotModel {
 public:
  RobotModel() = default;
  // 1 <= joints.size() <= kMaxJoints, each axis non-zero (normalised here), each fixed rotation a
  // rotation; checked (caller bug: InvalidArgument). Readers of user data check first.
  RobotModel(std::string name, std::vector<Joint> joints, Rigid3 last_from_wrist = {});

  // RR-0994 eq. (2.1) with lengths L1, L2, L3 (mm). Defaults: docs/robot.md.
  static RobotModel AidV5(double l1 = 500.0, double l2 = 450.0, double l3 = 400.0);
  // KUKA KR 6 R900 sixx, standard DH (mm), docs/robot.md.
  static RobotModel KukaKr6R900();
  // Franka Emika Panda, modified DH to the flange (mm), docs/robot.md.
  static RobotModel FrankaPanda();
  // Standard DH: T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (revolute; prismatic:
  // Rz(offset_i) Tz(d_i + q_i) Tx(a_i) Rx(alpha_i)). The last row's Tz Tx Rx is last_from_wrist.
  static RobotModel FromStandardDh(std::string name, const std::vector<DhRow>& rows);
  // Modified DH (Craig): T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i + offset_i) Tz(d_i); row i holds
  // (a_{i-1}, alpha_{i-1}, d_i, offset_i) (prismatic: Tz(d_i + q_i)). `last_from_wrist` is the
  // flange transform after the last joint (e.g. Tz(d_flange)).
  static RobotModel FromModifiedDh(std::string name, const std::vector<DhRow>& rows,
                                   const Rigid3& last_from_wrist = {});
  // "aid-v5", "kuka-kr6-r900" or "franka-panda"; nullopt otherwise.
  static std::optional<RobotModel> Preset(std::string_view name);
  static std::vector<std::string> PresetNames();

  const std::string& name() const { return name_; }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  // True for the arms of the RR-0994 procedures: six revolute joints.
  bool Is6R() const;
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int i) const { return joints_[i]; }
  const Rigid3& last_from_wrist() const { return last_from_wrist_; }
  JointValues Zeros() const;
  // q0.size() must be num_joints() (checked).
  void SetZeros(const Eigen::Ref<const Eigen::VectorXd>& q0);
  // Replaces joint i's fixed transform (used to model construction defects and length changes).
  void SetPrevFromJointRest(int i, const Rigid3& t);
  void SetLastFromWrist(const Rigid3& t) { last_from_wrist_ = t; }

  // Joint i's transform M_{i-1}^i at reading q_i.
  Rigid3 PrevFromJoint(int i, double q_i) const;
  // base_from_wrist = M_0^n (RR-0994 (2.1)); no heap. q.size() must be num_joints() (checked).
  Rigid3 BaseFromWrist(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // base_from_joint_i for i = 0..n (frames[n] is joint n's frame, before last_from_wrist).
  void Frames(const Eigen::Ref<const Eigen::VectorXd>& q, JointFrames* frames) const;
  // Geometric Jacobian (6 x n) of the wrist frame in the base frame: rows (v; omega) with v the
  // velocity of the wrist origin. Column i, with w_i, p_i joint i's axis and origin in base:
  //   revolute (w_i x (o_wrist - p_i); w_i),   prismatic (w_i; 0).
  JacobianN GeometricJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const;

 private:
  void Prepare();
  std::string name_;
  std::vector<Joint> joints_;
  Rigid3 last_from_wrist_;
  bool last_is_identity_ = true;
  // Per joint: which coordinate axis (0, 1, 2) with sign, or -1 for a general axis (fast path).
  std::vector<int> axis_index_;
  std::vector<double> axis_sign_;
};

// Rotation about a unit axis (RR-0994 (1.5)).
Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& unit_axis, double angle);
// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

}  // namespace eyeinhand
