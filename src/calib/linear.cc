#include "eyeinhand/calib/linear.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "calib_internal.h"
#include "lanes.h"
#include "eyeinhand/calib/homography.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

using internal::Lanes;

using Matrix34d = Eigen::Matrix<double, 3, 4>;
using Matrix39d = Eigen::Matrix<double, 3, 9>;
using Matrix93d = Eigen::Matrix<double, 9, 3>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

struct LagrangeSolution {
  // P = [P1; P2; P3] with P1 = (I4, I5, I6, I10), P2 = (I7, I8, I9, I11), P3 = (I1, I2, I3, I12):
  // pixel ~ P (x_o, y_o, z_o, 1) for the pixels given, |(I1, I2, I3)| = 1.
  Matrix34d P;
  double lambda = 0.0;  // smallest eigenvalue of E (3.13) = the criterion C (3.11) at the solution
  std::string why;      // non-empty on failure
};

// RR-0994 eqs. (3.7)-(3.13): the Lagrange / eigenvector solution of the homogeneous system whose
// rows are, for each point (x_o, y_o, z_o) seen at pixel (Xp, Yp),
//   [Xp xo, Xp yo, Xp zo, -xo, -yo, -zo, 0, 0, 0, -1, 0, Xp] I = 0
//   [Yp xo, Yp yo, Yp zo, 0, 0, 0, -xo, -yo, -zo, 0, -1, Yp] I = 0
// A X1 + B X2 = 0 with X1 = (I1, I2, I3), |X1| = 1, X2 = (I4..I12):
//   X2 = -(B^T B)^-1 B^T A X1,  X1 = unit eigenvector of E = A^T A - A^T B (B^T B)^-1 B^T A for its
//   smallest eigenvalue lambda = min C.
// Numerics: the system is the DLT of P = [P1; P2; P3] under the constraint |P3(1:3)| = 1, and that
// constraint is invariant under translations of the object points (P -> P S, S = [I c; 0 1] leaves
// P3(1:3) unchanged) and of the pixels (P -> T P, T = [I d; 0 1], likewise). For each X1 the
// minimum over X2 is therefore the same before and after centring both point sets, so E, lambda and
// the solution are exactly the report's estimator on raw coordinates; centring only removes the
// cancellation in E. No scaling is applied (anisotropic scaling would change the estimator). The
// normal matrices are accumulated from moments of the centred data (fixed-size, no heap).
// `polish`: the iterative refinement below; `criterion`: lambda from the residuals of the final
// solution (one more pass over the points; otherwise lambda is the residual criterion before the
// last refinement step, or the eigenvalue when not polishing).
// The moments of SolveLagrange: column c of `mom` is the sum over the points of m_c w, with the
// weights w = (1, x, y, x^2 + y^2) as one Lanes value (one vector operation per monomial).
template <typename PixelOf>
[[gnu::always_inline]] inline void AccumulateMomentsBody(std::span<const PointObservation> points,
                                                         const PixelOf& pixel_of,
                                                         const Eigen::Vector3d& cp,
                                                         const Eigen::Vector2d& cu,
                                                         Eigen::Matrix<double, 4, 10>* mom) {
  Lanes acc[10] = {};
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& o = points[i].object;
    const double q0 = o.x() - cp.x(), q1 = o.y() - cp.y(), q2 = o.z() - cp.z();
    const Eigen::Vector2d pixel = pixel_of(i);
    const double x = pixel.x() - cu.x(), y = pixel.y() - cu.y();
    const Lanes w = {1.0, x, y, x * x + y * y};
    acc[0] += (q0 * q0) * w;
    acc[1] += (q0 * q1) * w;
    acc[2] += (q0 * q2) * w;
    acc[3] += (q1 * q1) * w;
    acc[4] += (q1 * q2) * w;
    acc[5] += (q2 * q2) * w;
    acc[6] += q0 * w;
    acc[7] += q1 * w;
    acc[8] += q2 * w;
    acc[9] += w;
  }
  for (int c = 0; c < 10; ++c)
    for (int r = 0; r < 4; ++r) (*mom)(r, c) = acc[c][r];
}

