// Hand-eye calibration, RR-0994 ch. 4: the wrist-to-camera transform M_p^c (`wrist_from_cam`).
//
// Chain (1.8), the target does not move:
//     base_from_object = base_from_wrist(i) * wrist_from_cam * cam_from_object(i)   for every pose i.
// For two poses i, j (4.3)-(4.4) this gives A X = X B with X = wrist_from_cam and
//     A = base_from_wrist(j)^-1 * base_from_wrist(i)     (wrist_j from wrist_i: R_r(ij)^p, T_r(ij)^p)
//     B = cam_from_object(j) * cam_from_object(i)^-1     (cam_j from cam_i:     R_c(ij)^o, T_c(ij)^o)
// whose rotation and translation parts are (4.7) and (4.8):
//     R_A R_X = R_X R_B,        (R_A - I) T_X = R_X T_B - T_A.
// Note on (4.6): the translation of A is T_A = R_r(j)^p^T (T_r(i)^p - T_r(j)^p); the report
// prints R_r(j)^p^-1 (T_r(j)^p - T_r(i)^p) in the definition and a minus sign in (4.6),
// one sign too many; the form above is the one that follows from (4.4) and is what is implemented.
//
// Solvers (HandEyeMethod):
//  * kTsai: RR-0994 (4.9) after Tsai-Lenz [TSA 87b]: with P = 2 sin(t/2) U of A and B,
//        As(P_A + P_B) y = P_B - P_A,   y = tan(t_X/2) U_X = P'_X / 2,
//    by least squares over all pairs i < j, then T_X from (4.8) by least squares. (The report writes
//    P' = 2 tan(t/2) U and (4.9) with P' itself; with P = 2 sin(t/2) U the equation holds for
//    P'/2: checked to machine precision in handeye_test.cc.)
//  * kTranslations: the remark of RR-0994 §4.2: with a constant wrist orientation, R_X dT_B = -R_A^T
//    dT_A for every pair of pure translations; R_X by orthogonal Procrustes (least squares over all
//    such pairs; the report's two perpendicular translations are the minimal case). T_X still needs
//    rotating pairs, (4.8). Less precise, as the report says: no redundancy in rotation and the
//    robot's translations are its least accurate motions.
//  * kParkMartin: Park & Martin 1994, R_X from the log vectors of the pairs (closed form).
//  * kDaniilidis: Daniilidis 1999, dual quaternions, rotation and translation together (SVD).
//  * kShah: Shah 2013 (Kronecker product), the robot-world / hand-eye form A_i X = Z B_i with
//    A_i = base_from_wrist(i), Z = base_from_object, B_i = cam_from_object(i)^-1; returns Z directly.
//  * kRefine: a linear start (Shah), then maximum likelihood over wrist_from_cam and base_from_object
//    whose noise model adapts to the data (refine.cc):
//    - on the poses: each pose's chain residual has the covariance propagated from four sources, robot
//      rotation (about the flange origin), camera rotation about the camera centre (Exp(n) *
//      cam_from_object), rotation of the target about its origin, and translation (robot and camera;
//      not separable from the poses); the variances not given in HandEyeNoise are estimated from the
//      residuals by iterated variance-component estimation (REML estimating equations);
//    - on the target points (every pose has points and a camera is given): errors in variables, the
//      robot pose of each station a nuisance with its Gaussian prior, eliminated by a Schur
//      complement; pixel and robot variances estimated jointly the same way.
//    Covariance of the hand-eye transform from the inverse normal matrix at the estimated variances.
//
// Mounts (HandEyeMount): eye-in-hand (above) and eye-to-hand: the camera fixed in the base frame,
// the target on the gripper: base_from_wrist(i) * wrist_from_object = base_from_cam *
// cam_from_object(i). Writing A'(i) = base_from_wrist(i)^-1 this is the eye-in-hand chain
// wrist_from_object = A'(i) * base_from_cam * cam_from_object(i) with X = base_from_cam and
// Z = wrist_from_object: every solver runs on it; the noise model keeps the robot noise on
// base_from_wrist itself.
//
// Scale: every solver is O(n) in time and memory. Up to kAllPairsUpTo poses every pair i < j is
// used; beyond, each pose is paired with the partners of largest relative rotation among a fixed
// set of candidate offsets (MakePairs), so the rotation systems stay well conditioned.
//
// Robustness: relative rotations up to 180 degrees (quaternion and log-vector signs are aligned with
// a sign-free Kronecker estimate when a pair is within 35 degrees of a half turn, and Tsai is solved in
// a frame where X is near the identity when X itself is near a half turn); pairs rotating less than
// `min_pair_rotation_deg` are dropped from the rotation-based solvers; outlier poses are detected by
// leave-one-out prediction against a robust scale (MAD) and reported, optionally removed; degenerate
// motion sets return Status::kDegenerate with what motion to add and the conditioning figure.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {


