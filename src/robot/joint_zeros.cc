#include "eyeinhand/robot/joint_zeros.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

bool SearchOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(half_range > 0.0) || !std::isfinite(half_range)) return fail("half_range must be positive");
  if (coarse_samples < 5) return fail("coarse_samples must be >= 5");
  if (samples_per_window < 4) return fail("samples_per_window must be >= 4 (quadratic fit and a residual)");
  if (!(tolerance > 0.0)) return fail("tolerance must be positive");
  if (max_refinements < 1 || max_shifts < 0) return fail("iteration bounds must be positive");
  return true;
}

bool JointZeroOptions::IsValid(std::string* why) const {
  if (!search.IsValid(why)) return false;
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  for (double d : {d_q5, d_q23, d_q4})
    if (!std::isfinite(d) || std::abs(std::sin(d / 2)) < 1e-3) return fail("each d must be finite and not a multiple of 2 pi");
  if (!(vertical_wrist_height_fraction > 0.1 && vertical_wrist_height_fraction < 1.0))
    return fail("vertical_wrist_height_fraction must be in (0.1, 1)");
  if (max_alternations < 1 || !(alternation_tolerance > 0.0))
    return fail("max_alternations and alternation_tolerance must be positive");
  if (images_per_configuration < 0 || images_per_configuration > 10000)
    return fail("images_per_configuration must be in [0, 10000] (0: automatic)");
  if (max_images_per_configuration < 1 || max_images_per_configuration > 10000)
    return fail("max_images_per_configuration must be in [1, 10000]");
  if (!(target_sd > 0.0) || !std::isfinite(target_sd)) return fail("target_sd must be positive");
  if (!(design_displacement_px > 0.0) || !std::isfinite(design_displacement_px))
    return fail("design_displacement_px must be positive");
  if (!(upstream_step > 0.0) || !(upstream_step < 0.1)) return fail("upstream_step must be in (0, 0.1) rad");
  return true;
}

PairDiscrepancy MeasurePair(CameraRobot& robot, const JointVector& qa, const JointVector& qb) {
  PairDiscrepancy d;
  const PairVector v = MeasurePairVector(robot, qa, qb, 1);
  if (!v.ok) {
    d.message = v.message;
    return d;
  }
  const int n = static_cast<int>(v.r.size() / 2);
  for (int k = 0; k < n; ++k) {
    const double e2 = v.r.segment<2>(2 * k).squaredNorm();
    d.sum_sq += e2;
    d.max_px = std::max(d.max_px, std::sqrt(e2));
  }
  d.rms_px = std::sqrt(d.sum_sq / n);
  d.ok = true;
  return d;
}

PairVector MeasurePairVector(CameraRobot& robot, const JointVector& qa, const JointVector& qb, int images) {
  EYEINHAND_CHECK(images >= 1, "images per configuration must be >= 1");
  PairVector out;
  std::vector<Eigen::Vector2d> mean[2];
  const JointVector* qs[2] = {&qa, &qb};
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < images; ++k) {
      const CameraObservation o = k == 0 ? robot.MoveAndObserve(*qs[side]) : robot.ObserveAgain(*qs[side]);
      if (!o.ok) {
        out.message = o.message;
        return out;
      }
      if (k == 0) {
        mean[side] = o.points;
      } else {
        if (o.points.size() != mean[side].size()) {
          out.message = "the number of observed points changed between images";
          return out;
        }
        for (size_t i = 0; i < o.points.size(); ++i) mean[side][i] += o.points[i];
      }
    }
    for (Eigen::Vector2d& p : mean[side]) p /= images;
  }
  if (mean[0].size() != mean[1].size() || mean[0].size() < 4) {
    out.message = "fewer than 4 points observed";
    return out;
  }
  out.r.resize(2 * static_cast<Eigen::Index>(mean[0].size()));
  for (size_t k = 0; k < mean[0].size(); ++k) out.r.segment<2>(2 * k) = mean[0][k] - mean[1][k];
  out.ok = true;
  return out;
}

namespace {

struct Counter {
  int moves = 0, images = 0;
};

// The signed discrepancy of a procedure's pair as a function of the searched readings x (1 or 2) and
// of offsets added to the upstream zeros it uses (empty: none), `images` images per configuration.
using SignedFunction = std::function<PairVector(const Eigen::VectorXd& x, const Eigen::VectorXd& upstream, int images)>;

struct Sample {
  Eigen::VectorXd x, r;
  double weight = 1.0;  // images per configuration: the variance of r is sigma1^2 / weight
  int design = -1;      // -1: coarse scan
};

// Affine or quadratic basis in design coordinates s (m = 1 or 2): 1, s_i[, s_i s_j (i <= j)].
int BasisSize(int m, bool quadratic) { return 1 + m + (quadratic ? m * (m + 1) / 2 : 0); }
Eigen::VectorXd Basis(const Eigen::VectorXd& s, bool quadratic) {
  const int m = static_cast<int>(s.size());
  Eigen::VectorXd b(BasisSize(m, quadratic));
  int k = 0;
  b[k++] = 1.0;
  for (int i = 0; i < m; ++i) b[k++] = s[i];
  if (quadratic)
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j) b[k++] = s[i] * s[j];
  return b;
}
Eigen::MatrixXd BasisJacobian(const Eigen::VectorXd& s, bool quadratic) {  // p x m
  const int m = static_cast<int>(s.size());
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(BasisSize(m, quadratic), m);
  int k = 1;
  for (int i = 0; i < m; ++i) d(k++, i) = 1.0;
  if (quadratic)
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j, ++k) {
        d(k, i) += s[j];
        d(k, j) += s[i];
      }
  return d;
}
// Second derivative of basis function k (constant for a quadratic basis).
Eigen::MatrixXd BasisHessian(int m, int k) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, m);
  int idx = 1 + m;
  for (int i = 0; i < m; ++i)
    for (int j = i; j < m; ++j, ++idx)
      if (idx == k) {
        h(i, j) += 1.0;
        h(j, i) += 1.0;
      }
  return h;
}

