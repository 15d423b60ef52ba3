// RR-0994 (3.15)-(3.16): nonlinear calibration and pose, see calib/calibrate.h.
//
// Solver: the library's Levenberg-Marquardt driver (util/levenberg_marquardt.h; Gauss-Newton with
// a trust region, the report uses Gauss-Newton for sums of squares) on the structured normal
// equations of schur_solver.h, whose per-view sums come from pose_kernel.h; the linear start is
// calibrate_init.cc. The Jacobians are analytic (camera/camera_models.h, geometry/rotation.h).
#include "eyeinhand/calib/calibrate.h"

#include <Eigen/Eigenvalues>

#include "calib_internal.h"
#include "schur_solver.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <utility>

#include "eyeinhand/util/error.h"
#include "eyeinhand/util/levenberg_marquardt.h"

namespace eyeinhand {
namespace {

using internal::IntrinsicsMap;
using internal::Linearization;
using internal::MatC;
using internal::ParamsFromPose;
using internal::PoseFromParams;
using internal::StructuredSolver;
using internal::VecC;
using internal::WrapRotationVector;

// The calibration (or pose) problem for the Levenberg-Marquardt driver: the state is the full
// camera parameter vector and one pose per view, the linear system the Schur complement.
template <typename Model>
struct CalibrationProblem {
  struct State {
    std::vector<double> params;
    std::vector<Vector6d> poses;
  };
  using Linearization = internal::Linearization;
  struct Step {
    VecC dc;                   // free intrinsics
    std::vector<Vector6d> dp;  // per view
  };

  const StructuredSolver<Model>& solver;
  const IntrinsicsMap& map;

  bool Linearize(const State& s, Linearization* lin) const {
    return solver.Linearize(s.params.data(), s.poses, lin);
  }
  double C2(const Linearization& lin) const { return lin.c2; }
  double GradientMaxNorm(const Linearization& lin) const {
    double m = lin.g.size() > 0 ? lin.g.cwiseAbs().maxCoeff() : 0.0;
    for (const auto& v : lin.views) m = std::max(m, v.g.cwiseAbs().maxCoeff());
    return m;
  }
  bool Solve(const Linearization& lin, double lambda, Step* step) const {
    return solver.Solve(lin, lambda, &step->dc, &step->dp);
  }
  // -(2 g^T dx + dx^T H dx) with H in its blocks U, V_j, W_j.
  double PredictedDecrease(const Linearization& lin, const Step& step) const {
    const VecC& dc = step.dc;
    const std::vector<Vector6d>& dp = step.dp;
    double s = 0.0;
    for (size_t j = 0; j < dp.size(); ++j) s += lin.views[j].g.dot(dp[j]);
    double q = dc.size() > 0 ? dc.dot(lin.U * dc) : 0.0;
    for (size_t j = 0; j < dp.size(); ++j) {
      q += dp[j].dot(lin.views[j].V * dp[j]);
      if (dc.size() > 0) q += 2.0 * dc.dot(lin.views[j].W * dp[j]);
    }
    return -(2.0 * lin.g.dot(dc) + 2.0 * s) - q;
  }
  // Relative step: intrinsics relative to themselves, poses relative to their norm.
  double Apply(const State& from, const Step& step, State* to) const {
    double step2 = 0.0, norm2 = 0.0;
    to->params = from.params;
    for (size_t i = 0; i < from.params.size(); ++i) {
      const int f = map.free_of_full[i];
      if (f < 0) continue;
      to->params[i] += step.dc(f);
      const double scale = std::max(std::abs(from.params[i]), 1e-300);
      step2 += (step.dc(f) / scale) * (step.dc(f) / scale);
      norm2 += 1.0;
    }
    to->poses.resize(from.poses.size());
    for (size_t j = 0; j < from.poses.size(); ++j) {
      to->poses[j] = from.poses[j] + step.dp[j];
      WrapRotationVector(&to->poses[j]);
      step2 += step.dp[j].squaredNorm();
      norm2 += from.poses[j].squaredNorm();
    }
    return std::sqrt(step2 / std::max(norm2, 1e-300));
  }
  bool AcceptWithoutDerivatives(const State& s, Linearization* lin) const {
    double c2 = 0.0, max2 = 0.0;
    if (!solver.Cost(s.params.data(), s.poses, &c2, &max2) || !(c2 <= lin->c2)) return false;
    lin->c2 = c2;
    lin->max2 = max2;  // (lin's Jacobian blocks stay one negligible step old)
    return true;
  }
};

struct SolveOutcome {
  Status status = Status::kOk;
  std::string message;
  bool start_behind = false;  // some point is not in front of the camera at the start
  int iterations = 0;
  Linearization lin;  // at the solution
};

// The relative C2 tolerance for the statistical stopping rule (CalibrationOptions::last_step_sd):
// a step whose predicted decrease is below (last_step_sd sigma)^2 = last_step_sd^2 C2 / dof is
// shorter than last_step_sd standard deviations in the metric of the covariance and is the last
// one; `floor` (the classic relative tolerance) decides for noise-free data.
double StoppingTolerance(double floor, double last_step_sd, int dof) {
  return std::max(floor, last_step_sd * last_step_sd / std::max(1, dof));
}

// The floor of the damping (relative to diag H) after a successful step.
constexpr double kMinLambda = 1e-12;

// The free parameters of a direction (|entry| per free parameter, any common scale): those of at
// least a tenth of the largest.
std::vector<int> MovedParams(const std::vector<double>& weight) {
  std::vector<int> moved;  // free indices
  const double w_max = weight.empty() ? 0.0 : *std::max_element(weight.begin(), weight.end());
  for (int f = 0; f < static_cast<int>(weight.size()); ++f)
    if (weight[f] >= 0.1 * w_max && w_max > 0.0) moved.push_back(f);
  return moved;
}

// The names of free parameters (equal_focal: fx names the shared focal length).
std::vector<std::string> NamesOfFree(const std::vector<int>& free_indices, const IntrinsicsMap& map,
                                     const Camera& camera) {
  std::vector<std::string> out;
  const auto names = camera.ParamNames();
  for (int f : free_indices)
    for (int i = 0; i < static_cast<int>(names.size()); ++i)
      if (map.free_of_full[i] == f) {
        out.emplace_back(names[i]);
        break;
      }
  return out;
}

// "k1, k2, k4".
std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t k = 0; k < names.size(); ++k) out += (k ? ", " : "") + names[k];
  return out;
}

