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
// Each 1-D adjustment is a bracketed search on the squared image discrepancy D^2(c) = sum_k
// |u_k(pair 1) - u_k(pair 2)|^2, which is quadratic in c - c* near the zero c*: a coarse scan of
// the bracket, then least-squares parabolas on shrinking windows around the vertex, stopped when the
// window is below the tolerance or when the parabola's rise over the window drops below 10x the
// fit's residual (noise floor). Bounded iterations, so it never hangs; the parabola gives a
// predicted standard deviation of the vertex. (2.3) first alternates as the report does (q3, then
// q2, a few sweeps, with Aitken extrapolation), then finishes with least-squares quadratic surfaces
// of D^2(q2, q3) on shrinking 5x5 grids: the alternation alone crawls along the long valley of the
// discrepancy (a narrow-field camera barely separates a small tilt from a small shift: curvature
// ratio ~1e4 in the default cell, docs/robot.md).
//
// The robot is reached through the abstract CameraRobot (sim/robot_cell.h implements it for a
// simulated cell; a real robot and camera plug in the same way).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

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
};

struct SearchOptions {
  double half_range = 0.0872664626;  // initial bracket around the nominal zero: +-5 deg
  int coarse_samples = 11;           // samples of the initial scan
  int samples_per_window = 7;        // samples of each parabola fit
  double shrink = 0.2;               // window factor per refinement
  double tolerance = 1e-9;           // radians: stop when the window is below
  int max_refinements = 30;
  int max_shifts = 4;                // bracket moves when the minimum sits at its edge
  bool IsValid(std::string* why = nullptr) const;
};

struct JointZeroOptions {
  double d_q5 = 1.5707963268;   // d of (2.2), radians
  double d_q23 = 1.5707963268;  // d of (2.3)
  double d_q4 = 1.5707963268;   // d of (2.6)
  // Height h of the wrist centre in the vertical-wrist configuration (2.4), as a fraction of the
  // fully extended height (L1 + L2 + L3 for the A.I.D. V5).
  double vertical_wrist_height_fraction = 0.8;
  int max_alternations = 3;     // sweeps (q3 then q2) of (2.3), as the report does
  double alternation_tolerance = 1e-9;  // radians, for the sweeps and the 2-D refinement
  double q23_grid_start = 0.01;         // spacing (radians) of the first 5x5 grid of the refinement
  SearchOptions search;
  bool IsValid(std::string* why = nullptr) const;
};

// Result of one adjustment (one joint, or q2 and q3 together).
struct ZeroSearchResult {
  Status status = Status::kNoConvergence;
  std::string message;
  std::vector<int> joints;            // 0-based joint indices found (e.g. {4} for q0_5)
  std::vector<double> zeros;          // identified zeros (radians), same order
  std::vector<double> predicted_sd;   // from the parabola fits (radians); 0 if noise-free
  double discrepancy_rms_px = 0.0;    // remaining image discrepancy at the result, RMS over points
  double discrepancy_max_px = 0.0;    // largest point distance between the two images
  int moves = 0;                      // robot moves
  int images = 0;                     // images taken
  int iterations = 0;                 // refinements (1-D) or alternations (2.3)
};

struct IkCheckResult {  // RR-0994 sec. 2.5 check
  Status status = Status::kNoConvergence;
  std::string message;
  int num_solutions = 0;
  std::vector<std::string> labels;
  double max_discrepancy_px = 0.0;  // largest distance of one point between two solutions' images
  int moves = 0;
  int images = 0;
};

struct JointZeroReport {
  Status status = Status::kNoConvergence;
  std::string message;
  ZeroSearchResult q5, q23, q4;
  IkCheckResult check;
  JointVector zeros = JointVector::Zero();  // nominal q0_1, q0_6; identified q0_2..q0_5
  int moves = 0;
  int images = 0;
};

// RR-0994 eq. (2.2). `model` is the nominal robot (its zeros are the starting guesses); `base_q` the
// readings of joints 1-4 and 6 used for the pair (q5 is the search variable).
ZeroSearchResult FindZeroQ5(CameraRobot& robot, const RobotModel& model, const JointVector& base_q,
                            const JointZeroOptions& options);
// RR-0994 eq. (2.3), with q5 set to `q05`.
ZeroSearchResult FindZerosQ2Q3(CameraRobot& robot, const RobotModel& model, double q05,
                               const JointVector& base_q, const JointZeroOptions& options);
// RR-0994 eqs. (2.4)-(2.6): `model` carries the zeros identified so far (q0_2, q0_3, q0_5).
ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options);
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

}  // namespace eyeinhand