// The largest translation component a pose (and the hand-eye transform given to validation) may
// have, in the data's length unit: 1e12 holds any real cell in any unit down to nanometres, and the
// solvers' sums of squares and products of such numbers stay far from overflow. A pose beyond it
// is bad input (kInvalidInput naming the pose), never an infinite answer.
constexpr double kMaxHandEyeTranslation = 1e12;

// One station of the robot: the wrist pose (robot model) and what the camera saw.
struct HandEyePose {
  std::string name;
  Rigid3 base_from_wrist;                 // M_r^p
  std::optional<Rigid3> cam_from_object;  // M_c^o (camera calibration / EstimatePose)
  std::vector<PointObservation> points;   // target points of the image (optional)
};

enum class HandEyeMethod { kTsai, kTranslations, kParkMartin, kDaniilidis, kShah, kRefine };

// "tsai", "translations", "park", "daniilidis", "shah", "refine".
std::string_view HandEyeMethodName(HandEyeMethod method);
std::optional<HandEyeMethod> HandEyeMethodFromName(std::string_view name);

enum class HandEyeMount { kEyeInHand, kEyeToHand };
// "eye-in-hand", "eye-to-hand".
std::string_view HandEyeMountName(HandEyeMount mount);
std::optional<HandEyeMount> HandEyeMountFromName(std::string_view name);

// Noise of the measured poses: standard deviations per component (radians, length units). A value
// fixes that source (0: absent); nullopt lets the refinement estimate it from the residuals.
struct HandEyeNoise {
  // Robot (base_from_wrist): rotation about the flange origin, translation; isotropic, so the same
  // in the flange and the base frame.
  std::optional<double> robot_rotation, robot_translation;
  // Camera (cam_from_object): rotation about the camera centre, cam_from_object <- Exp(n) *
  // cam_from_object; rotation of the target about its own origin; translation.
  std::optional<double> camera_rotation, target_rotation, camera_translation;
};

// Robot rotation noise of the points refinement (when estimated): one variance for the three axes;
// one for the base x and y axes and one for z (a robot standing upright, deflecting under gravity
// about the horizontal axes); one per base axis; or kSelect (see HandEyeOptions).
enum class HandEyeRobotRotationModel { kSelect, kIsotropic, kVerticalSeparate, kPerBaseAxis };
// "select", "isotropic", "vertical", "per-axis".
std::string_view HandEyeRobotRotationModelName(HandEyeRobotRotationModel model);
std::optional<HandEyeRobotRotationModel> HandEyeRobotRotationModelFromName(std::string_view name);

struct HandEyeOptions {
  HandEyeMethod method = HandEyeMethod::kRefine;
  HandEyeMount mount = HandEyeMount::kEyeInHand;
  // Pairs whose robot or camera relative rotation is below this (radians) are dropped from the
  // rotation-based solvers (their axis is noise); kTranslations uses exactly these pairs.
  double min_pair_rotation = 2.0 * 3.14159265358979323846 / 180.0;
  // Conditioning figure (smallest / largest singular value of the stacked rotation system, resp. of
  // the translation system) below which the motion set is reported as degenerate.
  double min_condition = 1e-2;

  HandEyeNoise noise;  // pose-based refinement; robot_* also the prior of the points refinement
  // Refinement (points and poses) with the robot rotation noise estimated: kSelect fits the
  // isotropic model and, when a score test at its solution points to a difference between the
  // vertical and the horizontal axes, kVerticalSeparate, kept when its REML likelihood exceeds the isotropic one's
  // by more than its one extra variance component (Akaike's criterion). kPerBaseAxis is fitted only
  // when asked for.
  HandEyeRobotRotationModel robot_rotation_model = HandEyeRobotRotationModel::kSelect;

  // Refinement on target points (needs points in every pose and a camera).
  bool use_points = true;
  bool refine_intrinsics = false;  // also the camera parameters (the distortion too)
  int max_iterations = 100;
  bool compute_covariance = true;
  // Called from the calling thread once per iteration of the refinement (on poses or on points)
  // with (iteration, max_iterations); may be empty.
  ProgressCallback progress;

