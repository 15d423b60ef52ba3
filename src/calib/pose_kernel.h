// Private to the calib module: the normal equations of one view's points for the calibration and
// pose solvers (schur_solver.h), in the pose parameterisation of RR-0994 (3.15)-(3.16): rotation
// vector T = t U then translation, d(R(T) x)/dT = -[R x]x J_l(T).
//
// Two paths compute the same sums: AccumulateView, point by point for any number K of free
// intrinsics, and for the pose-only sums (K = 0) a vector kernel that takes four points at a time
// through the GCC/Clang vector extension (lanes.h). Both evaluate the camera model through its one
// Pixel<T> template (camera/camera_models.h, T = double or Lanes), so no model formula is copied
// here. calibrate_test.cc checks both paths against central differences of Camera::Project for
// every model.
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
    Lanes r0 = u - iu, r1 = v - iv;
    if constexpr (kWeighted) {
      const Lanes w00 = soa.Load(5, i), w10 = soa.Load(6, i), w11 = soa.Load(7, i);
      r1 = w10 * r0 + w11 * r1;
      r0 = w00 * r0;
      j10 = w10 * j00 + w11 * j10;
      j11 = w10 * j01 + w11 * j11;
      j00 = w00 * j00;
      j01 = w00 * j01;
    }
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

#if EYEINHAND_HAVE_AVX2_BUILD
template <typename Model, bool kWeighted>
EYEINHAND_AVX2_TARGET int AccumulatePoseLanesAvx2(const double* params, const PointLanes& soa,
                                                      const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t, double max_r2,
                                                      Matrix6d* H, Vector6d* g, double* c2,
                                                      double* max2) {
  return AccumulatePoseLanesBody<Model, kWeighted>(params, soa, R, t, max_r2, H, g, c2, max2);
}
#endif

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

// `whitening`: one (w00, w10, w11) per point of `points` (ViewWhitening), or nullptr (unweighted).
template <typename Model, int K>
bool AccumulateView(const double* params, double max_r2, std::span<const PointObservation> points,
                    const Vector6d& pose, const int* free_of_full, ViewSums<K>* sums,
                    const PointLanes* lanes = nullptr, const Eigen::Vector3d* whitening = nullptr) {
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
      if (whitening != nullptr) whitening += done;
    }
  }
  Eigen::Matrix2d J_pm;
  typename Model::ParamJacobian J_params;
  Eigen::Matrix<double, N, 2> Jt;  // J^T of the point
  for (size_t i = 0; i < points.size(); ++i) {
    const PointObservation& obs = points[i];
    const Eigen::Vector3d y = R * obs.object;
    const Eigen::Vector3d x = y + t;
    if (!(x.z() > 0.0)) return false;
    const double inv_z = 1.0 / x.z();
    const Eigen::Vector2d m(x.x() * inv_z, x.y() * inv_z);
    if (!InValidRegion<Model>(params, m, max_r2)) return false;
    Eigen::Vector2d r =
        ImageFromNormalizedWithModel<Model>(params, m, &J_pm, K > 0 ? &J_params : nullptr) -
        obs.image;
    if (whitening != nullptr) {
      Whiten(whitening[i], &r);
      Whiten(whitening[i], &J_pm);
      if constexpr (K > 0) Whiten(whitening[i], &J_params);
    }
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

}  // namespace eyeinhand::internal
