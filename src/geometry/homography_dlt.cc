#include "eyeinhand/geometry/homography_dlt.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

namespace eyeinhand {

namespace {
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
}  // namespace

bool HartleyNormalization(std::span<const Eigen::Vector2d> pts, Eigen::Matrix3d* T) {
  if (pts.empty()) return false;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  double mean = 0.0;
  for (const auto& p : pts) mean += (p - c).norm();
  mean /= static_cast<double>(pts.size());
  if (!(mean > 0.0) || !std::isfinite(mean)) return false;
  const double s = std::sqrt(2.0) / mean;
  *T << s, 0.0, -s * c.x(), 0.0, s, -s * c.y(), 0.0, 0.0, 1.0;
  return true;
}

HomographyDltSolution SolveNormalizedHomographyDlt(std::span<const Eigen::Vector2d> x,
                                                   std::span<const Eigen::Vector2d> u) {
  HomographyDltSolution out;
  if (x.size() != u.size() || x.size() < 4) return out;
  HomographyNormalSums sums;  // rows (p, 0, -u p), (0, p, -v p) with p = (x, y, 1)
  for (size_t i = 0; i < x.size(); ++i) sums.Add(x[i].homogeneous(), u[i].x(), u[i].y());
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(sums.Matrix());
  if (eig.info() != Eigen::Success) return out;
  const Vector9d ev = eig.eigenvalues();
  out.conditioning = ev(8) > 0.0 ? std::max(0.0, ev(1) / ev(8)) : 0.0;
  out.h = eig.eigenvectors().col(0).normalized();
  return out;
}

bool EstimateHomographyDlt(std::span<const Eigen::Vector2d> from, std::span<const Eigen::Vector2d> to,
                           Eigen::Matrix3d* to_from_from, double min_conditioning) {
  const size_t n = from.size();
  if (n < 4 || to.size() != n) return false;
  Eigen::Matrix3d Ta, Tb;
  if (!HartleyNormalization(from, &Ta) || !HartleyNormalization(to, &Tb)) return false;
  std::vector<Eigen::Vector2d> a(n), b(n);
  for (size_t i = 0; i < n; ++i) {
    a[i] = (Ta * from[i].homogeneous()).hnormalized();
    b[i] = (Tb * to[i].homogeneous()).hnormalized();
  }
  const HomographyDltSolution dlt = SolveNormalizedHomographyDlt(a, b);
  if (!(dlt.conditioning > min_conditioning)) return false;
  Eigen::Matrix3d Hn;
  Hn << dlt.h(0), dlt.h(1), dlt.h(2), dlt.h(3), dlt.h(4), dlt.h(5), dlt.h(6), dlt.h(7), dlt.h(8);
  *to_from_from = Tb.inverse() * Hn * Ta;
  return to_from_from->allFinite();
}

}  // namespace eyeinhand
