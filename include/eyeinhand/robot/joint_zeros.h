// The joint-zero procedures of RR-0994 ch. 2: the wrist camera as the measuring instrument.
//
// A singularity of the arm is a set of joint vectors giving one wrist pose; at such a set, two
// configurations of a pair give identical images of a fixed scene. Each procedure adjusts one (or
// two) joint readings until the images of >= 4 non-coplanar points agree (RR-0994 sec. 2.2-2.4):
//
//   q0_5, eq. (2.2):        (q1..q6) vs (q1, q2, q3, q4 + d, q5, q6 - d)   agree iff q5 = q0_5
//   q0_2, q0_3, eq. (2.3):  (q1, q2, q3, q4, q0_5, q6) vs (q1 + d, ..., q6 - d) on the extended arm,
//                           agree iff q2 = q0_2 and q3 = q0_3; adjusted alternately (q3, then q2,
//                           repeated), as the report does
//   q0_4, eqs. (2.4)-(2.6): the vertical-wrist configuration (O_6 on the base axis at height h,
//                           z_6 = z_0), computed by the inverse kinematics from the zeros found so
//                           far and the candidate q0_4, vs (q1 + d, ..., q6 - d); agree iff q4 = q0_4
//
// Each adjustment drives the robot and minimises the image discrepancy of the pair, D^2 = |r|^2 with
// r(c) = (u_k(pair 1) - u_k(pair 2))_k the SIGNED discrepancy (the stacked point displacements, 2 per
// point). r is smooth and, near the zero c*, linear in c - c* (plus the small residual a construction
// defect leaves), so instead of chasing the noisy minimum of D^2 each search:
//   1. scans a bracket coarsely (D^2 of one image per configuration; the bracket moves if the minimum
//      is at its edge, bounded);
//   2. samples r on a small design around the current estimate (1-D: `samples_per_window` points;
//      (2.3): a 3x3 grid along the principal axes of the fitted slope matrix, each axis spread so that
//      its edge moves the points by `design_displacement_px`), averaging `images_per_configuration`
//      images per configuration (automatic: chosen from the noise the first fit measures, to reach
//      `target_sd`), fits a quadratic model of every component of r by weighted least squares, and
//      takes the minimiser of |r_model|^2 (Gauss-Newton on the model) as the new centre;
//   3. repeats 2 until the step is below half its predicted sd (or `tolerance`) and the predicted sd
//      of the pooled designs is below `target_sd` (or the design budget is spent), then refits all the
//      designs centred near the result together.
// The predicted sd comes from the fit by the delta method (pixel noise estimated from the fit
// residuals, not assumed). (2.3) first alternates as the report does (q3, then q2, each a 1-D search
// as above, `max_alternations` sweeps), then finishes with the 2-D fit: in the default cell the
// alternation alone crawls, because r barely changes when the forearm tilts so that axis 6 pivots
// about the scene (its slope is two orders of magnitude below the one across it: docs/robot.md).
// Errors of the zeros found before a procedure (q0_5 for (2.3); q0_2, q0_3, q0_5 for (2.6)) bias it;
// the gain is measured by a few extra pairs with the upstream zero moved by +-`upstream_step`, and the
// upstream covariance propagated into the predicted sd (FindJointZeros does this).
//
// The robot is reached through the abstract CameraRobot (sim/robot_cell.h implements it for a
// simulated cell; a real robot and camera plug in the same way).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eyeinhand/robot/response_surface.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct CameraObservation {
  bool ok = false;
  std::string message;                  // why not ok (point out of view, behind the camera, ...)
  std::vector<Eigen::Vector2d> points;  // pixels of the scene's reference points, fixed order
};

// A robot carrying a camera: move to joint readings q (radians), take one image, return the image
// points of the fixed scene's reference points (>= 4 non-coplanar ones).
class CameraRobot {
 public:
  virtual ~CameraRobot() = default;
  virtual CameraObservation MoveAndObserve(const JointVector& q) = 0;
  // One more image without moving, the robot standing at q (the last move). The procedures count it
  // as an image, not a move. Default: MoveAndObserve(q) (a controller asked for the pose it holds
  // does not move).
  virtual CameraObservation ObserveAgain(const JointVector& q) { return MoveAndObserve(q); }
};

struct JointZeroOptions {
  // d of (2.2), (2.3), (2.6), radians. The slope of r grows with d up to 180 deg. (2.3) keeps 90 deg:
  // with wrist axes that are not concurrent, the residual the defect leaves pulls the estimate along
  // the flat direction by an amount that grows with d (docs/robot.md).
  double d_q5 = 3.14159265358979;
  double d_q23 = 1.5707963268;
  double d_q4 = 3.14159265358979;
  // Height h of the wrist centre in the vertical-wrist configuration (2.4), as a fraction of the
  // fully extended height (L1 + L2 + L3 for the A.I.D. V5).
  double vertical_wrist_height_fraction = 0.8;
  int max_alternations = 1;     // sweeps (q3 then q2) of (2.3) before the 2-D designs
  double alternation_tolerance = 1e-9;  // radians: a 2-D step below this converges (noise-free case)
  // Images averaged per configuration: 0 = automatic (1 for the first design, then what reaches
  // target_sd for the noise the fits measure, at most max_images_per_configuration).
  int images_per_configuration = 0;
  int max_images_per_configuration = 32;
  double target_sd = 5e-5;             // radians (0.003 deg): stop refining when the pooled sd is below
  double design_displacement_px = 3.0;  // image displacement at the edge of each design axis
  // Radians: +- step of the upstream zeros for their gains. Large enough that the gains' own noise
  // (which adds to the propagated variance) stays small: the pairs' slopes are linear over it.
  double upstream_step = 1e-2;
  SearchOptions search;
  bool IsValid(std::string* why = nullptr) const;
};

