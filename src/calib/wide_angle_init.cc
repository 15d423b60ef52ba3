// Generic-model linear start for wide-angle cameras (fisheye, double sphere, EUCM) from planar
// views, after Scaramuzza, Martinelli, Siegwart, "A Toolbox for Easily Calibrating Omnidirectional
// Cameras" (IROS 2006), sec. III-B:
//
//   a pixel (u, v), taken from the image centre, sees the ray (u, v, f(rho)), rho = |(u, v)|,
//   f(rho) = a0 + a2 rho^2 + a3 rho^3 + a4 rho^4, and a board point (X, Y, 0) maps to
//   lambda (u, v, f(rho)) = [r1 r2 t] (X, Y, 1).
//
// The third row of the cross product, u (r21 X + r22 Y + t2) - v (r11 X + r12 Y + t1) = 0, does not
// involve f: each view gives (r11, r12, r21, r22, t1, t2) up to scale linearly; r31, r32 and the scale
// follow from the orthonormality of r1, r2. The first two rows are then linear in (a0, a2, a3, a4) and
// every view's t3. The ray of every radius gives the angle theta(rho) = atan2(rho, f(rho)), to which
// the model's own radial map is fitted (linear for fisheye, a one-dimensional search for the unified
// model's alpha). No pinhole guess is involved, so it holds where a pinhole start is far off (fields
// of view well beyond 90 degrees).
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "calib_internal.h"
#include "eyeinhand/calib/homography.h"

