// The image of a disk of the target under the full camera model (perspective and distortion).
//
// A disk of centre c and radius r in the plane z_o = c.z of the object frame projects to a region
// bounded by the curve t -> Project(cam_from_object * (c + r (cos t, sin t, 0))). Under perspective
// the region is an ellipse whose centroid is NOT the projection of c, and distortion moves it further
// (Heikkila 2000, "Geometric camera calibration using circular control points", IEEE PAMI 22(10);
// OpenCV issue #7312). A detector that measures the centre of gravity of the disk's image therefore
// measures AreaCentroid below, and the bias
//
//   b = AreaCentroid(region) - Project(cam_from_object * c)
//
// can be predicted from the current camera model and pose and subtracted (detect/centroid_bias.h).
//
// The region is approximated by the inscribed polygon of n boundary points (every vertex exactly on
// the projected curve); its area and centroid follow from Green's theorem:
//   A = 1/2 sum (x_i y_{i+1} - x_{i+1} y_i),  C = 1/(6A) sum (p_i + p_{i+1}) (x_i y_{i+1} - x_{i+1} y_i).
// The chord error is r theta^2 / 8 per edge (theta = 2 pi / n); DiskBoundaryVertices picks n so that
// it stays below 1e-4 px.
//
// Header-only (inline) so that modules above image (calib) can use it without a link dependency.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"

namespace eyeinhand {

// Number of boundary vertices so that the chord error stays below `max_chord_error_px` for a
// projected radius of `radius_px` pixels.
inline int DiskBoundaryVertices(double radius_px, double max_chord_error_px = 1e-4) {
  const double n = 2.0 * std::numbers::pi * std::sqrt(std::max(radius_px, 0.1) / (8.0 * max_chord_error_px));
  // Clamped as a double: a huge (or NaN) radius must not reach the int conversion.
  const double eighths = std::ceil(n / 8.0);
  if (!(eighths < 16384.0 / 8.0)) return 16384;
  return std::max(static_cast<int>(eighths) * 8, 64);
}

// n points of the projected boundary, counter-clockwise in the object's (x_o, y_o) plane. False if
// a point is not in front of the camera.
inline bool ProjectDiskBoundary(const Camera& camera, const Rigid3& cam_from_object,
                                const Eigen::Vector3d& centre, double radius, int n,
                                std::vector<Eigen::Vector2d>* polygon) {
  polygon->resize(n);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * std::numbers::pi * i / n;
    const Eigen::Vector3d p = centre + Eigen::Vector3d(radius * std::cos(t), radius * std::sin(t), 0.0);
    if (!camera.Project(cam_from_object * p, &(*polygon)[i])) return false;
  }
  return true;
}

struct PolygonMoments {
  double area = 0.0;  // signed (positive counter-clockwise in a y-up frame)
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};

// Green's theorem; coordinates relative to the first vertex to avoid cancellation.
inline PolygonMoments ComputePolygonMoments(const std::vector<Eigen::Vector2d>& polygon) {
  PolygonMoments m;
  if (polygon.size() < 3) return m;
  const Eigen::Vector2d o = polygon[0];
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = polygon[i] - o, q = polygon[(i + 1) % n] - o;
    const double cross = p.x() * q.y() - q.x() * p.y();
    a2 += cross;
    c += (p + q) * cross;
  }
  m.area = 0.5 * a2;
  m.centroid = a2 != 0.0 ? Eigen::Vector2d(o + c / (3.0 * a2)) : o;
  return m;
}

struct ProjectedDisk {
  bool ok = false;                                 // every boundary point in front of the camera
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();    // Project(cam_from_object * c)
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // area centroid of the projected region
  double area_px = 0.0;                            // area of the region, px^2
  Eigen::Vector2d bias_px() const { return centroid_px - centre_px; }
};

// Centre projection, area centroid and area of the image of a disk. n = 0: DiskBoundaryVertices.
inline ProjectedDisk ProjectDisk(const Camera& camera, const Rigid3& cam_from_object,
                                 const Eigen::Vector3d& centre, double radius, int n = 0) {
  ProjectedDisk d;
  const Eigen::Vector3d c_cam = cam_from_object * centre;
  if (!camera.Project(c_cam, &d.centre_px)) return d;
  if (n <= 0) {
    const double r_px = radius * std::max(camera.fx(), camera.fy()) / c_cam.z();
    n = DiskBoundaryVertices(r_px);
  }
  std::vector<Eigen::Vector2d> polygon;
  if (!ProjectDiskBoundary(camera, cam_from_object, centre, radius, n, &polygon)) return d;
  const PolygonMoments m = ComputePolygonMoments(polygon);
  d.area_px = std::abs(m.area);
  d.centroid_px = m.centroid;
  d.ok = d.area_px > 0.0 && d.centroid_px.allFinite();
  return d;
}

}  // namespace eyeinhand

namespace eyeinhand {

// Projected centres of the disks of a grid (row-major), e.g. DiskDetectorOptions::predicted_px from
// an approximate pose; points behind the camera get NaN.
template <typename Target>
std::vector<Eigen::Vector2d> PredictedGridPixels(const Camera& camera, const Rigid3& cam_from_object,
                                                 const Target& target, int stage) {
  std::vector<Eigen::Vector2d> out;
  for (int r = 0; r < target.rows; ++r)
    for (int c = 0; c < target.cols; ++c) {
      Eigen::Vector2d p;
      if (!camera.Project(cam_from_object * target.Centre(stage, r, c), &p))
        p = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      out.push_back(p);
    }
  return out;
}

}  // namespace eyeinhand
