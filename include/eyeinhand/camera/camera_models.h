// Camera models: pixel = ImageFromNormalized(params, m), m = (x/z, y/z) for a point (x, y, z) in the
// camera frame (x right, y down, z forward, see docs/conventions.md). Pixel (0, 0) is the centre of
// the top-left pixel. Every model handles points in front of the camera (z > 0, a field of view
// below 180 degrees).
//
// Rr0994Model "rr0994", RR-0994 eq. (3.4), the report's model with radial distortion in pixels:
//   a = Fx x/z,  b = Fy y/z,  s = a^2 + b^2
//   Xd = Xc + a (1 + Kd s),   Yd = Yc + b (1 + Kd s)
//   params = (fx, fy, cx, cy, kd) = (Fx, Fy, Xc, Yc, Kd); kd in 1/pixel^2.
//
// OpenCvModel "opencv", Brown-Conrady as in OpenCV's calib3d / ROS "plumb_bob" (k3 = 0) / Bouguet,
// with Zhang's skew gamma:
//   r^2 = x^2 + y^2 (x, y normalised),  g = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   x'' = x g + 2 p1 x y + p2 (r^2 + 2 x^2),   y'' = y g + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x'' + skew y'' + cx,   v = fy y'' + cy
//   params = (fx, fy, cx, cy, k1, k2, p1, p2, k3, skew): OpenCV's order for K and distCoeffs, then
//   the skew (pixels; K = [fx skew cx; 0 fy cy; 0 0 1]), fixed at 0 unless freed.
//
// RationalModel "opencv-rational", OpenCV's CALIB_RATIONAL_MODEL with optional thin prism
// (CALIB_THIN_PRISM_MODEL):
//   g = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//   x'' = x g + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4
//   y'' = y g + p1 (r^2 + 2 y^2) + 2 p2 x y + s3 r^2 + s4 r^4
//   u = fx x'' + skew y'' + cx,   v = fy y'' + cy
//   params = (fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4, skew) (OpenCV's
//   distCoeffs order); s1..s4 and skew fixed at 0 unless freed.
//
// FisheyeModel "fisheye", OpenCV's cv::fisheye = Kalibr's "equidistant" distortion:
//   r = |m|,  theta = atan(r),  theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   x'' = (theta_d / r) x,  y'' = (theta_d / r) y,   u = fx x'' + cx,   v = fy y'' + cy
//   params = (fx, fy, cx, cy, k1, k2, k3, k4).
//
// DoubleSphereModel "double-sphere", Usenko, Demmel, Cremers, "The Double Sphere Camera Model"
// (3DV 2018), eq. (40)-(41), written for (x, y, z) = (m_x, m_y, 1):
//   d1 = sqrt(x^2 + y^2 + 1),  zeta = xi d1 + 1,  d2 = sqrt(x^2 + y^2 + zeta^2)
//   u = fx x / (alpha d2 + (1 - alpha) zeta) + cx,   v = fy y / (...) + cy
//   params = (fx, fy, cx, cy, xi, alpha); alpha in [0, 1], xi in (-1, 1].
//
// EucmModel "eucm", Khomutenko, Garcia, Martinet, "An Enhanced Unified Camera Model" (RA-L 2016),
// eq. (5)-(6), written for z = 1:
//   d = sqrt(beta (x^2 + y^2) + 1),   u = fx x / (alpha d + 1 - alpha) + cx,   v = fy y / (...) + cy
//   params = (fx, fy, cx, cy, alpha, beta); alpha in [0, 1], beta > 0.
//
// Every model has the same interface, reached by every solver through the same templates:
//   Pixel<T>(p, x, y, &u, &v, &j00, &j01, &j10, &j11): pixel and J_pixel_m for T = double or a
//     vector of doubles (the calibration's four-lane kernel uses this very function);
//   ParamRows<T>(p, x, y, ju, jv): the two rows of J_pixel_params (kNumParams each), for T = double
//     or a vector of doubles (the calibration's kernel with free intrinsics);
//   ImageFromNormalized(p, m, J_pixel_m, J_pixel_params): the pixel with both Jacobians;
//   Radius2<T>(p, x, y) and RadialProfile(p, r): the radial variable of the model and the radial
//     map r -> distorted radius; the validity region is Radius2 < MaxValidRadius2<Model>(p), the
//     ball in which the radial map is increasing (beyond it the projection folds over and a
//     pixel has two rays). Points outside are refused, never folded.
//   NormalizedFromImage(p, pixel, &m): the inverse, Newton's method from the model's start
//     (closed form for double-sphere and eucm), to |ImageFromNormalized(m) - pixel| <= 1e-10 px,
//     inside the validity region; false where no such m exists.
//   CheckParams(p): nullptr or the reason the parameters are not a camera of the model.
//   kDefaultFixed: parameters held at 0 by calibration unless freed (skew, thin prism).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>
#include <type_traits>

// (-Wpsabi: GCC's note that a vector of four doubles would be returned differently with AVX
// enabled; the Pixel/Radius2 instantiations on vectors are inlined into one translation unit.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace eyeinhand {

enum class CameraModelId { kRr0994, kOpenCv, kRational, kFisheye, kDoubleSphere, kEucm };

