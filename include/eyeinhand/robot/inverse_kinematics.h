// Closed-form inverse kinematics for 6R arms with a concurrent (spherical) wrist.
//
// Requirements (checked by the InverseKinematics constructor): axes 2 and 3 parallel, axes 4, 5, 6 meeting in one
// point (the wrist centre) at the zero configuration. Any first axis is allowed (shoulder offsets
// too). The method is the product-of-exponentials form of the chain with Paden-Kahan subproblems:
//   1. wrist centre p = base_from_wrist * last_from_wrist^-1 * ... (fixed by joints 4-6);
//   2. theta_1 from "p rotated back about axis 1 lies in the plane of motion of joints 2-3":
//      A cos(theta_1) + B sin(theta_1) = C   (0, 1 or 2 solutions; shoulder flag);
//   3. theta_3 from the distance between the wrist centre and axis 2 (law of cosines in the plane
//      of joints 2-3: 0, 1 or 2 solutions; elbow flag), theta_2 by a planar rotation;
//   4. theta_4, theta_5 from the direction of axis 6 (subproblem 2: 2 solutions; wrist flag),
//      theta_6 by subproblem 1.
// Up to 8 solutions, fixed-size storage, no heap, no rotation matrices: each angle is carried as
// (cos, sin) taken from its equation, one atan2 per output angle (timed in docs/benchmarks.md).
// Singular cases (the report's procedures use them):
//   shoulder: the wrist centre is on axis 1 (theta_1 free: set to the hint);
//   elbow:    the arm fully extended or folded (the two elbow solutions coincide: the tangent point
//             is returned once, labelled "up");
//   wrist:    axes 4 and 6 aligned (only theta_4 + theta_6 is determined: theta_4 = hint; labelled
//             "noflip").
// The pose of every solution holds to rounding, also at and near these singularities (the angles
// themselves are determined only to ~sqrt(eps) there).
// A pose outside the workspace gives Status::kUnreachable.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct IkConfiguration {
  // shoulder: "front" when the wrist centre lies on the positive side of the arm's forward
  // direction (axis 1 x axis 2 at theta_1), else "back".
  bool shoulder_front = true;
  // elbow: "up" when the elbow (axis 3) lies above the line from axis 2 to the wrist centre,
  // "above" measured along axis 1; "up" at the elbow singularity (elbow on that line).
  bool elbow_up = true;
  // wrist: "flip" when sin(theta_5) < 0; "noflip" at the wrist singularity (sin(theta_5) ~ 0).
  bool wrist_flip = false;
  std::string Label() const;  // e.g. "front/up/noflip"
};

struct IkSolution {
  JointVector q = JointVector::Zero();  // joint readings (theta + zero), each within zero +- pi
  IkConfiguration configuration;
  bool shoulder_singular = false;
  bool elbow_singular = false;
  bool wrist_singular = false;
};

struct IkOptions {
  // Distances (in length units) and sines below which a case is treated as singular.
  double singular_tolerance = 1e-9;
  // Values used for the free joint at a singularity (readings, radians).
  double hint_q1 = 0.0;
  double hint_q4 = 0.0;
  bool IsValid(std::string* why = nullptr) const;
};

struct IkResult : ResultStatus {
  int num_solutions = 0;
  std::array<IkSolution, 8> solutions;
};

struct InverseKinematicsResult;

// Geometry of the chain at the zero configuration, precomputed once per model and zeros.
class InverseKinematics {
 public:
  // The solver of a model, or kInvalidInput with the reason when the model is not six revolute
  // joints (arms of other joint counts or with prismatic joints have forward kinematics only), or
  // does not have parallel axes 2-3 and a concurrent wrist within `tolerance` (length units /
  // radians).
  static InverseKinematicsResult Create(const RobotModel& model, double tolerance = 1e-9);
  const RobotModel& model() const { return model_; }

  // All solutions for a wanted base_from_wrist.
  IkResult Solve(const Rigid3& base_from_wrist, const IkOptions& options = {}) const;

 private:
  // The precomputation; leaves why_ non-empty when the model does not qualify.
  InverseKinematics(const RobotModel& model, double tolerance);
  RobotModel model_;
  std::string why_;
  // Axes (unit) and points in the base frame at theta = 0.
  std::array<Eigen::Vector3d, kNumJoints> w_;
  std::array<Eigen::Vector3d, kNumJoints> p_;
  Eigen::Vector3d wrist_centre_;  // base frame, theta = 0
  Rigid3 base_from_wrist_zero_;   // M at theta = 0
  Rigid3 wrist_from_last_;        // last_from_wrist^-1
  // Pose-independent quantities of Solve, precomputed (all in the base frame at theta = 0).
  Rigid3 zero_from_base_;         // base_from_wrist_zero_^-1
  Eigen::Vector3d forward0_;      // unit w1 x w2
  Eigen::Vector3d w1_x_forward0_;
  double u_dot_w1_ = 0.0;         // w2 . w1
  double u_dot_c_ = 0.0;          // w2 . (wrist centre - p1)
  Eigen::Vector3d o2_;            // axis 2's point in the plane of joints 2-3 through the centre
  Eigen::Vector3d a_, b_;         // o3 - o2, centre - o3 (both orthogonal to w2)
  Eigen::Vector3d u_x_a_, u_x_b_;
  double elbow_rhs_ = 0.0;        // -(|a|^2 + |b|^2) / 2
  double k_norm_ = 0.0;           // |(a.b, a.(w2 x b))|, the amplitude of the elbow equation
  double k_cos_ = 1.0, k_sin_ = 0.0, k_phi_ = 0.0;  // its phase
  double s3_ = 1.0;               // +1 when axis 3 is parallel to axis 2, -1 antiparallel
  Eigen::Vector3d perp6_;         // a unit vector orthogonal to w6
  Eigen::Vector3d w6_x_perp6_;
  Eigen::Vector3d w6_perp5_;      // w6 without its component along w5
  Eigen::Vector3d w5_x_w6_;
  Eigen::Vector3d w4_x_w5_;
  double c45_ = 0.0, w45_sq_ = 1.0, w5_dot_w6_ = 0.0, w56_sq_ = 1.0;
  // w4 _|_ w5 _|_ w6 and w6 = +-w4 at zero: the second wrist solution follows from the first.
  bool flip_symmetric_wrist_ = false;
};

struct InverseKinematicsResult : ResultStatus {
  std::optional<InverseKinematics> solver;  // set when status is kOk
};

}  // namespace eyeinhand