#if EYEINHAND_HAVE_AVX2_BUILD
template <typename PixelOf>
EYEINHAND_AVX2_TARGET void AccumulateMomentsAvx2(std::span<const PointObservation> points,
                                                 const PixelOf& pixel_of, const Eigen::Vector3d& cp,
                                                 const Eigen::Vector2d& cu,
                                                 Eigen::Matrix<double, 4, 10>* mom) {
  AccumulateMomentsBody(points, pixel_of, cp, cu, mom);
}
#endif

template <typename PixelOf>
void AccumulateMoments(std::span<const PointObservation> points, const PixelOf& pixel_of,
                       const Eigen::Vector3d& cp, const Eigen::Vector2d& cu,
                       Eigen::Matrix<double, 4, 10>* mom) {
#if EYEINHAND_HAVE_AVX2_BUILD
  if (internal::CpuHasAvx2Fma()) return AccumulateMomentsAvx2(points, pixel_of, cp, cu, mom);
#endif
  AccumulateMomentsBody(points, pixel_of, cp, cu, mom);
}

template <typename PixelOf>
LagrangeSolution SolveLagrange(std::span<const PointObservation> points, PixelOf pixel_of,
                               bool polish = true, bool criterion_at_solution = true) {
  LagrangeSolution sol;
  const int n = static_cast<int>(points.size());
  Eigen::Vector3d cp = Eigen::Vector3d::Zero();
  Eigen::Vector2d cu = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    cp += points[i].object;
    cu += pixel_of(i);
  }
  cp /= n;
  cu /= n;

  // Moments of the centred data q = object - cp, (x, y) = pixel - cu, r = x^2 + y^2: the sums of
  // w m^T for the weights w = (1, x, y, r) and the monomials
  // m = (q0 q0, q0 q1, q0 q2, q1 q1, q1 q2, q2 q2, q0, q1, q2, 1), one fixed-size outer product
  // per point.
  Eigen::Matrix<double, 4, 10> mom;
  AccumulateMoments(points, pixel_of, cp, cu, &mom);
  auto sym = [&](int row) {
    Eigen::Matrix3d out;
    out << mom(row, 0), mom(row, 1), mom(row, 2), mom(row, 1), mom(row, 3), mom(row, 4), mom(row, 2),
        mom(row, 4), mom(row, 5);
    return out;
  };
  auto vec = [&](int row) { return Eigen::Vector3d(mom(row, 6), mom(row, 7), mom(row, 8)); };
  const Eigen::Matrix3d s_qq = sym(0), s_xqq = sym(1), s_yqq = sym(2), s_rqq = sym(3);
  const Eigen::Vector3d s_q = vec(0), s_xq = vec(1), s_yq = vec(2), s_rq = vec(3);
  const double s_x = mom(1, 9), s_y = mom(2, 9), s_r = mom(3, 9);

  // A^T A, A^T B, B^T B (X2 index 0-2: I4-I6, 3-5: I7-I9, 6: I10, 7: I11, 8: I12).
  const Eigen::Matrix3d AtA = s_rqq;
  Matrix39d AtB = Matrix39d::Zero();
  AtB.block<3, 3>(0, 0) = -s_xqq;
  AtB.block<3, 3>(0, 3) = -s_yqq;
  AtB.col(6) = -s_xq;
  AtB.col(7) = -s_yq;
  AtB.col(8) = s_rq;
  Matrix9d BtB = Matrix9d::Zero();
  BtB.block<3, 3>(0, 0) = s_qq;
  BtB.block<3, 3>(3, 3) = s_qq;
  BtB.block<3, 1>(0, 6) = s_q;
  BtB.block<3, 1>(0, 8) = -s_xq;
  BtB.block<3, 1>(3, 7) = s_q;
  BtB.block<3, 1>(3, 8) = -s_yq;
  BtB(6, 6) = n;
  BtB(7, 7) = n;
  BtB(6, 8) = -s_x;
  BtB(7, 8) = -s_y;
  BtB(8, 8) = s_r;
  BtB.triangularView<Eigen::StrictlyLower>() = BtB.transpose().triangularView<Eigen::StrictlyLower>();

  // (B^T B)^-1 B^T A with a diagonal equilibration D (the columns of B mix mm, pixels and 1).
  Vector9d d;
  for (int k = 0; k < 9; ++k) {
    if (!(BtB(k, k) > 0.0)) {
      sol.why = "B^T B of RR-0994 (3.12) is singular (the points do not span the unknowns)";
      return sol;
    }
    d(k) = 1.0 / std::sqrt(BtB(k, k));
  }
  const Matrix9d scaled = d.asDiagonal() * BtB * d.asDiagonal();
  const Eigen::LLT<Matrix9d> llt(scaled);
  if (llt.info() != Eigen::Success || !(llt.rcond() > 1e-13)) {
    sol.why = "B^T B of RR-0994 (3.12) is singular (the points do not span the unknowns)";
    return sol;
  }
  const Matrix93d G = d.asDiagonal() * llt.solve(d.asDiagonal() * AtB.transpose());  // (B^T B)^-1 B^T A
  Eigen::Matrix3d E = AtA - AtB * G;  // RR-0994 (3.13)
  E = (0.5 * (E + E.transpose())).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(E);
  if (eig.info() != Eigen::Success) {
    sol.why = "the eigen decomposition of E (3.13) failed";
    return sol;
  }
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  if (!(ev(1) - ev(0) > 1e-13 * std::abs(ev(2)))) {
    sol.why = "the smallest eigenvalue of E (3.13) is not simple: the points do not determine the "
              "projection";
    return sol;
  }
  Eigen::Vector3d X1 = eig.eigenvectors().col(0).normalized();
  Vector9d X2 = -G * X1;
  // Sign: the centroid of the points in front of the camera (its depth is I12 in centred
  // coordinates; it equals the report's Zo > 0 whenever the object origin is in front).
  if (X2(8) < 0.0) {
    X1 = -X1;
    X2 = -X2;
  }
  // One step of iterative refinement (Newton on the Lagrangian of (3.11) with the gradient from
  // residuals recomputed on the data): the normal matrices square the condition number of the
  // system, and this step brings the noise-free error back from ~cond^2 eps to ~cond eps (e.g.
  // 1e-8 -> 1e-13 on 6-point targets) at the cost of one more pass over the points.
  // Unknowns I = (X1, X2) in centred coordinates; rows m_x = [x q, -q, 0, -1, 0, x],
  // m_y = [y q, 0, -q, 0, -1, y].
  using Vector12d = Eigen::Matrix<double, 12, 1>;
  using Matrix13d = Eigen::Matrix<double, 13, 13>;
  using Vector13d = Eigen::Matrix<double, 13, 1>;
  Vector12d I;
  I << X1, X2;
  double criterion = ev(0);
  for (int iter = 0; iter < (polish ? 2 : 0); ++iter) {
    if (iter == 1 && !criterion_at_solution) break;
    Vector12d g = Vector12d::Zero();  // M I = sum m (m . I)
    criterion = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d q = points[i].object - cp;
      const Eigen::Vector2d uv = pixel_of(i) - cu;
      const double x = uv.x(), y = uv.y();
      const double depth = I.head<3>().dot(q) + I(11);
      const double rx = x * depth - I.segment<3>(3).dot(q) - I(9);
      const double ry = y * depth - I.segment<3>(6).dot(q) - I(10);
      const double w = x * rx + y * ry;
      g.head<3>() += w * q;
      g.segment<3>(3) -= rx * q;
      g.segment<3>(6) -= ry * q;
      g(9) -= rx;
      g(10) -= ry;
      g(11) += w;
      criterion += rx * rx + ry * ry;
    }
    if (iter == 1) break;
    // [M - l C, C I; I^T C, 0] (dI, -dl) = (-(M I - l C I), 0), C = diag(1, 1, 1, 0, ..., 0),
    // l = criterion (|X1| = 1), equilibrated by the diagonal of M.
    Matrix13d K = Matrix13d::Zero();
    K.block<3, 3>(0, 0) = AtA;
    K.block<3, 9>(0, 3) = AtB;
    K.block<9, 3>(3, 0) = AtB.transpose();
    K.block<9, 9>(3, 3) = BtB;
    K.block<3, 3>(0, 0).diagonal().array() -= criterion;
    K.block<3, 1>(0, 12) = I.head<3>();
    K.block<1, 3>(12, 0) = I.head<3>().transpose();
    Vector13d rhs = Vector13d::Zero();
    rhs.head<12>() = -(g - criterion * (Vector12d() << I.head<3>(), Eigen::Matrix<double, 9, 1>::Zero()).finished());
    Vector13d e;
    for (int k = 0; k < 12; ++k) e(k) = K(k, k) > 0.0 ? 1.0 / std::sqrt(K(k, k) + criterion * (k < 3)) : 1.0;
    e(12) = 1.0;
    const Matrix13d Ks = e.asDiagonal() * K * e.asDiagonal();
    const Vector13d delta = e.asDiagonal() * Ks.partialPivLu().solve(e.asDiagonal() * rhs);
    if (!delta.allFinite()) break;
    Vector12d refined = I + delta.head<12>();
    refined /= refined.head<3>().norm();
    I = refined;
  }
  X1 = I.head<3>();
  X2 = I.tail<9>();
  Matrix34d Pc;
  Pc << X2(0), X2(1), X2(2), X2(6),  //
      X2(3), X2(4), X2(5), X2(7),    //
      X1(0), X1(1), X1(2), X2(8);
  // Back to raw coordinates: P = T Pc S, T = [I cu; 0 1], S = [I -cp; 0 1].
  Matrix34d P = Pc;
  P.row(0) += cu.x() * Pc.row(2);
  P.row(1) += cu.y() * Pc.row(2);
  P.col(3) -= P.leftCols<3>() * cp;
  sol.P = P;
  sol.lambda = criterion;  // = the smallest eigenvalue of E, computed from the residuals (polish)
  return sol;
}

