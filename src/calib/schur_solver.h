// Private to the calib module: the structured normal equations of the calibration (RR-0994
// (3.15)) and the pose-only problem (3.16), for the Levenberg-Marquardt driver
// (util/levenberg_marquardt.h). With K free intrinsics and 6 pose parameters per view they have
// the block structure
//
//   [ U    W_1 ... W_n ] [dc ]     [g_c ]      U   = sum J_c^T J_c    (free intrinsics)
//   [ W_1^T V_1        ] [dp1]  = -[g_p1]      V_j = sum J_pj^T J_pj  (6 pose parameters of view j)
//   [  :        ...    ] [ : ]     [ :  ]      W_j = sum J_c^T J_pj
//
// The poses are eliminated by a Schur complement, S = U - sum W_j V_j^-1 W_j^T, so the cost per
// iteration is linear in the number of views. The same code with no free intrinsics is the
// pose-only problem. The per-view sums come from pose_kernel.h.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pose_kernel.h"

namespace eyeinhand::internal {

// Free-intrinsics counts with fixed-size per-view sums (more: dynamic sizes, kDynamicFree).
constexpr int kMaxFixedParams = 10;
using MatC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;
using VecC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
using MatC6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxParams, 6>;

struct ViewBlocks {
  Matrix6d V;
  MatC6 W;
  Vector6d g;
};

struct Linearization {
  MatC U;
  VecC g;
  std::vector<ViewBlocks> views;
  double c2 = 0.0;
  double max2 = 0.0;  // largest squared point distance

  void Reset(int num_free, size_t num_views) {
    U.setZero(num_free, num_free);
    g.setZero(num_free);
    views.resize(num_views);
    c2 = 0.0;
    max2 = 0.0;
  }
};

// Parameterisation of the intrinsics: full parameter i is free parameter free_of_full[i], or fixed
// (-1). equal_focal maps fx and fy to one free parameter.
struct IntrinsicsMap {
  std::vector<int> free_of_full;
  int num_free = 0;
};

template <typename Model>
class StructuredSolver {
 public:
  StructuredSolver(const std::vector<std::span<const PointObservation>>& views,
                   const IntrinsicsMap& map, bool use_image_cov = true)
      : views_(views), map_(map), lane_map_(map.free_of_full) {
    for (const auto& view : views) {
      whitening_.push_back(use_image_cov ? ViewWhitening(view) : std::vector<Eigen::Vector3d>{});
      weighted_ = weighted_ || !whitening_.back().empty();
    }
    for (size_t j = 0; j < views.size(); ++j) lanes_.emplace_back(views[j], whitening_[j]);
  }

  // MaxValidRadius2 of the model at params, cached for the last parameters seen (the pose-only
  // problem never changes them).
  double MaxRadius2(const double* params) const {
    if (!std::equal(params, params + Model::kNumParams, cached_params_.begin())) {
      std::copy(params, params + Model::kNumParams, cached_params_.begin());
      cached_max_r2_ = MaxValidRadius2<Model>(params);
    }
    return cached_max_r2_;
  }

  // Residuals, C2 and normal equations at (params, poses); false if a point is not in front.
  bool Linearize(const double* params, const std::vector<Vector6d>& poses, Linearization* lin) const {
    const int nf = map_.num_free;
    // Fixed-size accumulation for up to kMaxFixedParams free intrinsics, dynamic sizes above.
    bool ok = false;
    const bool handled = [&]<int... Ks>(std::integer_sequence<int, Ks...>) {
      return ((nf == Ks && (ok = LinearizeViews<Ks>(params, poses, lin), true)) || ...);
    }(std::make_integer_sequence<int, std::min(Model::kNumParams, kMaxFixedParams) + 1>{});
    if (handled) return ok;
    return LinearizeViews<kDynamicFree>(params, poses, lin);
  }