struct ModelFit {
  bool ok = false;
  std::string why;
  Eigen::VectorXd x;    // minimiser of |r_model|^2 (readings, radians)
  Eigen::VectorXd s;    // the same in design coordinates
  Eigen::MatrixXd cov;  // of x (radians^2), this fit's noise
  Eigen::MatrixXd J;    // d r_model / d x at x (pixels per radian)
  Eigen::VectorXd r;    // r_model at x (pixels)
  double sigma1 = 0.0;  // sd of one component of r at weight 1 (from the residuals)
  bool inside = true;   // the minimiser lies within the design (|s|_inf <= 1.5)
  int used = 0;
  bool quadratic = false;
  // Per design axis: |slope of r| over the norm its noise alone would give (~1 without a slope).
  Eigen::VectorXd slope_snr;
};

// Weighted least-squares fit of every component of r by a quadratic in s = T^-1 (x - centre), then
// Gauss-Newton on the model for the minimiser of |r|^2, and its covariance by the delta method
// (errors of the model's value and slope at the minimiser; the residual a defect leaves included).
ModelFit FitModel(const std::vector<Sample>& samples, const Eigen::VectorXd& centre, const Eigen::MatrixXd& T,
                  const std::function<bool(const Sample&)>& use, bool quadratic) {
  ModelFit f;
  f.quadratic = quadratic;
  const int m = static_cast<int>(centre.size());
  const int p = BasisSize(m, quadratic);
  const Eigen::MatrixXd Ti = T.inverse();
  std::vector<const Sample*> used;
  for (const Sample& s : samples)
    if (use(s)) used.push_back(&s);
  const int n = static_cast<int>(used.size());
  if (n < p + 1) {
    f.why = "too few samples for the model";
    return f;
  }
  const int q = static_cast<int>(used[0]->r.size());
  Eigen::MatrixXd phi(n, p), R(n, q);
  Eigen::VectorXd w(n);
  for (int j = 0; j < n; ++j) {
    phi.row(j) = Basis(Ti * (used[j]->x - centre), quadratic).transpose();
    R.row(j) = used[j]->r.transpose();
    w[j] = used[j]->weight;
  }
  const Eigen::MatrixXd sw_phi = w.cwiseSqrt().asDiagonal() * phi;
  Eigen::JacobiSVD<Eigen::MatrixXd> design_svd(sw_phi);
  const Eigen::VectorXd sv = design_svd.singularValues();
  if (!(sv[p - 1] > 1e-9 * sv[0])) {
    f.why = "degenerate design";
    return f;
  }
  const Eigen::MatrixXd G = (sw_phi.transpose() * sw_phi).inverse();  // p x p
  const Eigen::MatrixXd C = G * phi.transpose() * w.asDiagonal() * R;  // p x q
  const Eigen::MatrixXd res = R - phi * C;
  double ss = 0.0;
  for (int j = 0; j < n; ++j) ss += w[j] * res.row(j).squaredNorm();
  f.sigma1 = std::sqrt(ss / (static_cast<double>(q) * (n - p)));
  f.slope_snr.resize(m);
  for (int i = 0; i < m; ++i)
    f.slope_snr[i] = C.row(1 + i).norm() / std::max(1e-300, f.sigma1 * std::sqrt(q * G(1 + i, 1 + i)));
  // Gauss-Newton on the model, from the design centre; the step is bounded (trust region |s| <= 3).
  Eigen::VectorXd s = Eigen::VectorXd::Zero(m);
  Eigen::MatrixXd Jm;
  Eigen::VectorXd rm;
  for (int it = 0; it < 50; ++it) {
    rm = C.transpose() * Basis(s, quadratic);
    Jm = C.transpose() * BasisJacobian(s, quadratic);
    const Eigen::MatrixXd jtj = Jm.transpose() * Jm;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(jtj);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14 * ldlt.vectorD().maxCoeff())) {
      f.why = "the discrepancy has no slope along some direction";
      return f;
    }
    Eigen::VectorXd step = -ldlt.solve(Jm.transpose() * rm);
    const double big = step.lpNorm<Eigen::Infinity>();
    if (big > 1.0) step *= 1.0 / big;
    s += step;
    for (int i = 0; i < m; ++i) s[i] = std::clamp(s[i], -3.0, 3.0);
    if (step.norm() < 1e-14 * (1.0 + s.norm())) break;
  }
  rm = C.transpose() * Basis(s, quadratic);
  Jm = C.transpose() * BasisJacobian(s, quadratic);
  const Eigen::VectorXd phi_s = Basis(s, quadratic);
  const Eigen::MatrixXd D = BasisJacobian(s, quadratic);  // p x m
  Eigen::MatrixXd H = Jm.transpose() * Jm;
  for (int b = 1 + m; b < p; ++b) {
    const double weight = C.row(b).dot(rm);  // sum_k r_k * C(b, k)
    H += weight * BasisHessian(m, b);
  }
  Eigen::LDLT<Eigen::MatrixXd> hl(H);
  if (hl.info() != Eigen::Success || !(hl.vectorD().minCoeff() > 0.0)) hl.compute(Jm.transpose() * Jm);
  // Gradient g = Jm^T rm; its error from the coefficients' errors dC_k (column k, cov sigma1^2 G):
  // dg = sum_k (Jm_k phi^T + rm_k D^T) dC_k.
  Eigen::MatrixXd cov_g = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < q; ++k) {
    const Eigen::MatrixXd Mk = Jm.row(k).transpose() * phi_s.transpose() + rm[k] * D.transpose();  // m x p
    cov_g += Mk * G * Mk.transpose();
  }
  cov_g *= f.sigma1 * f.sigma1;
  const Eigen::MatrixXd Hinv = hl.solve(Eigen::MatrixXd::Identity(m, m));
  f.s = s;
  f.x = centre + T * s;
  f.cov = T * (Hinv * cov_g * Hinv.transpose()) * T.transpose();
  f.J = Jm * Ti;
  f.r = rm;
  f.inside = s.lpNorm<Eigen::Infinity>() <= 1.5;
  f.used = n;
  f.ok = f.x.allFinite() && f.cov.allFinite();
  if (!f.ok) f.why = "the fit is not finite";
  return f;
}