// Counts points with depth <= 0 and accumulates the squared reprojection error of a camera.
struct Reprojection {
  int behind = 0;
  double rms_px = 0.0;
};

template <typename Model>
Reprojection ReprojectWithModel(const double* params, const Rigid3& cam_from_object,
                                std::span<const PointObservation> points) {
  Reprojection out;
  double sum = 0.0;
  for (const PointObservation& p : points) {
    const Eigen::Vector3d x = cam_from_object * p.object;
    if (!(x.z() > 0.0)) {
      ++out.behind;
      continue;
    }
    sum += (ProjectWithModel<Model>(params, x) - p.image).squaredNorm();
  }
  out.rms_px = std::sqrt(sum / static_cast<double>(points.size()));
  if (!std::isfinite(out.rms_px)) out.rms_px = std::numeric_limits<double>::infinity();
  return out;
}

Reprojection Reproject(const Camera& camera, const Rigid3& cam_from_object,
                       std::span<const PointObservation> points) {
  return VisitCameraModel(camera.model(), [&](auto model) {
    return ReprojectWithModel<decltype(model)>(camera.params().data(), cam_from_object, points);
  });
}

// Depth test and reprojection RMS of result->cam_from_object; sets status and message.
template <typename Result>
void FinishWithReprojection(const Camera& camera, std::span<const PointObservation> points,
                            const char* prefix, Result* result) {
  const Reprojection rep = Reproject(camera, result->cam_from_object, points);
  if (rep.behind > 0) {
    result->status = Status::kDegenerate;
    result->message = prefix + std::to_string(rep.behind) + " of " + std::to_string(points.size()) +
                      " points lie behind the camera in the recovered pose";
    return;
  }
  result->rms_px = rep.rms_px;
  result->status = Status::kOk;
}