// "; fix some of them (the rational denominator: fix k4,k5) or add views that fill the image".
std::string FixSuggestion(const std::vector<std::string>& undetermined) {
  std::string msg = "; fix some of them";
  std::string denominator;
  for (const char* name : {"k4", "k5", "k6"})
    if (std::find(undetermined.begin(), undetermined.end(), name) != undetermined.end())
      denominator += (denominator.empty() ? "" : ",") + std::string(name);
  if (!denominator.empty()) msg += " (the rational denominator: fix " + denominator + ")";
  return msg + " or add views that fill the image";
}

// The parameters of a rank-deficient direction of the intrinsics (StructuredSolver::Covariance's
// `flat`) into result->nearly_undetermined; returns ": k1, k2 move together; fix some of them ...".
std::string NameFlatDirection(const VecC& flat, const IntrinsicsMap& map, CalibrationResult* result) {
  if (flat.size() != map.num_free || map.num_free == 0) return "";
  std::vector<double> weight(map.num_free);
  for (int f = 0; f < map.num_free; ++f) weight[f] = std::abs(flat(f));
  result->nearly_undetermined = NamesOfFree(MovedParams(weight), map, result->camera);
  std::string msg = ": " + JoinNames(result->nearly_undetermined);
  msg += result->nearly_undetermined.size() > 1 ? " move together" : " is free";
  return msg + FixSuggestion(result->nearly_undetermined);
}

