#include "eyeinhand/calib/homography.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <string>

#include "calib_internal.h"
#include "eyeinhand/geometry/homography_dlt.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

Eigen::Vector2d Apply(const Eigen::Matrix3d& T, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = T * p.homogeneous();
  return q.head<2>() / q.z();
}

// Twice the signed area of the triangle abc.
double Area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  return u.x() * v.y() - u.y() * v.x();
}

// Sum of squared image errors of h (row-major 3x3) on normalised data, +inf if a point maps to
// w <= 0; and there the Gauss-Newton sums: J^T J without the gauge term and J^T r. The two
// Jacobian rows of a point are (a, 0, -px a) and (0, a, -py a) with a = (X, Y, 1) / w, the shape of
// HomographyNormalSums.
double HomographyCostAndSums(const Vector9d& h, std::span<const Eigen::Vector2d> x,
                             std::span<const Eigen::Vector2d> u, HomographyNormalSums* JtJ,
                             Vector9d* Jtr) {
  double cost = 0.0;
  HomographyNormalSums sums;  // local: the sums stay in registers (JtJ could alias the points)
  Eigen::Vector3d gx = Eigen::Vector3d::Zero(), gy = Eigen::Vector3d::Zero(),
                  gz = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < x.size(); ++i) {
    const double X = x[i].x(), Y = x[i].y();
    const double w = h(6) * X + h(7) * Y + h(8);
    if (!(w > 0.0)) return std::numeric_limits<double>::infinity();
    const double iw = 1.0 / w;
    const double px = (h(0) * X + h(1) * Y + h(2)) * iw;
    const double py = (h(3) * X + h(4) * Y + h(5)) * iw;
    const double rx = px - u[i].x(), ry = py - u[i].y();
    cost += rx * rx + ry * ry;
    const Eigen::Vector3d a(X * iw, Y * iw, iw);
    sums.Add(a, px, py);
    gx += rx * a;
    gy += ry * a;
    gz -= (px * rx + py * ry) * a;
  }
  *JtJ = sums;
  *Jtr << gx, gy, gz;
  return cost;
}

}  // namespace

namespace internal {

Rigid3 CamFromPlaneFromHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& H) {
  // Zhang (2000) eq. (2)/(13): H = lambda^-1 K [r1 r2 t].
  const Eigen::Matrix3d M = K.inverse() * H;
  double lambda = 1.0 / M.col(0).norm();
  if (lambda * M(2, 2) < 0.0) lambda = -lambda;  // plane origin in front: t_z > 0
  const Eigen::Vector3d r1 = lambda * M.col(0), r2 = lambda * M.col(1);
  Eigen::Matrix3d R;
  R.col(0) = r1;
  R.col(1) = r2;
  R.col(2) = r1.cross(r2);
  return Rigid3(ProjectToSO3(R), lambda * M.col(2));
}

}  // namespace internal

