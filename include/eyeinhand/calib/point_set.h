// Geometry of the object points of a view (target/view.h): rank and flatness, which choose and guard
// the linear methods.
#pragma once

#include <Eigen/Core>
#include <span>

#include "eyeinhand/target/view.h"

namespace eyeinhand {

// Geometry of a point set, used to choose and guard the linear methods.
struct PointSetShape {
  int num_points = 0;
  bool all_finite = true;
  // Singular values of the centred object points (3), descending; relative flatness s[2]/s[0].
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();
  bool collinear = false;  // s[1] <= 1e-9 s[0]
  bool coplanar = false;   // s[2] <= 1e-9 s[0]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // of the best-fit plane
};
PointSetShape AnalysePointSet(std::span<const PointObservation> points);

}  // namespace eyeinhand
