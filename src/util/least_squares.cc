#include "eyeinhand/util/least_squares.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "eyeinhand/util/error.h"
#include "eyeinhand/util/levenberg_marquardt.h"

namespace eyeinhand {

bool LeastSquaresOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0) || !(parameter_tolerance >= 0.0) || !(gradient_tolerance >= 0.0))
    return fail("tolerances must be >= 0");
  if (!(initial_lambda > 0.0)) return fail("initial_lambda must be > 0");
  return true;
}

namespace {

// The dense linear system for the driver (util/levenberg_marquardt.h): J^T J formed and factored.
struct DenseProblem {
  struct State {
    Eigen::VectorXd x;
  };
  struct Linearization {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    Eigen::MatrixXd JtJ;
    Eigen::VectorXd g;  // J^T r
    double c2 = 0.0;
  };
  using Step = Eigen::VectorXd;

  const ResidualFunction& f;
  const PlusFunction& plus;
  double parameter_tolerance = 0.0;
  mutable double mean_diag = -1.0;  // mean of diag(J^T J) at the start (damping floor)

  bool Linearize(const State& s, Linearization* lin) const {
    if (!f(s.x, &lin->r, &lin->J) || !lin->r.allFinite() || !lin->J.allFinite()) return false;
    lin->JtJ = lin->J.transpose() * lin->J;
    lin->g = lin->J.transpose() * lin->r;
    lin->c2 = lin->r.squaredNorm();
    if (mean_diag < 0.0)
      mean_diag = lin->JtJ.rows() > 0 ? std::max(lin->JtJ.diagonal().mean(), 1e-300) : 1.0;
    return true;
  }
  double C2(const Linearization& lin) const { return lin.c2; }
  double GradientMaxNorm(const Linearization& lin) const {
    return lin.g.size() > 0 ? lin.g.lpNorm<Eigen::Infinity>() : 0.0;
  }
  // Marquardt: J^T J + lambda diag(J^T J), the diagonal floored at 1e-12 of its starting mean.
  bool Solve(const Linearization& lin, double lambda, Step* dx) const {
    Eigen::MatrixXd A = lin.JtJ;
    A.diagonal() += lambda * lin.JtJ.diagonal().cwiseMax(1e-12 * mean_diag);
    *dx = Eigen::LDLT<Eigen::MatrixXd>(A).solve(-lin.g);
    return dx->allFinite();
  }
  double PredictedDecrease(const Linearization& lin, const Step& dx) const {
    return -(2.0 * lin.g.dot(dx) + dx.dot(lin.JtJ * dx));
  }
  // |dx| / (|x| + parameter_tolerance): the step test |dx| <= tol (|x| + tol).
  double Apply(const State& from, const Step& dx, State* to) const {
    to->x = from.x;
    if (plus)
      plus(dx, &to->x);
    else
      to->x += dx;
    return dx.norm() / (from.x.norm() + parameter_tolerance);
  }
  bool AcceptWithoutDerivatives(const State& s, Linearization* lin) const {
    Eigen::VectorXd r;
    if (!f(s.x, &r, nullptr) || !r.allFinite() || !(r.squaredNorm() <= lin->c2)) return false;
    lin->r.swap(r);
    lin->c2 = lin->r.squaredNorm();
    return true;
  }
};

}  // namespace

LeastSquaresSummary SolveLeastSquares(const ResidualFunction& f, Eigen::VectorXd* x,
                                      const LeastSquaresOptions& options, const PlusFunction& plus) {
  EYEINHAND_CHECK(x != nullptr, "x must not be null");
  LeastSquaresSummary summary;
  std::string why;
  if (!options.IsValid(&why)) {
    summary.status = Status::kInvalidInput;
    summary.message = "options: " + why;
    return summary;
  }
  summary.status = Status::kNoConvergence;
  const int n = static_cast<int>(x->size());
  summary.num_parameters = n;

  const DenseProblem problem{f, plus, options.parameter_tolerance};
  LevenbergMarquardtOptions lm;
  lm.max_iterations = options.max_iterations;
  lm.function_tolerance = options.function_tolerance;
  lm.parameter_tolerance = options.parameter_tolerance;
  lm.gradient_tolerance = options.gradient_tolerance;
  lm.initial_lambda = options.initial_lambda;
  lm.progress = options.progress;
  DenseProblem::State state{*x};
  DenseProblem::Linearization lin;
  const LevenbergMarquardtOutcome outcome = RunLevenbergMarquardt(problem, &state, &lin, lm);
  if (outcome.start_invalid) {
    summary.status = Status::kInvalidInput;
    summary.message = "the residuals are not defined at the initial estimate";
    return summary;
  }
  *x = state.x;
  summary.num_residuals = static_cast<int>(lin.r.size());
  const bool converged = outcome.status == Status::kOk;
  const std::string& reason = outcome.message;
  const int it = outcome.iterations;
  summary.iterations = it;
  summary.initial_c2 = outcome.initial_c2;
  summary.final_c2 = lin.c2;
  const Eigen::MatrixXd& J = lin.J;

  // Conditioning and covariance at the solution.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, options.compute_covariance ? Eigen::ComputeThinV : 0);
  summary.singular_values = svd.singularValues();
  const double smax = n > 0 && summary.singular_values.size() > 0 ? summary.singular_values(0) : 0.0;
  summary.rank = 0;
  for (int i = 0; i < summary.singular_values.size(); ++i)
    if (summary.singular_values(i) > 1e-10 * smax) ++summary.rank;
  if (options.compute_covariance && summary.rank == n && n > 0) {
    const Eigen::MatrixXd& V = svd.matrixV();
    const Eigen::VectorXd inv_s2 = summary.singular_values.array().square().inverse();
    summary.inverse_normal_matrix = V * inv_s2.asDiagonal() * V.transpose();
  }

  std::ostringstream msg;
  if (summary.rank < n) {
    summary.status = Status::kDegenerate;
    msg << "the Jacobian has rank " << summary.rank << " < " << n
        << " parameters: some parameters are not determined by the data";
  } else if (converged) {
    summary.status = Status::kOk;
    msg << "converged after " << it << " iterations (" << reason << ")";
  } else {
    summary.status = Status::kNoConvergence;
    msg << "no convergence after " << it << " iterations";
  }
  summary.message = msg.str();
  return summary;
}

}  // namespace eyeinhand
