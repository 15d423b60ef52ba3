// The one Levenberg-Marquardt driver of the library: the iteration, the damping update and the
// stopping rule, with the linear system left to the problem.
//
// RR-0994 (3.15) minimises a sum of squares C2 with a Gauss-Newton method [NAG 84];
// Levenberg-Marquardt is Gauss-Newton with a trust-region safeguard: each iteration solves the
// damped normal equations (H + lambda D) dx = -g, with H = J^T J, g = J^T r and D a diagonal
// scaling (Marquardt: D = diag H), and takes the step when C2 decreases. lambda follows the gain
// ratio rho = (actual decrease) / (predicted decrease) (Nielsen's update, lambda -> 0 near the
// solution, so the last iterations are Gauss-Newton steps).
//
// The problem owns the state, its linearisation and the linear system, so a dense problem
// (util/least_squares.h: J^T J formed and factored) and a structured one (calib: the poses
// eliminated by a Schur complement) share this loop. A Problem provides
//
//   using State; using Linearization; using Step;
//   bool Linearize(const State&, Linearization*) const;   // false: outside the domain
//   double C2(const Linearization&) const;
//   double GradientMaxNorm(const Linearization&) const;   // max |g|
//   bool Solve(const Linearization&, double lambda, Step*) const;   // false: singular
//   // Decrease of C2 predicted by the undamped quadratic model: -(2 g^T dx + dx^T H dx).
//   double PredictedDecrease(const Linearization&, const Step&) const;
//   // *to = from (+) step; returns the relative size of the step (the problem's norm).
//   double Apply(const State& from, const Step&, State* to) const;
//   // C2 only at `state`: when defined and <= C2(*lin), stores it in *lin (the derivatives stay
//   // those of the previous state) and returns true.
//   bool AcceptWithoutDerivatives(const State& state, Linearization* lin) const;
//
// Stopping rule (the same for every problem):
//   - converged when the predicted decrease of a step is <= function_tolerance C2 or the step is
//     <= parameter_tolerance: that step is the last one, taken after evaluating C2 alone;
//   - converged after a successful step whose relative decrease of C2 is <= function_tolerance,
//     whose relative size is <= parameter_tolerance, that reaches C2 <= zero_c2, or after which
//     max |g| <= gradient_tolerance (gradient_tolerance > 0 only);
//   - converged when a rejected step is <= parameter_tolerance (no smaller step can decrease C2
//     at machine precision);
//   - not converged when lambda exceeds 1e16 (no decrease possible) or after max_iterations.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct LevenbergMarquardtOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-14;   // relative decrease of C2 (see the stopping rule)
  double parameter_tolerance = 1e-12;  // relative step size, in the problem's norm
  double gradient_tolerance = 0.0;     // max |J^T r|; 0: not used
  double zero_c2 = 0.0;                // C2 at or below this: an exact fit, stop
  double initial_lambda = 1e-4;        // dimensionless (it scales the problem's diagonal D)
  double min_lambda = 0.0;             // floor of lambda after a successful step
  // A decrease-rule stop taken with lambda above min_lambda is first confirmed: if the step at
  // min_lambda still predicts more than the tolerance, lambda drops to min_lambda and the iteration
  // goes on (once per accepted state; a damped step can be short from the damping alone).
  bool confirm_stop = false;
  // Called once per iteration with (iteration, max_iterations), from the calling thread.
  ProgressCallback progress;

  bool IsValid(std::string* why = nullptr) const {
    auto fail = [&](const char* reason) {
      if (why) *why = reason;
      return false;
    };
    if (max_iterations < 0) return fail("max_iterations must be >= 0");
    if (!(function_tolerance >= 0.0) || !(parameter_tolerance >= 0.0) ||
        !(gradient_tolerance >= 0.0) || !(zero_c2 >= 0.0))
      return fail("tolerances must be >= 0");
    if (!(initial_lambda > 0.0)) return fail("initial_lambda must be > 0");
    if (!(min_lambda >= 0.0)) return fail("min_lambda must be >= 0");
    return true;
  }
};

struct LevenbergMarquardtOutcome : ResultStatus {
  // kOk: converged; kNoConvergence: stopped by max_iterations or lambda; kDegenerate: the
  // problem is not defined at the start (start_invalid). message: the rule that stopped it, also
  // when it converged.
  int iterations = 0;
  double initial_c2 = 0.0;  // C2 at the start
  bool start_invalid = false;
};