// Pixel noise sd per coordinate from `images` images at one configuration (one move): the scatter
// about the mean, pooled over the points. Tells the fits' model misfit from the noise.
bool ProbeNoise(CameraRobot& robot, const JointVector& q, int images, Counter* counter, double* sigma,
                std::string* why) {
  std::vector<std::vector<Eigen::Vector2d>> obs;
  for (int k = 0; k < images; ++k) {
    const CameraObservation o = k == 0 ? robot.MoveAndObserve(q) : robot.ObserveAgain(q);
    if (k == 0) ++counter->moves;
    ++counter->images;
    if (!o.ok || (k > 0 && o.points.size() != obs[0].size())) {
      *why = "noise probe: " + (o.ok ? std::string("the number of observed points changed") : o.message);
      return false;
    }
    obs.push_back(o.points);
  }
  double ss = 0.0;
  const size_t n = obs[0].size();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& o : obs) mean += o[i];
    mean /= images;
    for (const auto& o : obs) ss += (o[i] - mean).squaredNorm();
  }
  *sigma = std::sqrt(ss / (2.0 * n * (images - 1)));
  return true;
}

constexpr int kProbeImages = 4;

struct SignedSearchResult {
  Status status = Status::kNoConvergence;
  std::string message;
  ModelFit fit;
  int designs = 0;
  int images_per_configuration = 1;
};

class Searcher {
 public:
  Searcher(const SignedFunction& f, const JointZeroOptions& o, Counter* counter, double probe_noise_px)
      : f_(f), o_(o), counter_(counter), probe_noise_px_(probe_noise_px), design_px_(o.design_displacement_px) {}

  // The fit's residuals exceed what the probed noise explains (sd ratio > 2, i.e. variance ratio > 4,
  // beyond F's 99 % point for these degrees of freedom): the model does not hold over the design.
  // Noise-free: the residual must reach rounding level.
  bool Misfits(const ModelFit& fit) const { return fit.sigma1 > 2.0 * std::sqrt(2.0) * probe_noise_px_ + 1e-10; }

  // The affine model (the signed discrepancy is linear in the offsets near the zero: the smallest
  // variance at the design centre), the quadratic one when the affine misfits; when both misfit the
  // next designs shrink (*misfit true).
  ModelFit Fit(const Eigen::VectorXd& centre, const Eigen::MatrixXd& T, const std::function<bool(const Sample&)>& use,
               bool* misfit) {
    const ModelFit affine = FitModel(samples_, centre, T, use, false);
    *misfit = false;
    if (affine.ok && !Misfits(affine)) return affine;
    const ModelFit quadratic = FitModel(samples_, centre, T, use, true);
    if (quadratic.ok && !Misfits(quadratic)) return quadratic;
    *misfit = true;
    return quadratic.ok ? quadratic : affine;
  }

  // One pair at x with `images` images per configuration, kept as a sample of `design`.
  bool Eval(const Eigen::VectorXd& x, int images, int design, Eigen::VectorXd* r = nullptr) {
    const PairVector v = f_(x, Eigen::VectorXd(), images);
    counter_->moves += 2;
    counter_->images += 2 * images;
    if (!v.ok) {
      failure_ = "observation failed at (" + Describe(x) + ") rad: " + v.message;
      return false;
    }
    samples_.push_back({x, v.r, static_cast<double>(images), design});
    if (r) *r = v.r;
    return true;
  }
  const std::string& failure() const { return failure_; }
  std::vector<Sample>& samples() { return samples_; }

  int NextImages(int current, double variance) const {
    if (o_.images_per_configuration > 0) return o_.images_per_configuration;
    const double want = std::ceil(current * variance / (o_.target_sd * o_.target_sd));
    return static_cast<int>(std::clamp(want, 1.0, static_cast<double>(o_.max_images_per_configuration)));
  }

  static std::string Describe(const Eigen::VectorXd& x) {
    std::string s;
    for (int i = 0; i < x.size(); ++i) s += (i ? ", " : "") + std::to_string(x[i]);
    return s;
  }

