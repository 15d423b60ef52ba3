#include "eyeinhand/robot/response_surface.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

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

namespace {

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

}  // namespace

// Weighted least-squares fit of every component of r by a quadratic in s = T^-1 (x - centre), then
// Gauss-Newton on the model for the minimiser of |r|^2, and its covariance by the delta method
// (errors of the model's value and slope at the minimiser; the residual a defect leaves included).
ModelFit FitModel(const std::vector<SurfaceSample>& samples, const Eigen::VectorXd& centre, const Eigen::MatrixXd& T,
                  const std::function<bool(const SurfaceSample&)>& use, bool quadratic) {
  ModelFit f;
  f.quadratic = quadratic;
  const int m = static_cast<int>(centre.size());
  const int p = BasisSize(m, quadratic);
  const Eigen::MatrixXd Ti = T.inverse();
  std::vector<const SurfaceSample*> used;
  for (const SurfaceSample& s : samples)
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

ResponseSurfaceSearch::ResponseSurfaceSearch(const ResponseFunction& f, const ResponseSurfaceOptions& o, SearchCost* cost, double probe_noise)
    : f_(f), o_(o), counter_(cost), probe_noise_(probe_noise), design_step_(o.design_displacement) {}

// The fit's residuals exceed what the probed noise explains (sd ratio > 2, i.e. variance ratio > 4,
// beyond F's 99 % point for these degrees of freedom): the model does not hold over the design.
// Noise-free: the residual must reach rounding level.
bool ResponseSurfaceSearch::Misfits(const ModelFit& fit) const { return fit.sigma1 > 2.0 * std::sqrt(2.0) * probe_noise_ + 1e-10; }

// The affine model (the signed discrepancy is linear in the offsets near the zero: the smallest
// variance at the design centre), the quadratic one when the affine misfits; when both misfit the
// next designs shrink (*misfit true).
ModelFit ResponseSurfaceSearch::Fit(const Eigen::VectorXd& centre, const Eigen::MatrixXd& T, const std::function<bool(const SurfaceSample&)>& use,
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
bool ResponseSurfaceSearch::Eval(const Eigen::VectorXd& x, int images, int design, Eigen::VectorXd* r) {
  const Response v = f_(x, Eigen::VectorXd(), images);
  counter_->moves += o_.configurations_per_evaluation;
  counter_->images += o_.configurations_per_evaluation * images;
  if (!v.ok) {
    failure_ = "observation failed at (" + Describe(x) + ") rad: " + v.message;
    return false;
  }
  samples_.push_back({x, v.r, static_cast<double>(images), design});
  if (r) *r = v.r;
  return true;
}

int ResponseSurfaceSearch::NextImages(int current, double variance) const {
  if (o_.images_per_sample > 0) return o_.images_per_sample;
  const double want = std::ceil(current * variance / (o_.target_sd * o_.target_sd));
  return static_cast<int>(std::clamp(want, 1.0, static_cast<double>(o_.max_images_per_sample)));
}

std::string ResponseSurfaceSearch::Describe(const Eigen::VectorXd& x) {
  std::string s;
  for (int i = 0; i < x.size(); ++i) s += (i ? ", " : "") + std::to_string(x[i]);
  return s;
}

// Bracketed 1-D search (joint_zeros.h): coarse scan of D^2, then signed-model designs.
SurfaceSearchResult ResponseSurfaceSearch::Search1D(double center, double half_range, int max_designs, bool to_target) {
  SurfaceSearchResult out;
  out.status = Status::kNoConvergence;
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
    return Eigen::MatrixXd::Constant(1, 1, slope > 0.0 ? std::clamp(design_step_ / slope, 1e-9, half_range) : half_range);
  };
  return Designs(Eigen::VectorXd::Constant(1, m), Eigen::MatrixXd::Constant(1, 1, w), max_designs, to_target,
                 o_.images_per_sample > 0 ? o_.images_per_sample : 1, so.tolerance, half_range,
                 [&](int) {
                   std::vector<Eigen::VectorXd> pts;
                   for (int i = 0; i < n; ++i) pts.push_back(Eigen::VectorXd::Constant(1, -1.0 + 2.0 * i / (n - 1)));
                   return pts;
                 },
                 frame);
}

// 2-D designs for (2.3): 3x3 grids along the principal axes of the slope matrix J (2P x 2), each
// axis spread so that its edge moves the points by the design displacement.
SurfaceSearchResult ResponseSurfaceSearch::Search2D(const Eigen::Vector2d& m, const Eigen::MatrixXd& J, int images, double tolerance) {
  const double hmax = o_.search.half_range;
  auto frame = [&](const Eigen::MatrixXd& j) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
    Eigen::MatrixXd T(2, 2);
    for (int i = 0; i < 2; ++i) {
      const double sv = svd.singularValues()[i];
      const double h = sv > 0.0 ? std::clamp(design_step_ / sv, 1e-9, hmax) : hmax;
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
SurfaceSearchResult ResponseSurfaceSearch::Designs(Eigen::VectorXd m, Eigen::MatrixXd T, int max_designs, bool to_target, int images,
                           double tolerance, double hmax,
                           const std::function<std::vector<Eigen::VectorXd>(int)>& points,
                           const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& frame,
                           const Eigen::MatrixXd& initial_slopes) {
  SurfaceSearchResult out;
  out.status = Status::kNoConvergence;
  const int dim = static_cast<int>(m.size());
  ModelFit best;
  int widen = 0, first_good = -1;
  if (initial_slopes.size() > 0 && to_target && o_.images_per_sample == 0 && probe_noise_ > 0.0) {
    // Images of the first design from the probed noise and the slopes known so far: the variance
    // of the zero is about 2 sigma^2 (J^T J)^-1 / (configurations * images).
    const Eigen::MatrixXd jtj = initial_slopes.transpose() * initial_slopes;
    Eigen::LDLT<Eigen::MatrixXd> l(jtj);
    if (l.info() == Eigen::Success && l.vectorD().minCoeff() > 0.0) {
      const Eigen::MatrixXd inv = l.solve(Eigen::MatrixXd::Identity(dim, dim));
      const double var1 = 2.0 * probe_noise_ * probe_noise_ * inv.diagonal().maxCoeff() /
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
    const ModelFit fit = Fit(m, T, [&](const SurfaceSample& s) { return s.design == design; }, &misfit);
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
        if (!changed && images < o_.max_images_per_sample) {
          images = std::min(4 * images, o_.max_images_per_sample);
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
    if (misfit) design_step_ *= 0.25;
    if (first_good < 0) first_good = design;
    // Pool the designs after the first good one near the estimate (the model holds there).
    const Eigen::MatrixXd T_new = frame(fit.J);
    const Eigen::MatrixXd Ti_new = T_new.inverse();
    const int first_pooled = first_good + 1;
    const Eigen::VectorXd x_fit = fit.x;
    bool pooled_misfit = false;
    ModelFit pooled;
    if (design >= first_pooled)
      pooled = Fit(x_fit, T_new, [&](const SurfaceSample& s) {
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
Eigen::MatrixXd ResponseSurfaceSearch::UpstreamGain(const ModelFit& fit, int num_upstream, int images, bool* ok) {
  const int m = static_cast<int>(fit.x.size());
  Eigen::MatrixXd gain(m, num_upstream);
  const Eigen::MatrixXd jtj = fit.J.transpose() * fit.J;
  images = std::max(images, 4);
  for (int u = 0; u < num_upstream; ++u) {
    Eigen::VectorXd rs[2];
    for (int side = 0; side < 2; ++side) {
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(num_upstream);
      delta[u] = side == 0 ? o_.upstream_step : -o_.upstream_step;
      const Response v = f_(fit.x, delta, images);
      counter_->moves += o_.configurations_per_evaluation;
      counter_->images += o_.configurations_per_evaluation * images;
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

SurfaceSearchResult& ResponseSurfaceSearch::Fail(SurfaceSearchResult& out, Status status) {
  out.status = status;
  out.message = failure_;
  return out;
}

}  // namespace eyeinhand