// Whether the stop can be trusted to be at the minimum. Levenberg-Marquardt stops on a step damped
// by the current lambda (>= kMinLambda diag H); along a combination of parameters that the views
// barely determine (the rational model's numerator and denominator nearly sharing a factor) the
// damping alone makes that step short, so the run can stop many sigma^2 of C2 above the minimum of
// that long flat valley. Two signs, either one flags the result:
//   - the correlation matrix of the free intrinsics has an eigenvalue below kUndeterminedEigenvalue
//     (a combination whose sd is below 1/1000 of what the parameters' own sd imply: the damping
//     at the stop, ~1e-8..1e-6 of diag H, is then of the size of that direction's curvature);
//   - the step at the floor damping still predicts a decrease above `tolerance_c2`.
// The parameters named are those of the flat direction (the eigenvector's or the step's entries of
// at least a tenth of the largest, in units of their sd). `cov_c` is the covariance of the free
// intrinsics over sigma^2 (empty: computed here). Fills result's nearly_undetermined and
// remaining_decrease_c2 and appends the explanation to its message.
constexpr double kUndeterminedEigenvalue = 1e-6;

template <typename Model>
void DiagnoseStop(const StructuredSolver<Model>& solver, const IntrinsicsMap& map,
                  const CalibrationProblem<Model>& problem,
                  const typename CalibrationProblem<Model>::State& state, const Linearization& last,
                  double tolerance_c2, double sigma2, bool converged, MatC cov_c,
                  CalibrationResult* result) {
  const int nf = map.num_free;
  if (nf == 0) return;
  std::vector<Matrix6d> cov_p;
  std::string why;
  VecC null_direction;
  if (cov_c.size() == 0 && !solver.Covariance(last, &cov_c, &cov_p, &why, nullptr, nullptr, &null_direction)) {
    // Rank deficient (e.g. on the validity region's boundary): name the flat direction.
    const std::string named = NameFlatDirection(null_direction, map, result);
    if (!named.empty()) result->message += "; the normal equations are rank deficient" + named;
    return;
  }
  Eigen::VectorXd scale(nf);
  for (int f = 0; f < nf; ++f) scale(f) = cov_c(f, f) > 0.0 ? 1.0 / std::sqrt(cov_c(f, f)) : 0.0;
  const Eigen::MatrixXd corr = scale.asDiagonal() * cov_c * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(corr);
  std::vector<double> weight(nf, 0.0);  // |entry| of the flat direction, in units of sd
  double predicted = 0.0;
  bool flat = eig.info() == Eigen::Success && eig.eigenvalues()(0) < kUndeterminedEigenvalue;
  if (flat) {
    for (int f = 0; f < nf; ++f) weight[f] = std::abs(eig.eigenvectors()(f, 0));
  }
  // `last` may be one step old (the last step is taken on C2 alone, and it decreased C2 by at
  // most the stop's tolerance): when even its undamped step predicts no more, so does the state's.
  typename CalibrationProblem<Model>::Step step;
  Linearization lin;
  if (problem.Solve(last, kMinLambda, &step) && problem.PredictedDecrease(last, step) > tolerance_c2 &&
      problem.Linearize(state, &lin) && problem.Solve(lin, kMinLambda, &step)) {
    const double p = problem.PredictedDecrease(lin, step);
    if (p > tolerance_c2) {
      predicted = p;
      if (!flat)
        for (int f = 0; f < nf; ++f) weight[f] = std::abs(step.dc(f)) * scale(f) / std::sqrt(sigma2);
      flat = true;
    }
  }
  if (!flat) return;
  const std::vector<int> moved = MovedParams(weight);
  double max_corr = 0.0;
  for (int a : moved)
    for (int b : moved)
      if (a < b) max_corr = std::max(max_corr, std::abs(corr(a, b)));
  result->remaining_decrease_c2 = predicted;
  result->nearly_undetermined = NamesOfFree(moved, map, result->camera);
  std::ostringstream msg;
  msg.precision(3);
  msg << "; " << JoinNames(result->nearly_undetermined) << " are nearly undetermined by these views";
  if (result->nearly_undetermined.size() > 1) {
    msg << " (correlation up to ";
    if (max_corr > 0.9999)
      msg << "1 - " << std::setprecision(2) << 1.0 - max_corr << ")";
    else
      msg << std::setprecision(4) << max_corr << ")";
  }
  msg << std::setprecision(3);
  if (predicted > 0.0)
    msg << (converged ? ": not at the minimum, the" : ": the") << " undamped step still predicts a C2 decrease of "
        << predicted << " px^2 (" << predicted / sigma2 << " sigma^2)";
  else
    msg << ": along them C2 is so flat that the stop may lie sigma^2 above its minimum";
  msg << FixSuggestion(result->nearly_undetermined);
  result->message += msg.str();
}