namespace camera_math {
// Elementwise square root and arc tangent for double and for GCC/Clang vectors of doubles.
template <typename T>
inline T Sqrt(const T& x) {
  if constexpr (std::is_same_v<T, double>) {
    return std::sqrt(x);
  } else {
    T r = x;
    for (int i = 0; i < static_cast<int>(sizeof(T) / sizeof(double)); ++i) r[i] = std::sqrt(x[i]);
    return r;
  }
}
template <typename T>
inline T Atan(const T& x) {
  if constexpr (std::is_same_v<T, double>) {
    return std::atan(x);
  } else {
    T r = x;
    for (int i = 0; i < static_cast<int>(sizeof(T) / sizeof(double)); ++i) r[i] = std::atan(x[i]);
    return r;
  }
}

// c[0] + c[1] x + ... + c[n] x^n (Horner).
inline double Polynomial(const double* c, int n, double x) {
  double v = c[n];
  for (int i = n - 1; i >= 0; --i) v = v * x + c[i];
  return v;
}

// The real roots in (a, b] of the polynomial c of degree n <= kMaxRootDegree, ascending, stored in
// roots (at most n); returns their count. The roots of the derivative (found the same way) split
// (a, b] into pieces on which the polynomial is monotonic, each holding at most one root, found by
// bisection to rounding; so a narrow dip below zero between two close roots is found as surely as
// a wide one (down to rounding). A root of even multiplicity is found only where the value is 0 in floating point.
constexpr int kMaxRootDegree = 8;
inline int RealRoots(const double* c, int n, double a, double b, double* roots) {
  while (n > 0 && c[n] == 0.0) --n;
  if (n <= 0 || !(b > a)) return 0;
  if (n == 1) {
    const double x = -c[0] / c[1];
    if (!(x > a && x <= b)) return 0;
    roots[0] = x;
    return 1;
  }
  double derivative[kMaxRootDegree], critical[kMaxRootDegree];
  for (int i = 1; i <= n; ++i) derivative[i - 1] = i * c[i];
  const int num_critical = RealRoots(derivative, n - 1, a, b, critical);
  int count = 0;
  double x0 = a, f0 = Polynomial(c, n, a);
  for (int k = 0; k <= num_critical; ++k) {
    const double x1 = k < num_critical ? critical[k] : b;
    if (!(x1 > x0)) continue;
    const double f1 = Polynomial(c, n, x1);
    if (f1 == 0.0) {
      roots[count++] = x1;
    } else if (f0 != 0.0 && (f0 < 0.0) != (f1 < 0.0)) {
      double lo = x0, hi = x1;  // the sign of f0 at lo, of f1 at hi
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (!(mid > lo && mid < hi)) break;
        const double fm = Polynomial(c, n, mid);
        if (fm == 0.0) {
          lo = hi = mid;
          break;
        }
        ((fm < 0.0) == (f0 < 0.0) ? lo : hi) = mid;
      }
      roots[count++] = lo;  // (the last point with f0's sign, or the exact root)
    }
    x0 = x1;
    f0 = f1;
  }
  return count;
}
// The first root in (0, max_s] of the derivative of the radial map x N(x^2) with respect to x,
// N(s) = c[0] + c[1] s + ... + c[n] s^n: d/dx (x N(x^2)) = N(s) + 2 s N'(s) = sum (1 + 2i) c[i] s^i;
// infinity when it has none (the map increases on the whole range).
inline double FirstFoldOfOddPolynomial(const double* c, int n, double max_s) {
  double derivative[kMaxRootDegree + 1] = {};
  for (int i = 0; i <= n; ++i) derivative[i] = (1.0 + 2.0 * i) * c[i];
  double roots[kMaxRootDegree];
  return RealRoots(derivative, n, 0.0, max_s, roots) > 0 ? roots[0] : std::numeric_limits<double>::infinity();
}
}  // namespace camera_math

// The pinhole start of the inverse: m with fx m_x + skew m_y + cx = u, fy m_y + cy = v.
inline Eigen::Vector2d PinholeInverse(double fx, double fy, double cx, double cy, double skew,
                                      const Eigen::Vector2d& pixel) {
  const double my = (pixel.y() - cy) / fy;
  return {(pixel.x() - cx - skew * my) / fx, my};
}

struct Rr0994Model {
  static constexpr CameraModelId kId = CameraModelId::kRr0994;
  static constexpr std::string_view kName = "rr0994";
  static constexpr int kNumParams = 5;
  enum Index { kFx = 0, kFy, kCx, kCy, kKd };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {"fx", "fy", "cx", "cy",
                                                                           "kd"};
  static constexpr std::array<std::string_view, 0> kDefaultFixed = {};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  // RR-0994 eq. (3.4).
  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double fx = p[kFx], fy = p[kFy], kd = p[kKd];
    const T a = fx * x, b = fy * y;
    const T s = a * a + b * b;
    const T g = 1.0 + kd * s;
    const T uab = 2.0 * kd * a * b;
    *j00 = (g + 2.0 * kd * a * a) * fx;
    *j01 = uab * fy;
    *j10 = uab * fx;
    *j11 = (g + 2.0 * kd * b * b) * fy;
    *u = p[kCx] + a * g;
    *v = p[kCy] + b * g;
  }
  template <typename T>
  static T Radius2(const double* p, const T& x, const T& y) {
    const T a = p[kFx] * x, b = p[kFy] * y;
    return a * a + b * b;  // pixels^2
  }
  static double RadialProfile(const double* p, double r) { return r * (1.0 + p[kKd] * r * r); }
  static double RadialScale(const double* p) { return std::max(p[kFx], p[kFy]); }
  // The validity region exactly (MaxValidRadius2 uses it instead of its grid): r (1 + Kd s),
  // s = r^2 in pixels^2, stops increasing at 1 + 3 Kd s = 0.
  static double FoldRadius2(const double* p, double max_r2) {
    const double n[2] = {1.0, p[kKd]};
    return camera_math::FirstFoldOfOddPolynomial(n, 1, max_r2);
  }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    const double kd = p[kKd];
    const T a = p[kFx] * x, b = p[kFy] * y;
    const T s = a * a + b * b, g = 1.0 + kd * s;
    const T uaa = g + 2.0 * kd * a * a, uab = 2.0 * kd * a * b, vbb = g + 2.0 * kd * b * b;
    const T zero{}, one = zero + 1.0;
    ju[kFx] = uaa * x, ju[kFy] = uab * y, ju[kCx] = one, ju[kCy] = zero, ju[kKd] = a * s;
    jv[kFx] = uab * x, jv[kFy] = vbb * y, jv[kCx] = zero, jv[kCy] = one, jv[kKd] = b * s;
  }
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    return PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], 0.0, pixel);
  }
  static const char* CheckParams(const double*) { return nullptr; }
};