  // Bracketed 1-D search (joint_zeros.h): coarse scan of D^2, then signed-model designs.
  SignedSearchResult Search1D(double center, double half_range, int max_designs, bool to_target) {
    SignedSearchResult out;
    const SearchOptions& so = o_.search;
    double c = center, h = half_range, m = c, w = 0.0;
    bool bracketed = false;
    for (int shift = 0; shift <= so.max_shifts && !bracketed; ++shift) {
      const int n = so.coarse_samples;
      std::vector<double> xs(n), ys(n);
      for (int i = 0; i < n; ++i) {
        xs[i] = c - h + 2.0 * h * i / (n - 1);
        Eigen::VectorXd r;
        if (!Eval(Eigen::VectorXd::Constant(1, xs[i]), 1, -1, &r)) return Fail(out, Status::kDegenerate);
        ys[i] = r.squaredNorm();
      }
      const int k = static_cast<int>(std::min_element(ys.begin(), ys.end()) - ys.begin());
      w = 2.0 * h / (n - 1);
      m = xs[k];
      if (k == 0 || k == n - 1) {
        c = xs[k];  // the minimum is beyond this edge: move the bracket there
        continue;
      }
      bracketed = true;
    }
    if (!bracketed) {
      out.message = "minimum not bracketed within " + std::to_string(so.max_shifts) +
                    " moves of the bracket (half range " + std::to_string(half_range) + " rad)";
      return out;
    }
    // Designs: 1-D grids of `samples_per_window` configurations around the current estimate.
    const int n = so.samples_per_window;
    auto frame = [&](const Eigen::MatrixXd& j) {
      const double slope = j.norm();
      return Eigen::MatrixXd::Constant(1, 1, slope > 0.0 ? std::clamp(design_px_ / slope, 1e-9, half_range) : half_range);
    };
    return Designs(Eigen::VectorXd::Constant(1, m), Eigen::MatrixXd::Constant(1, 1, w), max_designs, to_target,
                   o_.images_per_configuration > 0 ? o_.images_per_configuration : 1, so.tolerance, half_range,
                   [&](int) {
                     std::vector<Eigen::VectorXd> pts;
                     for (int i = 0; i < n; ++i) pts.push_back(Eigen::VectorXd::Constant(1, -1.0 + 2.0 * i / (n - 1)));
                     return pts;
                   },
                   frame);
  }