namespace eyeinhand::internal {
namespace {

struct PlaneView {
  std::vector<Eigen::Vector2d> plane;  // board coordinates / plane_scale
  std::vector<Eigen::Vector2d> pixel;  // (pixel - centre) / pixel_scale
};

// Rows 1-2 of the cross product for one view and one candidate (r11 r12 r21 r22 t1 t2 r31 r32):
// A_i f(rho_i) - v_i t3 = v_i (r31 X + r32 Y),  C_i f(rho_i) - u_i t3 = u_i (r31 X + r32 Y).
// Appends the rows for unknowns (a0, a2, a3, a4 [first num_poly], t3 at column t3_col).
void AppendRows(const PlaneView& view, const Eigen::Matrix<double, 8, 1>& r, int num_poly, int t3_col,
                int num_cols, std::vector<Eigen::VectorXd>* rows, std::vector<double>* rhs) {
  for (size_t i = 0; i < view.plane.size(); ++i) {
    const double X = view.plane[i].x(), Y = view.plane[i].y();
    const double u = view.pixel[i].x(), v = view.pixel[i].y();
    const double rho = std::hypot(u, v);
    const double A = r[2] * X + r[3] * Y + r[5], C = r[0] * X + r[1] * Y + r[4];
    const double z = r[6] * X + r[7] * Y;
    for (int row = 0; row < 2; ++row) {
      const double coef = row == 0 ? A : C, w = row == 0 ? v : u;
      Eigen::VectorXd a = Eigen::VectorXd::Zero(num_cols);
      double power = 1.0;
      for (int k = 0; k < num_poly; ++k) {
        a[k] = coef * power;  // a0, then a2 rho^2, a3 rho^3, ...
        power *= k == 0 ? rho * rho : rho;
      }
      a[t3_col] = -w;
      rows->push_back(a);
      rhs->push_back(w * z);
    }
  }
}

Eigen::VectorXd SolveRows(const std::vector<Eigen::VectorXd>& rows, const std::vector<double>& rhs,
                          double* residual) {
  const int m = static_cast<int>(rows.size()), n = static_cast<int>(rows[0].size());
  Eigen::MatrixXd M(m, n);
  Eigen::VectorXd b(m);
  for (int i = 0; i < m; ++i) {
    M.row(i) = rows[i].transpose();
    b[i] = rhs[i];
  }
  const Eigen::VectorXd x = M.colPivHouseholderQr().solve(b);
  *residual = (M * x - b).norm();
  return x;
}

// The first-row solution (r11 r12 r21 r22 t1 t2) of a view and its two (r31, r32) completions,
// scaled so that |r1| = 1 and signed so that the points project on the side of their pixels.
std::vector<Eigen::Matrix<double, 8, 1>> FirstStep(const PlaneView& view) {
  const int n = static_cast<int>(view.plane.size());
  Eigen::MatrixXd M(n, 6);
  for (int i = 0; i < n; ++i) {
    const double X = view.plane[i].x(), Y = view.plane[i].y();
    const double u = view.pixel[i].x(), v = view.pixel[i].y();
    M.row(i) << -v * X, -v * Y, u * X, u * Y, -v, u;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
  Eigen::Matrix<double, 6, 1> h = svd.matrixV().col(5);
  double side = 0.0;
  for (int i = 0; i < n; ++i) {
    const double X = view.plane[i].x(), Y = view.plane[i].y();
    side += (h[0] * X + h[1] * Y + h[4]) * view.pixel[i].x() + (h[2] * X + h[3] * Y + h[5]) * view.pixel[i].y();
  }
  if (side < 0.0) h = -h;
  const double A = h[0] * h[1] + h[2] * h[3];
  const double B = h[0] * h[0] + h[2] * h[2] - h[1] * h[1] - h[3] * h[3];
  const double root = std::sqrt(B * B + 4.0 * A * A);
  const double r31 = std::sqrt(std::max(0.0, 0.5 * (root - B)));
  const double r32 = (A > 0.0 ? -1.0 : 1.0) * std::sqrt(std::max(0.0, 0.5 * (root + B)));
  std::vector<Eigen::Matrix<double, 8, 1>> out;
  for (double sign : {1.0, -1.0}) {
    Eigen::Matrix<double, 8, 1> r;
    r << h, sign * r31, sign * r32;
    const double norm = std::sqrt(h[0] * h[0] + h[2] * h[2] + r31 * r31);
    if (!(norm > 0.0)) continue;
    out.push_back(r / norm);
  }
  return out;
}

}  // namespace

WideAngleStart InitializeWideAngleFromPlanarViews(const std::vector<View>& views, CameraModelId model,
                                                  int width, int height) {
  WideAngleStart result;
  auto fail = [&](std::string why) {
    result.message = "wide-angle initialisation: " + why;
    return result;
  };
  if (model != CameraModelId::kFisheye && model != CameraModelId::kDoubleSphere &&
      model != CameraModelId::kEucm)
    return fail("not a wide-angle model");
  const Eigen::Vector2d centre(0.5 * (width - 1), 0.5 * (height - 1));
  double pixel_scale = 0.0;
  for (const View& view : views)
    for (const PointObservation& obs : view.points)
      pixel_scale = std::max(pixel_scale, (obs.image - centre).norm());
  if (!(pixel_scale > 0.0) || !std::isfinite(pixel_scale)) return fail("no point off the image centre");

  std::vector<PlaneView> plane_views;
  for (const View& view : views) {
    if (view.points.size() < 6) continue;
    const Rigid3 plane_from_object = PlaneFrame(view.points).Inverse();
    PlaneView pv;
    double plane_scale = 0.0;
    for (const PointObservation& obs : view.points) {
      pv.plane.push_back((plane_from_object * obs.object).head<2>());
      pv.pixel.push_back((obs.image - centre) / pixel_scale);
      plane_scale = std::max(plane_scale, pv.plane.back().norm());
    }
    if (!(plane_scale > 0.0)) continue;
    for (auto& q : pv.plane) q /= plane_scale;
    plane_views.push_back(std::move(pv));
  }
  if (plane_views.empty()) return fail("no planar view with 6 points");

  // Per view, the completion whose second step fits best with f(0) > 0 and the board in front.
  std::vector<Eigen::Matrix<double, 8, 1>> chosen;
  std::vector<const PlaneView*> used;
  for (const PlaneView& pv : plane_views) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Matrix<double, 8, 1> best_r;
    for (const auto& r : FirstStep(pv)) {
      std::vector<Eigen::VectorXd> rows;
      std::vector<double> rhs;
      AppendRows(pv, r, 2, 2, 3, &rows, &rhs);
      double residual = 0.0;
      const Eigen::VectorXd x = SolveRows(rows, rhs, &residual);
      if (x[0] > 0.0 && x[2] > 0.0 && residual < best) {
        best = residual;
        best_r = r;
      }
    }
    if (std::isfinite(best)) {
      chosen.push_back(best_r);
      used.push_back(&pv);
    }
  }
  if (chosen.empty()) return fail("no view gives a ray model in front of the camera");

