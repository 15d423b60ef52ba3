// The direct linear transform (DLT) of a plane-to-plane homography with Hartley's normalisation
// (Hartley 1997, "In defense of the eight-point algorithm", IEEE PAMI 19(6); Hartley & Zisserman,
// Multiple View Geometry, alg. 4.2): to ~ H from, H the unit null vector of the stacked
// point equations. Used by the calibration's planar start (calib/homography.h, which refines it
// by Gauss-Newton on the image error) and by the disk grid's lattice (image/).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace eyeinhand {

// The 9x9 normal matrix sum_i (r1 r1^T + r2 r2^T) of point rows r1 = (a, 0, -s a) and
// r2 = (0, a, -t a) (a a 3-vector, s and t numbers per point): the shape of the DLT's equations
// (a = (x, y, 1), (s, t) = (u, v)) and of the Jacobian of a homography's image error
// (a = (x, y, 1) / w, (s, t) the mapped point). It is [A 0 -P; 0 A -Q; -P -Q S] with the 3x3 sums
// A = sum a a^T, P = sum s a a^T, Q = sum t a a^T, S = sum (s^2 + t^2) a a^T, accumulated as
// four upper triangles (24 products per point instead of 90).
class HomographyNormalSums {
 public:
  void Add(const Eigen::Vector3d& a, double s, double t) {
    const double aa[6] = {a(0) * a(0), a(0) * a(1), a(1) * a(1), a(0) * a(2), a(1) * a(2), a(2) * a(2)};
    const double st = s * s + t * t;
    for (int k = 0; k < 6; ++k) {
      A_[k] += aa[k];
      P_[k] += s * aa[k];
      Q_[k] += t * aa[k];
      S_[k] += st * aa[k];
    }
  }
  // The full (symmetric) matrix.
  Eigen::Matrix<double, 9, 9> Matrix() const {
    Eigen::Matrix<double, 9, 9> m = Eigen::Matrix<double, 9, 9>::Zero();
    m.block<3, 3>(0, 0) = m.block<3, 3>(3, 3) = Block(A_);
    m.block<3, 3>(0, 6) = -Block(P_);
    m.block<3, 3>(3, 6) = -Block(Q_);
    m.block<3, 3>(6, 0) = m.block<3, 3>(0, 6).transpose();
    m.block<3, 3>(6, 3) = m.block<3, 3>(3, 6).transpose();
    m.block<3, 3>(6, 6) = Block(S_);
    return m;
  }

 private:
  static Eigen::Matrix3d Block(const double* u) {
    return (Eigen::Matrix3d() << u[0], u[1], u[3], u[1], u[2], u[4], u[3], u[4], u[5]).finished();
  }
  double A_[6] = {}, P_[6] = {}, Q_[6] = {}, S_[6] = {};
};

// T with T (p, 1) = (s (p - c), 1): centroid c to the origin, mean distance to it sqrt(2).
// False when the points are not finite or all coincide.
bool HartleyNormalization(std::span<const Eigen::Vector2d> points, Eigen::Matrix3d* T);

struct HomographyDltSolution {
  Eigen::Matrix<double, 9, 1> h = Eigen::Matrix<double, 9, 1>::Zero();  // unit, row-major H: u ~ H (x, 1)
  // lambda_2 / lambda_9 of the 9x9 normal matrix of the equations (eigenvalues ascending): near 0
  // when the points do not determine a unique homography.
  double conditioning = 0.0;
};

// DLT on points that are already normalised (HartleyNormalization), >= 4 pairs:
// rows [x y 1 0 0 0 -u x -u y -u], [0 0 0 x y 1 -v x -v y -v] accumulated in the normal matrix,
// whose eigenvector of the smallest eigenvalue is h.
HomographyDltSolution SolveNormalizedHomographyDlt(std::span<const Eigen::Vector2d> x,
                                                   std::span<const Eigen::Vector2d> u);

// The whole normalised DLT in the input coordinates: *to_from_from ~ H with to_i ~ H from_i.
// False for fewer than 4 pairs, coincident points or conditioning <= min_conditioning.
bool EstimateHomographyDlt(std::span<const Eigen::Vector2d> from, std::span<const Eigen::Vector2d> to,
                           Eigen::Matrix3d* to_from_from, double min_conditioning = 1e-12);

}  // namespace eyeinhand
