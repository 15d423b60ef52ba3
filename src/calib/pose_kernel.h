// Private to the calib module: the normal equations of one view's points for the calibration and
// pose solvers (schur_solver.h), in the pose parameterisation of RR-0994 (3.15)-(3.16): rotation
// vector T = t U then translation, d(R(T) x)/dT = -[R x]x J_l(T).
//
// The points of a view go four at a time through vector kernels (the GCC/Clang vector extension,
// lanes.h): AccumulatePoseLanes for the pose-only sums (K = 0), AccumulateLanes with K free
// intrinsics (the model's parameter Jacobian on the lanes, the blocks intrinsics x intrinsics,
// intrinsics x pose and pose x pose of one view) and CostLanes for C2 alone; the n % 4 remaining
// points go through the scalar code of AccumulateView. Both evaluate the camera model through
// its templates (camera/camera_models.h: Pixel<T>, ParamRows<T>, T = double or Lanes), so no
// model formula is copied here. calibrate_test.cc checks the kernels against the scalar code
// and against central differences of Camera::Project for every model.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/camera/camera_models.h"
#include "eyeinhand/geometry/rotation.h"
#include "lanes.h"

namespace eyeinhand::internal {

// Pose parameters: rotation vector (rad) then translation.
inline Rigid3 PoseFromParams(const Vector6d& p) {
  return Rigid3::FromRotationVector(p.head<3>(), p.tail<3>());
}
inline Vector6d ParamsFromPose(const Rigid3& pose) {
  Vector6d p;
  p << pose.RotationVector(), pose.translation;
  return p;
}

// Keeps the rotation vector in the ball of radius pi (same rotation).
inline void WrapRotationVector(Vector6d* p) {
  const double t = p->head<3>().norm();
  if (t > kPi) p->head<3>() *= (t - 2.0 * kPi) / t;
}

constexpr int kMaxParams = 17;  // the most parameters of a model (RationalModel)

// Sums of one view over its points: the normal equations in N = K + 6 unknowns (K free
// intrinsics, then the pose: rotation vector, translation), fixed size.
// K = kDynamicFree: the number of free intrinsics known at run time (dynamic sizes, at most
// kMaxParams + 6 unknowns).
constexpr int kDynamicFree = -1;
template <int K>
struct ViewSums {
  static constexpr int N = K >= 0 ? K + 6 : Eigen::Dynamic;
  static constexpr int kMaxN = K >= 0 ? K + 6 : kMaxParams + 6;
  Eigen::Matrix<double, N, N, 0, kMaxN, kMaxN> H;  // J^T J
  Eigen::Matrix<double, N, 1, 0, kMaxN, 1> g;      // J^T r
  double c2 = 0.0;
  double max2 = 0.0;  // largest squared point distance
};

// Accumulates ViewSums<K> of the points seen from `pose`; false if a point is not in front of
// the camera or C2 is not finite. K = 0: pose only. For K != 0, free_of_full maps the model's
// parameters to the K free ones (nullptr: all free, K == Model::kNumParams).
// Per point the pose Jacobian is formed for a rotation increment on the left,
// d(exp(d) y)/dd = -[y]x with y = R x_o, whose rows are y x a for the rows a of J_pixel_point
// (no 3x3 products); the sums are mapped to the rotation vector by J_l(T) once per view
// (d(R(T) x)/dT = -[R x]x J_l(T)). Only the upper triangle of J^T J is accumulated.
// The vector kernels (below) take four points at a time: two SSE2 instructions per operation on
// x86-64, one with AVX2 + FMA, plain scalar code on targets without vectors. Their arithmetic is
// AccumulateView's, point for point; only the order of the sums differs. Timed in
// docs/benchmarks.md.

// Per-point weighting by the image covariance C = image_cov of a point (target/view.h): its
// residual and Jacobian rows are multiplied by L^-1, C = L L^T (Cholesky), so that the criterion
// sums |L^-1 r|^2 = r^T C^-1 r: RR-0994 (3.15) with a covariance per point, the maximum-likelihood
// criterion for Gaussian noise of that covariance. L^-1 = (w00 0; w10 w11) is stored as
// (w00, w10, w11); a point without image_cov (zero) keeps the identity.
inline bool WhiteningOf(const Eigen::Matrix2d& cov, Eigen::Vector3d* w) {
  const double a = cov(0, 0), b = 0.5 * (cov(0, 1) + cov(1, 0)), c = cov(1, 1);
  if (!(a > 0.0) || !std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) return false;
  const double l00 = std::sqrt(a), l10 = b / l00, d = c - l10 * l10;
  if (!(d > 0.0)) return false;
  const double l11 = std::sqrt(d);
  *w = Eigen::Vector3d(1.0 / l00, -l10 / (l00 * l11), 1.0 / l11);
  return w->allFinite();
}

// The whitening of each point of a view; empty when no point has an image_cov (the unweighted
// criterion). Points whose image_cov is not positive definite get the identity (CalibrateCamera
// and EstimatePose refuse them before).
inline std::vector<Eigen::Vector3d> ViewWhitening(std::span<const PointObservation> points) {
  std::vector<Eigen::Vector3d> w;
  bool any = false;
  for (const PointObservation& p : points) any = any || !p.image_cov.isZero();
  if (!any) return w;
  w.assign(points.size(), Eigen::Vector3d(1.0, 0.0, 1.0));
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].image_cov.isZero() && !WhiteningOf(points[i].image_cov, &w[i]))
      w[i] = Eigen::Vector3d(1.0, 0.0, 1.0);
  return w;
}