// Common input checks; false (with status and message set) when the points are unusable.
// `min_points` is 6 for the 3-D methods.
template <typename Result>
bool CheckPoints(std::span<const PointObservation> points, const PointSetShape& shape, int min_points,
                 const char* method, Result* result) {
  if (!shape.all_finite) {
    result->status = Status::kInvalidInput;
    result->message = std::string(method) + ": an object or image coordinate is NaN or infinite";
    return false;
  }
  if (static_cast<int>(points.size()) < min_points) {
    result->status = Status::kInvalidInput;
    result->message = std::string(method) + " needs at least " + std::to_string(min_points) +
                      " points, got " + std::to_string(points.size());
    return false;
  }
  if (shape.collinear) {
    result->status = Status::kDegenerate;
    result->message = std::string(method) + ": the object points are collinear (or coincide); "
                      "a pose cannot be determined";
    return false;
  }
  return true;
}

// AnalysePointSet for the linear methods, which only need all_finite, collinear and coplanar:
// when the centred scatter matrix S of the object points is clearly not flat, the answer
// "not coplanar (hence not collinear)" follows without the QR-based singular values. With
// l1 >= l2 >= l3 the eigenvalues of S, l3 / l1 >= det(S) / tr(S)^3, so det(S) > 1e-12 tr(S)^3
// means s3 / s1 > 1e-6, far above AnalysePointSet's threshold 1e-9 and far above the rounding of S
// (~n eps tr(S)); anything flatter goes to AnalysePointSet, so the decision is the same.
PointSetShape ShapeForLinear(std::span<const PointObservation> points) {
  const int n = static_cast<int>(points.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const PointObservation& p : points) {
    if (!p.object.allFinite() || !p.image.allFinite()) return AnalysePointSet(points);
    c += p.object;
  }
  if (n < 4) return AnalysePointSet(points);
  c /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const PointObservation& p : points) {
    const Eigen::Vector3d q = p.object - c;
    S.noalias() += q * q.transpose();
  }
  const double tr = S.trace();
  if (!(tr > 0.0) || !(S.determinant() > 1e-12 * tr * tr * tr)) return AnalysePointSet(points);
  PointSetShape shape;
  shape.num_points = n;
  shape.centroid = c;
  return shape;  // singular values and normal not computed (unused by the linear methods)
}

