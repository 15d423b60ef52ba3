// Camera calibration, RR-0994 ch. 3: a linear initial estimate, then nonlinear least squares (3.15)
//
//   C2 = sum_i (Xd_i - Xm_i)^2 + (Yd_i - Ym_i)^2
//
// over the intrinsics and one pose per view (rotation vector T = t U, translation), Kd (or k1..k3,
// p1, p2) starting at 0. Any number of views share the intrinsics. Views with non-coplanar points
// start from the Lagrange method (3.6)-(3.14); planar views from homographies (Zhang).
// Pose only, RR-0994 (3.16): EstimatePose, with known intrinsics.
//
// Uncertainty: covariance = sigma^2 (J^T J)^-1 at the solution, with the noise variance estimated
// from the residuals, sigma^2 = C2 / (2 N - p), N points and p free parameters.
// Points that carry an image covariance C (image_cov, from the detector) are weighted by it: each
// term of C2 becomes r^T C^-1 r (the maximum-likelihood criterion for Gaussian noise of covariance
// C), see CalibrationResult::weighted.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {


struct CalibrationOptions {
  CameraModelId model = CameraModelId::kRr0994;
  // Parameters held fixed, by name ("kd", "k3", "cx", ...): at the given value, or, for
  // std::nullopt, at the initial estimate (0 for distortion coefficients).
  std::map<std::string, std::optional<double>> fixed;
  // Parameters the model holds fixed by default (CameraDefaultFixedParams: skew, thin prism) that
  // are estimated instead. The other default-fixed ones stay at their initial value (0).
  std::set<std::string> freed;
  // Fx = Fy (one shared focal length).
  bool equal_focal = false;
  // Stop after the linear step (rr0994 model only, Kd = 0).
  bool linear_only = false;
  // Start from this camera instead of the linear step (model and size must match).
  std::optional<Camera> initial_camera;
  bool compute_covariance = true;
  int max_iterations = 100;
  // Stop when a step decreases C2 by less than this fraction, or changes every parameter by less
  // than this fraction (intrinsics relative to themselves, poses relative to their norm). A step
  // whose predicted decrease is already below it is the last one and is checked by C2 only (its
  // covariance comes from the Jacobian before that negligible step).
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  // Statistical stopping rule: a step whose predicted C2 decrease is below (last_step_sd sigma)^2,
  // sigma^2 = C2 / dof, i.e. a step shorter than last_step_sd standard deviations in the metric
  // of the covariance, is also the last one (taken after the C2 check; Gauss-Newton's quadratic
  // convergence leaves the result far closer than that). 0: function_tolerance alone.
  double last_step_sd = 0.01;
  // Called once per Levenberg-Marquardt iteration with (iteration, max_iterations).
  ProgressCallback progress;
  // Weight the points that carry an image_cov by it (CalibrationResult::weighted); false: every
  // point has unit weight, image_cov is ignored.
  bool use_image_cov = true;

  // Checks the names of fixed and freed parameters against the model; the reason on failure.
  bool IsValid(std::string* why = nullptr) const;
};

struct ViewCalibration {
  std::string name;
  Rigid3 cam_from_object;
  // Standard deviations of (rotation vector [rad], translation [object units]); zero when the
  // covariance was not computed.
  Vector6d pose_stddev = Vector6d::Zero();
  // The pose's part of the joint covariance of (camera parameters, poses), in a compact form: a
  // deviation of the pose is pose_from_params times the deviation of the camera parameters plus
  // an independent deviation of covariance pose_covariance_given_params (the pose's covariance
  // with the intrinsics known), so that
  //   Cov(params, pose_j)  = covariance pose_from_params_j^T,
  //   Cov(pose_i, pose_j)  = pose_from_params_i covariance pose_from_params_j^T
  //                          (+ pose_covariance_given_params_j when i = j).
  // Rotation vector [rad] then translation; 6 x NumParams() (zero columns for fixed parameters;
  // with equal_focal the shared focal length's column is fx's). Empty when the covariance was
  // not computed.
  Eigen::Matrix<double, 6, Eigen::Dynamic> pose_from_params;
  Matrix6d pose_covariance_given_params = Matrix6d::Zero();
  int num_points = 0;
  double rms_px = 0.0;
  double max_px = 0.0;
};

