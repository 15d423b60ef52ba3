// Point correspondences: a known point of the target (object frame, user units, mm by default) and
// its measured pixel (docs/conventions.md). A View is one camera pose: every point of a view shares
// one cam_from_object. In the report's setup the 5 stage positions of the grid are one view (the
// camera does not move; the stage moves the grid along z_o by known amounts).
//
// Every target type (target/<type>.h) and every detector ends in Views: they are what the
// calibration, pose and hand-eye solvers consume.
#pragma once

#include <Eigen/Core>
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

}  // namespace eyeinhand
