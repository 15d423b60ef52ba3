// RR-0994 (3.15)-(3.16): nonlinear calibration and pose, see calib/calibrate.h.
//
// Solver: Levenberg-Marquardt (Gauss-Newton with a trust region; the report uses Gauss-Newton for
// sums of squares) on the normal equations, which have the block structure
//
//   [ U    W_1 ... W_n ] [dc ]     [g_c ]      U   = sum J_c^T J_c    (free intrinsics)
//   [ W_1^T V_1        ] [dp1]  = -[g_p1]      V_j = sum J_pj^T J_pj  (6 pose parameters of view j)
//   [  :        ...    ] [ : ]     [ :  ]      W_j = sum J_c^T J_pj
//
// The poses are eliminated by a Schur complement, S = U - sum W_j V_j^-1 W_j^T, so the cost per
// iteration is linear in the number of views. The same code with no free intrinsics is the pose-only
// problem (3.16). The Jacobians are analytic (camera/camera_models.h, geometry/rotation.h), the
// rotation is the rotation vector T = t U as in the report, with d(R(T) x)/dT = -[R x]x J_l(T).
#include "eyeinhand/calib/calibrate.h"

#include "calib_internal.h"
#include "lanes.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstring>
#include <sstream>
#include <utility>

#include "eyeinhand/calib/homography.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

constexpr int kMaxParams = 17;  // RationalModel
// Free-intrinsics counts with a fixed-size accumulation (larger ones take the general path).
constexpr int kMaxFixedParams = 10;
using MatC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;
using VecC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
using MatC6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxParams, 6>;
using Mat2C = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxParams>;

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
  double max2 = 0.0;  // largest squared point distance (fixed-size path only)
};

// Pose parameters: rotation vector (rad) then translation.
Rigid3 PoseFromParams(const Vector6d& p) {
  return Rigid3::FromRotationVector(p.head<3>(), p.tail<3>());
}
Vector6d ParamsFromPose(const Rigid3& pose) {
  Vector6d p;
  p << pose.RotationVector(), pose.translation;
  return p;
}

// Keeps the rotation vector in the ball of radius pi (same rotation).
void WrapRotationVector(Vector6d* p) {
  const double t = p->head<3>().norm();
  if (t > kPi) p->head<3>() *= (t - 2.0 * kPi) / t;
}

// Parameterisation of the intrinsics: full parameter i is free parameter free_of_full[i], or fixed
// (-1). equal_focal maps fx and fy to one free parameter.
struct IntrinsicsMap {
  std::vector<int> free_of_full;
  int num_free = 0;
};

// Sums of one view over its points: the normal equations in N = K + 6 unknowns (K free
// intrinsics, then the pose: rotation vector, translation), fixed size.
template <int K>
struct ViewSums {
  static constexpr int N = K + 6;
  Eigen::Matrix<double, N, N> H;  // J^T J
  Eigen::Matrix<double, N, 1> g;  // J^T r
  double c2 = 0.0;
  double max2 = 0.0;  // largest squared point distance
};

// Accumulates ViewSums<K> of the points seen from `pose`; false if a point is not in front of
// the camera or C2 is not finite. K = 0: pose only. For K > 0, free_of_full maps the model's
// parameters to the K free ones (nullptr: all free, K == Model::kNumParams).
// Per point the pose Jacobian is formed for a rotation increment on the left,
// d(exp(d) y)/dd = -[y]x with y = R x_o, whose rows are y x a for the rows a of J_pixel_point
// (no 3x3 products); the sums are mapped to the rotation vector by J_l(T) once per view
// (d(R(T) x)/dT = -[R x]x J_l(T)). Only the upper triangle of J^T J is accumulated.
// Four points at a time for the pose-only sums (K = 0), through the GCC/Clang vector extension:
// two SSE2 instructions per operation on x86-64, plain scalar code on targets without vectors.
// The arithmetic is AccumulateView's, point for point; only the order of the sums differs.
// Timed in docs/benchmarks.md.
using internal::kLanes;
using internal::LaneMask;
using internal::Lanes;

// The pixel and J_pixel_m of every camera model on Lanes come from the model's own Pixel<T>
// template (camera/camera_models.h): the vector kernel and the scalar path share the formulas.
// The points of a view as five arrays (object x, y, z, image u, v) of the first
// floor(n / 4) * 4 points, for vector loads (building Lanes from the interleaved points
// goes through the stack and stalls on store forwarding).
struct PointLanes {
  int num_grouped = 0;
  std::vector<double> data;  // 5 rows of num_grouped values (no alignment assumed: loadu)
  explicit PointLanes(std::span<const PointObservation> points)
      : num_grouped(static_cast<int>(points.size()) / kLanes * kLanes),
        data(5 * static_cast<size_t>(num_grouped)) {
    for (int i = 0; i < num_grouped; ++i) {
      const PointObservation& p = points[i];
      const double v[5] = {p.object.x(), p.object.y(), p.object.z(), p.image.x(), p.image.y()};
      for (int r = 0; r < 5; ++r) data[static_cast<size_t>(r) * num_grouped + i] = v[r];
    }
  }
  [[gnu::always_inline]] Lanes Load(int row, int i) const {
    Lanes v;
    std::memcpy(&v, data.data() + static_cast<size_t>(row) * num_grouped + i, sizeof(v));
    return v;
  }
};