struct OpenCvModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCv;
  static constexpr std::string_view kName = "opencv";
  static constexpr int kNumParams = 10;
  enum Index { kFx = 0, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3, kSkew };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "skew"};
  static constexpr std::array<std::string_view, 1> kDefaultFixed = {"skew"};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double k1 = p[kK1], k2 = p[kK2], k3 = p[kK3], p1 = p[kP1], p2 = p[kP2];
    const double fx = p[kFx], fy = p[kFy], sk = p[kSkew];
    const T r2 = x * x + y * y;
    const T g = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const T dg = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // dg/d(r^2)
    const T cross = 2.0 * x * y * dg + 2.0 * p1 * x + 2.0 * p2 * y;
    const T dxx = g + 2.0 * x * x * dg + 2.0 * p1 * y + 6.0 * p2 * x;
    const T dyy = g + 2.0 * y * y * dg + 6.0 * p1 * y + 2.0 * p2 * x;
    const T xd = x * g + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const T yd = y * g + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    *j00 = fx * dxx + sk * cross;
    *j01 = fx * cross + sk * dyy;
    *j10 = fy * cross;
    *j11 = fy * dyy;
    *u = fx * xd + sk * yd + p[kCx];
    *v = fy * yd + p[kCy];
  }
  template <typename T>
  static T Radius2(const double*, const T& x, const T& y) {
    return x * x + y * y;
  }
  static double RadialProfile(const double* p, double r) {
    const double r2 = r * r;
    return r * (1.0 + r2 * (p[kK1] + r2 * (p[kK2] + r2 * p[kK3])));
  }
  static double RadialScale(const double*) { return 1.0; }
  // The validity region exactly (MaxValidRadius2 uses it instead of its grid): r N(r^2),
  // N(s) = 1 + k1 s + k2 s^2 + k3 s^3, stops increasing at the first positive root of
  // 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3 (a narrow dip between two close roots included).
  static double FoldRadius2(const double* p, double max_r2) {
    const double n[4] = {1.0, p[kK1], p[kK2], p[kK3]};
    return camera_math::FirstFoldOfOddPolynomial(n, 3, max_r2);
  }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    const double fx = p[kFx], fy = p[kFy], sk = p[kSkew];
    const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const T g = 1.0 + r2 * (p[kK1] + r2 * (p[kK2] + r2 * p[kK3]));
    const T xd = x * g + 2.0 * p[kP1] * x * y + p[kP2] * (r2 + 2.0 * x * x);
    const T yd = y * g + p[kP1] * (r2 + 2.0 * y * y) + 2.0 * p[kP2] * x * y;
    // d(x'', y'')/d(k1, k2, p1, p2, k3)
    const T dx[5] = {x * r2, x * r4, 2.0 * x * y, r2 + 2.0 * x * x, x * r6};
    const T dy[5] = {y * r2, y * r4, r2 + 2.0 * y * y, 2.0 * x * y, y * r6};
    const T zero{}, one = zero + 1.0;
    ju[kFx] = xd, ju[kFy] = zero, ju[kCx] = one, ju[kCy] = zero, ju[kSkew] = yd;
    jv[kFx] = zero, jv[kFy] = yd, jv[kCx] = zero, jv[kCy] = one, jv[kSkew] = zero;
    const int idx[5] = {kK1, kK2, kP1, kP2, kK3};
    for (int i = 0; i < 5; ++i) {
      ju[idx[i]] = fx * dx[i] + sk * dy[i];
      jv[idx[i]] = fy * dy[i];
    }
  }
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    return PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], p[kSkew], pixel);
  }
  static const char* CheckParams(const double*) { return nullptr; }
};