// Levenberg-Marquardt on the structured problem; params and poses are updated in place.
template <typename Model>
SolveOutcome SolveStructured(const StructuredSolver<Model>& solver, const IntrinsicsMap& map,
                             std::vector<double>* params, std::vector<Vector6d>* poses,
                             int max_iterations, double function_tolerance,
                             double parameter_tolerance, const ProgressCallback& progress) {
  SolveOutcome out;
  const CalibrationProblem<Model> problem{solver, map};
  LevenbergMarquardtOptions lm;
  lm.max_iterations = max_iterations;
  lm.function_tolerance = function_tolerance;
  lm.parameter_tolerance = parameter_tolerance;
  lm.zero_c2 = 1e-26 * static_cast<double>(std::max<size_t>(1, solver.NumPoints()));
  lm.initial_lambda = 1e-6;
  lm.min_lambda = kMinLambda;
  lm.confirm_stop = true;
  lm.progress = progress;
  typename CalibrationProblem<Model>::State state{std::move(*params), std::move(*poses)};
  const LevenbergMarquardtOutcome lmo = RunLevenbergMarquardt(problem, &state, &out.lin, lm);
  *params = std::move(state.params);
  *poses = std::move(state.poses);
  out.iterations = lmo.iterations;
  out.status = lmo.status;
  if (lmo.start_invalid) {
    out.start_behind = true;
    out.status = Status::kDegenerate;
    out.message = "some points lie behind the camera at the initial estimate";
  } else if (lmo.status != Status::kOk) {
    std::ostringstream msg;
    msg << "no convergence after " << lmo.iterations << " iterations (C2 = " << out.lin.c2
        << " px^2)";
    out.message = msg.str();
  }
  return out;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const auto names = CameraParamNames(model);
  for (const auto& [name, value] : fixed) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fail("parameter '" + name + "' is not a parameter of the " +
                  std::string(CameraModelName(model)) + " model");
    if (value && !std::isfinite(*value)) return fail("fixed value of '" + name + "' is not finite");
  }
  const auto defaults = CameraDefaultFixedParams(model);
  for (const std::string& name : freed) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fail("parameter '" + name + "' is not a parameter of the " +
                  std::string(CameraModelName(model)) + " model");
    if (std::find(defaults.begin(), defaults.end(), name) == defaults.end())
      return fail("parameter '" + name + "' is free by default (only " +
                  [&] {
                    std::string list;
                    for (std::string_view n : defaults) list += (list.empty() ? "" : ", ") + std::string(n);
                    return list.empty() ? std::string("none") : list;
                  }() + " can be freed)");
    if (fixed.count(name)) return fail("parameter '" + name + "' is both fixed and freed");
  }
  if (equal_focal && (fixed.count("fx") || fixed.count("fy")))
    return fail("equal_focal cannot be combined with fixing fx or fy");
  if (initial_camera && initial_camera->model() != model)
    return fail("initial_camera has a different model than options.model");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0) || !(parameter_tolerance >= 0.0))
    return fail("tolerances must be >= 0");
  if (!(last_step_sd >= 0.0 && last_step_sd <= 1.0)) return fail("last_step_sd must be in [0, 1]");
  return true;
}

