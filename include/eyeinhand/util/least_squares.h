// Dense Levenberg-Marquardt for small nonlinear least-squares problems (tens of parameters,
// hundreds to thousands of residuals): minimise C2(x) = |r(x)|^2.
//
// RR-0994 (3.15) minimises the same sum of squares with a Gauss-Newton method for sums of squares
// [NAG 84]; Levenberg-Marquardt is Gauss-Newton with a trust-region safeguard (lambda -> 0 near the
// solution, so the final iterations are Gauss-Newton steps).
//
// The problem supplies residuals and an analytic Jacobian; the iteration and its stopping rule are
// the library's one Levenberg-Marquardt driver (util/levenberg_marquardt.h) with a dense linear
// system. The camera calibration runs the same driver on a structured system (calib/), which
// eliminates the per-view poses by a Schur complement; this one is for robot identification and
// other small dense problems.
// Why not Ceres: see docs/math.md (measured in bench/calibration_benchmark.cc).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct LeastSquaresOptions {
  int max_iterations = 100;
  // Stop when the relative decrease of C2 in a successful step is below this.
  double function_tolerance = 1e-14;
  // Stop when |dx| <= parameter_tolerance * (|x| + parameter_tolerance).
  double parameter_tolerance = 1e-12;
  // Stop when max |J^T r| <= gradient_tolerance.
  double gradient_tolerance = 1e-14;
  double initial_lambda = 1e-4;  // Marquardt damping: J^T J + lambda diag(J^T J)
  bool compute_covariance = true;
  // Called once per iteration with (iteration, max_iterations).
  ProgressCallback progress;

  bool IsValid(std::string* why = nullptr) const;
};

// Fills residuals (size m) and, when jacobian is non-null, the m x n Jacobian dr/dx at x.
// Returns false when x is outside the domain (e.g. a point behind the camera): the step is rejected.
using ResidualFunction =
    std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian)>;
// x <- x (+) dx. Default: x += dx.
using PlusFunction = std::function<void(const Eigen::VectorXd& dx, Eigen::VectorXd* x)>;

struct LeastSquaresSummary : ResultStatus {
  int iterations = 0;
  double initial_c2 = 0.0;  // |r|^2 at the start
  double final_c2 = 0.0;    // |r|^2 at the solution
  int num_residuals = 0;
  int num_parameters = 0;
  // (J^T J)^-1 at the solution (unscaled). Multiply by sigma^2 = C2 / (m - n) for the covariance
  // of x with the noise level estimated from the residuals. Empty when not computed or when J is
  // rank deficient.
  Eigen::MatrixXd inverse_normal_matrix;
  // Singular values of J at the solution, descending (observability / conditioning).
  Eigen::VectorXd singular_values;
  int rank = 0;  // numerical rank of J (relative threshold 1e-10)

  bool IsSolutionUsable() const { return status == Status::kOk; }
};

LeastSquaresSummary SolveLeastSquares(const ResidualFunction& residuals, Eigen::VectorXd* x,
                                      const LeastSquaresOptions& options = {},
                                      const PlusFunction& plus = nullptr);

}  // namespace eyeinhand
