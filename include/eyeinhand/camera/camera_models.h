// Camera models: pixel = ImageFromNormalized(params, m), m = (x/z, y/z) for a point (x, y, z) in the
// camera frame (x right, y down, z forward, see docs/conventions.md). Pixel (0, 0) is the centre of
// the top-left pixel.
//
// Rr0994Model, RR-0994 eq. (3.4), the report's model with radial distortion in pixel units:
//   a = Fx x/z,  b = Fy y/z,  s = a^2 + b^2
//   Xd = Xc + a (1 + Kd s),   Yd = Yc + b (1 + Kd s)
//   params = (fx, fy, cx, cy, kd) = (Fx, Fy, Xc, Yc, Kd); kd in 1/pixel^2.
//
// OpenCvModel, Brown-Conrady as in OpenCV's calib3d / ROS "plumb_bob" (k3 = 0) / Bouguet:
//   r^2 = x^2 + y^2 (x, y normalised),  g = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   x'' = x g + 2 p1 x y + p2 (r^2 + 2 x^2),   y'' = y g + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x'' + cx,   v = fy y'' + cy
//   params = (fx, fy, cx, cy, k1, k2, p1, p2, k3), OpenCV's order for K and distCoeffs.
//
// Both give analytic Jacobians J_pixel_m (2x2) and J_pixel_params (2 x kNumParams). The inverse
// NormalizedFromImage iterates Newton's method to |ImageFromNormalized(m) - pixel| <= 1e-10 px and
// fails (returns false) where the distortion folds over (no unique inverse) or does not converge.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <string_view>

namespace eyeinhand {

enum class CameraModelId { kRr0994, kOpenCv };

struct Rr0994Model {
  static constexpr CameraModelId kId = CameraModelId::kRr0994;
  static constexpr int kNumParams = 5;
  enum Index { kFx = 0, kFy, kCx, kCy, kKd };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {"fx", "fy", "cx", "cy",
                                                                           "kd"};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  // RR-0994 eq. (3.4).
  static Eigen::Vector2d ImageFromNormalized(const double* p, const Eigen::Vector2d& m,
                                             Eigen::Matrix2d* J_pixel_m = nullptr,
                                             ParamJacobian* J_pixel_params = nullptr) {
    const double fx = p[kFx], fy = p[kFy], kd = p[kKd];
    const double a = fx * m.x(), b = fy * m.y();
    const double s = a * a + b * b;
    const double g = 1.0 + kd * s;
    if (J_pixel_m || J_pixel_params) {
      // d(pixel)/d(a, b)
      const double uaa = g + 2.0 * kd * a * a, uab = 2.0 * kd * a * b, vbb = g + 2.0 * kd * b * b;
      if (J_pixel_m) *J_pixel_m << uaa * fx, uab * fy, uab * fx, vbb * fy;
      if (J_pixel_params) {
        *J_pixel_params << uaa * m.x(), uab * m.y(), 1.0, 0.0, a * s,  //
            uab * m.x(), vbb * m.y(), 0.0, 1.0, b * s;
      }
    }
    return {p[kCx] + a * g, p[kCy] + b * g};
  }