template <typename Model>
bool PinholePixels(const Camera& camera, std::span<const PointObservation> points,
                   std::vector<Eigen::Vector2d>* pinhole, int* failed) {
  const double* p = camera.params().data();
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  const double max_r2 = camera.MaxValidRadius2();
  pinhole->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d m;
    if (!NormalizedFromImageWithModel<Model>(p, points[i].image, &m, max_r2)) {
      *failed = static_cast<int>(i);
      return false;
    }
    (*pinhole)[i] = Eigen::Vector2d(fx * m.x() + cx, fy * m.y() + cy);  // skew-free pinhole
  }
  return true;
}

}  // namespace

// RR-0994 eqs. (3.6)-(3.14).
LinearCalibrationResult CalibrateLinear(std::span<const PointObservation> points, int width,
                                        int height) {
  LinearCalibrationResult result;
  const PointSetShape shape = ShapeForLinear(points);
  if (!CheckPoints(points, shape, 6, "linear calibration (RR-0994 3.14)", &result)) return result;
  if (width <= 0 || height <= 0) {
    result.status = Status::kInvalidInput;
    result.message = "linear calibration: image size must be positive, got " +
                     std::to_string(width) + "x" + std::to_string(height);
    return result;
  }
  if (shape.coplanar) {
    result.status = Status::kDegenerate;
    result.message =
        "linear calibration (RR-0994 3.14): the object points are coplanar; the 3-D linear method "
        "needs non-coplanar points (planar views are initialised by homographies, "
        "InitializeFromPlanarViews)";
    return result;
  }
  result.status = Status::kDegenerate;
  const LagrangeSolution sol = SolveLagrange(points, [&](int i) { return points[i].image; });
  if (!sol.why.empty()) {
    result.message = "linear calibration: " + sol.why;
    return result;
  }
  // RR-0994 (3.14). I1..I3 = P3(1:3), I4..I6 = P1(1:3), I7..I9 = P2(1:3), I10, I11, I12 = P(:, 4).
  const Eigen::Vector3d a3 = sol.P.row(2).head<3>().transpose();
  const Eigen::Vector3d i456 = sol.P.row(0).head<3>().transpose();
  const Eigen::Vector3d i789 = sol.P.row(1).head<3>().transpose();
  const double i10 = sol.P(0, 3), i11 = sol.P(1, 3), i12 = sol.P(2, 3);
  const double xc = a3.dot(i456);
  const double yc = a3.dot(i789);
  const double fx2 = i456.squaredNorm() - xc * xc;
  const double fy2 = i789.squaredNorm() - yc * yc;
  if (!(fx2 > 0.0) || !(fy2 > 0.0)) {
    result.message = "linear calibration (RR-0994 3.14): imaginary focal length (Fx^2 = " +
                     std::to_string(fx2) + ", Fy^2 = " + std::to_string(fy2) + ")";
    return result;
  }
  const double fx = std::sqrt(fx2), fy = std::sqrt(fy2);
  Eigen::Matrix3d a;
  a.row(0) = (i456 - xc * a3).transpose() / fx;
  a.row(1) = (i789 - yc * a3).transpose() / fy;
  a.row(2) = a3.transpose();
  const Eigen::Vector3d t((i10 - xc * i12) / fx, (i11 - yc * i12) / fy, i12);
  if (!a.allFinite() || !t.allFinite() || !std::isfinite(xc) || !std::isfinite(yc)) {
    result.message = "linear calibration: the solution is not finite";
    return result;
  }
  if (!(a.determinant() > 0.0)) {
    result.message =
        "linear calibration: the recovered [a_ij] is a reflection (det <= 0): are the image axes "
        "mirrored?";
    return result;
  }
  result.camera = Camera::Rr0994(fx, fy, xc, yc, 0.0, width, height);
  result.cam_from_object = Rigid3(ProjectToSO3(a), t);
  result.lambda = sol.lambda;
  FinishWithReprojection(result.camera, points, "linear calibration: ", &result);
  return result;
}

