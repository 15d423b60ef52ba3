#include "eyeinhand/util/least_squares.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "eyeinhand/util/error.h"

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

LeastSquaresSummary SolveLeastSquares(const ResidualFunction& f, Eigen::VectorXd* x,
                                      const LeastSquaresOptions& options, const PlusFunction& plus) {
  EYEINHAND_CHECK(x != nullptr, "x must not be null");
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  LeastSquaresSummary summary;
  const int n = static_cast<int>(x->size());
  summary.num_parameters = n;

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!f(*x, &r, &J) || !r.allFinite() || !J.allFinite()) {
    summary.status = Status::kInvalidInput;
    summary.message = "the residuals are not defined at the initial estimate";
    return summary;
  }
  const int m = static_cast<int>(r.size());
  summary.num_residuals = m;
  double c2 = r.squaredNorm();
  summary.initial_c2 = c2;

  auto apply = [&](const Eigen::VectorXd& dx, const Eigen::VectorXd& from) {
    Eigen::VectorXd out = from;
    if (plus)
      plus(dx, &out);
    else
      out += dx;
    return out;
  };

  Eigen::MatrixXd JtJ = J.transpose() * J;
  Eigen::VectorXd g = J.transpose() * r;
  const double mean_diag = n > 0 ? std::max(JtJ.diagonal().mean(), 1e-300) : 1.0;
  double lambda = options.initial_lambda;  // dimensionless: scales diag(J^T J) (Marquardt)
  double nu = 2.0;
  bool converged = n == 0 || g.lpNorm<Eigen::Infinity>() <= options.gradient_tolerance;
  std::string reason = converged ? "gradient below tolerance" : "";
  Eigen::VectorXd r_new;
  Eigen::MatrixXd J_new;
  int it = 0;
  for (; it < options.max_iterations && !converged; ++it) {
    Eigen::MatrixXd A = JtJ;
    A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12 * mean_diag);
    Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    const Eigen::VectorXd dx = ldlt.solve(-g);
    if (!dx.allFinite()) {
      lambda *= nu;
      nu *= 2.0;
      continue;
    }
    const Eigen::VectorXd x_new = apply(dx, *x);
    const bool valid = f(x_new, &r_new, &J_new) && r_new.allFinite() && J_new.allFinite();
    const double c2_new = valid ? r_new.squaredNorm() : INFINITY;
    // Gain ratio: actual / predicted decrease of C2.
    const double predicted = -(2.0 * g.dot(dx) + dx.dot(JtJ * dx));
    if (valid && c2_new < c2) {
      const double rho = predicted > 0.0 ? (c2 - c2_new) / predicted : 1.0;
      const double rel_decrease = (c2 - c2_new) / std::max(c2, 1e-300);
      *x = x_new;
      r.swap(r_new);
      J.swap(J_new);
      c2 = c2_new;
      JtJ = J.transpose() * J;
      g = J.transpose() * r;
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (rel_decrease <= options.function_tolerance) {
        converged = true;
        reason = "relative decrease of C2 below tolerance";
      } else if (dx.norm() <= options.parameter_tolerance * (x->norm() + options.parameter_tolerance)) {
        converged = true;
        reason = "step below tolerance";
      } else if (g.lpNorm<Eigen::Infinity>() <= options.gradient_tolerance) {
        converged = true;
        reason = "gradient below tolerance";
      }
    } else {
      if (dx.norm() <= options.parameter_tolerance * (x->norm() + options.parameter_tolerance)) {
        converged = true;  // no further progress possible at machine precision
        reason = "step below tolerance";
        break;
      }
      lambda *= nu;
      nu *= 2.0;
      if (!std::isfinite(lambda) || lambda > 1e30) {
        converged = c2 == 0.0;
        reason = "no further decrease possible";
        break;
      }
    }
  }
  summary.iterations = it;
  summary.final_c2 = c2;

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