namespace {

IntrinsicsMap MakeMap(const Camera& camera, const CalibrationOptions& options) {
  IntrinsicsMap map;
  map.free_of_full.assign(camera.NumParams(), -1);
  const auto defaults = CameraDefaultFixedParams(camera.model());
  for (int i = 0; i < camera.NumParams(); ++i) {
    const std::string name(camera.ParamNames()[i]);
    if (options.fixed.count(name)) continue;
    if (std::find(defaults.begin(), defaults.end(), name) != defaults.end() &&
        !options.freed.count(name))
      continue;
    if (options.equal_focal && i == 1) {
      map.free_of_full[1] = map.free_of_full[0];
      continue;
    }
    map.free_of_full[i] = map.num_free++;
  }
  return map;
}

// Per-view and global residual statistics of the model: the pixel distances (c2, rms_px, max_px)
// and the criterion minimised (weighted_c2: sum r^T C^-1 r over the points with an image_cov C,
// |r|^2 for the others; equal to c2 without image_cov).
template <typename Model>
void FillResiduals(const std::vector<View>& views, const StructuredSolver<Model>& solver,
                   const Camera& camera, CalibrationResult* result) {
  double c2 = 0.0, max_px = 0.0, weighted_c2 = 0.0;
  int n = 0;
  for (size_t j = 0; j < views.size(); ++j) {
    ViewCalibration& vc = result->views[j];
    double view_c2 = 0.0, view_max = 0.0;
    const Eigen::Vector3d* whitening = solver.Whitening(j);
    for (size_t i = 0; i < views[j].points.size(); ++i) {
      const PointObservation& obs = views[j].points[i];
      const Eigen::Vector3d x = vc.cam_from_object * obs.object;
      Eigen::Vector2d r = ProjectWithModel<Model>(camera.params().data(), x) - obs.image;
      const double e = r.norm();
      view_c2 += e * e;
      view_max = std::max(view_max, e);
      if (whitening != nullptr) {
        internal::Whiten(whitening[i], &r);
        weighted_c2 += r.squaredNorm();
      } else {
        weighted_c2 += e * e;
      }
    }
    vc.num_points = static_cast<int>(views[j].points.size());
    vc.rms_px = std::sqrt(view_c2 / std::max(1, vc.num_points));
    vc.max_px = view_max;
    c2 += view_c2;
    max_px = std::max(max_px, view_max);
    n += vc.num_points;
  }
  result->c2 = c2;
  result->num_points = n;
  result->rms_px = std::sqrt(c2 / std::max(1, n));
  result->max_px = max_px;
  result->weighted = solver.Weighted();
  result->weighted_c2 = result->weighted ? weighted_c2 : c2;
}

// "view 'name' point i: image_cov ..." for the first point whose image_cov is given (not zero) but
// is not a positive definite covariance; empty when every one is usable.
std::string CheckImageCovariances(std::span<const PointObservation> points, const std::string& label) {
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d w;
    if (!points[i].image_cov.isZero() && !internal::WhiteningOf(points[i].image_cov, &w))
      return label + " point " + std::to_string(i) +
             ": image_cov is not a finite positive definite covariance";
  }
  return "";
}