// Applies a whitening (w00, w10, w11) to the two rows of a residual or Jacobian.
template <typename Rows>
inline void Whiten(const Eigen::Vector3d& w, Rows* m) {
  m->row(1) = w(1) * m->row(0) + w(2) * m->row(1);
  m->row(0) *= w(0);
}

// The pixel and J_pixel_m of every camera model on Lanes come from the model's own Pixel<T>
// template (camera/camera_models.h): the vector kernel and the scalar path share the formulas.
// The points of a view as five arrays (object x, y, z, image u, v) of the first
// floor(n / 4) * 4 points, for vector loads (building Lanes from the interleaved points
// goes through the stack and stalls on store forwarding); three more (w00, w10, w11) when the
// view is weighted (`whitening` of ViewWhitening not empty).
struct PointLanes {
  int num_grouped = 0;
  bool weighted = false;
  std::vector<double> data;  // 5 or 8 rows of num_grouped values (no alignment assumed: loadu)
  PointLanes(std::span<const PointObservation> points, const std::vector<Eigen::Vector3d>& whitening)
      : num_grouped(static_cast<int>(points.size()) / kLanes * kLanes),
        weighted(!whitening.empty()),
        data((weighted ? 8 : 5) * static_cast<size_t>(num_grouped)) {
    for (int i = 0; i < num_grouped; ++i) {
      const PointObservation& p = points[i];
      const double v[5] = {p.object.x(), p.object.y(), p.object.z(), p.image.x(), p.image.y()};
      for (int r = 0; r < 5; ++r) data[static_cast<size_t>(r) * num_grouped + i] = v[r];
      if (weighted)
        for (int r = 0; r < 3; ++r) data[static_cast<size_t>(5 + r) * num_grouped + i] = whitening[i](r);
    }
  }
  [[gnu::always_inline]] Lanes Load(int row, int i) const {
    Lanes v;
    std::memcpy(&v, data.data() + static_cast<size_t>(row) * num_grouped + i, sizeof(v));
    return v;
  }
};

// One group of four points of a view seen from (R, t): normalised coordinates, residuals and the
// transposed pose Jacobian rows (c0: u, c1: v; rotation increment on the left, then translation),
// whitened when kWeighted. `ok` loses the lanes whose point is not in front of the camera or
// outside the model's validity region (their sums are garbage and are discarded by the caller).
struct LaneGroup {
  Lanes mx, my, r0, r1, e2;
  Lanes c0[6], c1[6];
  Lanes w00, w10, w11;  // kWeighted only
};