  // 2-D designs for (2.3): 3x3 grids along the principal axes of the slope matrix J (2P x 2), each
  // axis spread so that its edge moves the points by the design displacement.
  SignedSearchResult Search2D(const Eigen::Vector2d& m, const Eigen::MatrixXd& J, int images, double tolerance) {
    const double hmax = o_.search.half_range;
    auto frame = [&](const Eigen::MatrixXd& j) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
      Eigen::MatrixXd T(2, 2);
      for (int i = 0; i < 2; ++i) {
        const double sv = svd.singularValues()[i];
        const double h = sv > 0.0 ? std::clamp(design_px_ / sv, 1e-9, hmax) : hmax;
        T.col(i) = h * svd.matrixV().col(i);
      }
      return T;
    };
    return Designs(m, frame(J), o_.search.max_refinements, true, images, tolerance, hmax,
                   [&](int) {
                     std::vector<Eigen::VectorXd> pts;
                     for (int i = -1; i <= 1; ++i)
                       for (int j = -1; j <= 1; ++j) pts.push_back(Eigen::Vector2d(i, j));
                     return pts;
                   },
                   frame, J);
  }

  // The design loop shared by the 1-D and 2-D searches: sample the pattern `points` (design
  // coordinates) at x = m + T s, fit, recentre on the pooled estimate of the designs so far (those
  // that lie within 3 design units of it), re-spread along the fitted slopes; stop when the step is
  // noise (chi-square of the step with this design's covariance < 4 in 1-D, < 9 in 2-D) or below
  // `tolerance`, and the pooled sd reaches target_sd (`to_target`); at most `max_designs`.
  SignedSearchResult Designs(Eigen::VectorXd m, Eigen::MatrixXd T, int max_designs, bool to_target, int images,
                             double tolerance, double hmax,
                             const std::function<std::vector<Eigen::VectorXd>(int)>& points,
                             const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& frame,
                             const Eigen::MatrixXd& initial_slopes = Eigen::MatrixXd()) {
    SignedSearchResult out;
    const int dim = static_cast<int>(m.size());
    ModelFit best;
    int widen = 0, first_good = -1;
    if (initial_slopes.size() > 0 && to_target && o_.images_per_configuration == 0 && probe_noise_px_ > 0.0) {
      // Images of the first design from the probed noise and the slopes known so far: the variance
      // of the zero is about 2 sigma^2 (J^T J)^-1 / (configurations * images).
      const Eigen::MatrixXd jtj = initial_slopes.transpose() * initial_slopes;
      Eigen::LDLT<Eigen::MatrixXd> l(jtj);
      if (l.info() == Eigen::Success && l.vectorD().minCoeff() > 0.0) {
        const Eigen::MatrixXd inv = l.solve(Eigen::MatrixXd::Identity(dim, dim));
        const double var1 = 2.0 * probe_noise_px_ * probe_noise_px_ * inv.diagonal().maxCoeff() /
                            static_cast<double>(points(0).size());
        images = NextImages(1, var1);
      }
    }
    for (int it = 0; it < max_designs; ++it) {
      const int design = next_design_++;
      for (const Eigen::VectorXd& s : points(it))
        if (!Eval(m + T * s, images, design)) return Fail(out, Status::kDegenerate);
      ++out.designs;
      bool misfit = false;
      const ModelFit fit = Fit(m, T, [&](const Sample& s) { return s.design == design; }, &misfit);
      // A design axis whose slope does not stand out of the noise (5 sigma) leaves the zero undefined
      // along it: spread that axis (up to hmax), else average more images; bounded.
      if (!fit.ok || fit.slope_snr.minCoeff() < 5.0) {
        bool changed = false;
        if (widen++ < 8) {
          for (int i = 0; i < dim; ++i) {
            const double norm = T.col(i).norm();
            if ((!fit.ok || fit.slope_snr[i] < 5.0) && norm < hmax) {
              T.col(i) *= std::min(4.0, hmax / norm);
              changed = true;
            }
          }
          if (!changed && images < o_.max_images_per_configuration) {
            images = std::min(4 * images, o_.max_images_per_configuration);
            changed = true;
          }
        }
        if (changed) continue;
        if (best.ok) break;
        out.message = std::string(dim == 1 ? "" : "2-D fit: ") +
                      "no minimum found: the discrepancy does not rise above the noise";
        return out;
      }
      if (!fit.inside) {  // minimiser outside the design: recentre, re-spread, not converged
        Eigen::VectorXd s = fit.s;
        for (int i = 0; i < dim; ++i) s[i] = std::clamp(s[i], -2.0, 2.0);
        m += T * s;
        T = frame(fit.J);
        continue;
      }
      if (misfit) design_px_ *= 0.25;
      if (first_good < 0) first_good = design;
      // Pool the designs after the first good one near the estimate (the model holds there).
      const Eigen::MatrixXd T_new = frame(fit.J);
      const Eigen::MatrixXd Ti_new = T_new.inverse();
      const int first_pooled = first_good + 1;
      const Eigen::VectorXd x_fit = fit.x;
      bool pooled_misfit = false;
      ModelFit pooled;
      if (design >= first_pooled)
        pooled = Fit(x_fit, T_new, [&](const Sample& s) {
          return s.design >= first_pooled && (Ti_new * (s.x - x_fit)).lpNorm<Eigen::Infinity>() <= 3.0;
        }, &pooled_misfit);
      const ModelFit& now = pooled.ok && !pooled_misfit ? pooled : fit;
      const Eigen::VectorXd step = now.x - m;
      Eigen::LDLT<Eigen::MatrixXd> cl(fit.cov);
      const double chi2 =
          cl.info() == Eigen::Success && cl.vectorD().minCoeff() > 0 ? step.dot(cl.solve(step)) : 1e300;
      const bool small = step.lpNorm<Eigen::Infinity>() < tolerance;
      const bool settled = small || (!misfit && chi2 < (dim == 1 ? 4.0 : 9.0));
      const bool precise = !to_target || std::sqrt(now.cov.diagonal().maxCoeff()) <= o_.target_sd;
      best = now;
      m = now.x;
      T = frame(now.J);
      if (to_target) images = NextImages(images, fit.cov.diagonal().maxCoeff());
      if (design > first_good && settled && (precise || small)) break;
    }
    if (!best.ok) {
      out.message = "no converging fit within " + std::to_string(max_designs) + " designs";
      return out;
    }
    out.fit = best;
    out.images_per_configuration = images;
    out.status = Status::kOk;
    return out;
  }

  // d x / d upstream by central differences of the signed discrepancy at the result: one pair at
  // +-step for each upstream zero (`images`, at least 4, images each), G = -(J^T J)^-1 J^T dr/du.
  Eigen::MatrixXd UpstreamGain(const ModelFit& fit, int num_upstream, int images, bool* ok) {
    const int m = static_cast<int>(fit.x.size());
    Eigen::MatrixXd gain(m, num_upstream);
    const Eigen::MatrixXd jtj = fit.J.transpose() * fit.J;
    images = std::max(images, 4);
    for (int u = 0; u < num_upstream; ++u) {
      Eigen::VectorXd rs[2];
      for (int side = 0; side < 2; ++side) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(num_upstream);
        delta[u] = side == 0 ? o_.upstream_step : -o_.upstream_step;
        const PairVector v = f_(fit.x, delta, images);
        counter_->moves += 2;
        counter_->images += 2 * images;
        if (!v.ok) {
          failure_ = "upstream gain: " + v.message;
          *ok = false;
          return gain;
        }
        rs[side] = v.r;
      }
      const Eigen::VectorXd b = (rs[0] - rs[1]) / (2.0 * o_.upstream_step);
      gain.col(u) = -jtj.ldlt().solve(fit.J.transpose() * b);
    }
    *ok = true;
    return gain;
  }

 private:
  SignedSearchResult& Fail(SignedSearchResult& out, Status status) {
    out.status = status;
    out.message = failure_;
    return out;
  }

  const SignedFunction& f_;
  const JointZeroOptions& o_;
  Counter* counter_;
  double probe_noise_px_;
  double design_px_;
  std::vector<Sample> samples_;
  std::string failure_;
  int next_design_ = 0;
};

JointVector Pair(const JointVector& q, int a, double da, int b, double db) {
  JointVector p = q;
  p[a] += da;
  p[b] += db;
  return p;
}

// Fills a procedure's result from its final fit: zeros, sd, slopes, noise, the discrepancy left
// (one more pair with the final images per configuration), the cost.
void TakeFit(const SignedSearchResult& s, ZeroSearchResult* out) {
  const ModelFit& f = s.fit;
  const int m = static_cast<int>(f.x.size());
  out->zeros.assign(f.x.data(), f.x.data() + m);
  out->covariance = f.cov;
  out->search_sd.resize(m);
  for (int i = 0; i < m; ++i) out->search_sd[i] = std::sqrt(std::max(0.0, f.cov(i, i)));
  out->predicted_sd = out->search_sd;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(f.J);
  out->slopes_px_per_rad.assign(svd.singularValues().data(), svd.singularValues().data() + m);
  out->images_per_configuration = s.images_per_configuration;
  out->fitted_discrepancy_max_px = 0.0;
  for (int k = 0; 2 * k + 1 < f.r.size(); ++k)
    out->fitted_discrepancy_max_px = std::max(out->fitted_discrepancy_max_px, f.r.segment<2>(2 * k).norm());
}