namespace {

// The translation that best explains the pinhole pixels for a given rotation: the linear least
// squares of u' (y_z + t_z) = Fx (y_x + t_x), v' (y_z + t_z) = Fy (y_y + t_y) (u', v' relative to
// the principal point, y = R x_o), each point's two rows divided by its current depth so that the
// residuals are approximately pixels. 3x3 normal equations, one pass; the pose is kept when the
// system is singular or a depth is not positive.
void ResolveTranslation(const Camera& camera, std::span<const PointObservation> points,
                        const std::vector<Eigen::Vector2d>& pinhole, Rigid3* cam_from_object) {
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  const Eigen::Matrix3d& R = cam_from_object->rotation;
  const Eigen::Vector3d& t0 = cam_from_object->translation;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d y = R * points[i].object;
    const double depth = y.z() + t0.z();
    if (!(depth > 0.0)) return;
    const double w = 1.0 / (depth * depth);
    const double u = pinhole[i].x() - cx, v = pinhole[i].y() - cy;
    // Rows (-fx, 0, u) t = fx y_x - u y_z and (0, -fy, v) t = fy y_y - v y_z.
    const double ru = fx * y.x() - u * y.z(), rv = fy * y.y() - v * y.z();
    N(0, 0) += w * fx * fx;
    N(0, 2) -= w * fx * u;
    N(1, 1) += w * fy * fy;
    N(1, 2) -= w * fy * v;
    N(2, 2) += w * (u * u + v * v);
    b(0) -= w * fx * ru;
    b(1) -= w * fy * rv;
    b(2) += w * (u * ru + v * rv);
  }
  N(2, 0) = N(0, 2);
  N(2, 1) = N(1, 2);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return;
  const Eigen::Vector3d t = ldlt.solve(b);
  if (t.allFinite()) cam_from_object->translation = t;
}

}  // namespace