template <typename Model, bool kWeighted>
[[gnu::always_inline]] inline void ProjectLaneGroup(const double* params, const PointLanes& soa, int i,
                                                    const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                                    double max_r2, LaneGroup* q, LaneMask* ok) {
  const Lanes ox = soa.Load(0, i), oy = soa.Load(1, i), oz = soa.Load(2, i);
  const Lanes iu = soa.Load(3, i), iv = soa.Load(4, i);
  const Lanes y0 = R(0, 0) * ox + R(0, 1) * oy + R(0, 2) * oz;
  const Lanes y1 = R(1, 0) * ox + R(1, 1) * oy + R(1, 2) * oz;
  const Lanes y2 = R(2, 0) * ox + R(2, 1) * oy + R(2, 2) * oz;
  const Lanes z = y2 + t.z();
  *ok &= z > 0.0;
  const Lanes iz = 1.0 / z;
  const Lanes mx = (y0 + t.x()) * iz, my = (y1 + t.y()) * iz;
  *ok &= Model::Radius2(params, mx, my) < max_r2;  // the model's validity region
  Lanes u, v, j00, j01, j10, j11;
  Model::Pixel(params, mx, my, &u, &v, &j00, &j01, &j10, &j11);
  Lanes r0 = u - iu, r1 = v - iv;
  if constexpr (kWeighted) {
    q->w00 = soa.Load(5, i), q->w10 = soa.Load(6, i), q->w11 = soa.Load(7, i);
    r1 = q->w10 * r0 + q->w11 * r1;
    r0 = q->w00 * r0;
    j10 = q->w10 * j00 + q->w11 * j10;
    j11 = q->w10 * j01 + q->w11 * j11;
    j00 = q->w00 * j00;
    j01 = q->w00 * j01;
  }
  q->mx = mx, q->my = my, q->r0 = r0, q->r1 = r1;
  q->e2 = r0 * r0 + r1 * r1;
  // Rows a of J_pixel_point, then J^T = (y x a, a) as in AccumulateView.
  const Lanes a0x = j00 * iz, a0y = j01 * iz, a0z = -(j00 * mx + j01 * my) * iz;
  const Lanes a1x = j10 * iz, a1y = j11 * iz, a1z = -(j10 * mx + j11 * my) * iz;
  q->c0[0] = y1 * a0z - y2 * a0y, q->c0[1] = y2 * a0x - y0 * a0z, q->c0[2] = y0 * a0y - y1 * a0x;
  q->c0[3] = a0x, q->c0[4] = a0y, q->c0[5] = a0z;
  q->c1[0] = y1 * a1z - y2 * a1y, q->c1[1] = y2 * a1x - y0 * a1z, q->c1[2] = y0 * a1y - y1 * a1x;
  q->c1[3] = a1x, q->c1[4] = a1y, q->c1[5] = a1z;
}