HomographyResult EstimateHomography(std::span<const Eigen::Vector2d> plane_points,
                                    std::span<const Eigen::Vector2d> pixels) {
  EYEINHAND_CHECK(plane_points.size() == pixels.size(),
                  "EstimateHomography: " << plane_points.size() << " plane points but "
                                         << pixels.size() << " pixels");
  HomographyResult result;
  const int n = static_cast<int>(plane_points.size());
  for (int i = 0; i < n; ++i) {
    if (!plane_points[i].allFinite() || !pixels[i].allFinite()) {
      result.message = "homography: point " + std::to_string(i) + " is NaN or infinite";
      return result;
    }
  }
  if (n < 4) {
    result.message = "homography needs at least 4 points, got " + std::to_string(n);
    return result;
  }
  result.status = Status::kDegenerate;
  Eigen::Matrix3d Tx, Tu;
  if (!HartleyNormalization(plane_points, &Tx) || !HartleyNormalization(pixels, &Tu)) {
    result.message = "homography: all points coincide";
    return result;
  }
  std::vector<Eigen::Vector2d> x(n), u(n);
  for (int i = 0; i < n; ++i) {
    x[i] = Apply(Tx, plane_points[i]);
    u[i] = Apply(Tu, pixels[i]);
  }
  // Collinearity: the plane points (and for 4 points, any 3 of them, in both sets) must span 2-D.
  auto collinear = [&](const std::vector<Eigen::Vector2d>& p) {
    Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
    for (const auto& q : p) s += q * q.transpose();  // centred, mean distance sqrt(2)
    const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(s).eigenvalues();
    if (ev(0) <= 1e-18 * ev(1)) return true;
    if (p.size() == 4) {
      for (int skip = 0; skip < 4; ++skip) {
        int idx[3], k = 0;
        for (int j = 0; j < 4; ++j)
          if (j != skip) idx[k++] = j;
        if (std::abs(Area2(p[idx[0]], p[idx[1]], p[idx[2]])) <= 1e-9) return true;
      }
    }
    return false;
  };
  if (collinear(x) || collinear(u)) {
    result.message = n == 4 ? "homography: 3 of the 4 points are collinear (or all of them are)"
                            : "homography: the points are collinear";
    return result;
  }
  // DLT on the normalised data (geometry/homography_dlt.h).
  const HomographyDltSolution dlt = SolveNormalizedHomographyDlt(x, u);
  if (!(dlt.conditioning > 1e-12)) {
    result.message = "homography: the points do not determine a unique homography (degenerate "
                     "configuration)";
    return result;
  }
  Vector9d h = dlt.h;
  // Sign: the points map with w > 0 (in front of the camera).
  int positive = 0;
  for (int i = 0; i < n; ++i) positive += (h(6) * x[i].x() + h(7) * x[i].y() + h(8)) > 0.0;
  if (positive < n - positive) {
    h = -h;
    positive = n - positive;
  }
  if (positive != n) {
    result.message = "homography: " + std::to_string(n - positive) + " of " + std::to_string(n) +
                     " points map behind the camera (across the plane's horizon)";
    return result;
  }
  // Gauss-Newton on the image error sum |u_i - H(x_i)|^2 (normalised units, equivalent to pixels up
  // to the isotropic scale of Tu). The scale gauge is fixed by |h| = 1: the step solves
  // (J^T J + h h^T) dh = -J^T r, which is orthogonal to h since J h = 0.
  // Each trial point is evaluated with its derivatives (one pass over the points per iteration).
  HomographyNormalSums sums, trial_sums;
  Vector9d Jtr, trial_Jtr;
  double cost = HomographyCostAndSums(h, x, u, &sums, &Jtr);
  for (int iter = 0; iter < 20 && cost > 0.0; ++iter) {
    const Matrix9d JtJ = h * h.transpose() + sums.Matrix();
    const Vector9d step = -JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) break;
    // The Gauss-Newton model's decrease -step^T J^T r: below 1e-14 of the cost (the cost's own
    // rounding is ~n eps of it), no trial point can show an improvement.
    if (!(-step.dot(Jtr) > 1e-14 * cost)) break;
    double scale = 1.0;
    bool improved = false;
    for (int k = 0; k < 8; ++k, scale *= 0.5) {
      const Vector9d trial = (h + scale * step).normalized();
      const double c = HomographyCostAndSums(trial, x, u, &trial_sums, &trial_Jtr);
      if (c < cost) {
        h = trial;
        sums = trial_sums;
        Jtr = trial_Jtr;
        const double previous = cost;
        cost = c;
        improved = previous - c > 1e-15 * previous;
        break;
      }
    }
    if (!improved || step.norm() < 1e-15) break;
  }
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  if (!(std::abs(Hn.determinant()) > 1e-12)) {
    result.message = "homography: singular (the plane is seen edge-on or the pixels are collinear)";
    return result;
  }
  // Back to pixels: H = Tu^-1 Hn Tx, scaled to |H| = 1 with w > 0 at the points.
  Eigen::Matrix3d H = Tu.inverse() * Hn * Tx;
  H /= H.norm();
  if (!H.allFinite()) {
    result.message = "homography: the solution is not finite";
    return result;
  }
  result.image_from_plane = H;
  result.status = Status::kOk;
  return result;
}

Rigid3 PlaneFrame(std::span<const PointObservation> points) {
  Eigen::Vector3d centroid, s;
  Eigen::Matrix3d v;
  if (!internal::CentredPointSvd(points, &centroid, &s, &v)) return Rigid3();
  Eigen::Matrix3d r;
  r.col(0) = v.col(0);
  r.col(1) = v.col(1);
  r.col(2) = v.col(0).cross(v.col(1));
  return Rigid3(r, centroid);
}