  // Joint second step: a0, a2, a3, a4 and one t3 per view.
  const int num_poly = 4, num_cols = num_poly + static_cast<int>(chosen.size());
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> rhs;
  for (size_t j = 0; j < chosen.size(); ++j)
    AppendRows(*used[j], chosen[j], num_poly, num_poly + static_cast<int>(j), num_cols, &rows, &rhs);
  double residual = 0.0;
  const Eigen::VectorXd a = SolveRows(rows, rhs, &residual);
  if (!(a[0] > 0.0) || !a.allFinite()) return fail("the ray model has no forward axis");

  // theta(rho) on [0, rho_max] while it increases and stays below 89 degrees.
  std::vector<double> rho_px, theta;
  double last = -1.0;
  for (int k = 1; k <= 64; ++k) {
    const double rho = k / 64.0;
    const double f = a[0] + rho * rho * (a[1] + rho * (a[2] + rho * a[3]));
    const double t = std::atan2(rho, f);
    if (!(t > last) || t > 89.0 * M_PI / 180.0) break;
    rho_px.push_back(rho * pixel_scale);
    theta.push_back(t);
    last = t;
  }
  if (rho_px.size() < 8) return fail("the ray model is not monotonic near the image centre");

  std::vector<double> params(NumCameraParams(model), 0.0);
  params[2] = centre.x();
  params[3] = centre.y();
  const int n = static_cast<int>(theta.size());
  if (model == CameraModelId::kFisheye) {
    // rho = f theta (1 + k1 theta^2 + ... + k4 theta^8): linear in (f, f k1, ..., f k4). Fewer terms
    // when the fitted map is not increasing over the sampled angles.
    for (int terms = 5; terms >= 1; --terms) {
      Eigen::MatrixXd M(n, terms);
      Eigen::VectorXd b(n);
      for (int i = 0; i < n; ++i) {
        double p = theta[i];
        for (int k = 0; k < terms; ++k, p *= theta[i] * theta[i]) M(i, k) = p;
        b[i] = rho_px[i];
      }
      const Eigen::VectorXd c = M.colPivHouseholderQr().solve(b);
      if (!(c[0] > 0.0)) continue;
      std::vector<double> q(params);
      q[0] = q[1] = c[0];
      for (int k = 1; k < terms; ++k) q[3 + k] = c[k] / c[0];
      bool increasing = true;
      double prev = 0.0;
      for (int i = 0; i <= 100 && increasing; ++i) {
        const double t = theta.back() * i / 100.0, t2 = t * t;
        const double d = t * (1.0 + t2 * (q[4] + t2 * (q[5] + t2 * (q[6] + t2 * q[7]))));
        increasing = i == 0 || d > prev;
        prev = d;
      }
      if (!increasing) continue;
      params = q;
      break;
    }
    if (!(params[0] > 0.0)) return fail("no increasing equidistant map fits the rays");
  } else {
    // Unified model (EUCM with beta = 1, double sphere with xi = 0):
    // rho = f sin(theta) / (alpha + (1 - alpha) cos(theta)); f linear for each alpha.
    double best = std::numeric_limits<double>::infinity(), best_alpha = 0.0, best_f = 0.0;
    for (int step = 0; step < 100; ++step) {
      const double alpha = step / 100.0;
      double sgg = 0.0, sgr = 0.0, srr = 0.0;
      for (int i = 0; i < n; ++i) {
        const double g = std::sin(theta[i]) / (alpha + (1.0 - alpha) * std::cos(theta[i]));
        sgg += g * g;
        sgr += g * rho_px[i];
        srr += rho_px[i] * rho_px[i];
      }
      const double f = sgr / sgg, cost = srr - f * sgr;
      if (f > 0.0 && cost < best) {
        best = cost;
        best_alpha = alpha;
        best_f = f;
      }
    }
    if (!(best_f > 0.0)) return fail("no unified-model focal length fits the rays");
    params[0] = params[1] = best_f;
    if (model == CameraModelId::kEucm) {
      params[EucmModel::kAlpha] = best_alpha;
      params[EucmModel::kBeta] = 1.0;
    } else {
      params[DoubleSphereModel::kXi] = 0.0;
      params[DoubleSphereModel::kAlpha] = best_alpha;
    }
  }
  result.camera = Camera(model, width, height, params);
  std::string why;
  if (!result.camera.IsValid(&why)) return fail(why);
  result.status = Status::kOk;
  return result;
}

}  // namespace eyeinhand::internal
