// A response-surface search for the zero of a smooth vector response observed with noise.
//
// The response r(x) (a vector of any length, e.g. the stacked image discrepancies of a pair of
// robot configurations) depends on 1 or 2 search variables x and vanishes, up to a small residual,
// at the wanted x*. Each evaluation may average several noisy observations ("images"). The search
//   1. (1-D) scans a bracket coarsely on |r|^2, moving the bracket when the minimum is at its edge;
//   2. samples r on a small design around the current estimate (1-D: `samples_per_window` points;
//      2-D: a 3x3 grid along the principal axes of the fitted slope matrix), each design axis
//      spread so that its edge moves r by `design_displacement`, fits an affine (else quadratic)
//      model of every component of r by weighted least squares, and takes the minimiser of
//      |r_model|^2 (Gauss-Newton on the model) as the next centre;
//   3. repeats until the step is noise (or below `tolerance`) and the pooled sd reaches `target_sd`,
//      choosing the observations per evaluation from the noise the fits measure.
// The covariance of the result comes from the fit by the delta method (noise from the residuals).
// The joint-zero procedures of RR-0994 ch. 2 (joint_zeros.h) drive it; it knows nothing of robots.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct SearchOptions {
  double half_range = 0.0872664626;  // initial bracket around the start: +-5 deg (x units)
  int coarse_samples = 11;           // samples of the initial scan
  int samples_per_window = 7;        // configurations of each 1-D design (>= 4: quadratic fit + residual)
  double tolerance = 1e-9;           // x units: converged when a step is below (noise-free case)
  int max_refinements = 8;           // designs (fits) per search, including recentring ones
  int max_shifts = 4;                // bracket moves when the minimum sits at its edge
  bool IsValid(std::string* why = nullptr) const;
};

struct ResponseSurfaceOptions {
  SearchOptions search;
  // Observations averaged per evaluation: 0 = automatic (1 for the first design, then what reaches
  // target_sd for the noise the fits measure, at most max_images_per_sample).
  int images_per_sample = 0;
  int max_images_per_sample = 32;
  double target_sd = 5e-5;          // x units: stop refining when the pooled sd is below
  double design_displacement = 3.0;  // response change at the edge of each design axis (r units)
  double upstream_step = 1e-2;       // +- step of the upstream parameters for their gains
  // Configurations one evaluation visits (cost accounting: 2 for a pair of robot configurations).
  int configurations_per_evaluation = 1;
};

// One evaluation: r at x with `images` observations averaged; `upstream` offsets the parameters the
// response depends on besides x (empty: none).
struct Response {
  bool ok = false;
  std::string message;  // why not ok
  Eigen::VectorXd r;
};
using ResponseFunction = std::function<Response(const Eigen::VectorXd& x, const Eigen::VectorXd& upstream, int images)>;

struct SearchCost {
  int moves = 0;   // configurations visited
  int images = 0;  // observations taken
};

struct SurfaceSample {
  Eigen::VectorXd x, r;
  double weight = 1.0;  // observations averaged: the variance of r is sigma1^2 / weight
  int design = -1;      // -1: coarse scan
};

struct ModelFit {
  bool ok = false;
  std::string why;
  Eigen::VectorXd x;    // minimiser of |r_model|^2 (search variables)
  Eigen::VectorXd s;    // the same in design coordinates
  Eigen::MatrixXd cov;  // of x, this fit's noise
  Eigen::MatrixXd J;    // d r_model / d x at x
  Eigen::VectorXd r;    // r_model at x
  double sigma1 = 0.0;  // sd of one component of r at weight 1 (from the residuals)
  bool inside = true;   // the minimiser lies within the design (|s|_inf <= 1.5)
  int used = 0;
  bool quadratic = false;
  // Per design axis: |slope of r| over the norm its noise alone would give (~1 without a slope).
  Eigen::VectorXd slope_snr;
};

// Weighted least-squares fit of the samples `use` selects by an affine or quadratic model in design
// coordinates s = T^-1 (x - centre); minimiser of |r_model|^2 and its covariance (delta method).
ModelFit FitModel(const std::vector<SurfaceSample>& samples, const Eigen::VectorXd& centre, const Eigen::MatrixXd& T,
                  const std::function<bool(const SurfaceSample&)>& use, bool quadratic);

struct SurfaceSearchResult : ResultStatus {
  ModelFit fit;
  int designs = 0;
  int images_per_configuration = 1;  // observations per evaluation of the last design
};

class ResponseSurfaceSearch {
 public:
  // `probe_noise`: sd of one component of r from one observation, measured beforehand (0: unknown).
  // f and cost must outlive the search (o is copied).
  ResponseSurfaceSearch(const ResponseFunction& f, const ResponseSurfaceOptions& o, SearchCost* cost,
                        double probe_noise);

  // The fit's residuals exceed what the probed noise explains: the model does not hold.
  bool Misfits(const ModelFit& fit) const;
  // Affine model, the quadratic one when the affine misfits (*misfit when both do).
  ModelFit Fit(const Eigen::VectorXd& centre, const Eigen::MatrixXd& T,
               const std::function<bool(const SurfaceSample&)>& use, bool* misfit);
  // One evaluation at x kept as a sample of `design` (-1: coarse scan); false on failure().
  bool Eval(const Eigen::VectorXd& x, int images, int design, Eigen::VectorXd* r = nullptr);
  const std::string& failure() const { return failure_; }
  std::vector<SurfaceSample>& samples() { return samples_; }
  int NextImages(int current, double variance) const;
  static std::string Describe(const Eigen::VectorXd& x);

  // Bracketed 1-D search around `center` (+-half_range), at most `max_designs` designs; `to_target`:
  // refine until the pooled sd reaches target_sd.
  SurfaceSearchResult Search1D(double center, double half_range, int max_designs, bool to_target);
  // 2-D designs from m with the slope matrix J known so far.
  SurfaceSearchResult Search2D(const Eigen::Vector2d& m, const Eigen::MatrixXd& J, int images, double tolerance);
  // The design loop shared by both (response_surface.cc).
  SurfaceSearchResult Designs(Eigen::VectorXd m, Eigen::MatrixXd T, int max_designs, bool to_target, int images,
                              double tolerance, double hmax,
                              const std::function<std::vector<Eigen::VectorXd>(int)>& points,
                              const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& frame,
                              const Eigen::MatrixXd& initial_slopes = Eigen::MatrixXd());
  // d x / d upstream by central differences of r at the fit (+-upstream_step each).
  Eigen::MatrixXd UpstreamGain(const ModelFit& fit, int num_upstream, int images, bool* ok);

 private:
  SurfaceSearchResult& Fail(SurfaceSearchResult& out, Status status);

  const ResponseFunction& f_;
  const ResponseSurfaceOptions o_;
  SearchCost* counter_;
  double probe_noise_;
  double design_step_;
  std::vector<SurfaceSample> samples_;
  std::string failure_;
  int next_design_ = 0;
};

}  // namespace eyeinhand