// Pose-only sums of the first floor(n / 4) * 4 points into the upper triangle of H, g, c2, max2;
// returns the number of points done (-1: a point is not in front of the camera). Compiled twice on
// x86-64 with GCC or Clang (AccumulatePoseLanes picks at run time): the default SSE2 build and an
// AVX2 + FMA one (one instruction per Lanes operation instead of two; results differ by rounding).
template <typename Model>
[[gnu::always_inline]] inline int AccumulatePoseLanesBody(const double* params, const PointLanes& soa,
                                                 const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                                 double max_r2, Matrix6d* H, Vector6d* g,
                                                 double* c2, double* max2) {
  const int n4 = soa.num_grouped;
  Lanes h[21] = {}, gv[6] = {}, c2v = {}, max2v = {};
  LaneMask in_front = ~LaneMask{};
  LaneMask valid = ~LaneMask{};
  for (int i = 0; i < n4; i += kLanes) {
    const Lanes ox = soa.Load(0, i), oy = soa.Load(1, i), oz = soa.Load(2, i);
    const Lanes iu = soa.Load(3, i), iv = soa.Load(4, i);
    const Lanes y0 = R(0, 0) * ox + R(0, 1) * oy + R(0, 2) * oz;
    const Lanes y1 = R(1, 0) * ox + R(1, 1) * oy + R(1, 2) * oz;
    const Lanes y2 = R(2, 0) * ox + R(2, 1) * oy + R(2, 2) * oz;
    const Lanes z = y2 + t.z();
    in_front &= z > 0.0;  // (a point behind makes the sums garbage; they are discarded)
    const Lanes iz = 1.0 / z;
    const Lanes mx = (y0 + t.x()) * iz, my = (y1 + t.y()) * iz;
    valid &= Model::Radius2(params, mx, my) < max_r2;  // the model's validity region
    Lanes u, v, j00, j01, j10, j11;
    Model::Pixel(params, mx, my, &u, &v, &j00, &j01, &j10, &j11);
    const Lanes r0 = u - iu, r1 = v - iv;
    const Lanes e2 = r0 * r0 + r1 * r1;
    c2v += e2;
    max2v = e2 > max2v ? e2 : max2v;
    // Rows a of J_pixel_point, then J^T = (y x a, a) as in AccumulateView.
    const Lanes a0x = j00 * iz, a0y = j01 * iz, a0z = -(j00 * mx + j01 * my) * iz;
    const Lanes a1x = j10 * iz, a1y = j11 * iz, a1z = -(j10 * mx + j11 * my) * iz;
    const Lanes c0[6] = {y1 * a0z - y2 * a0y, y2 * a0x - y0 * a0z, y0 * a0y - y1 * a0x, a0x, a0y, a0z};
    const Lanes c1[6] = {y1 * a1z - y2 * a1y, y2 * a1x - y0 * a1z, y0 * a1y - y1 * a1x, a1x, a1y, a1z};
    int k = 0;
    for (int b = 0; b < 6; ++b) {
      for (int a = 0; a <= b; ++a, ++k) h[k] += c0[a] * c0[b] + c1[a] * c1[b];
      gv[b] += c0[b] * r0 + c1[b] * r1;
    }
  }
  for (int l = 0; l < kLanes; ++l)
    if (!in_front[l] || !valid[l]) return -1;
  const auto sum = internal::SumLanes;
  int k = 0;
  for (int b = 0; b < 6; ++b) {
    for (int a = 0; a <= b; ++a, ++k) (*H)(a, b) += sum(h[k]);
    (*g)(b) += sum(gv[b]);
  }
  *c2 += sum(c2v);
  for (int l = 0; l < kLanes; ++l) *max2 = std::max(*max2, max2v[l]);
  return n4;
}

#if EYEINHAND_HAVE_AVX2_BUILD
template <typename Model>
EYEINHAND_AVX2_TARGET int AccumulatePoseLanesAvx2(const double* params, const PointLanes& soa,
                                                      const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t, double max_r2,
                                                      Matrix6d* H, Vector6d* g, double* c2,
                                                      double* max2) {
  return AccumulatePoseLanesBody<Model>(params, soa, R, t, max_r2, H, g, c2, max2);
}
#endif

template <typename Model>
int AccumulatePoseLanes(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& t, double max_r2, Matrix6d* H, Vector6d* g,
                        double* c2, double* max2) {
#if EYEINHAND_HAVE_AVX2_BUILD
  if (internal::CpuHasAvx2Fma())
    return AccumulatePoseLanesAvx2<Model>(params, soa, R, t, max_r2, H, g, c2, max2);
#endif
  return AccumulatePoseLanesBody<Model>(params, soa, R, t, max_r2, H, g, c2, max2);
}