struct RationalModel {
  static constexpr CameraModelId kId = CameraModelId::kRational;
  static constexpr std::string_view kName = "opencv-rational";
  static constexpr int kNumParams = 17;
  enum Index { kFx = 0, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3, kK4, kK5, kK6, kS1, kS2, kS3, kS4,
               kSkew };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6",
      "s1", "s2", "s3", "s4", "skew"};
  static constexpr std::array<std::string_view, 5> kDefaultFixed = {"s1", "s2", "s3", "s4", "skew"};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double p1 = p[kP1], p2 = p[kP2], fx = p[kFx], fy = p[kFy], sk = p[kSkew];
    const T r2 = x * x + y * y;
    const T num = 1.0 + r2 * (p[kK1] + r2 * (p[kK2] + r2 * p[kK3]));
    const T den = 1.0 + r2 * (p[kK4] + r2 * (p[kK5] + r2 * p[kK6]));
    const T dnum = p[kK1] + r2 * (2.0 * p[kK2] + 3.0 * p[kK3] * r2);
    const T dden = p[kK4] + r2 * (2.0 * p[kK5] + 3.0 * p[kK6] * r2);
    const T inv_den = 1.0 / den;
    const T g = num * inv_den;
    const T dg = (dnum - g * dden) * inv_den;  // dg/d(r^2)
    // thin prism: x += s1 r^2 + s2 r^4, derivative wrt r^2: s1 + 2 s2 r^2
    const T dpx = p[kS1] + 2.0 * p[kS2] * r2, dpy = p[kS3] + 2.0 * p[kS4] * r2;
    const T cross = 2.0 * x * y * dg + 2.0 * p1 * x + 2.0 * p2 * y;
    const T dxx = g + 2.0 * x * x * dg + 2.0 * p1 * y + 6.0 * p2 * x + 2.0 * x * dpx;
    const T dxy = cross + 2.0 * y * dpx;
    const T dyx = cross + 2.0 * x * dpy;
    const T dyy = g + 2.0 * y * y * dg + 6.0 * p1 * y + 2.0 * p2 * x + 2.0 * y * dpy;
    const T xd = x * g + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) + r2 * (p[kS1] + p[kS2] * r2);
    const T yd = y * g + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y + r2 * (p[kS3] + p[kS4] * r2);
    *j00 = fx * dxx + sk * dyx;
    *j01 = fx * dxy + sk * dyy;
    *j10 = fy * dyx;
    *j11 = fy * dyy;
    *u = fx * xd + sk * yd + p[kCx];
    *v = fy * yd + p[kCy];
  }
  template <typename T>
  static T Radius2(const double*, const T& x, const T& y) {
    return x * x + y * y;
  }
  static double RadialProfile(const double* p, double r) {
    const double r2 = r * r;
    const double den = 1.0 + r2 * (p[kK4] + r2 * (p[kK5] + r2 * p[kK6]));
    if (!(den > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    return r * (1.0 + r2 * (p[kK1] + r2 * (p[kK2] + r2 * p[kK3]))) / den;
  }
  static double RadialScale(const double*) { return 1.0; }
  // The validity region exactly (MaxValidRadius2 uses it instead of its grid): with s = r^2,
  // N(s) = 1 + k1 s + k2 s^2 + k3 s^3 and D(s) = 1 + k4 s + k5 s^2 + k6 s^3, the radial map
  // r N / D has the derivative P(s) / D(s)^2 with P = N D + 2 s (N' D - N D') (degree <= 6), so
  // the map stops increasing at the first root in (0, max_r2] of D (a pole) or of P (a fold). A
  // numerator and denominator nearly sharing a root put a pole and a fold within a hair of each
  // other, which no grid of radii resolves; the roots are isolated exactly (RealRoots).
  static double FoldRadius2(const double* p, double max_r2) {
    const double n[4] = {1.0, p[kK1], p[kK2], p[kK3]}, d[4] = {1.0, p[kK4], p[kK5], p[kK6]};
    double poly[7] = {};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) poly[i + j] += (1.0 + 2.0 * (i - j)) * n[i] * d[j];  // s^(i+j)
    double roots[6];
    double first = std::numeric_limits<double>::infinity();
    if (camera_math::RealRoots(d, 3, 0.0, max_r2, roots) > 0) first = roots[0];
    if (camera_math::RealRoots(poly, 6, 0.0, max_r2, roots) > 0) first = std::min(first, roots[0]);
    return first;
  }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    const double fx = p[kFx], fy = p[kFy], sk = p[kSkew];
    const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const T num = 1.0 + r2 * (p[kK1] + r2 * (p[kK2] + r2 * p[kK3]));
    const T den = 1.0 + r2 * (p[kK4] + r2 * (p[kK5] + r2 * p[kK6]));
    const T g = num / den;
    const T xd = x * g + 2.0 * p[kP1] * x * y + p[kP2] * (r2 + 2.0 * x * x) +
                 r2 * (p[kS1] + p[kS2] * r2);
    const T yd = y * g + p[kP1] * (r2 + 2.0 * y * y) + 2.0 * p[kP2] * x * y +
                 r2 * (p[kS3] + p[kS4] * r2);
    const T zero{}, one = zero + 1.0;
    ju[kFx] = xd, ju[kFy] = zero, ju[kCx] = one, ju[kCy] = zero, ju[kSkew] = yd;
    jv[kFx] = zero, jv[kFy] = yd, jv[kCx] = zero, jv[kCy] = one, jv[kSkew] = zero;
    // d g / d k1..k3 = r^2k / den, d g / d k4..k6 = -g r^2k / den
    const T pw[3] = {r2, r4, r6};
    auto put = [&](int i, const T& ddx, const T& ddy) {
      ju[i] = fx * ddx + sk * ddy;
      jv[i] = fy * ddy;
    };
    for (int k = 0; k < 3; ++k) {
      const T dgn = pw[k] / den, dgd = -g * pw[k] / den;
      put(kK1 + (k == 0 ? 0 : k == 1 ? 1 : 4), x * dgn, y * dgn);
      put(kK4 + k, x * dgd, y * dgd);
    }
    put(kP1, 2.0 * x * y, r2 + 2.0 * y * y);
    put(kP2, r2 + 2.0 * x * x, 2.0 * x * y);
    put(kS1, r2, zero);
    put(kS2, r4, zero);
    put(kS3, zero, r2);
    put(kS4, zero, r4);
  }
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    return PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], p[kSkew], pixel);
  }
  static const char* CheckParams(const double*) { return nullptr; }
};

