// Point correspondences: a known point of the target (object frame, user units, mm by default) and
// its measured pixel (docs/conventions.md). A View is one camera pose: every point of a view shares
// one cam_from_object. In the report's setup the 5 stage positions of the grid are one view (the
// camera does not move; the stage moves the grid along z_o by known amounts).
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

namespace eyeinhand {

struct PointObservation {
  Eigen::Vector3d object = Eigen::Vector3d::Zero();  // in the object frame
  Eigen::Vector2d image = Eigen::Vector2d::Zero();   // pixel
  // Optional covariance of `image` (px^2) from the detector's local fit; zero = not given.
  Eigen::Matrix2d image_cov = Eigen::Matrix2d::Zero();
};

struct View {
  std::string name;
  std::vector<PointObservation> points;
};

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