template <typename Model, int K>
bool AccumulateView(const double* params, double max_r2, std::span<const PointObservation> points,
                    const Vector6d& pose, const int* free_of_full, ViewSums<K>* sums,
                    const PointLanes* lanes = nullptr) {
  constexpr int N = K + 6;
  const Eigen::Vector3d v = pose.head<3>();
  const Eigen::Vector3d t = pose.tail<3>();
  const Eigen::Matrix3d R = RotationFromVector(v);
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> g = Eigen::Matrix<double, N, 1>::Zero();
  double c2 = 0.0, max2 = 0.0;
  if constexpr (K == 0) {
    if (lanes != nullptr) {
      const int done = AccumulatePoseLanes<Model>(params, *lanes, R, t, max_r2, &H, &g, &c2, &max2);
      if (done < 0) return false;
      points = points.subspan(done);  // the remaining n % 4 points below
    }
  }
  Eigen::Matrix2d J_pm;
  typename Model::ParamJacobian J_params;
  Eigen::Matrix<double, N, 2> Jt;  // J^T of the point
  for (const PointObservation& obs : points) {
    const Eigen::Vector3d y = R * obs.object;
    const Eigen::Vector3d x = y + t;
    if (!(x.z() > 0.0)) return false;
    const double inv_z = 1.0 / x.z();
    const Eigen::Vector2d m(x.x() * inv_z, x.y() * inv_z);
    if (!InValidRegion<Model>(params, m, max_r2)) return false;
    const Eigen::Vector2d r =
        ImageFromNormalizedWithModel<Model>(params, m, &J_pm, K > 0 ? &J_params : nullptr) -
        obs.image;
    const double e2 = r.squaredNorm();
    c2 += e2;
    max2 = std::max(max2, e2);
    // J_pixel_point = J_pixel_m [1/z, 0, -m_x/z; 0, 1/z, -m_y/z].
    const Eigen::Vector3d a0(J_pm(0, 0) * inv_z, J_pm(0, 1) * inv_z,
                             -(J_pm(0, 0) * m.x() + J_pm(0, 1) * m.y()) * inv_z);
    const Eigen::Vector3d a1(J_pm(1, 0) * inv_z, J_pm(1, 1) * inv_z,
                             -(J_pm(1, 0) * m.x() + J_pm(1, 1) * m.y()) * inv_z);
    Jt.template block<3, 1>(K, 0) = y.cross(a0);
    Jt.template block<3, 1>(K + 3, 0) = a0;
    Jt.template block<3, 1>(K, 1) = y.cross(a1);
    Jt.template block<3, 1>(K + 3, 1) = a1;
    if constexpr (K > 0) {
      bool all_free = false;
      if constexpr (K == Model::kNumParams) {
        if (free_of_full == nullptr) {
          Jt.template topRows<K>() = J_params.transpose();
          all_free = true;
        }
      }
      if (!all_free) {
        Jt.template topRows<K>().setZero();
        for (int i = 0; i < Model::kNumParams; ++i)
          if (free_of_full[i] >= 0) Jt.row(free_of_full[i]) += J_params.col(i).transpose();
      }
    }
    for (int b = 0; b < N; ++b)
      for (int a = 0; a <= b; ++a) H(a, b) += Jt(a, 0) * Jt(b, 0) + Jt(a, 1) * Jt(b, 1);
    g.noalias() += Jt * r;
  }
  if (!std::isfinite(c2)) return false;
  H.template triangularView<Eigen::StrictlyLower>() = H.transpose();
  const Eigen::Matrix3d Jl = LeftJacobianSO3(v);
  H.template middleCols<3>(K) = (H.template middleCols<3>(K) * Jl).eval();
  H.template middleRows<3>(K) = (Jl.transpose() * H.template middleRows<3>(K)).eval();
  g.template segment<3>(K) = (Jl.transpose() * g.template segment<3>(K)).eval();
  sums->H = H;
  sums->g = g;
  sums->c2 = c2;
  sums->max2 = max2;
  return true;
}

template <typename Model>
class StructuredSolver {
 public:
  StructuredSolver(const std::vector<std::span<const PointObservation>>& views,
                   const IntrinsicsMap& map)
      : views_(views), map_(map) {
    if (map.num_free == 0)
      for (const auto& view : views) lanes_.emplace_back(view);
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
    // Fixed-size accumulation for every possible number of free intrinsics.
    bool ok = false;
    const bool handled = [&]<int... Ks>(std::integer_sequence<int, Ks...>) {
      return ((nf == Ks && (ok = LinearizeFixed<Ks>(params, poses, lin), true)) || ...);
    }(std::make_integer_sequence<int, std::min(Model::kNumParams, kMaxFixedParams) + 1>{});
    if (handled) return ok;
    return LinearizeGeneral(params, poses, lin);
  }

  template <int K>
  bool LinearizeFixed(const double* params, const std::vector<Vector6d>& poses,
                      Linearization* lin) const {
    bool identity = K == Model::kNumParams;
    for (int i = 0; i < Model::kNumParams && identity; ++i) identity = map_.free_of_full[i] == i;
    const int* free_of_full = identity ? nullptr : map_.free_of_full.data();
    lin->U.setZero(K, K);
    lin->g.setZero(K);
    lin->views.resize(views_.size());
    lin->c2 = 0.0;
    lin->max2 = 0.0;
    const double max_r2 = MaxRadius2(params);
    ViewSums<K> sums;
    for (size_t j = 0; j < views_.size(); ++j) {
      const PointLanes* lanes = j < lanes_.size() ? &lanes_[j] : nullptr;
      if (!AccumulateView<Model, K>(params, max_r2, views_[j], poses[j], free_of_full, &sums, lanes))
        return false;
      ViewBlocks& b = lin->views[j];
      b.V = sums.H.template bottomRightCorner<6, 6>();
      b.g = sums.g.template tail<6>();
      if constexpr (K > 0) {
        lin->U += sums.H.template topLeftCorner<K, K>();
        lin->g += sums.g.template head<K>();
        b.W = sums.H.template topRightCorner<K, 6>();
      } else {
        b.W.resize(0, 6);
      }
      lin->c2 += sums.c2;
      lin->max2 = std::max(lin->max2, sums.max2);
    }
    return std::isfinite(lin->c2);
  }