// Adds the upstream covariance through the measured gains.
void Propagate(const Eigen::MatrixXd& gain, const Eigen::MatrixXd& upstream_cov, const std::vector<int>& joints,
               ZeroSearchResult* out) {
  out->upstream_joints = joints;
  out->upstream_gain = gain;
  out->covariance += gain * upstream_cov * gain.transpose();
  for (size_t i = 0; i < out->zeros.size(); ++i) out->predicted_sd[i] = std::sqrt(std::max(0.0, out->covariance(i, i)));
}

void Finish(const SignedFunction& f, const Eigen::VectorXd& x, int images, Counter* counter, ZeroSearchResult* out) {
  const PairVector v = f(x, Eigen::VectorXd(), images);
  counter->moves += 2;
  counter->images += 2 * images;
  if (v.ok) {
    const int n = static_cast<int>(v.r.size() / 2);
    double ss = 0.0;
    out->discrepancy_max_px = 0.0;
    for (int k = 0; k < n; ++k) {
      ss += v.r.segment<2>(2 * k).squaredNorm();
      out->discrepancy_max_px = std::max(out->discrepancy_max_px, v.r.segment<2>(2 * k).norm());
    }
    out->discrepancy_rms_px = std::sqrt(ss / n);
  }
  out->moves = counter->moves;
  out->images = counter->images;
}

void Fail(const SignedSearchResult& s, const Counter& counter, ZeroSearchResult* out, const std::string& prefix = "") {
  out->status = s.status;
  out->message = prefix + s.message;
  out->iterations = s.designs;
  out->moves = counter.moves;
  out->images = counter.images;
}


// The search's failure into `out` (cost so far included).
void Failed(Status status, const std::string& message, const Counter& counter, ZeroSearchResult* out) {
  out->status = status;
  out->message = message;
  out->moves = counter.moves;
  out->images = counter.images;
}

// A 1-D procedure: the noise probe at q_probe, the search from `centre`, the fit into `out`. Returns
// the searcher (for the upstream gains), or null with `out` holding the failure.
std::unique_ptr<Searcher> ProbeAndSearch1D(CameraRobot& robot, const SignedFunction& f, const JointVector& q_probe,
                                           double centre, const JointZeroOptions& options, Counter* counter,
                                           SignedSearchResult* s, ZeroSearchResult* out) {
  double noise = 0.0;
  std::string why;
  if (!ProbeNoise(robot, q_probe, kProbeImages, counter, &noise, &why)) {
    Failed(Status::kDegenerate, why, *counter, out);
    return nullptr;
  }
  auto searcher = std::make_unique<Searcher>(f, options, counter, noise);
  *s = searcher->Search1D(centre, options.search.half_range, options.search.max_refinements, true);
  if (s->status != Status::kOk) {
    Fail(*s, *counter, out);
    return nullptr;
  }
  TakeFit(*s, out);
  out->noise_px = noise;
  out->iterations = s->designs;
  return searcher;
}

// Measures the gains on the upstream zeros and propagates their covariance; false on failure.
bool AddUpstream(Searcher& searcher, const SignedSearchResult& s, const Eigen::MatrixXd& upstream_cov,
                 const std::vector<int>& joints, const Counter& counter, ZeroSearchResult* out) {
  bool ok = false;
  const Eigen::MatrixXd gain =
      searcher.UpstreamGain(s.fit, static_cast<int>(joints.size()), s.images_per_configuration, &ok);
  if (!ok) {
    Failed(Status::kDegenerate, searcher.failure(), counter, out);
    return false;
  }
  Propagate(gain, upstream_cov, joints, out);
  return true;
}

}  // namespace