  static bool NormalizedFromImage(const double* p, const Eigen::Vector2d& pixel, Eigen::Vector2d* m) {
    const double du = pixel.x() - p[kCx], dv = pixel.y() - p[kCy], kd = p[kKd];
    double scale = 1.0;  // rho / rd, rho the undistorted radius in pixels: rho (1 + kd rho^2) = rd
    const double rd = kd != 0.0 ? std::hypot(du, dv) : 0.0;  // (not needed without distortion)
    if (kd != 0.0 && rd > 0.0) {
      if (kd < 0.0 && rd >= 2.0 / (3.0 * std::sqrt(-3.0 * kd))) return false;  // beyond the fold
      double rho = rd;
      bool converged = false;
      for (int it = 0; it < 50; ++it) {
        const double f = rho + kd * rho * rho * rho - rd;
        const double df = 1.0 + 3.0 * kd * rho * rho;
        if (df <= 0.0) return false;
        const double step = f / df;
        rho -= step;
        if (std::abs(step) <= 1e-14 * (1.0 + rho)) {
          converged = true;
          break;
        }
      }
      if (!converged || !(rho >= 0.0)) return false;
      scale = rho / rd;
    }
    *m = Eigen::Vector2d(scale * du / p[kFx], scale * dv / p[kFy]);
    return std::isfinite(m->x()) && std::isfinite(m->y());
  }
};

struct OpenCvModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCv;
  static constexpr int kNumParams = 9;
  enum Index { kFx = 0, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3 };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  // Normalised distorted coordinates (x'', y'') and their Jacobian.
  static Eigen::Vector2d Distort(const double* p, const Eigen::Vector2d& m,
                                 Eigen::Matrix2d* J_d_m = nullptr) {
    const double x = m.x(), y = m.y();
    const double k1 = p[kK1], k2 = p[kK2], k3 = p[kK3], p1 = p[kP1], p2 = p[kP2];
    const double r2 = x * x + y * y;
    const double g = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (J_d_m) {
      const double dg = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // dg/d(r^2)
      const double cross = 2.0 * x * y * dg + 2.0 * p1 * x + 2.0 * p2 * y;
      *J_d_m << g + 2.0 * x * x * dg + 2.0 * p1 * y + 6.0 * p2 * x, cross,  //
          cross, g + 2.0 * y * y * dg + 6.0 * p1 * y + 2.0 * p2 * x;
    }
    return {x * g + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * g + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
  }

  static Eigen::Vector2d ImageFromNormalized(const double* p, const Eigen::Vector2d& m,
                                             Eigen::Matrix2d* J_pixel_m = nullptr,
                                             ParamJacobian* J_pixel_params = nullptr) {
    Eigen::Matrix2d J_d_m;
    const Eigen::Vector2d d = Distort(p, m, J_pixel_m ? &J_d_m : nullptr);
    const double fx = p[kFx], fy = p[kFy];
    if (J_pixel_m) {
      J_pixel_m->row(0) = fx * J_d_m.row(0);
      J_pixel_m->row(1) = fy * J_d_m.row(1);
    }
    if (J_pixel_params) {
      const double x = m.x(), y = m.y();
      const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
      *J_pixel_params << d.x(), 0.0, 1.0, 0.0, fx * x * r2, fx * x * r4, fx * 2.0 * x * y,
          fx * (r2 + 2.0 * x * x), fx * x * r6,  //
          0.0, d.y(), 0.0, 1.0, fy * y * r2, fy * y * r4, fy * (r2 + 2.0 * y * y), fy * 2.0 * x * y,
          fy * y * r6;
    }
    return {fx * d.x() + p[kCx], fy * d.y() + p[kCy]};
  }

  static bool NormalizedFromImage(const double* p, const Eigen::Vector2d& pixel, Eigen::Vector2d* m) {
    const Eigen::Vector2d target((pixel.x() - p[kCx]) / p[kFx], (pixel.y() - p[kCy]) / p[kFy]);
    if (!target.allFinite()) return false;
    Eigen::Vector2d x = target;
    // Tolerance in normalised units equivalent to 1e-10 px.
    const double tol = 1e-10 / std::max(std::abs(p[kFx]), std::abs(p[kFy]));
    for (int it = 0; it < 100; ++it) {
      Eigen::Matrix2d J;
      const Eigen::Vector2d r = Distort(p, x, &J) - target;
      if (r.lpNorm<Eigen::Infinity>() <= tol) {
        *m = x;
        return true;
      }
      const double det = J.determinant();
      if (!(det > 0.0)) return false;  // fold-over: the distortion is not invertible here
      Eigen::Vector2d step = J.inverse() * r;
      // Damp steps that would leave the region of validity of the polynomial.
      const double max_step = 0.5 * (1.0 + x.norm());
      if (step.norm() > max_step) step *= max_step / step.norm();
      x -= step;
      if (!x.allFinite()) return false;
    }
    return false;
  }
};

// Projection of a point in the camera frame with a model known at compile time (hot path).
// Requires x_in_cam.z() > 0.
template <typename Model>
inline Eigen::Vector2d ProjectWithModel(const double* params, const Eigen::Vector3d& x_in_cam,
                                        Eigen::Matrix<double, 2, 3>* J_pixel_point = nullptr,
                                        typename Model::ParamJacobian* J_pixel_params = nullptr) {
  const double inv_z = 1.0 / x_in_cam.z();
  const Eigen::Vector2d m(x_in_cam.x() * inv_z, x_in_cam.y() * inv_z);
  if (!J_pixel_point) return Model::ImageFromNormalized(params, m, nullptr, J_pixel_params);
  Eigen::Matrix2d J_pixel_m;
  const Eigen::Vector2d pixel = Model::ImageFromNormalized(params, m, &J_pixel_m, J_pixel_params);
  Eigen::Matrix<double, 2, 3> J_m_point;
  J_m_point << inv_z, 0.0, -m.x() * inv_z, 0.0, inv_z, -m.y() * inv_z;
  *J_pixel_point = J_pixel_m * J_m_point;
  return pixel;
}

}  // namespace eyeinhand
