// Planar targets (a flat board, the common case): the 3-D linear method of RR-0994 (3.14) is
// degenerate for coplanar points, so the views are initialised by homographies (Zhang 2000,
// "A flexible new technique for camera calibration", IEEE PAMI 22(11)).
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct HomographyResult : ResultStatus {
  Eigen::Matrix3d image_from_plane = Eigen::Matrix3d::Identity();  // pixel ~ H (x, y, 1)
};

// Normalised DLT (Hartley) followed by Gauss-Newton on the symmetric-free image error; >= 4 points,
// no 3 of 4 collinear.
HomographyResult EstimateHomography(std::span<const Eigen::Vector2d> plane_points,
                                    std::span<const Eigen::Vector2d> pixels);

// A rigid frame in which the (coplanar) object points of a view have z = 0: object_from_plane.
// The plane frame's origin is the centroid, its z axis the plane normal.
Rigid3 PlaneFrame(std::span<const PointObservation> points);

struct PlanarInitResult : ResultStatus {
  Camera camera;                          // pinhole part (distortion zero), requested model
  std::vector<Rigid3> cam_from_object;    // one per view, in each view's own object frame
};

// Zhang's closed form: B = K^-T K^-1 from the homographies (zero skew), then each view's pose from
// K^-1 H projected onto SO(3). >= 3 views: full K; 2 views: zero skew gives full K; 1 view: principal
// point at the image centre, fx = fy. equal_focal forces fx = fy.
PlanarInitResult InitializeFromPlanarViews(const std::vector<View>& views, CameraModelId model,
                                           int width, int height, bool equal_focal = false);

}  // namespace eyeinhand