struct FisheyeModel {
  static constexpr CameraModelId kId = CameraModelId::kFisheye;
  static constexpr std::string_view kName = "fisheye";
  static constexpr int kNumParams = 8;
  enum Index { kFx = 0, kFy, kCx, kCy, kK1, kK2, kK3, kK4 };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  static constexpr std::array<std::string_view, 0> kDefaultFixed = {};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  // theta_d / r and its derivative with respect to r^2, with their limits at r -> 0 (series:
  // theta_d / r = 1 + (k1 - 1/3) r^2 + O(r^4)).
  static void Scale(const double* p, double r2, double* s, double* ds) {
    if (r2 < 1e-16) {
      *s = 1.0;
      *ds = p[kK1] - 1.0 / 3.0;
      return;
    }
    const double r = std::sqrt(r2), th = std::atan(r), t2 = th * th;
    const double poly = 1.0 + t2 * (p[kK1] + t2 * (p[kK2] + t2 * (p[kK3] + t2 * p[kK4])));
    // d theta_d / d theta
    const double dpoly =
        1.0 + t2 * (3.0 * p[kK1] + t2 * (5.0 * p[kK2] + t2 * (7.0 * p[kK3] + t2 * 9.0 * p[kK4])));
    *s = th * poly / r;
    // d theta / d r = 1 / (1 + r^2);  d(theta_d / r)/d(r^2) = (theta_d' / (1 + r^2) - theta_d / r) / (2 r^2)
    *ds = (dpoly / (1.0 + r2) - *s) / (2.0 * r2);
  }
  template <typename T>
  static void Scale(const double* p, const T& r2, T* s, T* ds) {  // vectors: lane by lane
    for (int i = 0; i < static_cast<int>(sizeof(T) / sizeof(double)); ++i) {
      double a, b;
      Scale(p, r2[i], &a, &b);
      (*s)[i] = a;
      (*ds)[i] = b;
    }
  }

  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double fx = p[kFx], fy = p[kFy];
    const T r2 = x * x + y * y;
    T s, ds;
    Scale(p, r2, &s, &ds);
    const T cross = 2.0 * x * y * ds;
    *j00 = fx * (s + 2.0 * x * x * ds);
    *j01 = fx * cross;
    *j10 = fy * cross;
    *j11 = fy * (s + 2.0 * y * y * ds);
    *u = fx * s * x + p[kCx];
    *v = fy * s * y + p[kCy];
  }
  template <typename T>
  static T Radius2(const double*, const T& x, const T& y) {
    return x * x + y * y;
  }
  static double RadialProfile(const double* p, double r) {
    const double th = std::atan(r), t2 = th * th;
    return th * (1.0 + t2 * (p[kK1] + t2 * (p[kK2] + t2 * (p[kK3] + t2 * p[kK4]))));
  }
  static double RadialScale(const double*) { return 1.0; }
  // The validity region exactly (MaxValidRadius2 uses it instead of its grid): theta_d =
  // theta N(theta^2), N(t) = 1 + k1 t + ... + k4 t^4, stops increasing in theta (and so in
  // r = tan(theta)) at the first positive root t of 1 + 3 k1 t + 5 k2 t^2 + 7 k3 t^3 + 9 k4 t^4.
  static double FoldRadius2(const double* p, double max_r2) {
    const double n[5] = {1.0, p[kK1], p[kK2], p[kK3], p[kK4]};
    const double max_theta = std::atan(std::sqrt(max_r2));
    const double t = camera_math::FirstFoldOfOddPolynomial(n, 4, max_theta * max_theta);
    if (!std::isfinite(t)) return t;
    const double r = std::tan(std::sqrt(t));
    return r * r;
  }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    const T r2 = x * x + y * y;
    T s, ds;
    Scale(p, r2, &s, &ds);
    const T r = camera_math::Sqrt(r2), th = camera_math::Atan(r), t2 = th * th;
    // d(theta_d / r)/dk_i = theta^(2i+1) / r (-> 0 at r = 0)
    const T zero{}, one = zero + 1.0;
    const T base = r2 < 1e-16 ? zero : th / r;
    ju[kFx] = s * x, ju[kFy] = zero, ju[kCx] = one, ju[kCy] = zero;
    jv[kFx] = zero, jv[kFy] = s * y, jv[kCx] = zero, jv[kCy] = one;
    T tp = t2;
    for (int i = 0; i < 4; ++i, tp *= t2) {
      ju[kK1 + i] = p[kFx] * base * tp * x;
      jv[kK1 + i] = p[kFy] * base * tp * y;
    }
  }
  // theta_d ~ |m''|: start on the ray at angle theta = |m''| (the k's are small corrections).
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    const Eigen::Vector2d md = PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], 0.0, pixel);
    const double rd = md.norm();
    if (rd < 1e-12) return md;
    const double th = std::min(rd, 1.5);
    return md * (std::tan(th) / rd);
  }
  static const char* CheckParams(const double*) { return nullptr; }
};