// Runs Levenberg-Marquardt from *state; *state and *lin end at the solution (lin may be one
// negligible step old, see AcceptWithoutDerivatives). options must be valid.
template <typename Problem>
LevenbergMarquardtOutcome RunLevenbergMarquardt(const Problem& problem, typename Problem::State* state,
                                                typename Problem::Linearization* lin,
                                                const LevenbergMarquardtOptions& options) {
  LevenbergMarquardtOutcome out;
  out.status = Status::kNoConvergence;
  if (!problem.Linearize(*state, lin)) {
    out.status = Status::kDegenerate;
    out.start_invalid = true;
    out.message = "the problem is not defined at the initial estimate";
    return out;
  }
  out.initial_c2 = problem.C2(*lin);
  const double ftol = options.function_tolerance, ptol = options.parameter_tolerance;
  auto small_gradient = [&](const typename Problem::Linearization& l) {
    return options.gradient_tolerance > 0.0 && problem.GradientMaxNorm(l) <= options.gradient_tolerance;
  };
  typename Problem::State trial = *state;
  typename Problem::Linearization trial_lin;
  typename Problem::Step step;
  double lambda = options.initial_lambda, nu = 2.0;
  bool converged = false;
  bool confirmed = false;  // the stop was confirmed at this state (confirm_stop)
  // Whether a stop of the decrease rules at the current state is premature (see confirm_stop).
  auto premature = [&]() {
    if (!options.confirm_stop || confirmed || !(lambda > options.min_lambda)) return false;
    confirmed = true;
    typename Problem::Step undamped;
    if (!problem.Solve(*lin, options.min_lambda, &undamped) ||
        !(problem.PredictedDecrease(*lin, undamped) > ftol * problem.C2(*lin)))
      return false;
    lambda = options.min_lambda;
    nu = 2.0;
    return true;
  };
  if (problem.C2(*lin) <= options.zero_c2) {
    converged = true;
    out.message = "C2 is zero";
  } else if (small_gradient(*lin)) {
    converged = true;
    out.message = "gradient below tolerance";
  }
  // One iteration; returns 0 to go on, 1 to stop counting this iteration, 2 to stop without.
  auto iterate = [&]() -> int {
    if (!problem.Solve(*lin, lambda, &step)) {
      lambda = std::max(lambda * nu, 1e-8);
      nu *= 2.0;
      if (lambda > 1e16) {
        out.message = "the damped normal equations stay singular";
        return 2;
      }
      return 0;
    }
    const double c2 = problem.C2(*lin);
    const double rel_step = problem.Apply(*state, step, &trial);
    const double predicted = problem.PredictedDecrease(*lin, step);
    if (predicted >= 0.0 && (predicted <= ftol * c2 || rel_step <= ptol)) {
      if (predicted <= ftol * c2 && premature()) return 0;
      // Last step: the model predicts a decrease below the tolerance, so it is taken after
      // checking C2 alone (no new derivatives).
      if (problem.AcceptWithoutDerivatives(trial, lin)) std::swap(*state, trial);
      converged = true;
      out.message = predicted <= ftol * c2 ? "predicted decrease of C2 below tolerance"
                                          : "step below tolerance";
      return 1;
    }
    const bool valid = problem.Linearize(trial, &trial_lin);
    const double c2_new = valid ? problem.C2(trial_lin) : 0.0;
    if (valid && c2_new < c2) {
      const double rho = predicted > 0.0 ? (c2 - c2_new) / predicted : 1.0;
      const double rel_decrease = (c2 - c2_new) / c2;
      std::swap(*state, trial);
      std::swap(*lin, trial_lin);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      lambda = std::max(lambda, options.min_lambda);
      nu = 2.0;
      confirmed = false;
      if (rel_decrease <= ftol && !premature()) {
        converged = true;
        out.message = "relative decrease of C2 below tolerance";
      } else if (rel_step <= ptol) {
        converged = true;
        out.message = "step below tolerance";
      } else if (c2_new <= options.zero_c2) {
        converged = true;
        out.message = "C2 is zero";
      } else if (small_gradient(*lin)) {
        converged = true;
        out.message = "gradient below tolerance";
      }
      return 0;
    }
    if (rel_step <= ptol) {
      converged = true;  // at machine precision: no smaller step can decrease C2
      out.message = "step below tolerance";
      return 1;
    }
    lambda *= nu;
    nu *= 2.0;
    if (!(lambda <= 1e16)) {
      converged = problem.C2(*lin) <= options.zero_c2;
      out.message = "no further decrease of C2 possible";
      return 2;
    }
    return 0;
  };
  int it = 0;
  while (it < options.max_iterations && !converged) {
    const int stop = iterate();
    if (stop != 2) ++it;
    if (options.progress) options.progress(std::max(1, it), options.max_iterations);
    if (stop != 0) break;
  }
  out.iterations = it;
  out.status = converged ? Status::kOk : Status::kNoConvergence;
  if (!converged && out.message.empty()) out.message = "iteration limit reached";
  return out;
}

}  // namespace eyeinhand
