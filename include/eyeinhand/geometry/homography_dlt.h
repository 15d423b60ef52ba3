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
