#include "eyeinhand/robot/response_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

namespace eyeinhand {
namespace {

// A synthetic response of 8 components vanishing at x*: r(x) = A (x - x* - g u) + quadratic
// terms, plus Gaussian noise of sd `sigma` per component and observation (averaged over `images`).
struct Synthetic {
  Eigen::VectorXd x_star;
  Eigen::MatrixXd A;  // 8 x dim
  Eigen::MatrixXd g;  // dim x upstream: how the zero moves with the upstream offsets
  double curvature = 0.0;
  double sigma = 0.0;
  std::mt19937 rng{1};
  int evaluations = 0;

  Response operator()(const Eigen::VectorXd& x, const Eigen::VectorXd& upstream, int images) {
    ++evaluations;
    Eigen::VectorXd d = x - x_star;
    if (upstream.size() > 0) d -= g * upstream;
    Response out;
    out.r = A * d;
    for (int k = 0; k < out.r.size(); ++k) out.r[k] += curvature * (k % 3 - 1) * d.squaredNorm();
    std::normal_distribution<double> n(0.0, sigma / std::sqrt(static_cast<double>(images)));
    for (int k = 0; k < out.r.size(); ++k) out.r[k] += n(rng);
    out.ok = true;
    return out;
  }
};

// A bracketed 1-D search of f with the options o (the search is returned for the upstream gains).
struct Run {
  ResponseFunction fn;
  SearchCost cost;
  std::unique_ptr<ResponseSurfaceSearch> search;
  SurfaceSearchResult result;
};
std::unique_ptr<Run> Search1D(Synthetic& f, const ResponseSurfaceOptions& o, double probe_noise = 0.0) {
  auto run = std::make_unique<Run>();
  run->fn = [&f](const Eigen::VectorXd& x, const Eigen::VectorXd& u, int k) { return f(x, u, k); };
  run->search = std::make_unique<ResponseSurfaceSearch>(run->fn, o, &run->cost, probe_noise);
  run->result = run->search->Search1D(0.0, o.search.half_range, o.search.max_refinements, true);
  return run;
}

Synthetic Make1D(double x_star, double sigma, unsigned seed) {
  Synthetic s;
  s.x_star = Eigen::VectorXd::Constant(1, x_star);
  s.A.resize(8, 1);
  s.A << 120, -80, 60, 30, -150, 90, 10, -40;  // response units per x unit
  s.g = Eigen::MatrixXd::Constant(1, 1, 0.5);
  s.curvature = 200.0;
  s.sigma = sigma;
  s.rng.seed(seed);
  return s;
}

TEST(ResponseSurface, NoiseFree1DFindsTheZeroToTolerance) {
  Synthetic f = Make1D(0.031, 0.0, 1);
  const auto run = Search1D(f, ResponseSurfaceOptions{});
  ASSERT_EQ(run->result.status, Status::kOk) << run->result.message;
  EXPECT_NEAR(run->result.fit.x[0], 0.031, 1e-9);
  EXPECT_EQ(run->cost.moves, f.evaluations);  // one configuration per evaluation by default
}

TEST(ResponseSurface, ZeroOutsideTheFirstBracketIsFoundByMovingIt) {
  Synthetic f = Make1D(0.2, 0.0, 1);  // +-0.087 bracket around 0: two moves away
  ResponseSurfaceOptions o;
  const auto run = Search1D(f, o);
  ASSERT_EQ(run->result.status, Status::kOk) << run->result.message;
  EXPECT_NEAR(run->result.fit.x[0], 0.2, 1e-9);
  // Too few bracket moves: a status, not a wrong answer.
  o.search.max_shifts = 0;
  const auto short_run = Search1D(f, o);
  EXPECT_EQ(short_run->result.status, Status::kNoConvergence);
  EXPECT_NE(short_run->result.message.find("bracket"), std::string::npos);
}

// With noise the result's predicted sd must be honest: over 200 searches z = (x - x*) / sd has mean
// z^2 = 1 (chi-square with 1 degree of freedom: sd of the mean sqrt(2 / 200) = 0.1; the bounds are
// 4 of it), and no |z| beyond 4.5 (probability 7e-6 per trial).
TEST(ResponseSurface, NoisySearchPredictsItsSd) {
  double sum_z2 = 0.0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    Synthetic f = Make1D(0.01 * (t % 7) - 0.03, 0.5, 100 + t);
    ResponseSurfaceOptions o;
    o.target_sd = 2e-3;
    const auto run = Search1D(f, o, 0.5);
    const SurfaceSearchResult& r = run->result;
    ASSERT_EQ(r.status, Status::kOk) << r.message;
    const double sd = std::sqrt(r.fit.cov(0, 0));
    const double z = (r.fit.x[0] - f.x_star[0]) / sd;
    EXPECT_LT(std::abs(z), 4.5) << "trial " << t;
    sum_z2 += z * z;
  }
  EXPECT_GT(sum_z2 / trials, 0.6);
  EXPECT_LT(sum_z2 / trials, 1.4);
}

TEST(ResponseSurface, TwoDimensionalDesignsConverge) {
  Synthetic f;
  f.x_star = Eigen::Vector2d(0.02, -0.015);
  f.A.resize(8, 2);
  // Strongly anisotropic slopes (a flat direction, as (2.3) of RR-0994 has).
  f.A << 100, 1, -80, 2, 60, -1, 30, 0.5, -150, 1, 90, -2, 10, 0.3, -40, 1;
  f.curvature = 50.0;
  const ResponseFunction fn = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u, int k) { return f(x, u, k); };
  ResponseSurfaceOptions o;
  SearchCost cost;
  ResponseSurfaceSearch search(fn, o, &cost, 0.0);
  const SurfaceSearchResult r = search.Search2D(Eigen::Vector2d(0.0, 0.0), f.A, 1, 1e-10);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_LT((r.fit.x - f.x_star).norm(), 1e-8);
}

TEST(ResponseSurface, UpstreamGainIsTheZerosSensitivity) {
  Synthetic f = Make1D(0.01, 0.0, 1);
  const auto run = Search1D(f, ResponseSurfaceOptions{});
  ASSERT_EQ(run->result.status, Status::kOk);
  bool ok = false;
  const Eigen::MatrixXd gain = run->search->UpstreamGain(run->result.fit, 1, 1, &ok);
  ASSERT_TRUE(ok);
  // The zero moves by g = 0.5 per unit upstream; central differences over +-0.01 are exact for
  // the linear part, the curvature adds O(step^2 * curvature / slope).
  EXPECT_NEAR(gain(0, 0), 0.5, 1e-3);
}

TEST(ResponseSurface, OptionsAreChecked) {
  SearchOptions s;
  EXPECT_TRUE(s.IsValid());
  s.samples_per_window = 3;
  std::string why;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("samples_per_window"), std::string::npos);
}

}  // namespace
}  // namespace eyeinhand