// The two unified models (double sphere, EUCM) map m = (x, y) / den, with a denominator den(r2)
// whose gradient is c (x, y) and which depends on two shape parameters a, b: the pixel, its
// Jacobian and the parameter Jacobian are the same given den, c and d(den)/da, d(den)/db. p holds
// fx, fy, cx, cy first.
namespace unified_model {
template <typename T>
inline void Pixel(const double* p, const T& x, const T& y, const T& den, const T& c, T* u, T* v,
                  T* j00, T* j01, T* j10, T* j11) {
  const double fx = p[0], fy = p[1];
  const T inv = 1.0 / den;
  const T mx = x * inv, my = y * inv;
  *j00 = fx * inv * (1.0 - mx * c * x);
  *j01 = -fx * mx * c * y * inv;
  *j10 = -fy * my * c * x * inv;
  *j11 = fy * inv * (1.0 - my * c * y);
  *u = fx * mx + p[2];
  *v = fy * my + p[3];
}
// The rows of J_pixel_params of a model with parameters (fx, fy, cx, cy, a, b).
template <typename T>
inline void ParamRows(const double* p, const T& x, const T& y, const T& den, const T& dden_a,
                      const T& dden_b, T* ju, T* jv) {
  const T zero{}, one = zero + 1.0;
  ju[0] = x / den, ju[1] = zero, ju[2] = one, ju[3] = zero;
  jv[0] = zero, jv[1] = y / den, jv[2] = zero, jv[3] = one;
  const T kx = -p[0] * x / (den * den), ky = -p[1] * y / (den * den);
  ju[4] = kx * dden_a;
  jv[4] = ky * dden_a;
  ju[5] = kx * dden_b;
  jv[5] = ky * dden_b;
}
}  // namespace unified_model

struct DoubleSphereModel {
  static constexpr CameraModelId kId = CameraModelId::kDoubleSphere;
  static constexpr std::string_view kName = "double-sphere";
  static constexpr int kNumParams = 6;
  enum Index { kFx = 0, kFy, kCx, kCy, kXi, kAlpha };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {"fx", "fy", "cx",
                                                                           "cy", "xi", "alpha"};
  static constexpr std::array<std::string_view, 0> kDefaultFixed = {};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double xi = p[kXi], al = p[kAlpha];
    const T r2 = x * x + y * y;
    const T d1 = camera_math::Sqrt(r2 + 1.0);
    const T zeta = xi * d1 + 1.0;
    const T d2 = camera_math::Sqrt(r2 + zeta * zeta);
    const T den = al * d2 + (1.0 - al) * zeta;
    // d(den)/dx = c x with c = alpha (1 + zeta xi / d1) / d2 + (1 - alpha) xi / d1
    const T c = al * (1.0 + zeta * xi / d1) / d2 + (1.0 - al) * xi / d1;
    unified_model::Pixel(p, x, y, den, c, u, v, j00, j01, j10, j11);
  }
  template <typename T>
  static T Radius2(const double*, const T& x, const T& y) {
    return x * x + y * y;
  }
  static double RadialProfile(const double* p, double r) {
    const double d1 = std::sqrt(r * r + 1.0), zeta = p[kXi] * d1 + 1.0;
    const double d2 = std::sqrt(r * r + zeta * zeta);
    const double den = p[kAlpha] * d2 + (1.0 - p[kAlpha]) * zeta;
    return den > 0.0 ? r / den : std::numeric_limits<double>::quiet_NaN();
  }
  static double RadialScale(const double*) { return 1.0; }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    static_assert(kXi == 4 && kAlpha == 5);
    const double xi = p[kXi], al = p[kAlpha];
    const T r2 = x * x + y * y;
    const T d1 = camera_math::Sqrt(r2 + 1.0), zeta = xi * d1 + 1.0;
    const T d2 = camera_math::Sqrt(r2 + zeta * zeta);
    const T den = al * d2 + (1.0 - al) * zeta;
    const T dden_xi = al * zeta * d1 / d2 + (1.0 - al) * d1;
    const T dden_al = d2 - zeta;
    unified_model::ParamRows(p, x, y, den, dden_xi, dden_al, ju, jv);
  }
  // The closed-form inverse, Usenko et al. eq. (47)-(50); the start is m = ray_xy / ray_z.
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    const Eigen::Vector2d md = PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], 0.0, pixel);
    const double xi = p[kXi], al = p[kAlpha], r2 = md.squaredNorm();
    const double q = 1.0 - (2.0 * al - 1.0) * r2;
    if (!(q >= 0.0)) return md;
    const double mz = (1.0 - al * al * r2) / (al * std::sqrt(q) + 1.0 - al);
    const double k = (mz * xi + std::sqrt(mz * mz + (1.0 - xi * xi) * r2)) / (mz * mz + r2);
    const double z = k * mz - xi;
    if (!(z > 1e-9)) return md;
    return md * (k / z);
  }
  static const char* CheckParams(const double* p) {
    if (!(p[kAlpha] >= 0.0 && p[kAlpha] <= 1.0)) return "double-sphere alpha must be in [0, 1]";
    if (!(p[kXi] > -1.0 && p[kXi] <= 1.0)) return "double-sphere xi must be in (-1, 1]";
    return nullptr;
  }
};

struct EucmModel {
  static constexpr CameraModelId kId = CameraModelId::kEucm;
  static constexpr std::string_view kName = "eucm";
  static constexpr int kNumParams = 6;
  enum Index { kFx = 0, kFy, kCx, kCy, kAlpha, kBeta };
  static constexpr std::array<std::string_view, kNumParams> kParamNames = {"fx", "fy", "cx",
                                                                           "cy", "alpha", "beta"};
  static constexpr std::array<std::string_view, 0> kDefaultFixed = {};
  using ParamJacobian = Eigen::Matrix<double, 2, kNumParams>;