// Pose-only sums of the first floor(n / 4) * 4 points into the upper triangle of H, g, c2, max2;
// returns the number of points done (-1: a point is not in front of the camera). Compiled twice on
// x86-64 with GCC or Clang (AccumulatePoseLanes picks at run time): the default SSE2 build and an
// AVX2 + FMA one (one instruction per Lanes operation instead of two; results differ by rounding).
// kWeighted: the residuals and J_pixel_m rows whitened by each point's (w00, w10, w11).
template <typename Model, bool kWeighted>
[[gnu::always_inline]] inline int AccumulatePoseLanesBody(const double* params, const PointLanes& soa,
                                                 const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                                 double max_r2, Matrix6d* H, Vector6d* g,
                                                 double* c2, double* max2) {
  const int n4 = soa.num_grouped;
  Lanes h[21] = {}, gv[6] = {}, c2v = {}, max2v = {};
  LaneMask ok = ~LaneMask{};
  LaneGroup q;
  for (int i = 0; i < n4; i += kLanes) {
    ProjectLaneGroup<Model, kWeighted>(params, soa, i, R, t, max_r2, &q, &ok);
    c2v += q.e2;
    max2v = q.e2 > max2v ? q.e2 : max2v;
    int k = 0;
    for (int b = 0; b < 6; ++b) {
      for (int a = 0; a <= b; ++a, ++k) h[k] += q.c0[a] * q.c0[b] + q.c1[a] * q.c1[b];
      gv[b] += q.c0[b] * q.r0 + q.c1[b] * q.r1;
    }
  }
  for (int l = 0; l < kLanes; ++l)
    if (!ok[l]) return -1;
  const auto sum = SumLanes;
  int k = 0;
  for (int b = 0; b < 6; ++b) {
    for (int a = 0; a <= b; ++a, ++k) (*H)(a, b) += sum(h[k]);
    (*g)(b) += sum(gv[b]);
  }
  *c2 += sum(c2v);
  for (int l = 0; l < kLanes; ++l) *max2 = std::max(*max2, max2v[l]);
  return n4;
}

// The free intrinsics of the lanes kernel: the model's parameter `full[k]` adds its Jacobian
// column to free parameter `free[k]` (equal_focal: fx and fy both to one), num_free of them.
struct LaneFreeMap {
  int num_free = 0;
  int count = 0;
  int full[kMaxParams] = {};
  int free[kMaxParams] = {};
  explicit LaneFreeMap(std::span<const int> free_of_full) {
    for (size_t i = 0; i < std::min<size_t>(free_of_full.size(), kMaxParams); ++i)
      if (free_of_full[i] >= 0) {
        full[count] = static_cast<int>(i);
        free[count++] = free_of_full[i];
        num_free = std::max(num_free, free_of_full[i] + 1);
      }
  }
};

// Sums of the first floor(n / 4) * 4 points with free intrinsics: the upper triangle of the
// N x N normal matrix H (column-major, leading dimension ldh; N = K + 6, the K free intrinsics
// first, then the pose as in the pose-only kernel) and g, c2, max2. Per group the model's
// ParamRows on the lanes gives J_pixel_params, mapped to the free parameters by `map`. Returns
// the number of points done, -1 when a point is not in front of the camera. (The loops over the
// N columns run to map.num_free: unrolling them for a compile-time K measured slower.)
template <typename Model, bool kWeighted>
[[gnu::always_inline]] inline int AccumulateLanesBody(const double* params, const PointLanes& soa,
                                                      const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t, double max_r2,
                                                      const LaneFreeMap& map, double* H, int ldh,
                                                      double* g, double* c2, double* max2) {
  constexpr int kMaxN = Model::kNumParams + 6;
  const int K = map.num_free, N = K + 6, num_h = N * (N + 1) / 2;
  const int n4 = soa.num_grouped;
  Lanes h[kMaxN * (kMaxN + 1) / 2], gv[kMaxN], c0[kMaxN], c1[kMaxN];
  for (int k = 0; k < num_h; ++k) h[k] = Lanes{};
  for (int k = 0; k < N; ++k) gv[k] = Lanes{};
  Lanes c2v = {}, max2v = {};
  LaneMask ok = ~LaneMask{};
  LaneGroup q;
  Lanes ju[Model::kNumParams], jv[Model::kNumParams];
  for (int i = 0; i < n4; i += kLanes) {
    ProjectLaneGroup<Model, kWeighted>(params, soa, i, R, t, max_r2, &q, &ok);
    c2v += q.e2;
    max2v = q.e2 > max2v ? q.e2 : max2v;
    Model::ParamRows(params, q.mx, q.my, ju, jv);
    for (int f = 0; f < K; ++f) c0[f] = c1[f] = Lanes{};
    for (int k = 0; k < map.count; ++k) {
      c0[map.free[k]] += ju[map.full[k]];
      c1[map.free[k]] += jv[map.full[k]];
    }
    if constexpr (kWeighted) {
      for (int f = 0; f < K; ++f) {
        c1[f] = q.w10 * c0[f] + q.w11 * c1[f];
        c0[f] = q.w00 * c0[f];
      }
    }
    for (int a = 0; a < 6; ++a) c0[K + a] = q.c0[a], c1[K + a] = q.c1[a];
    int k = 0;
    for (int b = 0; b < N; ++b) {
      const Lanes b0 = c0[b], b1 = c1[b];
      for (int a = 0; a <= b; ++a, ++k) h[k] += c0[a] * b0 + c1[a] * b1;
      gv[b] += b0 * q.r0 + b1 * q.r1;
    }
  }
  for (int l = 0; l < kLanes; ++l)
    if (!ok[l]) return -1;
  int k = 0;
  for (int b = 0; b < N; ++b) {
    for (int a = 0; a <= b; ++a, ++k) H[a + static_cast<size_t>(b) * ldh] += SumLanes(h[k]);
    g[b] += SumLanes(gv[b]);
  }
  *c2 += SumLanes(c2v);
  for (int l = 0; l < kLanes; ++l) *max2 = std::max(*max2, max2v[l]);
  return n4;
}

