// Test helpers (header only, shipped so users can check their own models): central-difference
// Jacobians, to compare against the library's analytic ones.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace eyeinhand::testing {

// J(i, j) = d f_i / d x_j by central differences with step h_j = step * max(1, |x_j|).
template <typename F>
Eigen::MatrixXd NumericJacobian(F&& f, const Eigen::VectorXd& x, double step = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (int j = 0; j < x.size(); ++j) {
    const double h = step * std::max(1.0, std::abs(x(j)));
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

// max |a - b| / (1 + max |b|), a scale-aware distance for Jacobian checks.
inline double RelativeMaxError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

}  // namespace eyeinhand::testing