ZeroSearchResult FindZeroQ5(CameraRobot& robot, const RobotModel& model, const JointVector& base_q,
                            const JointZeroOptions& options) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  ZeroSearchResult out;
  out.joints = {4};
  Counter counter;
  const double d = options.d_q5;
  // RR-0994 eq. (2.2): (q1..q6) vs (q1, q2, q3, q4 + d, q5, q6 - d).
  const SignedFunction f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd&, int images) {
    JointVector q = base_q;
    q[4] = x[0];
    return MeasurePairVector(robot, q, Pair(q, 3, d, 5, -d), images);
  };
  JointVector q_start = base_q;
  q_start[4] = model.joint(4).zero;
  SignedSearchResult s;
  if (!ProbeAndSearch1D(robot, f, q_start, model.joint(4).zero, options, &counter, &s, &out)) return out;
  out.status = Status::kOk;
  Finish(f, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

ZeroSearchResult FindZerosQ2Q3(CameraRobot& robot, const RobotModel& model, double q05,
                               const JointVector& base_q, const JointZeroOptions& options, double q05_variance) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  EYEINHAND_CHECK(q05_variance >= 0.0 && std::isfinite(q05_variance), "q05_variance must be >= 0");
  ZeroSearchResult out;
  out.joints = {1, 2};
  Counter counter;
  const double d = options.d_q23;
  // RR-0994 eq. (2.3): (q1, q2, q3, q4, q0_5, q6) vs (q1 + d, q2, q3, q4, q0_5, q6 - d).
  auto pair_at = [&](double a2, double a3, double q5) {
    JointVector q = base_q;
    q[1] = a2;
    q[2] = a3;
    q[4] = q5;
    return q;
  };
  const SignedFunction f2 = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& up, int images) {
    const JointVector q = pair_at(x[0], x[1], q05 + (up.size() ? up[0] : 0.0));
    return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
  };
  double q2 = model.joint(1).zero, q3 = model.joint(2).zero;
  double step2 = options.search.half_range, step3 = options.search.half_range;
  double noise = 0.0;
  std::string failure;
  if (!ProbeNoise(robot, pair_at(q2, q3, q05), kProbeImages, &counter, &noise, &failure)) {
    Failed(Status::kDegenerate, failure, counter, &out);
    return out;
  }
  Eigen::MatrixXd J(0, 2);
  Eigen::VectorXd J2, J3;
  // The report's alternation: adjust q3 (q2 fixed), then q2 (q3 fixed), `max_alternations` sweeps;
  // each adjustment is a 1-D search (two designs: the line minimum and the two slope columns).
  for (int it = 0; it < options.max_alternations; ++it) {
    out.iterations = it + 1;
    for (int pass = 0; pass < 2; ++pass) {
      const bool is_q3 = pass == 0;
      const SignedFunction f1 = [&](const Eigen::VectorXd& x, const Eigen::VectorXd&, int images) {
        const JointVector q = is_q3 ? pair_at(q2, x[0], q05) : pair_at(x[0], q3, q05);
        return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
      };
      Searcher searcher(f1, options, &counter, noise);
      double& value = is_q3 ? q3 : q2;
      double& step = is_q3 ? step3 : step2;
      const double range = it == 0 ? options.search.half_range : std::max(3.0 * std::abs(step), 0.01);
      const SignedSearchResult r = searcher.Search1D(value, std::min(range, options.search.half_range), 2, false);
      if (r.status != Status::kOk) {
        Fail(r, counter, &out, std::string(is_q3 ? "q3" : "q2") + " adjustment: ");
        return out;
      }
      step = r.fit.x[0] - value;
      value = r.fit.x[0];
      (is_q3 ? J3 : J2) = r.fit.J.col(0);
    }
    if (std::abs(step2) < options.alternation_tolerance && std::abs(step3) < options.alternation_tolerance) break;
  }
  // 2-D finish on the signed model (joint_zeros.h): the alternation's last slopes start the design.
  J.resize(J2.size(), 2);
  J.col(0) = J2;
  J.col(1) = J3;
  Searcher searcher(f2, options, &counter, noise);
  const int images = options.images_per_configuration > 0 ? options.images_per_configuration : 1;
  const SignedSearchResult s = searcher.Search2D(Eigen::Vector2d(q2, q3), J, images, options.alternation_tolerance);
  if (s.status != Status::kOk) {
    Fail(s, counter, &out, "q2/q3 refinement: ");
    return out;
  }
  TakeFit(s, &out);
  out.noise_px = noise;
  out.iterations += s.designs;
  if (q05_variance > 0.0 &&
      !AddUpstream(searcher, s, Eigen::MatrixXd::Constant(1, 1, q05_variance), {4}, counter, &out))
    return out;
  out.status = Status::kOk;
  Finish(f2, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

namespace {

// RR-0994 (2.4)-(2.5): readings placing O_6 on the base axis at height h with z_6 = z_0, from the
// inverse kinematics of `model` (whose zeros carry the candidate q0_4).
bool VerticalWristJoints(const RobotModel& model, double fraction, JointVector* q, std::string* why) {
  const InverseKinematics ik(model);
  if (!ik.ok()) {
    *why = ik.why();
    return false;
  }
  JointFrames frames;
  model.Frames(model.Zeros(), &frames);
  const Rigid3 zero_pose = frames[kNumJoints] * model.last_from_wrist();
  const Eigen::Vector3d w1 = frames[1].rotation * model.joint(0).axis;
  const Eigen::Vector3d p1 = frames[1].translation;
  const double full = w1.dot(zero_pose.translation - p1);
  const Rigid3 target(zero_pose.rotation, p1 + fraction * full * w1);
  IkOptions opt;
  opt.hint_q1 = model.joint(0).zero;
  opt.hint_q4 = model.joint(3).zero;
  const IkResult r = ik.Solve(target, opt);
  if (r.status != Status::kOk) {
    *why = "vertical-wrist configuration: " + r.message;
    return false;
  }
  // The solution with q1 at its hint, elbow up, wrist joint 4 nearest its zero.
  int best = -1;
  double best_score = 1e9;
  for (int k = 0; k < r.num_solutions; ++k) {
    const IkSolution& s = r.solutions[k];
    const double score = std::abs(WrapAngle(s.q[0] - opt.hint_q1)) + std::abs(WrapAngle(s.q[3] - opt.hint_q4)) +
                         (s.configuration.elbow_up ? 0.0 : 0.5);
    if (score < best_score) {
      best_score = score;
      best = k;
    }
  }
  *q = r.solutions[best].q;
  return true;
}

}  // namespace

ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options) {
  return FindZeroQ4(robot, model, options, Eigen::Matrix3d::Zero());
}

ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options,
                            const Eigen::Matrix3d& upstream_covariance) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  EYEINHAND_CHECK(upstream_covariance.allFinite() && upstream_covariance.diagonal().minCoeff() >= 0.0,
                  "upstream_covariance must be finite with a non-negative diagonal");
  ZeroSearchResult out;
  out.joints = {3};
  Counter counter;
  const double d = options.d_q4;
  // RR-0994 eq. (2.6): vertical wrist vs (q1 + d, ..., q6 - d), the configuration recomputed for each
  // candidate q0_4 (and for the upstream zeros q0_2, q0_3, q0_5 moved by `up`, for their gains).
  const SignedFunction f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& up, int images) {
    RobotModel m = model;
    JointVector zeros = m.Zeros();
    zeros[3] = x[0];
    if (up.size() == 3) {
      zeros[1] += up[0];
      zeros[2] += up[1];
      zeros[4] += up[2];
    }
    m.SetZeros(zeros);
    JointVector q;
    std::string failure;
    if (!VerticalWristJoints(m, options.vertical_wrist_height_fraction, &q, &failure)) {
      PairVector bad;
      bad.message = failure;
      return bad;
    }
    return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
  };
  JointVector q_start;
  std::string failure;
  if (!VerticalWristJoints(model, options.vertical_wrist_height_fraction, &q_start, &failure)) {
    Failed(Status::kDegenerate, failure, counter, &out);
    return out;
  }
  SignedSearchResult s;
  const std::unique_ptr<Searcher> searcher =
      ProbeAndSearch1D(robot, f, q_start, model.joint(3).zero, options, &counter, &s, &out);
  if (!searcher) return out;
  if (upstream_covariance.diagonal().maxCoeff() > 0.0 &&
      !AddUpstream(*searcher, s, upstream_covariance, {1, 2, 4}, counter, &out))
    return out;
  out.status = Status::kOk;
  Finish(f, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

IkCheckResult CheckIkSolutions(CameraRobot& robot, const RobotModel& model, const Rigid3& base_from_wrist) {
  IkCheckResult out;
  const InverseKinematics ik(model);
  if (!ik.ok()) {
    out.status = Status::kDegenerate;
    out.message = ik.why();
    return out;
  }
  IkOptions opt;
  opt.hint_q1 = model.joint(0).zero;
  opt.hint_q4 = model.joint(3).zero;
  const IkResult r = ik.Solve(base_from_wrist, opt);
  if (r.status != Status::kOk) {
    out.status = r.status;
    out.message = r.message;
    return out;
  }
  std::vector<CameraObservation> obs;
  for (int k = 0; k < r.num_solutions; ++k) {
    obs.push_back(robot.MoveAndObserve(r.solutions[k].q));
    ++out.moves;
    ++out.images;
    out.labels.push_back(r.solutions[k].configuration.Label());
    if (!obs.back().ok) {
      out.status = Status::kDegenerate;
      out.message = "solution " + out.labels.back() + ": " + obs.back().message;
      return out;
    }
  }
  out.num_solutions = r.num_solutions;
  for (size_t a = 0; a < obs.size(); ++a)
    for (size_t b = a + 1; b < obs.size(); ++b)
      for (size_t k = 0; k < obs[a].points.size() && k < obs[b].points.size(); ++k)
        out.max_discrepancy_px = std::max(out.max_discrepancy_px, (obs[a].points[k] - obs[b].points[k]).norm());
  out.status = Status::kOk;
  return out;
}

JointZeroReport FindJointZeros(CameraRobot& robot, const RobotModel& model, const Rigid3& check_pose,
                               const JointZeroOptions& options) {
  JointZeroReport rep;
  JointVector zeros = model.Zeros();
  rep.zeros = zeros;
  auto tally = [&](const ZeroSearchResult& r) {
    rep.moves += r.moves;
    rep.images += r.images;
  };
  Eigen::Matrix<double, 6, 6>& cov = rep.covariance;
  // Joints 1-4, 6 at their nominal zeros: the arm straight up (RR-0994 fig. 2.1).
  rep.q5 = FindZeroQ5(robot, model, zeros, options);
  tally(rep.q5);
  if (rep.q5.status != Status::kOk) {
    rep.status = rep.q5.status;
    rep.message = "q0_5 (2.2): " + rep.q5.message;
    return rep;
  }
  zeros[4] = rep.q5.zeros[0];
  cov(4, 4) = rep.q5.covariance(0, 0);
  rep.q23 = FindZerosQ2Q3(robot, model, zeros[4], zeros, options, cov(4, 4));
  tally(rep.q23);
  if (rep.q23.status != Status::kOk) {
    rep.status = rep.q23.status;
    rep.message = "q0_2/q0_3 (2.3): " + rep.q23.message;
    return rep;
  }
  zeros[1] = rep.q23.zeros[0];
  zeros[2] = rep.q23.zeros[1];
  // x23 = own + G5 e5: Cov(x23) is the result's covariance, Cov(x23, q0_5) = G5 var5.
  cov.block<2, 2>(1, 1) = rep.q23.covariance;
  if (rep.q23.upstream_gain.size() == 2) {
    cov.block<2, 1>(1, 4) = rep.q23.upstream_gain * cov(4, 4);
    cov.block<1, 2>(4, 1) = cov.block<2, 1>(1, 4).transpose();
  }
  RobotModel m = model;
  m.SetZeros(zeros);
  const int up[3] = {1, 2, 4};
  Eigen::Matrix3d cov_up;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) cov_up(a, b) = cov(up[a], up[b]);
  rep.q4 = FindZeroQ4(robot, m, options, cov_up);
  tally(rep.q4);
  if (rep.q4.status != Status::kOk) {
    rep.status = rep.q4.status;
    rep.message = "q0_4 (2.6): " + rep.q4.message;
    return rep;
  }
  zeros[3] = rep.q4.zeros[0];
  cov(3, 3) = rep.q4.covariance(0, 0);
  if (rep.q4.upstream_gain.size() == 3) {
    const Eigen::RowVector3d c = rep.q4.upstream_gain * cov_up;
    for (int a = 0; a < 3; ++a) cov(3, up[a]) = cov(up[a], 3) = c[a];
  }
  rep.zeros = zeros;
  m.SetZeros(zeros);
  rep.check = CheckIkSolutions(robot, m, check_pose);
  rep.moves += rep.check.moves;
  rep.images += rep.check.images;
  rep.status = Status::kOk;
  if (rep.check.status != Status::kOk) rep.message = "sec. 2.5 check: " + rep.check.message;
  return rep;
}

}  // namespace eyeinhand