// C2 and the largest squared residual of the first floor(n / 4) * 4 points (the derivatives of
// ProjectLaneGroup are not used and not computed once inlined); the number of points done, -1 when
// a point is not in front of the camera.
template <typename Model, bool kWeighted>
[[gnu::always_inline]] inline int CostLanesBody(const double* params, const PointLanes& soa,
                                                const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                                double max_r2, double* c2, double* max2) {
  Lanes c2v = {}, max2v = {};
  LaneMask ok = ~LaneMask{};
  for (int i = 0; i < soa.num_grouped; i += kLanes) {
    LaneGroup q;
    ProjectLaneGroup<Model, kWeighted>(params, soa, i, R, t, max_r2, &q, &ok);
    c2v += q.e2;
    max2v = q.e2 > max2v ? q.e2 : max2v;
  }
  for (int l = 0; l < kLanes; ++l)
    if (!ok[l]) return -1;
  *c2 += SumLanes(c2v);
  for (int l = 0; l < kLanes; ++l) *max2 = std::max(*max2, max2v[l]);
  return soa.num_grouped;
}

#if EYEINHAND_HAVE_AVX2_BUILD
template <typename Model, bool kWeighted>
EYEINHAND_AVX2_TARGET int CostLanesAvx2(const double* params, const PointLanes& soa,
                                        const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                        double max_r2, double* c2, double* max2) {
  return CostLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, c2, max2);
}
#endif
template <typename Model, bool kWeighted>
int CostLanesDefault(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
                     const Eigen::Vector3d& t, double max_r2, double* c2, double* max2) {
  return CostLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, c2, max2);
}
template <typename Model>
int CostLanes(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
              const Eigen::Vector3d& t, double max_r2, double* c2, double* max2) {
#if EYEINHAND_HAVE_AVX2_BUILD
  if (CpuHasAvx2Fma())
    return soa.weighted ? CostLanesAvx2<Model, true>(params, soa, R, t, max_r2, c2, max2)
                        : CostLanesAvx2<Model, false>(params, soa, R, t, max_r2, c2, max2);
#endif
  return soa.weighted ? CostLanesDefault<Model, true>(params, soa, R, t, max_r2, c2, max2)
                      : CostLanesDefault<Model, false>(params, soa, R, t, max_r2, c2, max2);
}

