#include "eyeinhand/util/least_squares.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// y = a exp(b t) + c, sampled without noise: exact recovery from a distant start, with parameters
// of very different scales (a ~ 1e-6, c ~ 1e3), which a correctly scaled damping must handle.
TEST(SolveLeastSquares, ExactRecoveryWithBadlyScaledParameters) {
  const Eigen::Vector3d truth(2e-6, 0.7, 1500.0);
  std::vector<double> t;
  for (int i = 0; i < 40; ++i) t.push_back(0.5 * i);
  auto model = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    r->resize(t.size());
    if (J) J->resize(t.size(), 3);
    for (size_t i = 0; i < t.size(); ++i) {
      const double e = std::exp(x(1) * t[i]);
      const double y = truth(0) * std::exp(truth(1) * t[i]) + truth(2);
      (*r)(i) = x(0) * e + x(2) - y;
      if (J) J->row(i) << e, x(0) * t[i] * e, 1.0;
    }
    return true;
  };
  Eigen::VectorXd x(3);
  x << 1e-6, 0.65, 1000.0;
  const LeastSquaresSummary s = SolveLeastSquares(model, &x);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_NEAR(x(0), truth(0), 1e-9 * truth(0));
  EXPECT_NEAR(x(1), truth(1), 1e-9);
  EXPECT_NEAR(x(2), truth(2), 1e-6);
  EXPECT_EQ(s.rank, 3);
}

// Linear regression: the covariance sigma^2 (J^T J)^-1 is exact, check it against the closed form
// and the spread of the estimates over noise draws.
TEST(SolveLeastSquares, CovarianceOfALinearModelMatchesMonteCarlo) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  const int m = 30, trials = 2000;
  double sum = 0, sum2 = 0, reported = 0;
  for (int k = 0; k < trials; ++k) {
    Eigen::VectorXd y(m);
    for (int i = 0; i < m; ++i) y(i) = 1.0 + 2.0 * i + noise(rng);
    auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
      r->resize(m);
      if (J) J->resize(m, 2);
      for (int i = 0; i < m; ++i) {
        (*r)(i) = x(0) + x(1) * i - y(i);
        if (J) J->row(i) << 1.0, double(i);
      }
      return true;
    };
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
    const LeastSquaresSummary s = SolveLeastSquares(f, &x);
    ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
    sum += x(1);
    sum2 += x(1) * x(1);
    reported += std::sqrt(s.final_c2 / (m - 2) * s.inverse_normal_matrix(1, 1)) / trials;
  }
  const double mean = sum / trials, sd = std::sqrt(sum2 / trials - mean * mean);
  const double expected = 0.1 / std::sqrt(m * (m * m - 1) / 12.0);  // sigma / sqrt(sum (i - mean)^2)
  EXPECT_NEAR(sd / expected, 1.0, 0.08);  // 2000 trials: 1.6% standard error
  EXPECT_NEAR(reported / expected, 1.0, 0.03);
  EXPECT_NEAR(mean, 2.0, 4 * expected / std::sqrt(trials));
}

TEST(SolveLeastSquares, RankDeficiencyAndDomainErrors) {
  // r = (x0 + x1 - 1, 2 x0 + 2 x1 - 2): only x0 + x1 is determined.
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    r->resize(2);
    (*r) << x(0) + x(1) - 1.0, 2 * x(0) + 2 * x(1) - 2.0;
    if (J) {
      J->resize(2, 2);
      *J << 1, 1, 2, 2;
    }
    return true;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  const LeastSquaresSummary s = SolveLeastSquares(f, &x);
  EXPECT_EQ(s.status, Status::kDegenerate);
  EXPECT_EQ(s.rank, 1);
  EXPECT_NE(s.message.find("rank 1"), std::string::npos) << s.message;

  auto undefined = [](const Eigen::VectorXd&, Eigen::VectorXd*, Eigen::MatrixXd*) { return false; };
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(SolveLeastSquares(undefined, &y).status, Status::kInvalidInput);

  LeastSquaresOptions bad;
  bad.initial_lambda = 0.0;
  const Eigen::VectorXd x_before = x;
  const LeastSquaresSummary invalid = SolveLeastSquares(f, &x, bad);
  EXPECT_EQ(invalid.status, Status::kInvalidInput);
  EXPECT_NE(invalid.message.find("initial_lambda"), std::string::npos) << invalid.message;
  EXPECT_EQ(x, x_before);  // nothing solved
}

// Rosenbrock's valley, r = (10 (x1 - x0^2), 1 - x0), from (-1.2, 1): Levenberg-Marquardt needs
// many iterations. The progress callback is called once per iteration with (iteration,
// max_iterations); a limit below what the problem needs stops it without convergence.
TEST(SolveLeastSquares, ProgressOncePerIterationAndTheIterationLimit) {
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    r->resize(2);
    (*r) << 10.0 * (x(1) - x(0) * x(0)), 1.0 - x(0);
    if (J) {
      J->resize(2, 2);
      *J << -20.0 * x(0), 10.0, -1.0, 0.0;
    }
    return true;
  };
  std::vector<std::pair<long, long>> calls;
  LeastSquaresOptions options;
  options.progress = [&](long done, long total) { calls.emplace_back(done, total); };
  Eigen::VectorXd x(2);
  x << -1.2, 1.0;
  const LeastSquaresSummary s = SolveLeastSquares(f, &x, options);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_NEAR(x(0), 1.0, 1e-10);
  EXPECT_NEAR(x(1), 1.0, 1e-10);
  ASSERT_GT(s.iterations, 5);
  ASSERT_EQ(static_cast<int>(calls.size()), s.iterations);
  for (int i = 0; i < s.iterations; ++i) {
    EXPECT_EQ(calls[i].first, i + 1);
    EXPECT_EQ(calls[i].second, options.max_iterations);
  }

  calls.clear();
  options.max_iterations = 3;
  x << -1.2, 1.0;
  const LeastSquaresSummary limited = SolveLeastSquares(f, &x, options);
  EXPECT_EQ(limited.status, Status::kNoConvergence);
  EXPECT_EQ(limited.iterations, 3);
  EXPECT_EQ(calls.size(), 3u);
  EXPECT_NE(limited.message.find("no convergence after 3 iterations"), std::string::npos)
      << limited.message;
  EXPECT_LE(limited.final_c2, limited.initial_c2);  // (a step is taken only when C2 decreases)
}

}  // namespace
}  // namespace eyeinhand