// Result of one adjustment (one joint, or q2 and q3 together).
struct ZeroSearchResult : ResultStatus {
  std::vector<int> joints;            // 0-based joint indices found (e.g. {4} for q0_5)
  std::vector<double> zeros;          // identified zeros (radians), same order
  // Predicted standard deviations (radians): this search's noise and, when the upstream covariance
  // was given, the propagated errors of the zeros found before (search_sd alone excludes them).
  std::vector<double> predicted_sd;
  std::vector<double> search_sd;
  Eigen::MatrixXd covariance;          // of `zeros`, total (radians^2)
  // d zeros / d upstream zeros (rows: zeros; columns: `upstream_joints`), measured by extra pairs.
  std::vector<int> upstream_joints;
  Eigen::MatrixXd upstream_gain;
  double discrepancy_rms_px = 0.0;    // remaining image discrepancy at the result, RMS over points
  double discrepancy_max_px = 0.0;    // largest point distance between the two images (K-image means)
  double fitted_discrepancy_max_px = 0.0;  // the same from the fitted model (noise averaged out)
  std::vector<double> slopes_px_per_rad;   // singular values of d r / d zeros at the result
  double noise_px = 0.0;              // pixel noise sd per coordinate, from repeated images at one configuration
  int images_per_configuration = 1;   // of the last design
  int moves = 0;                      // robot moves
  int images = 0;                     // images taken
  int iterations = 0;                 // designs fitted (1-D) or alternations + 2-D designs (2.3)
};

struct IkCheckResult : ResultStatus {  // RR-0994 sec. 2.5 check
  int num_solutions = 0;
  std::vector<std::string> labels;
  double max_discrepancy_px = 0.0;  // largest distance of one point between two solutions' images
  int moves = 0;
  int images = 0;
};

struct JointZeroReport : ResultStatus {
  ZeroSearchResult q5, q23, q4;
  IkCheckResult check;
  JointVector zeros = JointVector::Zero();  // nominal q0_1, q0_6; identified q0_2..q0_5
  // Predicted covariance of `zeros` (radians^2), the chain's propagation included; rows/columns of
  // q0_1 and q0_6 are 0 (not identified).
  Matrix6d covariance = Matrix6d::Zero();
  int moves = 0;
  int images = 0;
};

// RR-0994 eq. (2.2). `model` is the nominal robot (its zeros are the starting guesses); `base_q` the
// readings of joints 1-4 and 6 used for the pair (q5 is the search variable).
ZeroSearchResult FindZeroQ5(CameraRobot& robot, const RobotModel& model, const JointVector& base_q,
                            const JointZeroOptions& options);
// RR-0994 eq. (2.3), with q5 set to `q05`. `q05_variance` > 0 (radians^2): the gain of the result
// on q05 is measured and the variance propagated (upstream_joints = {4}).
ZeroSearchResult FindZerosQ2Q3(CameraRobot& robot, const RobotModel& model, double q05,
                               const JointVector& base_q, const JointZeroOptions& options,
                               double q05_variance = 0.0);
// RR-0994 eqs. (2.4)-(2.6): `model` carries the zeros identified so far (q0_2, q0_3, q0_5).
ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options);
// The same with the covariance of the zeros found so far (radians^2, order q0_2, q0_3, q0_5):
// their gains are measured and propagated (upstream_joints = {1, 2, 4}).
ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options,
                            const Eigen::Matrix3d& upstream_covariance);
// RR-0994 sec. 2.5: one wrist pose through every inverse-kinematics solution of `model`.
IkCheckResult CheckIkSolutions(CameraRobot& robot, const RobotModel& model, const Rigid3& base_from_wrist);

// The three procedures in the report's order (q0_5, then q0_2/q0_3, then q0_4) and the check of
// sec. 2.5 at `check_pose`, starting from the nominal `model`.
JointZeroReport FindJointZeros(CameraRobot& robot, const RobotModel& model, const Rigid3& check_pose,
                               const JointZeroOptions& options = {});

// Image discrepancy between two configurations (one move and one image each).
struct PairDiscrepancy {
  bool ok = false;
  std::string message;
  double sum_sq = 0.0;   // sum over points of |u_a - u_b|^2, px^2
  double rms_px = 0.0;
  double max_px = 0.0;
};
PairDiscrepancy MeasurePair(CameraRobot& robot, const JointVector& qa, const JointVector& qb);

// Signed discrepancy of a pair: r = (u_k(a) - u_k(b)) stacked (2 per point, pixels), each image the
// mean of `images` images taken at one move (2 moves, 2 * images images).
using PairVector = Response;
PairVector MeasurePairVector(CameraRobot& robot, const JointVector& qa, const JointVector& qb, int images = 1);

}  // namespace eyeinhand