// RR-0994 eq. (3.16) (3-D points) or the plane's homography (coplanar points).
namespace internal {
LinearPoseResult EstimatePoseLinear(const Camera& camera, std::span<const PointObservation> points,
                                    const LinearPoseOptions& options) {
  LinearPoseResult result;
  const int n = static_cast<int>(points.size());
  std::string why;
  if (!camera.IsValid(&why)) {
    result.status = Status::kInvalidInput;
    result.message = "linear pose: invalid camera: " + why;
    return result;
  }
  const PointSetShape shape = ShapeForLinear(points);
  const char* method = shape.coplanar ? "linear pose from coplanar points (homography)"
                                      : "linear pose from non-coplanar points (RR-0994 3.16)";
  if (!CheckPoints(points, shape, shape.coplanar ? 4 : 6, method, &result)) return result;

  // Undistorted pinhole pixels fx m + c.
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  std::vector<Eigen::Vector2d> pinhole;
  int failed = -1;
  if (!VisitCameraModel(camera.model(), [&](auto model) {
        return PinholePixels<decltype(model)>(camera, points, &pinhole, &failed);
      })) {
    result.status = Status::kInvalidInput;
    result.message = "linear pose: pixel " + std::to_string(failed) +
                     " cannot be undistorted (outside the invertible region of the camera model)";
    return result;
  }

  result.status = Status::kDegenerate;
  Rigid3 cam_from_object;
  if (!shape.coplanar) {
    // (3.16): A rows (Xp - Xc)(xo, yo, zo), B rows (-Fx xo, -Fx yo, -Fx zo, 0, 0, 0, -Fx, 0, Xp - Xc)
    // (and the same for y), X1 = (a31, a32, a33), X2 = (a11..a23, Xo, Yo, Zo). Its B is the B of
    // (3.8) times the invertible diagonal D = diag(Fx I3, Fy I3, Fx, Fy, 1) on pixels relative to
    // (Xc, Yc), so E (3.13) is the same matrix: X1 is the same eigenvector and X2 = D^-1 X2(3.8).
    // lambda is not used here: no pass for the criterion at the solution.
    const LagrangeSolution sol =
        SolveLagrange(points, [&](int i) { return pinhole[i]; }, options.polish, false);
    if (!sol.why.empty()) {
      result.message = "linear pose: " + sol.why;
      return result;
    }
    // Rows relative to the principal point: P1 - cx P3 = Fx (a1, Xo), P2 - cy P3 = Fy (a2, Yo).
    const Eigen::Matrix<double, 1, 4> p1 = (sol.P.row(0) - cx * sol.P.row(2)) / fx;
    const Eigen::Matrix<double, 1, 4> p2 = (sol.P.row(1) - cy * sol.P.row(2)) / fy;
    Eigen::Matrix3d a;
    a.row(0) = p1.head<3>();
    a.row(1) = p2.head<3>();
    a.row(2) = sol.P.row(2).head<3>();
    const Eigen::Vector3d t(p1(3), p2(3), sol.P(2, 3));
    if (!a.allFinite() || !t.allFinite()) {
      result.message = "linear pose: the solution is not finite";
      return result;
    }
    if (!(a.determinant() > 0.0)) {
      result.message = "linear pose: the recovered rotation is a reflection (det <= 0): are the "
                       "image axes mirrored?";
      return result;
    }
    cam_from_object = Rigid3(ProjectToSO3(a), t);
  } else {
    const Rigid3 object_from_plane = PlaneFrame(points);
    const Rigid3 plane_from_object = object_from_plane.Inverse();
    std::vector<Eigen::Vector2d> plane(n);
    for (int i = 0; i < n; ++i) plane[i] = (plane_from_object * points[i].object).head<2>();
    const HomographyResult h = EstimateHomography(plane, pinhole);
    if (!h.IsUsable()) {
      result.status = h.status;
      result.message = "linear pose from coplanar points: " + h.message;
      return result;
    }
    const Rigid3 cam_from_plane =
        internal::CamFromPlaneFromHomography(
            (Eigen::Matrix3d() << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0).finished(),
            h.image_from_plane);
    cam_from_object = cam_from_plane * plane_from_object;
    if (!cam_from_object.rotation.allFinite() || !cam_from_object.translation.allFinite()) {
      result.message = "linear pose from coplanar points: the solution is not finite";
      return result;
    }
  }
  if (options.resolve_translation) ResolveTranslation(camera, points, pinhole, &cam_from_object);
  result.cam_from_object = cam_from_object;
  if (options.reproject) {
    FinishWithReprojection(camera, points, "linear pose: ", &result);
  } else {
    result.status = Status::kOk;
  }
  return result;
}

void CheckLinearPose(const Camera& camera, std::span<const PointObservation> points,
                     LinearPoseResult* result) {
  FinishWithReprojection(camera, points, "linear pose: ", result);
}
}  // namespace internal

LinearPoseResult EstimatePoseLinear(const Camera& camera, std::span<const PointObservation> points) {
  return internal::EstimatePoseLinear(camera, points, internal::LinearPoseOptions{});
}

}  // namespace eyeinhand