struct CalibrationResult : ResultStatus {
  Camera camera;
  // One per camera parameter (0 for fixed ones); covariance of the camera parameters.
  std::vector<double> stddev;
  Eigen::MatrixXd covariance;
  std::vector<ViewCalibration> views;
  double c2 = 0.0;       // RR-0994 (3.15), px^2
  double rms_px = 0.0;   // sqrt(C2 / N): RMS distance between measured and modelled points
  double max_px = 0.0;   // largest point distance
  double sigma_px = 0.0; // estimated per-coordinate noise, sqrt(C2 / (2N - p))
  int num_points = 0;
  int num_free_params = 0;
  int dof = 0;           // 2N - p
  int iterations = 0;
  bool linear_only = false;
  // Points with an image_cov C (PointObservation::image_cov) are weighted: the criterion minimised
  // is weighted_c2 = sum r^T C^-1 r (|r|^2 for the points without one), and the covariance is
  // weighted_sigma^2 (J^T C^-1 J)^-1 with weighted_sigma = sqrt(weighted_c2 / dof), the factor on
  // the image_cov that the residuals support (about 1 when the covariances are right). c2, rms_px,
  // max_px and sigma_px stay the unweighted pixel figures. Without image_cov: weighted is false,
  // weighted_c2 = c2 and weighted_sigma = sigma_px.
  bool weighted = false;
  double weighted_c2 = 0.0;
  double weighted_sigma = 0.0;
  // Free parameters that the views barely determine, in a combination along which C2 is so flat
  // that the Levenberg-Marquardt stop may lie well above its minimum (e.g. the rational model's
  // numerator and denominator nearly sharing a factor): the correlation matrix of the free
  // intrinsics has an eigenvalue below 1e-6, or the Gauss-Newton step with the least damping still
  // predicts a decrease of the criterion above (0.1 sigma)^2. nearly_undetermined names the
  // parameters of that direction (entries of at least a tenth of the largest, in units of their
  // sd), remaining_decrease_c2 is that predicted decrease (0 when only the correlation flags it),
  // and the message says so and suggests what to fix. Set for a converged result and for
  // kNoConvergence, and for kDegenerate at a minimum whose intrinsics are rank deficient (the
  // combination of the Schur complement's smallest eigenvalue); empty and 0 otherwise. A result
  // that names none ends within a small fraction of sigma^2 of C2's minimum.
  double remaining_decrease_c2 = 0.0;
  std::vector<std::string> nearly_undetermined;
};

CalibrationResult CalibrateCamera(const std::vector<View>& views, int width, int height,
                                  const CalibrationOptions& options = {});

struct PoseOptions {
  bool linear_only = false;
  bool compute_covariance = true;
  int max_iterations = 100;
  // The statistical stopping rule of CalibrationOptions::last_step_sd (0: relative C2 tolerance
  // 1e-10 alone); must be in [0, 1].
  double last_step_sd = 0.01;
  // As CalibrationOptions::use_image_cov.
  bool use_image_cov = true;

  // The reason on failure (max_iterations >= 0, last_step_sd in [0, 1]).
  bool IsValid(std::string* why = nullptr) const;
};

struct PoseResult : ResultStatus {
  Rigid3 cam_from_object;
  Rigid3 linear_cam_from_object;  // the linear (3.16) estimate it started from
  // Covariance and standard deviations of (rotation vector [rad], translation).
  Matrix6d covariance = Matrix6d::Zero();
  Vector6d stddev = Vector6d::Zero();
  double c2 = 0.0;
  double rms_px = 0.0;
  double max_px = 0.0;
  double sigma_px = 0.0;
  int iterations = 0;
  // As in CalibrationResult: points with an image_cov are weighted by it; the covariance is
  // weighted_sigma^2 (J^T C^-1 J)^-1, c2 / rms_px / max_px / sigma_px are the pixel figures.
  bool weighted = false;
  double weighted_sigma = 0.0;
};

// Cramer-Rao lower bound for the calibration of a given geometry: the covariance of any unbiased
// estimator of the free parameters is >= sigma_px^2 (J^T J)^-1, with J the Jacobian of the image
// points at the true camera and poses (the same parameterisation as CalibrateCamera: rotation
// vectors, fixed parameters have zero variance). With every intrinsic fixed it is the bound of the
// pose-only problem (3.16). Only the object points of `views` (and their image_cov, when given:
// then the bound is sigma_px^2 (J^T C^-1 J)^-1, sigma_px the factor on image_cov, 1 when the
// covariances are the noise's) are used.
struct PredictedUncertainty : ResultStatus {
  std::vector<double> camera_stddev;   // one per camera parameter
  Eigen::MatrixXd camera_covariance;
  std::vector<Vector6d> pose_stddev;   // per view: rotation vector [rad], translation
};
PredictedUncertainty PredictCalibrationUncertainty(const std::vector<View>& views,
                                                   const Camera& camera,
                                                   const std::vector<Rigid3>& cam_from_object,
                                                   const CalibrationOptions& options,
                                                   double sigma_px);

// RR-0994 (3.16) then the nonlinear refinement of the 6 extrinsics.
PoseResult EstimatePose(const Camera& camera, std::span<const PointObservation> points,
                        const PoseOptions& options = {});

}  // namespace eyeinhand