#if EYEINHAND_HAVE_AVX2_BUILD
template <typename Model, bool kWeighted>
EYEINHAND_AVX2_TARGET int AccumulatePoseLanesAvx2(const double* params, const PointLanes& soa,
                                                      const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t, double max_r2,
                                                      Matrix6d* H, Vector6d* g, double* c2,
                                                      double* max2) {
  return AccumulatePoseLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, H, g, c2, max2);
}
template <typename Model, bool kWeighted>
EYEINHAND_AVX2_TARGET int AccumulateLanesAvx2(const double* params, const PointLanes& soa,
                                              const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                              double max_r2, const LaneFreeMap& map, double* H,
                                              int ldh, double* g, double* c2, double* max2) {
  return AccumulateLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2);
}
#endif
template <typename Model, bool kWeighted>
int AccumulateLanesDefault(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
                           const Eigen::Vector3d& t, double max_r2, const LaneFreeMap& map,
                           double* H, int ldh, double* g, double* c2, double* max2) {
  return AccumulateLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2);
}

template <typename Model>
int AccumulatePoseLanes(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& t, double max_r2, Matrix6d* H, Vector6d* g,
                        double* c2, double* max2) {
#if EYEINHAND_HAVE_AVX2_BUILD
  if (CpuHasAvx2Fma())
    return soa.weighted
               ? AccumulatePoseLanesAvx2<Model, true>(params, soa, R, t, max_r2, H, g, c2, max2)
               : AccumulatePoseLanesAvx2<Model, false>(params, soa, R, t, max_r2, H, g, c2, max2);
#endif
  return soa.weighted
             ? AccumulatePoseLanesBody<Model, true>(params, soa, R, t, max_r2, H, g, c2, max2)
             : AccumulatePoseLanesBody<Model, false>(params, soa, R, t, max_r2, H, g, c2, max2);
}

// The free-intrinsics kernel, the build for this CPU (see AccumulateLanesBody).
template <typename Model>
int AccumulateLanes(const double* params, const PointLanes& soa, const Eigen::Matrix3d& R,
                    const Eigen::Vector3d& t, double max_r2, const LaneFreeMap& map, double* H,
                    int ldh, double* g, double* c2, double* max2) {
#if EYEINHAND_HAVE_AVX2_BUILD
  if (CpuHasAvx2Fma())
    return soa.weighted ? AccumulateLanesAvx2<Model, true>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2)
                        : AccumulateLanesAvx2<Model, false>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2);
#endif
  return soa.weighted ? AccumulateLanesDefault<Model, true>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2)
                      : AccumulateLanesDefault<Model, false>(params, soa, R, t, max_r2, map, H, ldh, g, c2, max2);
}