  bool LinearizeGeneral(const double* params, const std::vector<Vector6d>& poses,
                        Linearization* lin) const {
    const int nf = map_.num_free;
    lin->U.setZero(nf, nf);
    lin->g.setZero(nf);
    lin->views.resize(views_.size());
    lin->c2 = 0.0;
    lin->max2 = 0.0;
    const double max_r2 = MaxRadius2(params);
    typename Model::ParamJacobian J_params;
    Eigen::Matrix<double, 2, 3> J_point;
    Mat2C J_c(2, nf);
    Eigen::Matrix<double, 2, 6> J_p;
    for (size_t j = 0; j < views_.size(); ++j) {
      ViewBlocks& b = lin->views[j];
      b.V.setZero();
      b.W.setZero(nf, 6);
      b.g.setZero();
      const Eigen::Vector3d v = poses[j].head<3>();
      const Eigen::Vector3d t = poses[j].tail<3>();
      const Eigen::Matrix3d R = RotationFromVector(v);
      const Eigen::Matrix3d Jl = LeftJacobianSO3(v);
      for (const PointObservation& obs : views_[j]) {
        const Eigen::Vector3d rx = R * obs.object;
        const Eigen::Vector3d x_in_cam = rx + t;
        if (!(x_in_cam.z() > 0.0)) return false;
        if (!InValidRegion<Model>(params, x_in_cam.head<2>() / x_in_cam.z(), max_r2)) return false;
        const Eigen::Vector2d pixel = ProjectWithModel<Model>(params, x_in_cam, &J_point, &J_params);
        const Eigen::Vector2d r = pixel - obs.image;
        lin->c2 += r.squaredNorm();
        lin->max2 = std::max(lin->max2, r.squaredNorm());
        J_p.leftCols<3>() = -(J_point * Skew(rx)) * Jl;
        J_p.rightCols<3>() = J_point;
        b.V.noalias() += J_p.transpose() * J_p;
        b.g.noalias() += J_p.transpose() * r;
        if (nf > 0) {
          J_c.setZero();
          for (int i = 0; i < Model::kNumParams; ++i)
            if (map_.free_of_full[i] >= 0) J_c.col(map_.free_of_full[i]) += J_params.col(i);
          lin->U.noalias() += J_c.transpose() * J_c;
          lin->g.noalias() += J_c.transpose() * r;
          b.W.noalias() += J_c.transpose() * J_p;
        }
      }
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
  // solution; false when the problem is rank deficient.
  bool Covariance(const Linearization& lin, MatC* cov_c, std::vector<Matrix6d>* cov_p,
                  std::string* why) const {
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
      for (const PointObservation& obs : views_[j]) {
        const Eigen::Vector3d x = R * obs.object + t;
        if (!(x.z() > 0.0)) return false;
        if (!InValidRegion<Model>(params, x.head<2>() / x.z(), max_r2)) return false;
        const double e2 = (ProjectWithModel<Model>(params, x) - obs.image).squaredNorm();
        sum += e2;
        largest = std::max(largest, e2);
      }
    }
    *c2 = sum;
    if (max2 != nullptr) *max2 = largest;
    return std::isfinite(sum);
  }

  size_t NumPoints() const {
    size_t n = 0;
    for (const auto& v : views_) n += v.size();
    return n;
  }

 private:
  const std::vector<std::span<const PointObservation>>& views_;
  const IntrinsicsMap& map_;
  std::vector<PointLanes> lanes_;  // pose only (no free intrinsic), for the vector kernel
  mutable std::array<double, Model::kNumParams> cached_params_ = MakeNanArray();
  mutable double cached_max_r2_ = 0.0;
  static std::array<double, Model::kNumParams> MakeNanArray() {
    std::array<double, Model::kNumParams> a;
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
  }
};

struct SolveOutcome {
  Status status = Status::kOk;
  std::string message;
  bool start_behind = false;  // some point is not in front of the camera at the start
  int iterations = 0;
  Linearization lin;  // at the solution
};

// The relative C2 tolerance of RunLevenbergMarquardt for the statistical stopping rule
// (CalibrationOptions::last_step_sd): a step whose predicted decrease is below
// (last_step_sd sigma)^2 = last_step_sd^2 C2 / dof is shorter than last_step_sd standard
// deviations in the metric of the covariance and is the last one; `floor` (the classic relative
// tolerance) decides for noise-free data.
double StoppingTolerance(double floor, double last_step_sd, int dof) {
  return std::max(floor, last_step_sd * last_step_sd / std::max(1, dof));
}

// Levenberg-Marquardt on the structured problem; params and poses are updated in place.
template <typename Model>
SolveOutcome RunLevenbergMarquardt(const StructuredSolver<Model>& solver, const IntrinsicsMap& map,
                                   std::vector<double>* params, std::vector<Vector6d>* poses,
                                   int max_iterations, double function_tolerance,
                                   double parameter_tolerance) {
  SolveOutcome out;
  const double zero_c2 = 1e-26 * static_cast<double>(std::max<size_t>(1, solver.NumPoints()));
  if (!solver.Linearize(params->data(), *poses, &out.lin)) {
    out.start_behind = true;
    out.status = Status::kDegenerate;
    out.message = "some points lie behind the camera at the initial estimate";
    return out;
  }
  Linearization trial;
  std::vector<double> trial_params(params->size());
  std::vector<Vector6d> trial_poses(poses->size());
  VecC dc;
  std::vector<Vector6d> dp;
  double lambda = 1e-6, nu = 2.0;
  bool converged = out.lin.c2 <= zero_c2;
  int it = 0;
  for (; it < max_iterations && !converged; ++it) {
    if (!solver.Solve(out.lin, lambda, &dc, &dp)) {
      lambda = std::max(lambda * nu, 1e-8);
      nu *= 2.0;
      if (lambda > 1e16) break;
      continue;
    }
    // Candidate and the size of the step relative to the parameters.
    double step2 = 0.0, norm2 = 0.0;
    trial_params = *params;
    for (size_t i = 0; i < params->size(); ++i) {
      const int f = map.free_of_full[i];
      if (f < 0) continue;
      trial_params[i] += dc(f);
      const double scale = std::max(std::abs((*params)[i]), 1e-300);
      step2 += (dc(f) / scale) * (dc(f) / scale);
      norm2 += 1.0;
    }
    for (size_t j = 0; j < poses->size(); ++j) {
      trial_poses[j] = (*poses)[j] + dp[j];
      WrapRotationVector(&trial_poses[j]);
      step2 += dp[j].squaredNorm();
      norm2 += (*poses)[j].squaredNorm();
    }
    const double predicted = -(2.0 * out.lin.g.dot(dc) + [&] {
      double s = 0.0;
      for (size_t j = 0; j < dp.size(); ++j) s += out.lin.views[j].g.dot(dp[j]);
      return 2.0 * s;
    }()) - [&] {
      // -dx^T H dx (the quadratic term of the model decrease)
      double q = dc.size() > 0 ? dc.dot(out.lin.U * dc) : 0.0;
      for (size_t j = 0; j < dp.size(); ++j) {
        q += dp[j].dot(out.lin.views[j].V * dp[j]);
        if (dc.size() > 0) q += 2.0 * dc.dot(out.lin.views[j].W * dp[j]);
      }
      return q;
    }();
    if (predicted >= 0.0 && (predicted <= function_tolerance * out.lin.c2 ||
                             std::sqrt(step2 / std::max(norm2, 1e-300)) <= parameter_tolerance)) {
      // Last step: the model predicts a decrease below the tolerance, so the step is taken after
      // checking only C2 (no new Jacobian); the covariance then comes from the Jacobian one
      // negligible step earlier.
      double c2 = 0.0, max2 = 0.0;
      if (solver.Cost(trial_params.data(), trial_poses, &c2, &max2) && c2 <= out.lin.c2) {
        params->swap(trial_params);
        poses->swap(trial_poses);
        out.lin.c2 = c2;
        out.lin.max2 = max2;  // (lin's Jacobian blocks stay one negligible step old)
      }
      converged = true;
      ++it;
      break;
    }
    const bool valid = solver.Linearize(trial_params.data(), trial_poses, &trial);
    if (valid && trial.c2 < out.lin.c2) {
      const double rho = predicted > 0.0 ? (out.lin.c2 - trial.c2) / predicted : 1.0;
      const double rel_decrease = (out.lin.c2 - trial.c2) / out.lin.c2;
      params->swap(trial_params);
      poses->swap(trial_poses);
      std::swap(out.lin, trial);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      lambda = std::max(lambda, 1e-12);
      nu = 2.0;
      // Relative step: intrinsics relative to themselves, poses relative to their norm.
      const double rel_step = std::sqrt(step2 / std::max(norm2, 1e-300));
      if (rel_decrease <= function_tolerance || rel_step <= parameter_tolerance ||
          out.lin.c2 <= zero_c2)
        converged = true;
    } else {
      const double rel_step = std::sqrt(step2 / std::max(norm2, 1e-300));
      if (rel_step <= parameter_tolerance) {
        converged = true;  // at machine precision: no smaller step can decrease C2
        ++it;
        break;
      }
      lambda *= nu;
      nu *= 2.0;
      if (lambda > 1e16) break;
    }
  }
  out.iterations = it;
  if (!converged) {
    out.status = Status::kNoConvergence;
    std::ostringstream msg;
    msg << "no convergence after " << it << " iterations (C2 = " << out.lin.c2 << " px^2)";
    out.message = msg.str();
  }
  return out;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const auto names = CameraParamNames(model);
  for (const auto& [name, value] : fixed) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fail("parameter '" + name + "' is not a parameter of the " +
                  std::string(CameraModelName(model)) + " model");
    if (std::isinf(value)) return fail("fixed value of '" + name + "' is not finite");
  }
  const auto defaults = CameraDefaultFixedParams(model);
  for (const std::string& name : freed) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fail("parameter '" + name + "' is not a parameter of the " +
                  std::string(CameraModelName(model)) + " model");
    if (std::find(defaults.begin(), defaults.end(), name) == defaults.end())
      return fail("parameter '" + name + "' is free by default (only " +
                  [&] {
                    std::string list;
                    for (std::string_view n : defaults) list += (list.empty() ? "" : ", ") + std::string(n);
                    return list.empty() ? std::string("none") : list;
                  }() + " can be freed)");
    if (fixed.count(name)) return fail("parameter '" + name + "' is both fixed and freed");
  }
  if (equal_focal && (fixed.count("fx") || fixed.count("fy")))
    return fail("equal_focal cannot be combined with fixing fx or fy");
  if (initial_camera && initial_camera->model() != model)
    return fail("initial_camera has a different model than options.model");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0) || !(parameter_tolerance >= 0.0))
    return fail("tolerances must be >= 0");
  if (!(last_step_sd >= 0.0 && last_step_sd <= 1.0)) return fail("last_step_sd must be in [0, 1]");
  return true;
}