template <typename Model>
CalibrationResult CalibrateWithModel(const std::vector<View>& views, int width, int height,
                                     const CalibrationOptions& options) {
  CalibrationResult result;
  result.linear_only = options.linear_only;
  internal::CalibrationStart init = internal::InitializeCalibration(views, width, height, options);
  if (init.status != Status::kOk) {
    result.status = init.status;
    result.message = init.message;
    return result;
  }
  const IntrinsicsMap map = MakeMap(init.camera, options);
  result.num_free_params = map.num_free + 6 * static_cast<int>(views.size());
  result.views.resize(views.size());
  for (size_t j = 0; j < views.size(); ++j) {
    result.views[j].name = views[j].name;
    result.views[j].cam_from_object = init.cam_from_object[j];
  }
  result.camera = init.camera;
  result.stddev.assign(init.camera.NumParams(), 0.0);
  result.num_points = 0;
  for (const View& v : views) result.num_points += static_cast<int>(v.points.size());
  result.dof = 2 * result.num_points - result.num_free_params;
  if (result.dof <= 0) {
    result.status = Status::kInvalidInput;
    result.message = std::to_string(result.num_points) + " points give " +
                     std::to_string(2 * result.num_points) + " equations for " +
                     std::to_string(result.num_free_params) + " unknowns: add points or views";
    return result;
  }
  std::vector<std::span<const PointObservation>> view_points;
  for (const View& v : views) view_points.emplace_back(v.points);
  const StructuredSolver<Model> solver(view_points, map, options.use_image_cov);
  if (options.linear_only) {
    FillResiduals<Model>(views, solver, result.camera, &result);
    result.status = Status::kOk;
    result.sigma_px = std::sqrt(result.c2 / result.dof);
    result.weighted_sigma = std::sqrt(result.weighted_c2 / result.dof);
    result.message = "linear estimate only (no standard deviations)";
    return result;
  }

  std::vector<Vector6d> poses;
  for (const Rigid3& pose : init.cam_from_object) poses.push_back(ParamsFromPose(pose));
  std::vector<double> params = init.camera.params();
  SolveOutcome outcome = SolveStructured(
      solver, map, &params, &poses, options.max_iterations,
      StoppingTolerance(options.function_tolerance, options.last_step_sd, result.dof),
      options.parameter_tolerance, options.progress);
  result.iterations = outcome.iterations;
  result.camera = Camera(options.model, width, height, params);
  for (size_t j = 0; j < views.size(); ++j) result.views[j].cam_from_object = PoseFromParams(poses[j]);
  FillResiduals<Model>(views, solver, result.camera, &result);
  result.sigma_px = std::sqrt(result.c2 / result.dof);
  result.weighted_sigma = std::sqrt(result.weighted_c2 / result.dof);
  result.status = outcome.status;
  result.message = outcome.message;
  const CalibrationProblem<Model> problem{solver, map};
  const typename CalibrationProblem<Model>::State final_state{params, poses};
  const double s2 = result.weighted_sigma * result.weighted_sigma;
  // A remaining decrease that matters: more than (0.1 sigma)^2, a step of 0.1 sd (the stopping
  // rule itself stops on steps of last_step_sd = 0.01 sd).
  const double stop_c2 = std::max(
      0.01 * s2, StoppingTolerance(options.function_tolerance, options.last_step_sd, result.dof) * result.weighted_c2);
  if (outcome.status == Status::kNoConvergence)
    DiagnoseStop(solver, map, problem, final_state, outcome.lin, stop_c2, s2, false, MatC(), &result);
  if (outcome.status != Status::kOk) return result;
  std::string why;
  if (!result.camera.IsValid(&why)) {
    result.status = Status::kDegenerate;
    result.message = "the solution is not a valid camera: " + why;
    return result;
  }

  MatC cov_c;
  std::vector<Matrix6d> cov_p, cov_p_given_c;
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> pose_from_c;
  VecC flat;
  if (!solver.Covariance(outcome.lin, &cov_c, &cov_p, &why, &pose_from_c, &cov_p_given_c, &flat)) {
    result.status = Status::kDegenerate;
    result.message = why + NameFlatDirection(flat, map, &result);
    return result;
  }
  if (options.compute_covariance) {
    // sigma^2 (J^T J)^-1 with J the (whitened) Jacobian of the criterion and sigma^2 its value
    // over the degrees of freedom.
    const int k = result.camera.NumParams();
    result.covariance = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (map.free_of_full[a] >= 0 && map.free_of_full[b] >= 0)
          result.covariance(a, b) = s2 * cov_c(map.free_of_full[a], map.free_of_full[b]);
    for (int a = 0; a < k; ++a) result.stddev[a] = std::sqrt(std::max(0.0, result.covariance(a, a)));
    // The first full parameter of each free one carries its column (equal_focal: fx).
    std::vector<int> full_of_free(map.num_free, -1);
    for (int a = k - 1; a >= 0; --a)
      if (map.free_of_full[a] >= 0) full_of_free[map.free_of_full[a]] = a;
    for (size_t j = 0; j < views.size(); ++j) {
      ViewCalibration& vc = result.views[j];
      vc.pose_stddev = (s2 * cov_p[j].diagonal()).cwiseMax(0.0).cwiseSqrt();
      vc.pose_covariance_given_params = s2 * cov_p_given_c[j];
      vc.pose_from_params.setZero(6, k);
      for (int f = 0; f < map.num_free; ++f) vc.pose_from_params.col(full_of_free[f]) = pose_from_c[j].col(f);
    }
  }
  std::ostringstream msg;
  msg << "converged in " << result.iterations << " iterations, RMS " << result.rms_px << " px";
  if (result.weighted) msg << " (points weighted by their image_cov)";
  result.message = msg.str();
  DiagnoseStop(solver, map, problem, final_state, outcome.lin, stop_c2, s2, true, cov_c, &result);
  return result;
}

}  // namespace