// `whitening`: one (w00, w10, w11) per point of `points` (ViewWhitening), or nullptr (unweighted).
// `lanes`: the view's points for the vector kernels (nullptr: point by point); `lane_map`: the free
// intrinsics for the kernel with K != 0 (the same map as free_of_full). K = kDynamicFree: as many
// free intrinsics as free_of_full maps to (it must not be nullptr then).
template <typename Model, int K>
bool AccumulateView(const double* params, double max_r2, std::span<const PointObservation> points,
                    const Vector6d& pose, const int* free_of_full, ViewSums<K>* sums,
                    const PointLanes* lanes = nullptr, const Eigen::Vector3d* whitening = nullptr,
                    const LaneFreeMap* lane_map = nullptr) {
  using Sums = ViewSums<K>;
  int nf = K;
  if constexpr (K < 0) {
    nf = 0;
    for (int i = 0; i < Model::kNumParams; ++i) nf = std::max(nf, free_of_full[i] + 1);
  }
  const int n = nf + 6;
  const Eigen::Vector3d v = pose.head<3>();
  const Eigen::Vector3d t = pose.tail<3>();
  const Eigen::Matrix3d R = RotationFromVector(v);
  decltype(Sums::H) H;
  decltype(Sums::g) g;
  H.setZero(n, n);
  g.setZero(n);
  double c2 = 0.0, max2 = 0.0;
  if (lanes != nullptr && (K == 0 || lane_map != nullptr)) {
    int done;
    if constexpr (K == 0)
      done = AccumulatePoseLanes<Model>(params, *lanes, R, t, max_r2, &H, &g, &c2, &max2);
    else
      done = AccumulateLanes<Model>(params, *lanes, R, t, max_r2, *lane_map, H.data(), n, g.data(),
                                    &c2, &max2);
    if (done < 0) return false;
    points = points.subspan(done);  // the remaining n % 4 points below
    if (whitening != nullptr) whitening += done;
  }
  Eigen::Matrix2d J_pm;
  typename Model::ParamJacobian J_params;
  Eigen::Matrix<double, Sums::N, 2, 0, Sums::kMaxN, 2> Jt(n, 2);  // J^T of the point
  for (size_t i = 0; i < points.size(); ++i) {
    const PointObservation& obs = points[i];
    const Eigen::Vector3d y = R * obs.object;
    const Eigen::Vector3d x = y + t;
    if (!(x.z() > 0.0)) return false;
    const double inv_z = 1.0 / x.z();
    const Eigen::Vector2d m(x.x() * inv_z, x.y() * inv_z);
    if (!InValidRegion<Model>(params, m, max_r2)) return false;
    Eigen::Vector2d r =
        ImageFromNormalizedWithModel<Model>(params, m, &J_pm, K != 0 ? &J_params : nullptr) -
        obs.image;
    if (whitening != nullptr) {
      Whiten(whitening[i], &r);
      Whiten(whitening[i], &J_pm);
      if constexpr (K != 0) Whiten(whitening[i], &J_params);
    }
    const double e2 = r.squaredNorm();
    c2 += e2;
    max2 = std::max(max2, e2);
    // J_pixel_point = J_pixel_m [1/z, 0, -m_x/z; 0, 1/z, -m_y/z].
    const Eigen::Vector3d a0(J_pm(0, 0) * inv_z, J_pm(0, 1) * inv_z,
                             -(J_pm(0, 0) * m.x() + J_pm(0, 1) * m.y()) * inv_z);
    const Eigen::Vector3d a1(J_pm(1, 0) * inv_z, J_pm(1, 1) * inv_z,
                             -(J_pm(1, 0) * m.x() + J_pm(1, 1) * m.y()) * inv_z);
    Jt.template block<3, 1>(nf, 0) = y.cross(a0);
    Jt.template block<3, 1>(nf + 3, 0) = a0;
    Jt.template block<3, 1>(nf, 1) = y.cross(a1);
    Jt.template block<3, 1>(nf + 3, 1) = a1;
    if constexpr (K != 0) {
      bool all_free = false;
      if constexpr (K == Model::kNumParams) {
        if (free_of_full == nullptr) {
          Jt.template topRows<K>() = J_params.transpose();
          all_free = true;
        }
      }
      if (!all_free) {
        Jt.topRows(nf).setZero();
        for (int i = 0; i < Model::kNumParams; ++i)
          if (free_of_full[i] >= 0) Jt.row(free_of_full[i]) += J_params.col(i).transpose();
      }
    }
    for (int b = 0; b < n; ++b)
      for (int a = 0; a <= b; ++a) H(a, b) += Jt(a, 0) * Jt(b, 0) + Jt(a, 1) * Jt(b, 1);
    g.noalias() += Jt * r;
  }
  if (!std::isfinite(c2)) return false;
  H.template triangularView<Eigen::StrictlyLower>() = H.transpose();
  const Eigen::Matrix3d Jl = LeftJacobianSO3(v);
  H.template middleCols<3>(nf) = (H.template middleCols<3>(nf) * Jl).eval();
  H.template middleRows<3>(nf) = (Jl.transpose() * H.template middleRows<3>(nf)).eval();
  g.template segment<3>(nf) = (Jl.transpose() * g.template segment<3>(nf)).eval();
  sums->H = H;
  sums->g = g;
  sums->c2 = c2;
  sums->max2 = max2;
  return true;
}

}  // namespace eyeinhand::internal
