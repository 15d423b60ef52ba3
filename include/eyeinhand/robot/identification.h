// General kinematic identification from camera observations (the methodology RR-0994 sec. 2.5
// announces): nonlinear least squares over the joint zeros (optionally link lengths, wrist_from_cam
// and base_from_object) from image points of known target points, or from camera poses, at N
// arbitrary configurations, for a serial arm of any number of revolute and prismatic joints.
//
// Model of an image point k at configuration j (RR-0994 (1.8) and (3.4)):
//   u_jk = Project(cam_from_object_j * X_k),
//   cam_from_object_j = (base_from_wrist(q_j; q0, lengths) * wrist_from_cam)^-1 * base_from_object.
// A camera-pose observation (cam_from_object measured, e.g. by EstimatePose) is used through four
// virtual points (object origin and 100 units along each axis) compared in the camera frame.
// Residuals are weighted by 1/pixel_sigma and 1/pose_sigma; the Jacobian is analytic (joint axes of
// the chain: d x_cam / d q0_i = R_cam^T (w_i x (x_base - p_i)) for a revolute joint, R_cam^T w_i
// for a prismatic one).
//
// Observability: the Jacobian's columns (scaled to unit norm) are admitted greedily in the order
// base_from_object, wrist_from_cam, q0_2..q0_{n-1}, link lengths, q0_1, q0_n; a column within
// rank_tolerance of the span of the admitted ones is not identifiable and is fixed at its nominal
// value and reported (q0_1 merges with base_from_object's rotation about axis 1, q0_n with
// wrist_from_cam's rotation about axis n, exactly, for revolute first and last joints). If a parameter listed in `required` is not
// identifiable the result is Status::kDegenerate, naming it and the rank.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct IdentificationConfiguration {
  JointValues q;  // one reading per joint of the robot (radians / length units)
  // Image points of the target points (same order as object_points); nullopt = not seen.
  std::vector<std::optional<Eigen::Vector2d>> image_points;
  std::optional<Rigid3> cam_from_object;  // alternatively / additionally, a measured camera pose
};

struct IdentificationProblem {
  RobotModel robot;  // nominal: its zeros and lengths are the starting values
  Camera camera;
  std::vector<Eigen::Vector3d> object_points;
  std::vector<IdentificationConfiguration> configurations;
  Rigid3 wrist_from_cam;    // initial value (or the known value if not estimated)
  Rigid3 base_from_object;  // initial value (or the known value if not estimated)
};

struct IdentificationOptions {
  // Per joint (size = the robot's joints); empty: every joint's zero is a candidate.
  std::vector<bool> estimate_zero;
  bool estimate_link_lengths = false;  // the non-zero translation components of the joints' fixed transforms
  bool estimate_wrist_from_cam = true;
  bool estimate_base_from_object = true;
  double pixel_sigma = 1.0;   // px, weight of image residuals (and the noise used for sd if known)
  double pose_sigma = 1.0;    // length units, weight of the virtual points of pose observations
  // When true the standard deviations use pixel_sigma as the noise; otherwise the a-posteriori
  // sigma from the residuals (C2 / (m - n)).
  bool noise_known = false;
  double rank_tolerance = 1e-7;  // relative, on unit-norm columns
  std::vector<std::string> required;  // parameter names that must be identifiable
  int max_iterations = 50;
  // Called from the calling thread with (done, total): the Levenberg-Marquardt iterations, then one
  // unit per configuration of the information analysis (total = max_iterations + configurations;
  // the count jumps to max_iterations when the fit converges earlier).
  ProgressCallback progress;
  bool IsValid(std::string* why = nullptr) const;
};

struct IdentifiedParameter {
  std::string name;        // "q0_2", "L.q3.x" (translation x of joint 3's fixed transform), ...
  bool identified = false;  // false: not identifiable here, fixed at its nominal value
  std::string reason;       // why not identified
  double value = 0.0;       // radians / length units
  double nominal = 0.0;
  double sd = 0.0;
};

struct ConfigurationInformation {
  int index = 0;
  // Decrease of log det(J^T J) (free parameters, unit-scaled) when this configuration is left out:
  // the larger, the more information it carries.
  double logdet_drop = 0.0;
  // Smallest singular value of the scaled Jacobian without this configuration.
  double min_singular_value_without = 0.0;
};

struct IdentificationResult : ResultStatus {
  std::vector<IdentifiedParameter> zeros;    // the 6 joint zeros
  std::vector<IdentifiedParameter> lengths;  // when estimated
  Rigid3 wrist_from_cam, base_from_object;
  Vector6d wrist_from_cam_sd = Vector6d::Zero();  // rot (rad), trans
  Vector6d base_from_object_sd = Vector6d::Zero();
  RobotModel robot;  // the nominal robot with the identified zeros (and lengths)
  std::vector<std::string> free_names;     // estimated parameters, in order
  Eigen::MatrixXd correlation;             // of the free parameters
  Eigen::VectorXd singular_values;         // of the unit-scaled Jacobian of all candidate parameters
  int rank = 0;                            // numerical rank of that Jacobian
  int num_candidates = 0;
  std::vector<ConfigurationInformation> information;  // sorted by decreasing logdet_drop
  double rms_px = 0.0;        // image residual RMS at the solution (px)
  double sigma = 0.0;         // a-posteriori sigma (unitless: 1 when the weights are right)
  int num_residuals = 0;
  int iterations = 0;
};

IdentificationResult IdentifyKinematics(const IdentificationProblem& problem,
                                        const IdentificationOptions& options = {});

}  // namespace eyeinhand