namespace {

// Zhang (2000) eq. (8)-(9) with zero skew. B = K^-T K^-1 = [b11 0 b13; 0 b22 b23; b13 b23 b33].
// Row of the constraint h_i^T B h_j for the unknowns (b11, b22, b13, b23, b33).
Eigen::Matrix<double, 1, 5> ConstraintRow(const Eigen::Vector3d& hi, const Eigen::Vector3d& hj) {
  Eigen::Matrix<double, 1, 5> v;
  v << hi(0) * hj(0), hi(1) * hj(1), hi(2) * hj(0) + hi(0) * hj(2), hi(2) * hj(1) + hi(1) * hj(2),
      hi(2) * hj(2);
  return v;
}

}  // namespace

PlanarInitResult InitializeFromPlanarViews(const std::vector<View>& views, CameraModelId model,
                                           int width, int height, bool equal_focal) {
  PlanarInitResult result;
  if (views.empty()) {
    result.message = "planar initialisation: no views";
    return result;
  }
  if (width <= 0 || height <= 0) {
    result.message = "planar initialisation: image size must be positive, got " +
                     std::to_string(width) + "x" + std::to_string(height);
    return result;
  }
  const int num_views = static_cast<int>(views.size());
  auto view_label = [&](int k) {
    return "view " + std::to_string(k) + (views[k].name.empty() ? "" : " '" + views[k].name + "'");
  };
  // Image normalisation N (isotropic, centred): K' = N K keeps zero skew; improves conditioning of
  // the closed form (pixel homographies have entries of very different sizes).
  const double scale = 2.0 / (width + height);
  const Eigen::Vector2d centre(0.5 * (width - 1), 0.5 * (height - 1));  // pixel-centre convention
  Eigen::Matrix3d N;
  N << scale, 0.0, -scale * centre.x(), 0.0, scale, -scale * centre.y(), 0.0, 0.0, 1.0;

  std::vector<Eigen::Matrix3d> homographies(num_views);  // normalised image from plane
  std::vector<Rigid3> object_from_plane(num_views);
  for (int k = 0; k < num_views; ++k) {
    const auto& pts = views[k].points;
    const PointSetShape shape = AnalysePointSet(pts);
    if (!shape.all_finite) {
      result.status = Status::kInvalidInput;
      result.message = "planar initialisation: " + view_label(k) + ": a coordinate is NaN or infinite";
      return result;
    }
    if (pts.size() < 4) {
      result.status = Status::kInvalidInput;
      result.message = "planar initialisation: " + view_label(k) + " needs at least 4 points, got " +
                       std::to_string(pts.size());
      return result;
    }
    if (!shape.coplanar) {
      result.status = Status::kDegenerate;
      result.message = "planar initialisation: " + view_label(k) +
                       " is not planar (use the 3-D linear method for non-coplanar points)";
      return result;
    }
    if (shape.collinear) {
      result.status = Status::kDegenerate;
      result.message = "planar initialisation: " + view_label(k) + ": the points are collinear";
      return result;
    }
    object_from_plane[k] = PlaneFrame(pts);
    const Rigid3 plane_from_object = object_from_plane[k].Inverse();
    std::vector<Eigen::Vector2d> plane(pts.size()), pixels(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      plane[i] = (plane_from_object * pts[i].object).head<2>();
      pixels[i] = pts[i].image;
    }
    const HomographyResult h = EstimateHomography(plane, pixels);
    if (!h.IsUsable()) {
      result.status = h.status;
      result.message = "planar initialisation: " + view_label(k) + ": " + h.message;
      return result;
    }
    homographies[k] = N * h.image_from_plane;
    homographies[k] /= homographies[k].norm();
  }

  // Closed form for K' = N K (zero skew).
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // of K'
  const char* kTooSimilar =
      "planar initialisation: the views do not determine the intrinsics (views too similar or "
      "fronto-parallel: tilt the board differently between views)";
  result.status = Status::kDegenerate;
  if (num_views >= 2) {
    // Zhang's V b = 0 (zero skew: 5 unknowns), 2 rows per view; the null vector by SVD.
    Eigen::MatrixXd V(2 * num_views, 5);
    for (int k = 0; k < num_views; ++k) {
      const Eigen::Vector3d h1 = homographies[k].col(0), h2 = homographies[k].col(1);
      V.row(2 * k) = ConstraintRow(h1, h2);
      V.row(2 * k + 1) = ConstraintRow(h1, h1) - ConstraintRow(h2, h2);
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    // The null space must be one-dimensional: the 4th singular value separated from zero.
    if (!(sv(3) > 1e-10 * sv(0))) {
      result.message = kTooSimilar;
      return result;
    }
    Eigen::Matrix<double, 5, 1> b = svd.matrixV().col(4);
    if (b(0) < 0.0) b = -b;
    const double b11 = b(0), b22 = b(1), b13 = b(2), b23 = b(3), b33 = b(4);
    // B = s K'^-T K'^-1: b11 = s/fx^2, b22 = s/fy^2, b13 = -s cx/fx^2, b23 = -s cy/fy^2,
    // b33 = s (cx^2/fx^2 + cy^2/fy^2 + 1).
    if (!(b11 > 0.0) || !(b22 > 0.0)) {
      result.message = std::string(kTooSimilar) + " (B is not positive definite)";
      return result;
    }
    cx = -b13 / b11;
    cy = -b23 / b22;
    const double s = b33 - b13 * b13 / b11 - b23 * b23 / b22;
    if (!(s > 0.0)) {
      result.message = std::string(kTooSimilar) + " (B is not positive definite)";
      return result;
    }
    fx = std::sqrt(s / b11);
    fy = std::sqrt(s / b22);
  } else {
    cx = cy = 0.0;  // 1 view: principal point at the image centre (the origin of N)
  }
  if (num_views == 1 || equal_focal) {
    // fx = fy = f with the principal point (cx, cy) fixed: with h = T H, T the translation by
    // -(cx, cy), B ~ diag(omega, omega, 1), omega = 1/f^2, and each view gives
    //   omega (h1x h2x + h1y h2y) + h1z h2z = 0,   omega (|h1xy|^2 - |h2xy|^2) + h1z^2 - h2z^2 = 0,
    // solved for omega by least squares over all views.
    Eigen::Matrix3d T;
    T << 1.0, 0.0, -cx, 0.0, 1.0, -cy, 0.0, 0.0, 1.0;
    double num = 0.0, den = 0.0;
    for (int k = 0; k < num_views; ++k) {
      Eigen::Matrix3d h = T * homographies[k];
      h /= h.norm();
      const Eigen::Vector3d h1 = h.col(0), h2 = h.col(1);
      const double a1 = h1(0) * h2(0) + h1(1) * h2(1), c1 = h1(2) * h2(2);
      const double a2 = h1.head<2>().squaredNorm() - h2.head<2>().squaredNorm();
      const double c2 = h1(2) * h1(2) - h2(2) * h2(2);
      num -= a1 * c1 + a2 * c2;
      den += a1 * a1 + a2 * a2;
    }
    const double omega = num / den;
    if (!(den > 0.0) || !(omega > 0.0) || !std::isfinite(omega)) {
      result.message = kTooSimilar;
      return result;
    }
    fx = fy = 1.0 / std::sqrt(omega);
  }
  // A focal length of more than 1e4 image sizes means the tilt carried no information (a
  // fronto-parallel view leaves f undetermined and rounding then gives any huge value).
  if (!(fx < 1e4) || !(fy < 1e4)) {
    result.message = kTooSimilar;
    return result;
  }
  // K = N^-1 K'.
  const double fx_px = fx / scale, fy_px = fy / scale;
  const double cx_px = cx / scale + centre.x(), cy_px = cy / scale + centre.y();
  if (!std::isfinite(fx_px) || !std::isfinite(fy_px) || !std::isfinite(cx_px) ||
      !std::isfinite(cy_px)) {
    result.message = kTooSimilar;
    return result;
  }
  std::vector<double> params(NumCameraParams(model), 0.0);
  params[0] = fx_px;
  params[1] = fy_px;
  params[2] = cx_px;
  params[3] = cy_px;
  result.camera = Camera(model, width, height, std::move(params));
  const Eigen::Matrix3d Kn = N * result.camera.K();
  result.cam_from_object.resize(num_views);
  for (int k = 0; k < num_views; ++k) {
    const Rigid3 cam_from_plane = internal::CamFromPlaneFromHomography(Kn, homographies[k]);
    result.cam_from_object[k] = cam_from_plane * object_from_plane[k].Inverse();
    int behind = 0;
    for (const auto& p : views[k].points) behind += !((result.cam_from_object[k] * p.object).z() > 0.0);
    if (behind > 0) {
      result.cam_from_object.clear();
      result.message = "planar initialisation: " + view_label(k) + ": " + std::to_string(behind) +
                       " of " + std::to_string(views[k].points.size()) +
                       " points lie behind the camera in the recovered pose";
      return result;
    }
  }
  result.status = Status::kOk;
  return result;
}

}  // namespace eyeinhand