  template <typename T>
  static void Pixel(const double* p, const T& x, const T& y, T* u, T* v, T* j00, T* j01, T* j10,
                    T* j11) {
    const double al = p[kAlpha], be = p[kBeta];
    const T r2 = x * x + y * y;
    const T d = camera_math::Sqrt(be * r2 + 1.0);
    const T den = al * d + (1.0 - al);
    const T c = al * be / d;  // d(den)/dx = c x
    unified_model::Pixel(p, x, y, den, c, u, v, j00, j01, j10, j11);
  }
  template <typename T>
  static T Radius2(const double*, const T& x, const T& y) {
    return x * x + y * y;
  }
  static double RadialProfile(const double* p, double r) {
    const double den = p[kAlpha] * std::sqrt(p[kBeta] * r * r + 1.0) + 1.0 - p[kAlpha];
    return den > 0.0 ? r / den : std::numeric_limits<double>::quiet_NaN();
  }
  static double RadialScale(const double*) { return 1.0; }

  template <typename T>
  static void ParamRows(const double* p, const T& x, const T& y, T* ju, T* jv) {
    static_assert(kAlpha == 4 && kBeta == 5);
    const double al = p[kAlpha], be = p[kBeta];
    const T r2 = x * x + y * y;
    const T d = camera_math::Sqrt(be * r2 + 1.0), den = al * d + 1.0 - al;
    const T dden_al = d - 1.0, dden_be = al * r2 / (2.0 * d);
    unified_model::ParamRows(p, x, y, den, dden_al, dden_be, ju, jv);
  }
  // The closed-form inverse, Khomutenko et al. eq. (7)-(9).
  static Eigen::Vector2d InverseStart(const double* p, const Eigen::Vector2d& pixel) {
    const Eigen::Vector2d md = PinholeInverse(p[kFx], p[kFy], p[kCx], p[kCy], 0.0, pixel);
    const double al = p[kAlpha], be = p[kBeta], r2 = md.squaredNorm();
    const double q = 1.0 - (2.0 * al - 1.0) * be * r2;
    if (!(q >= 0.0)) return md;
    const double mz = (1.0 - be * al * al * r2) / (al * std::sqrt(q) + 1.0 - al);
    if (!(mz > 1e-9)) return md;
    return md / mz;
  }
  static const char* CheckParams(const double* p) {
    if (!(p[kAlpha] >= 0.0 && p[kAlpha] <= 1.0)) return "eucm alpha must be in [0, 1]";
    if (!(p[kBeta] > 0.0)) return "eucm beta must be > 0";
    return nullptr;
  }
};

// ---- the same templates for every model ------------------------------------------------------

// Squared radius (in the model's radial variable, Model::Radius2) of the validity region: the
// ball around the axis in which the radial map Model::RadialProfile increases, found on a grid of
// 256 field angles up to 90 degrees and refined by bisection on the sign of its derivative
// (to 1e-12 relative); a model with FoldRadius2 (rr0994, opencv, opencv-rational, fisheye: the
// roots of a polynomial) gives it exactly up to that field angle. Infinity when the map increases
// everywhere.
namespace camera_math {
// tan(pi/2 i / 257), i = 0..256: the field-angle grid of MaxValidRadius2 (computed once).
inline const std::array<double, 257>& TanGrid() {
  static const std::array<double, 257> grid = [] {
    std::array<double, 257> g{};
    for (int i = 0; i < 257; ++i) g[i] = std::tan(1.5707963267948966 * i / 257.0);
    return g;
  }();
  return grid;
}
}  // namespace camera_math

template <typename Model>
double MaxValidRadius2(const double* p) {
  constexpr int kSteps = 256;
  const double scale = Model::RadialScale(p);
  const std::array<double, 257>& tan_grid = camera_math::TanGrid();
  auto radius = [&](int i) { return scale * tan_grid[i]; };
  if constexpr (requires { Model::FoldRadius2(p, 0.0); }) {
    return Model::FoldRadius2(p, radius(kSteps) * radius(kSteps));
  }
  auto increasing = [&](double r) {
    const double h = 1e-7 * (r + scale * 1e-3);
    const double a = Model::RadialProfile(p, r - h), b = Model::RadialProfile(p, r + h);
    return std::isfinite(a) && std::isfinite(b) && b > a;
  };
  double prev = Model::RadialProfile(p, 0.0);
  for (int i = 1; i <= kSteps; ++i) {
    const double r = radius(i);
    const double f = Model::RadialProfile(p, r);
    if (!std::isfinite(f) || !(f > prev)) {
      // The peak lies in (r_{i-2}, r_i): increasing at lo, not at hi.
      double lo = i >= 2 ? radius(i - 2) : 0.0, hi = r;
      for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (increasing(mid) && std::isfinite(Model::RadialProfile(p, mid)))
          lo = mid;
        else
          hi = mid;
      }
      return lo * lo;
    }
    prev = f;
  }
  return std::numeric_limits<double>::infinity();
}

template <typename Model>
inline bool InValidRegion(const double* p, const Eigen::Vector2d& m, double max_radius2) {
  return Model::Radius2(p, m.x(), m.y()) < max_radius2;
}