namespace {

struct Initialization {
  Status status = Status::kOk;
  std::string message;
  Camera camera;
  std::vector<Rigid3> cam_from_object;
};

Initialization Fail(Status status, std::string message) {
  Initialization out;
  out.status = status;
  out.message = std::move(message);
  return out;
}

std::string ViewLabel(const View& view, size_t index) {
  return view.name.empty() ? "view " + std::to_string(index) : "view '" + view.name + "'";
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool IsWideAngleModel(CameraModelId model) {
  return model == CameraModelId::kFisheye || model == CameraModelId::kDoubleSphere ||
         model == CameraModelId::kEucm;
}

// Checks the views and computes the linear initial estimate: Lagrange (3.6)-(3.14) when some view
// has >= 6 non-coplanar points, otherwise (planar views) the generic ray model for the wide-angle
// models (wide_angle_init.cc) or Zhang's homography method; then every view's pose by the
// linear pose method (3.16) with those intrinsics.
Initialization Initialize(const std::vector<View>& views, int width, int height,
                          const CalibrationOptions& options) {
  if (views.empty()) return Fail(Status::kInvalidInput, "no views");
  std::vector<int> non_planar, planar;
  for (size_t j = 0; j < views.size(); ++j) {
    const View& view = views[j];
    const PointSetShape shape = AnalysePointSet(view.points);
    const std::string label = ViewLabel(view, j);
    if (!shape.all_finite) return Fail(Status::kInvalidInput, label + ": a point is not finite");
    if (view.points.size() < 4)
      return Fail(Status::kInvalidInput, label + " has " + std::to_string(view.points.size()) +
                                             " points: at least 4 (coplanar) or 6 are needed");
    if (shape.collinear) return Fail(Status::kDegenerate, label + ": the object points are collinear");
    if (shape.coplanar) {
      planar.push_back(static_cast<int>(j));
    } else if (view.points.size() >= 6) {
      non_planar.push_back(static_cast<int>(j));
    } else {
      return Fail(Status::kInvalidInput,
                  label + " has " + std::to_string(view.points.size()) +
                      " non-coplanar points: at least 6 are needed");
    }
  }

  Initialization init;
  std::optional<Rigid3> lagrange_pose;
  if (options.initial_camera) {
    std::string why;
    if (!options.initial_camera->IsValid(&why)) return Fail(Status::kInvalidInput, "initial camera: " + why);
    init.camera = *options.initial_camera;
    init.camera = Camera(options.model, width, height, init.camera.params());
  } else {
    std::vector<double> pinhole(4);
    internal::WideAngleStart wide;
    if (!non_planar.empty()) {
      std::vector<std::vector<double>> per_view(4);
      std::string last_error;
      Status last_status = Status::kOk;
      for (int j : non_planar) {
        const LinearCalibrationResult lin = CalibrateLinear(views[j].points, width, height);
        if (!lin.IsUsable()) {
          last_error = ViewLabel(views[j], j) + ": " + lin.message;
          last_status = lin.status;
          continue;
        }
        for (int i = 0; i < 4; ++i) per_view[i].push_back(lin.camera.params()[i]);
        // One view: its Lagrange pose (3.14) goes with these intrinsics, no need for (3.16).
        if (views.size() == 1) lagrange_pose = lin.cam_from_object;
      }
      if (per_view[0].empty()) return Fail(last_status, last_error);
      for (int i = 0; i < 4; ++i) pinhole[i] = Median(per_view[i]);
    } else if (IsWideAngleModel(options.model) &&
               (wide = internal::InitializeWideAngleFromPlanarViews(views, options.model, width,
                                                                   height))
                       .status == Status::kOk) {
      // The wide-angle models start from the generic ray model, not from a pinhole guess.
    } else {
      std::vector<View> planar_views;
      for (int j : planar) planar_views.push_back(views[j]);
      const PlanarInitResult zhang =
          InitializeFromPlanarViews(planar_views, options.model, width, height, options.equal_focal);
      if (!zhang.IsUsable()) return Fail(zhang.status, zhang.message);
      for (int i = 0; i < 4; ++i) pinhole[i] = zhang.camera.params()[i];
    }
    if (wide.status == Status::kOk) {
      init.camera = wide.camera;
    } else {
      std::vector<double> params(NumCameraParams(options.model), 0.0);
      std::copy(pinhole.begin(), pinhole.end(), params.begin());
      // The start of the model's own parameters: the pinhole (eucm alpha = 0 with beta = 1,
      // double-sphere alpha = xi = 0, distortion 0).
      if (options.model == CameraModelId::kEucm) params[EucmModel::kBeta] = 1.0;
      init.camera = Camera(options.model, width, height, params);
    }
  }
  // Fixed values and the equal-focal constraint apply to the starting point.
  auto& p = init.camera.params();
  if (options.equal_focal) p[0] = p[1] = 0.5 * (p[0] + p[1]);
  for (const auto& [name, value] : options.fixed)
    if (!std::isnan(value)) p[init.camera.ParamIndex(name)] = value;
  std::string why;
  if (!init.camera.IsValid(&why)) return Fail(Status::kDegenerate, "initial estimate: " + why);

  init.cam_from_object.resize(views.size());
  if (lagrange_pose) {
    init.cam_from_object[0] = *lagrange_pose;
    return init;
  }
  for (size_t j = 0; j < views.size(); ++j) {
    const LinearPoseResult pose = EstimatePoseLinear(init.camera, views[j].points);
    if (!pose.IsUsable()) return Fail(pose.status, ViewLabel(views[j], j) + ": " + pose.message);
    init.cam_from_object[j] = pose.cam_from_object;
  }
  return init;
}

IntrinsicsMap MakeMap(const Camera& camera, const CalibrationOptions& options) {
  IntrinsicsMap map;
  map.free_of_full.assign(camera.NumParams(), -1);
  const auto defaults = CameraDefaultFixedParams(camera.model());
  for (int i = 0; i < camera.NumParams(); ++i) {
    const std::string name(camera.ParamNames()[i]);
    if (options.fixed.count(name)) continue;
    if (std::find(defaults.begin(), defaults.end(), name) != defaults.end() &&
        !options.freed.count(name))
      continue;
    if (options.equal_focal && i == 1) {
      map.free_of_full[1] = map.free_of_full[0];
      continue;
    }
    map.free_of_full[i] = map.num_free++;
  }
  return map;
}

// Per-view and global residual statistics of the model.
template <typename Model>
void FillResiduals(const std::vector<View>& views, const Camera& camera, CalibrationResult* result) {
  double c2 = 0.0, max_px = 0.0;
  int n = 0;
  for (size_t j = 0; j < views.size(); ++j) {
    ViewCalibration& vc = result->views[j];
    double view_c2 = 0.0, view_max = 0.0;
    for (const PointObservation& obs : views[j].points) {
      const Eigen::Vector3d x = vc.cam_from_object * obs.object;
      const double e = (ProjectWithModel<Model>(camera.params().data(), x) - obs.image).norm();
      view_c2 += e * e;
      view_max = std::max(view_max, e);
    }
    vc.num_points = static_cast<int>(views[j].points.size());
    vc.rms_px = std::sqrt(view_c2 / std::max(1, vc.num_points));
    vc.max_px = view_max;
    c2 += view_c2;
    max_px = std::max(max_px, view_max);
    n += vc.num_points;
  }
  result->c2 = c2;
  result->num_points = n;
  result->rms_px = std::sqrt(c2 / std::max(1, n));
  result->max_px = max_px;
}

template <typename Model>
CalibrationResult CalibrateWithModel(const std::vector<View>& views, int width, int height,
                                     const CalibrationOptions& options) {
  CalibrationResult result;
  result.linear_only = options.linear_only;
  Initialization init = Initialize(views, width, height, options);
  if (init.status != Status::kOk) {
    result.status = init.status;
    result.message = init.message;
    return result;
  }
  const IntrinsicsMap map = MakeMap(init.camera, options);
  result.num_free_params = map.num_free + 6 * static_cast<int>(views.size());
  result.views.resize(views.size());
  for (size_t j = 0; j < views.size(); ++j) {
    result.views[j].name = views[j].name;
    result.views[j].cam_from_object = init.cam_from_object[j];
  }
  result.camera = init.camera;
  result.stddev.assign(init.camera.NumParams(), 0.0);
  result.num_points = 0;
  for (const View& v : views) result.num_points += static_cast<int>(v.points.size());
  result.dof = 2 * result.num_points - result.num_free_params;
  if (result.dof <= 0) {
    result.status = Status::kInvalidInput;
    result.message = std::to_string(result.num_points) + " points give " +
                     std::to_string(2 * result.num_points) + " equations for " +
                     std::to_string(result.num_free_params) + " unknowns: add points or views";
    return result;
  }
  if (options.linear_only) {
    FillResiduals<Model>(views, result.camera, &result);
    result.status = Status::kOk;
    result.sigma_px = std::sqrt(result.c2 / result.dof);
    result.message = "linear estimate only (no standard deviations)";
    return result;
  }

  std::vector<std::span<const PointObservation>> view_points;
  for (const View& v : views) view_points.emplace_back(v.points);
  const StructuredSolver<Model> solver(view_points, map);
  std::vector<Vector6d> poses;
  for (const Rigid3& pose : init.cam_from_object) poses.push_back(ParamsFromPose(pose));
  std::vector<double> params = init.camera.params();
  SolveOutcome outcome = RunLevenbergMarquardt(
      solver, map, &params, &poses, options.max_iterations,
      StoppingTolerance(options.function_tolerance, options.last_step_sd, result.dof),
      options.parameter_tolerance);
  result.iterations = outcome.iterations;
  result.camera = Camera(options.model, width, height, params);
  for (size_t j = 0; j < views.size(); ++j) result.views[j].cam_from_object = PoseFromParams(poses[j]);
  FillResiduals<Model>(views, result.camera, &result);
  result.sigma_px = std::sqrt(result.c2 / result.dof);
  result.status = outcome.status;
  result.message = outcome.message;
  if (outcome.status != Status::kOk) return result;
  std::string why;
  if (!result.camera.IsValid(&why)) {
    result.status = Status::kDegenerate;
    result.message = "the solution is not a valid camera: " + why;
    return result;
  }

  MatC cov_c;
  std::vector<Matrix6d> cov_p;
  if (!solver.Covariance(outcome.lin, &cov_c, &cov_p, &why)) {
    result.status = Status::kDegenerate;
    result.message = why;
    return result;
  }
  if (options.compute_covariance) {
    const double s2 = result.sigma_px * result.sigma_px;
    const int k = result.camera.NumParams();
    result.covariance = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (map.free_of_full[a] >= 0 && map.free_of_full[b] >= 0)
          result.covariance(a, b) = s2 * cov_c(map.free_of_full[a], map.free_of_full[b]);
    for (int a = 0; a < k; ++a) result.stddev[a] = std::sqrt(std::max(0.0, result.covariance(a, a)));
    for (size_t j = 0; j < views.size(); ++j)
      result.views[j].pose_stddev = (s2 * cov_p[j].diagonal()).cwiseMax(0.0).cwiseSqrt();
  }
  std::ostringstream msg;
  msg << "converged in " << result.iterations << " iterations, RMS " << result.rms_px << " px";
  result.message = msg.str();
  return result;
}

}  // namespace

CalibrationResult CalibrateCamera(const std::vector<View>& views, int width, int height,
                                  const CalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    CalibrationResult result;
    result.status = Status::kInvalidInput;
    result.message = why;
    return result;
  }
  if (width <= 0 || height <= 0) {
    CalibrationResult result;
    result.status = Status::kInvalidInput;
    result.message = "image size must be positive";
    return result;
  }
  return VisitCameraModel(options.model, [&](auto model) {
    return CalibrateWithModel<decltype(model)>(views, width, height, options);
  });
}