  // Outliers: a pose whose leave-one-out rotation or translation residual exceeds
  // outlier_threshold robust standard deviations (1.4826 MAD) is flagged; removed when
  // reject_outliers (then the solve is repeated without them).
  bool detect_outliers = true;
  double outlier_threshold = 4.0;
  bool reject_outliers = false;

  bool IsValid(std::string* why = nullptr) const;
};

// Poses up to which every pair i < j enters the pair-based solvers.
inline constexpr int kAllPairsUpTo = 16;

// Noise levels used (given or estimated) by the refinement, standard deviations.
struct HandEyeNoiseEstimate {
  double robot_rotation = 0.0, robot_translation = 0.0;  // rad, length
  double camera_rotation = 0.0, target_rotation = 0.0, camera_translation = 0.0;
  // Pose refinement: robot and camera translation noise are not separable; this is their
  // combined sd (sqrt(robot^2 + camera^2)) when either was estimated.
  double translation = 0.0;
  std::optional<double> pixel;  // points refinement: pixel sd
  // When a robot rotation model other than the isotropic one was kept: the robot
  // rotation sd about the base axes x, y, z (robot_rotation is then their RMS).
  std::optional<Eigen::Vector3d> robot_rotation_base_axes;
  bool estimated = false;       // some component came from the residuals
};

struct HandEyePoseResidual {
  std::string name;
  // Distance of base_from_wrist * wrist_from_cam * cam_from_object of this pose to base_from_object.
  double rotation_deg = 0.0;
  double translation = 0.0;
  std::optional<double> rms_px;  // reprojection RMS of its points (with points and a camera)
  // Same distances when the pose is predicted from a calibration without it (leave-one-out).
  std::optional<double> loo_rotation_deg;
  std::optional<double> loo_translation;
  bool outlier = false;
  bool used = true;  // false when rejected as an outlier
};

struct HandEyeResult : ResultStatus {
  HandEyeMethod method = HandEyeMethod::kRefine;
  HandEyeMount mount = HandEyeMount::kEyeInHand;
  bool refined_on_points = false;

  // The two unknowns of the chain. Eye-in-hand: X = wrist_from_cam (M_p^c), Z = base_from_object
  // (M_r^o). Eye-to-hand: X = base_from_cam, Z = wrist_from_object (see the mount note above).
  Rigid3 wrist_from_cam;    // X
  Rigid3 base_from_object;  // Z
  const Rigid3& base_from_cam() const { return wrist_from_cam; }
  const Rigid3& wrist_from_object() const { return base_from_object; }

  // Covariance of X in (rotation left perturbation [rad], translation), its standard
  // deviations in degrees and length units. has_covariance is false for the linear solvers.
  bool has_covariance = false;
  Matrix6d covariance = Matrix6d::Zero();
  Eigen::Vector3d rotation_sd_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sd = Eigen::Vector3d::Zero();
  // Points refinement: `covariance` is the larger, direction by direction, of two estimates (in the
  // metric of the model-based one, the eigenvalues of model^-1/2 robust model^-1/2 below 1 are
  // raised to 1): model_covariance, from the noise model (inverse normal matrix at the estimated
  // variances, inflated for their error), and robust_covariance, the cluster-robust (sandwich)
  // estimate from each station's own contribution to the gradient, which holds whatever the
  // per-station error's covariance (anisotropic or pose-dependent robot errors, camera-pose errors)
  // as long as stations are independent. has_robust_covariance is false on poses only.
  Matrix6d model_covariance = Matrix6d::Zero();
  Matrix6d robust_covariance = Matrix6d::Zero();
  bool has_robust_covariance = false;
  double variance_factor = 0.0;  // C2 / (m - n) of the refinement (about 1 when the noise model fits)
  HandEyeNoiseEstimate noise;    // noise levels of the refinement (given or estimated)

  // Conditioning figures (s_min / s_max) of the rotation and translation systems.
  double rotation_condition = 0.0;
  double translation_condition = 0.0;
  int num_poses = 0;
  int num_pairs_used = 0;
  int num_pairs_dropped = 0;

  std::vector<HandEyePoseResidual> residuals;  // one per input pose, in input order
  std::vector<std::string> outliers;           // names of flagged poses
  double rms_rotation_deg = 0.0;               // over used poses
  double rms_translation = 0.0;

  // Refinement on points.
  std::optional<Camera> camera;  // refined intrinsics when refine_intrinsics
  std::optional<double> rms_px;
  int iterations = 0;

};