  template <int K>
  bool LinearizeViews(const double* params, const std::vector<Vector6d>& poses,
                      Linearization* lin) const {
    const int nf = map_.num_free;
    bool identity = K == Model::kNumParams;
    for (int i = 0; i < Model::kNumParams && identity; ++i) identity = map_.free_of_full[i] == i;
    const int* free_of_full = identity ? nullptr : map_.free_of_full.data();
    lin->Reset(nf, views_.size());
    const double max_r2 = MaxRadius2(params);
    ViewSums<K> sums;
    for (size_t j = 0; j < views_.size(); ++j) {
      if (!AccumulateView<Model, K>(params, max_r2, views_[j], poses[j], free_of_full, &sums,
                                    &lanes_[j], Whitening(j), &lane_map_))
        return false;
      ViewBlocks& b = lin->views[j];
      b.V = sums.H.template bottomRightCorner<6, 6>();
      b.g = sums.g.template tail<6>();
      if (nf > 0) {
        lin->U += sums.H.topLeftCorner(nf, nf);
        lin->g += sums.g.head(nf);
        b.W = sums.H.topRightCorner(nf, 6);
      } else {
        b.W.resize(0, 6);
      }
      lin->c2 += sums.c2;
      lin->max2 = std::max(lin->max2, sums.max2);
    }
    return std::isfinite(lin->c2);
  }

  // Solves the damped normal equations (Marquardt: lambda scales the diagonal). False if singular.
  bool Solve(const Linearization& lin, double lambda, VecC* dc, std::vector<Vector6d>* dp) const {
    const int nf = map_.num_free;
    MatC S = lin.U;
    S.diagonal() += lambda * lin.U.diagonal();
    VecC rhs = -lin.g;
    std::vector<Eigen::LLT<Matrix6d>> v_inv(lin.views.size());
    for (size_t j = 0; j < lin.views.size(); ++j) {
      Matrix6d V = lin.views[j].V;
      V.diagonal() += lambda * lin.views[j].V.diagonal();
      v_inv[j].compute(V);
      if (v_inv[j].info() != Eigen::Success) return false;
      if (nf > 0) {
        const MatC6 Y = v_inv[j].solve(lin.views[j].W.transpose()).transpose();  // W V^-1
        S.noalias() -= Y * lin.views[j].W.transpose();
        rhs.noalias() += Y * lin.views[j].g;
      }
    }
    dc->setZero(nf);
    if (nf > 0) {
      // Jacobi scaling: intrinsics differ by many orders of magnitude (Kd ~ 1e-7, Fx ~ 400).
      const VecC d = S.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      const MatC Ss = d.asDiagonal() * S * d.asDiagonal();
      Eigen::LDLT<MatC> ldlt(Ss);
      if (ldlt.info() != Eigen::Success) return false;
      *dc = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
      if (!dc->allFinite()) return false;
    }
    dp->resize(lin.views.size());
    for (size_t j = 0; j < lin.views.size(); ++j) {
      Vector6d b = -lin.views[j].g;
      if (nf > 0) b.noalias() -= lin.views[j].W.transpose() * (*dc);
      (*dp)[j] = v_inv[j].solve(b);
      if (!(*dp)[j].allFinite()) return false;
    }
    return true;
  }