CalibrationResult CalibrateCamera(const std::vector<View>& views, int width, int height,
                                  const CalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    CalibrationResult result;
    result.status = Status::kInvalidInput;
    result.message = why;
    return result;
  }
  if (width <= 0 || height <= 0) {
    CalibrationResult result;
    result.status = Status::kInvalidInput;
    result.message = "image size must be positive";
    return result;
  }
  for (size_t j = 0; j < views.size() && options.use_image_cov; ++j) {
    const std::string bad = CheckImageCovariances(
        views[j].points,
        views[j].name.empty() ? "view " + std::to_string(j) : "view '" + views[j].name + "'");
    if (!bad.empty()) {
      CalibrationResult result;
      result.status = Status::kInvalidInput;
      result.message = bad;
      return result;
    }
  }
  return VisitCameraModel(options.model, [&](auto model) {
    return CalibrateWithModel<decltype(model)>(views, width, height, options);
  });
}

bool PoseOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(last_step_sd >= 0.0 && last_step_sd <= 1.0)) return fail("last_step_sd must be in [0, 1]");
  return true;
}

PoseResult EstimatePose(const Camera& camera, std::span<const PointObservation> points,
                        const PoseOptions& options) {
  PoseResult result;
  std::string why;
  if (!camera.IsValid(&why)) {
    result.status = Status::kInvalidInput;
    result.message = "camera: " + why;
    return result;
  }
  if (!options.IsValid(&why)) {
    result.status = Status::kInvalidInput;
    result.message = "pose options: " + why;
    return result;
  }
  // The nonlinear step polishes the pose and tests the depths: the linear step skips both.
  internal::LinearPoseOptions linear_options;
  linear_options.polish = options.linear_only;
  linear_options.reproject = options.linear_only;
  linear_options.resolve_translation = !options.linear_only;
  LinearPoseResult linear = internal::EstimatePoseLinear(camera, points, linear_options);
  if (!linear.IsUsable()) {
    result.status = linear.status;
    result.message = linear.message;
    return result;
  }
  result.linear_cam_from_object = linear.cam_from_object;
  result.cam_from_object = linear.cam_from_object;
  if (const std::string bad = options.use_image_cov ? CheckImageCovariances(points, "pose") : "";
      !bad.empty()) {
    result.status = Status::kInvalidInput;
    result.message = bad;
    return result;
  }
  const int n = static_cast<int>(points.size());
  const int dof = 2 * n - 6;
  return VisitCameraModel(camera.model(), [&](auto model) {
    using Model = decltype(model);
    auto residuals = [&](const Rigid3& pose) {
      double c2 = 0.0, max_px = 0.0;
      for (const PointObservation& obs : points) {
        const double e =
            (ProjectWithModel<Model>(camera.params().data(), pose * obs.object) - obs.image).norm();
        c2 += e * e;
        max_px = std::max(max_px, e);
      }
      result.c2 = c2;
      result.rms_px = std::sqrt(c2 / std::max(1, n));
      result.max_px = max_px;
      result.sigma_px = dof > 0 ? std::sqrt(c2 / dof) : 0.0;
    };
    if (options.linear_only) {
      residuals(result.cam_from_object);
      result.status = Status::kOk;
      result.message = "linear estimate only (no standard deviations)";
      return result;
    }
    if (dof <= 0) {
      result.status = Status::kInvalidInput;
      result.message = "at least 4 points are needed for the nonlinear pose";
      return result;
    }
    const std::vector<std::span<const PointObservation>> views = {points};
    IntrinsicsMap map;
    map.free_of_full.assign(camera.NumParams(), -1);
    const StructuredSolver<Model> solver(views, map, options.use_image_cov);
    std::vector<Vector6d> poses = {ParamsFromPose(linear.cam_from_object)};
    std::vector<double> params = camera.params();
    SolveOutcome outcome = SolveStructured(solver, map, &params, &poses, options.max_iterations,
                                           StoppingTolerance(1e-10, options.last_step_sd, dof),
                                           1e-10, nullptr);
    result.iterations = outcome.iterations;
    result.cam_from_object = PoseFromParams(poses[0]);
    result.status = outcome.status;
    result.message = outcome.message;
    if (outcome.start_behind) {
      internal::CheckLinearPose(camera, points, &linear);  // the linear step's own message
      if (!linear.IsUsable()) {
        result.status = linear.status;
        result.message = linear.message;
      }
    }
    result.weighted = solver.Weighted();
    if (outcome.status != Status::kOk || result.weighted) {
      residuals(result.cam_from_object);  // (the pixel figures; lin holds the weighted criterion)
    } else {
      result.c2 = outcome.lin.c2;
      result.rms_px = std::sqrt(outcome.lin.c2 / std::max(1, n));
      result.max_px = std::sqrt(outcome.lin.max2);
      result.sigma_px = std::sqrt(outcome.lin.c2 / dof);
    }
    if (outcome.status != Status::kOk) return result;
    MatC cov_c;
    std::vector<Matrix6d> cov_p;
    std::string why;
    if (!solver.Covariance(outcome.lin, &cov_c, &cov_p, &why)) {
      result.status = Status::kDegenerate;
      result.message = why;
      return result;
    }
    result.weighted_sigma = std::sqrt(outcome.lin.c2 / dof);
    if (options.compute_covariance) {
      result.covariance = result.weighted_sigma * result.weighted_sigma * cov_p[0];
      result.stddev = result.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
    std::ostringstream msg;
    msg << "converged in " << result.iterations << " iterations, RMS " << result.rms_px << " px";
    result.message = msg.str();
    return result;
  });
}


PredictedUncertainty PredictCalibrationUncertainty(const std::vector<View>& views,
                                                   const Camera& camera,
                                                   const std::vector<Rigid3>& cam_from_object,
                                                   const CalibrationOptions& options,
                                                   double sigma_px) {
  PredictedUncertainty out;
  std::string why;
  if (!options.IsValid(&why) || !camera.IsValid(&why)) {
    out.message = why;
    return out;
  }
  EYEINHAND_CHECK(views.size() == cam_from_object.size(), "one pose per view is needed");
  EYEINHAND_CHECK(camera.model() == options.model, "camera model differs from options.model");
  return VisitCameraModel(camera.model(), [&](auto model) {
    using Model = decltype(model);
    const IntrinsicsMap map = MakeMap(camera, options);
    std::vector<std::span<const PointObservation>> view_points;
    for (const View& v : views) view_points.emplace_back(v.points);
    const StructuredSolver<Model> solver(view_points, map, options.use_image_cov);
    std::vector<Vector6d> poses;
    for (const Rigid3& pose : cam_from_object) poses.push_back(ParamsFromPose(pose));
    Linearization lin;
    if (!solver.Linearize(camera.params().data(), poses, &lin)) {
      out.status = Status::kDegenerate;
      out.message = "some points lie behind the camera";
      return out;
    }
    MatC cov_c;
    std::vector<Matrix6d> cov_p;
    if (!solver.Covariance(lin, &cov_c, &cov_p, &why)) {
      out.status = Status::kDegenerate;
      out.message = why;
      return out;
    }
    const double s2 = sigma_px * sigma_px;
    const int k = camera.NumParams();
    out.camera_covariance = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (map.free_of_full[a] >= 0 && map.free_of_full[b] >= 0)
          out.camera_covariance(a, b) = s2 * cov_c(map.free_of_full[a], map.free_of_full[b]);
    out.camera_stddev.resize(k);
    for (int a = 0; a < k; ++a) out.camera_stddev[a] = std::sqrt(out.camera_covariance(a, a));
    for (const Matrix6d& c : cov_p) out.pose_stddev.push_back((s2 * c.diagonal()).cwiseSqrt());
    out.status = Status::kOk;
    return out;
  });
}

}  // namespace eyeinhand