PoseResult EstimatePose(const Camera& camera, std::span<const PointObservation> points,
                        const PoseOptions& options) {
  PoseResult result;
  std::string why;
  if (!camera.IsValid(&why)) {
    result.status = Status::kInvalidInput;
    result.message = "camera: " + why;
    return result;
  }
  if (!(options.last_step_sd >= 0.0 && options.last_step_sd <= 1.0)) {
    result.status = Status::kInvalidInput;
    result.message = "pose options: last_step_sd must be in [0, 1]";
    return result;
  }
  // The nonlinear step polishes the pose and tests the depths: the linear step skips both.
  internal::LinearPoseOptions linear_options;
  linear_options.polish = options.linear_only;
  linear_options.reproject = options.linear_only;
  linear_options.resolve_translation = !options.linear_only;
  LinearPoseResult linear = internal::EstimatePoseLinear(camera, points, linear_options);
  if (!linear.IsUsable()) {
    result.status = linear.status;
    result.message = linear.message;
    return result;
  }
  result.linear_cam_from_object = linear.cam_from_object;
  result.cam_from_object = linear.cam_from_object;
  const int n = static_cast<int>(points.size());
  const int dof = 2 * n - 6;
  return VisitCameraModel(camera.model(), [&](auto model) {
    using Model = decltype(model);
    auto residuals = [&](const Rigid3& pose) {
      double c2 = 0.0, max_px = 0.0;
      for (const PointObservation& obs : points) {
        const double e =
            (ProjectWithModel<Model>(camera.params().data(), pose * obs.object) - obs.image).norm();
        c2 += e * e;
        max_px = std::max(max_px, e);
      }
      result.c2 = c2;
      result.rms_px = std::sqrt(c2 / std::max(1, n));
      result.max_px = max_px;
      result.sigma_px = dof > 0 ? std::sqrt(c2 / dof) : 0.0;
    };
    if (options.linear_only) {
      residuals(result.cam_from_object);
      result.status = Status::kOk;
      result.message = "linear estimate only (no standard deviations)";
      return result;
    }
    if (dof <= 0) {
      result.status = Status::kInvalidInput;
      result.message = "at least 4 points are needed for the nonlinear pose";
      return result;
    }
    const std::vector<std::span<const PointObservation>> views = {points};
    IntrinsicsMap map;
    map.free_of_full.assign(camera.NumParams(), -1);
    const StructuredSolver<Model> solver(views, map);
    std::vector<Vector6d> poses = {ParamsFromPose(linear.cam_from_object)};
    std::vector<double> params = camera.params();
    SolveOutcome outcome = RunLevenbergMarquardt(
        solver, map, &params, &poses, options.max_iterations,
        StoppingTolerance(1e-10, options.last_step_sd, dof), 1e-10);
    result.iterations = outcome.iterations;
    result.cam_from_object = PoseFromParams(poses[0]);
    result.status = outcome.status;
    result.message = outcome.message;
    if (outcome.start_behind) {
      internal::CheckLinearPose(camera, points, &linear);  // the linear step's own message
      if (!linear.IsUsable()) {
        result.status = linear.status;
        result.message = linear.message;
      }
    }
    if (outcome.status != Status::kOk) {
      residuals(result.cam_from_object);
    } else {
      result.c2 = outcome.lin.c2;
      result.rms_px = std::sqrt(outcome.lin.c2 / std::max(1, n));
      result.max_px = std::sqrt(outcome.lin.max2);
      result.sigma_px = std::sqrt(outcome.lin.c2 / dof);
    }
    if (outcome.status != Status::kOk) return result;
    MatC cov_c;
    std::vector<Matrix6d> cov_p;
    std::string why;
    if (!solver.Covariance(outcome.lin, &cov_c, &cov_p, &why)) {
      result.status = Status::kDegenerate;
      result.message = why;
      return result;
    }
    if (options.compute_covariance) {
      result.covariance = result.sigma_px * result.sigma_px * cov_p[0];
      result.stddev = result.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
    std::ostringstream msg;
    msg << "converged in " << result.iterations << " iterations, RMS " << result.rms_px << " px";
    result.message = msg.str();
    return result;
  });
}


PredictedUncertainty PredictCalibrationUncertainty(const std::vector<View>& views,
                                                   const Camera& camera,
                                                   const std::vector<Rigid3>& cam_from_object,
                                                   const CalibrationOptions& options,
                                                   double sigma_px) {
  PredictedUncertainty out;
  std::string why;
  if (!options.IsValid(&why) || !camera.IsValid(&why)) {
    out.message = why;
    return out;
  }
  EYEINHAND_CHECK(views.size() == cam_from_object.size(), "one pose per view is needed");
  EYEINHAND_CHECK(camera.model() == options.model, "camera model differs from options.model");
  return VisitCameraModel(camera.model(), [&](auto model) {
    using Model = decltype(model);
    const IntrinsicsMap map = MakeMap(camera, options);
    std::vector<std::span<const PointObservation>> view_points;
    for (const View& v : views) view_points.emplace_back(v.points);
    const StructuredSolver<Model> solver(view_points, map);
    std::vector<Vector6d> poses;
    for (const Rigid3& pose : cam_from_object) poses.push_back(ParamsFromPose(pose));
    Linearization lin;
    if (!solver.Linearize(camera.params().data(), poses, &lin)) {
      out.status = Status::kDegenerate;
      out.message = "some points lie behind the camera";
      return out;
    }
    MatC cov_c;
    std::vector<Matrix6d> cov_p;
    if (!solver.Covariance(lin, &cov_c, &cov_p, &why)) {
      out.status = Status::kDegenerate;
      out.message = why;
      return out;
    }
    const double s2 = sigma_px * sigma_px;
    const int k = camera.NumParams();
    out.camera_covariance = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (map.free_of_full[a] >= 0 && map.free_of_full[b] >= 0)
          out.camera_covariance(a, b) = s2 * cov_c(map.free_of_full[a], map.free_of_full[b]);
    out.camera_stddev.resize(k);
    for (int a = 0; a < k; ++a) out.camera_stddev[a] = std::sqrt(out.camera_covariance(a, a));
    for (const Matrix6d& c : cov_p) out.pose_stddev.push_back((s2 * c.diagonal()).cwiseSqrt());
    out.status = Status::kOk;
    return out;
  });
}

}  // namespace eyeinhand