  // Covariances (unscaled: multiply by sigma^2) of the free intrinsics and of each pose at the
  // solution; false when the problem is rank deficient. Optionally the blocks of the joint
  // covariance: per view, the sensitivity of its pose to the free intrinsics at the conditional
  // optimum, dp_j/dc = -V_j^-1 W_j^T (6 x K), and its conditional covariance V_j^-1, so that
  //   Cov(c, p_j) = -S^-1 W_j V_j^-1,  Cov(p_i, p_j) = delta_ij V_j^-1 + V_i^-1 W_i^T S^-1 W_j V_j^-1.
  // When the intrinsics are rank deficient, `flat` (if given) receives the unit eigenvector of the
  // smallest eigenvalue of the Jacobi-scaled Schur complement: the combination the views leave
  // undetermined, each entry in units of its parameter's own scale.
  bool Covariance(const Linearization& lin, MatC* cov_c, std::vector<Matrix6d>* cov_p,
                  std::string* why, std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>>* pose_from_c = nullptr,
                  std::vector<Matrix6d>* cov_p_given_c = nullptr, VecC* flat = nullptr) const {
    const int nf = map_.num_free;
    MatC S = lin.U;
    std::vector<Matrix6d> V_inv(lin.views.size());
    std::vector<MatC6> Y(lin.views.size());
    for (size_t j = 0; j < lin.views.size(); ++j) {
      Eigen::LDLT<Matrix6d> ldlt(lin.views[j].V);
      const double vmax = lin.views[j].V.diagonal().maxCoeff();
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * vmax)) {
        *why = "the pose of view " + std::to_string(j) + " is not determined by its points";
        return false;
      }
      V_inv[j] = ldlt.solve(Matrix6d::Identity());
      if (nf > 0) {
        Y[j] = lin.views[j].W * V_inv[j];
        S.noalias() -= Y[j] * lin.views[j].W.transpose();
      }
    }
    MatC S_inv(nf, nf);
    if (nf > 0) {
      const VecC d = S.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
      const MatC Ss = d.asDiagonal() * S * d.asDiagonal();
      Eigen::LDLT<MatC> ldlt(Ss);
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12)) {
        *why = "the intrinsics are not all determined by the data (rank-deficient normal equations)";
        if (flat != nullptr) {
          const Eigen::SelfAdjointEigenSolver<MatC> eig(Ss);
          if (eig.info() == Eigen::Success) *flat = eig.eigenvectors().col(0);
        }
        return false;
      }
      S_inv = d.asDiagonal() * ldlt.solve(MatC::Identity(nf, nf)) * d.asDiagonal();
    }
    *cov_c = S_inv;
    cov_p->resize(lin.views.size());
    for (size_t j = 0; j < lin.views.size(); ++j) {
      (*cov_p)[j] = V_inv[j];
      if (nf > 0) (*cov_p)[j].noalias() += Y[j].transpose() * S_inv * Y[j];
    }
    if (pose_from_c != nullptr) {
      pose_from_c->resize(lin.views.size());
      for (size_t j = 0; j < lin.views.size(); ++j)
        (*pose_from_c)[j] = nf > 0 ? Eigen::Matrix<double, 6, Eigen::Dynamic>(-Y[j].transpose())
                                   : Eigen::Matrix<double, 6, Eigen::Dynamic>(6, 0);
    }
    if (cov_p_given_c != nullptr) *cov_p_given_c = V_inv;
    return true;
  }

  // C2 (and the largest squared point distance) at (params, poses); false if a point is not in
  // front.
  bool Cost(const double* params, const std::vector<Vector6d>& poses, double* c2,
            double* max2 = nullptr) const {
    double sum = 0.0, largest = 0.0;
    const double max_r2 = MaxRadius2(params);
    for (size_t j = 0; j < views_.size(); ++j) {
      const Eigen::Matrix3d R = RotationFromVector(poses[j].head<3>());
      const Eigen::Vector3d t = poses[j].tail<3>();
      const Eigen::Vector3d* whitening = Whitening(j);
      // The first floor(n / 4) * 4 points by the vector kernel, the others below.
      const int done = CostLanes<Model>(params, lanes_[j], R, t, max_r2, &sum, &largest);
      if (done < 0) return false;
      for (size_t i = done; i < views_[j].size(); ++i) {
        const PointObservation& obs = views_[j][i];
        const Eigen::Vector3d x = R * obs.object + t;
        if (!(x.z() > 0.0)) return false;
        if (!InValidRegion<Model>(params, x.head<2>() / x.z(), max_r2)) return false;
        Eigen::Vector2d r = ProjectWithModel<Model>(params, x) - obs.image;
        if (whitening != nullptr) Whiten(whitening[i], &r);
        const double e2 = r.squaredNorm();
        sum += e2;
        largest = std::max(largest, e2);
      }
    }
    *c2 = sum;
    if (max2 != nullptr) *max2 = largest;
    return std::isfinite(sum);
  }

  // True when some point carries an image_cov: C2 is then sum r^T C^-1 r (pose_kernel.h).
  bool Weighted() const { return weighted_; }
  // The whitening of view j's points, nullptr when the view is unweighted.
  const Eigen::Vector3d* Whitening(size_t j) const {
    return whitening_[j].empty() ? nullptr : whitening_[j].data();
  }

  size_t NumPoints() const {
    size_t n = 0;
    for (const auto& v : views_) n += v.size();
    return n;
  }

 private:
  const std::vector<std::span<const PointObservation>>& views_;
  const IntrinsicsMap& map_;
  LaneFreeMap lane_map_;           // map_ for the vector kernel
  std::vector<PointLanes> lanes_;  // per view, for the vector kernels
  std::vector<std::vector<Eigen::Vector3d>> whitening_;  // per view (ViewWhitening)
  bool weighted_ = false;
  mutable std::array<double, Model::kNumParams> cached_params_ = MakeNanArray();
  mutable double cached_max_r2_ = 0.0;
  static std::array<double, Model::kNumParams> MakeNanArray() {
    std::array<double, Model::kNumParams> a;
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
  }
};

}  // namespace eyeinhand::internal