// Pixel of normalised coordinates with analytic Jacobians J_pixel_m (2x2) and J_pixel_params.
template <typename Model>
inline Eigen::Vector2d ImageFromNormalizedWithModel(
    const double* p, const Eigen::Vector2d& m, Eigen::Matrix2d* J_pixel_m = nullptr,
    typename Model::ParamJacobian* J_pixel_params = nullptr) {
  double u, v, j00, j01, j10, j11;
  Model::Pixel(p, m.x(), m.y(), &u, &v, &j00, &j01, &j10, &j11);
  if (J_pixel_m) *J_pixel_m << j00, j01, j10, j11;
  if (J_pixel_params) {
    double ju[Model::kNumParams], jv[Model::kNumParams];
    Model::ParamRows(p, m.x(), m.y(), ju, jv);
    for (int i = 0; i < Model::kNumParams; ++i) {
      (*J_pixel_params)(0, i) = ju[i];
      (*J_pixel_params)(1, i) = jv[i];
    }
  }
  return {u, v};
}

// Inverse of ImageFromNormalizedWithModel: Newton's method with a backtracking line search from
// Model::InverseStart, kept inside the validity region; true when |pixel(m) - pixel| <= 1e-10 px.
template <typename Model>
bool NormalizedFromImageWithModel(const double* p, const Eigen::Vector2d& pixel, Eigen::Vector2d* m,
                                  double max_radius2) {
  if (!pixel.allFinite()) return false;
  Eigen::Vector2d x = Model::InverseStart(p, pixel);
  if (!x.allFinite()) return false;
  if (!InValidRegion<Model>(p, x, max_radius2)) {
    // Pull the start inside the region (same direction).
    const double r2 = Model::Radius2(p, x.x(), x.y());
    x *= std::sqrt(0.5 * max_radius2 / r2);
  }
  constexpr double kTol = 1e-10;
  Eigen::Matrix2d J;
  Eigen::Vector2d r = ImageFromNormalizedWithModel<Model>(p, x, &J) - pixel;
  for (int it = 0; it < 100; ++it) {
    if (r.lpNorm<Eigen::Infinity>() <= kTol) {
      *m = x;
      return true;
    }
    const double det = J.determinant();
    if (!(det > 0.0)) return false;  // fold-over: the distortion is not invertible here
    const Eigen::Vector2d step = J.inverse() * r;
    double t = 1.0;
    bool moved = false;
    for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
      const Eigen::Vector2d xn = x - t * step;
      if (!xn.allFinite() || !InValidRegion<Model>(p, xn, max_radius2)) continue;
      Eigen::Matrix2d Jn;
      const Eigen::Vector2d rn = ImageFromNormalizedWithModel<Model>(p, xn, &Jn) - pixel;
      if (rn.squaredNorm() < r.squaredNorm()) {
        x = xn;
        r = rn;
        J = Jn;
        moved = true;
        break;
      }
    }
    if (!moved) {
      if (r.lpNorm<Eigen::Infinity>() <= 1e3 * kTol) {  // at rounding level of large pixels
        *m = x;
        return r.lpNorm<Eigen::Infinity>() <= kTol * (1.0 + pixel.lpNorm<Eigen::Infinity>());
      }
      return false;
    }
  }
  return false;
}

// Projection of a point in the camera frame with a model known at compile time (hot path).
// Requires x_in_cam.z() > 0.
template <typename Model>
inline Eigen::Vector2d ProjectWithModel(const double* params, const Eigen::Vector3d& x_in_cam,
                                        Eigen::Matrix<double, 2, 3>* J_pixel_point = nullptr,
                                        typename Model::ParamJacobian* J_pixel_params = nullptr) {
  const double inv_z = 1.0 / x_in_cam.z();
  const Eigen::Vector2d m(x_in_cam.x() * inv_z, x_in_cam.y() * inv_z);
  if (!J_pixel_point) return ImageFromNormalizedWithModel<Model>(params, m, nullptr, J_pixel_params);
  Eigen::Matrix2d J_pixel_m;
  const Eigen::Vector2d pixel =
      ImageFromNormalizedWithModel<Model>(params, m, &J_pixel_m, J_pixel_params);
  Eigen::Matrix<double, 2, 3> J_m_point;
  J_m_point << inv_z, 0.0, -m.x() * inv_z, 0.0, inv_z, -m.y() * inv_z;
  *J_pixel_point = J_pixel_m * J_m_point;
  return pixel;
}

// Calls f(ModelStruct{}) with the model type for `id`, e.g.
//   VisitCameraModel(cam.model(), [&](auto model) { using M = decltype(model); ... });
template <typename F>
decltype(auto) VisitCameraModel(CameraModelId id, F&& f) {
  switch (id) {
    case CameraModelId::kOpenCv: return f(OpenCvModel{});
    case CameraModelId::kRational: return f(RationalModel{});
    case CameraModelId::kFisheye: return f(FisheyeModel{});
    case CameraModelId::kDoubleSphere: return f(DoubleSphereModel{});
    case CameraModelId::kEucm: return f(EucmModel{});
    case CameraModelId::kRr0994: break;
  }
  return f(Rr0994Model{});
}

// Every model, for loops over the models (names, tests).
inline constexpr std::array<CameraModelId, 6> kAllCameraModels = {
    CameraModelId::kRr0994,  CameraModelId::kOpenCv,       CameraModelId::kRational,
    CameraModelId::kFisheye, CameraModelId::kDoubleSphere, CameraModelId::kEucm};

}  // namespace eyeinhand

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