// Full calibration: the chosen solver, residuals, outliers, for options.mount. `camera` is needed for the refinement on
// points and the reprojection residuals. Every pose must have cam_from_object (fill it from the
// points with calib's EstimatePose first); a pose without it gives kInvalidInput.
HandEyeResult CalibrateHandEye(std::span<const HandEyePose> poses, const HandEyeOptions& options = {},
                               const Camera* camera = nullptr);

// The individual solvers (no residuals, no outlier search), for options.mount. Z is the mean of the
// chain over the poses (kShah and kRefine: their own estimate).
HandEyeResult SolveTsaiLenz(std::span<const HandEyePose> poses, const HandEyeOptions& options = {});
HandEyeResult SolveFromTranslations(std::span<const HandEyePose> poses,
                                    const HandEyeOptions& options = {});
HandEyeResult SolveParkMartin(std::span<const HandEyePose> poses, const HandEyeOptions& options = {});
HandEyeResult SolveDaniilidis(std::span<const HandEyePose> poses, const HandEyeOptions& options = {});
HandEyeResult SolveShah(std::span<const HandEyePose> poses, const HandEyeOptions& options = {});
// Nonlinear refinement from `initial` (wrist_from_cam and base_from_object used as the start).
HandEyeResult RefineHandEye(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                            const HandEyeOptions& options = {}, const Camera* camera = nullptr);

// --- convention checks --------------------------------------------------------------------------
// A quaternion stored in one order and read in the other: kXyzwReadAsWxyz, the file holds
// [x y z w] and the reader took it as [w x y z] (the reverse for kWxyzReadAsXyzw). The fix takes the
// quaternion of each rotation as read and re-reads its four numbers in the stored order.
enum class QuaternionMisread { kNone, kXyzwReadAsWxyz, kWxyzReadAsXyzw };

// Usual input mistakes, applied in this order: quaternions re-read, rotation blocks transposed,
// robot translations scaled, poses inverted.
struct HandEyeInputFix {
  bool invert_robot = false, invert_camera = false;
  bool transpose_robot = false, transpose_camera = false;
  double robot_scale = 1.0;
  QuaternionMisread robot_quaternion = QuaternionMisread::kNone, camera_quaternion = QuaternionMisread::kNone;
};
// The rotation whose quaternion, read as `misread` says, gave `as_read`.
Eigen::Matrix3d RereadQuaternion(const Eigen::Matrix3d& as_read, QuaternionMisread misread);
std::vector<HandEyePose> ApplyInputFix(std::span<const HandEyePose> poses, const HandEyeInputFix& fix);

struct ConventionCheck {
  bool inconsistent = false;  // chain spread above 2 degrees or 5% of the mean robot translation
  double rotation_deg = 0.0, translation = 0.0;  // RMS chain spread as given (Shah)
  std::optional<HandEyeInputFix> likely_fix;      // a mistake that fits (5x smaller spread)
  std::string message;  // "base_from_wrist looks inverted ...: chain 0.2 / 0.01 deg if so, 33 / 28 deg
                        // as given; pass --invert-robot-poses"
};
// O(n): Shah's chain spread as given and under each mistake of HandEyeInputFix.
ConventionCheck CheckConventions(std::span<const HandEyePose> poses, const HandEyeOptions& options = {});

// --- rotation representations of RR-0994 §4.2 -----------------------------------------------------
// P = 2 sin(t/2) U (t in [0, pi]).
Eigen::Vector3d HalfSineVectorFromRotation(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d RotationFromHalfSineVector(const Eigen::Vector3d& p);  // |p| <= 2
// P' = 2 tan(t/2) U (infinite at t = pi).
Eigen::Vector3d HalfTangentVectorFromRotation(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d RotationFromHalfTangentVector(const Eigen::Vector3d& p_prime);

// The poses in the eye-in-hand chain form of `mount` (eye-to-hand: base_from_wrist inverted).
std::vector<HandEyePose> ChainFormPoses(std::span<const HandEyePose> poses, HandEyeMount mount);

// Relative motion of RR-0994 (4.4): A = base_from_wrist(j)^-1 base_from_wrist(i),
// B = cam_from_object(j) cam_from_object(i)^-1.
struct RelativeMotion {
  int i = 0, j = 0;
  Rigid3 wrist_j_from_wrist_i;  // A
  Rigid3 cam_j_from_cam_i;      // B
};
std::vector<RelativeMotion> RelativeMotions(std::span<const HandEyePose> poses);

// Chordal mean of rotations (projected onto SO(3)) and mean of translations.
Rigid3 MeanRigid(std::span<const Rigid3> transforms);

}  // namespace eyeinhand
