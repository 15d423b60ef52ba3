// Scenes shared by the image module's tests (not installed): generic grids and poses, and helpers
// to compare a detection with the renderer's truth. The report's camera, pose and target are in
// target/rr0994_setups.h.
#pragma once

#include <cmath>
#include <numbers>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/target/rr0994_setups.h"

namespace eyeinhand::testing {

// A 6 x 8 grid (pitch 20 mm, radius 6 mm) centred on the optical axis of a camera at `distance`,
// tilted by `tilt_deg` about the target's x_o axis, then `yaw_deg` about y_o, and rolled by
// `roll_deg` about the optical axis.
inline DiskGridTarget GenericTarget() {
  DiskGridTarget t;
  t.pitch = 20.0;
  t.radius = 6.0;
  return t;
}

inline Rigid3 GenericPose(double tilt_deg, double yaw_deg, double roll_deg, double distance,
                          const DiskGridTarget& t = GenericTarget()) {
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Vector3d centre(t.origin.x() + 0.5 * (t.cols - 1) * t.pitch,
                               t.origin.y() + 0.5 * (t.rows - 1) * t.pitch, 0.0);
  const Eigen::Matrix3d R =
      Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, roll_deg * d2r), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(0, yaw_deg * d2r, 0), Eigen::Vector3d::Zero()).rotation *
      Rigid3::FromRotationVector(Eigen::Vector3d(tilt_deg * d2r, 0, 0), Eigen::Vector3d::Zero()).rotation;
  return Rigid3(R, Eigen::Vector3d(0, 0, distance) - R * centre);
}

// Image direction of the target's +x_o axis at the grid centre.
inline Eigen::Vector2d XAxisInImage(const Camera& cam, const Rigid3& pose, const DiskGridTarget& t) {
  Eigen::Vector2d a, b;
  const Eigen::Vector3d c(t.origin.x() + 0.5 * (t.cols - 1) * t.pitch, t.origin.y() + 0.5 * (t.rows - 1) * t.pitch, 0);
  cam.Project(pose * c, &a);
  cam.Project(pose * (c + Eigen::Vector3d(t.pitch, 0, 0)), &b);
  return (b - a).normalized();
}

struct MatchStats {
  int matched = 0;        // found disks with the right (row, col)
  int wrong = 0;          // found disks whose (row, col) is not the rendered one
  int expected = 0;       // rendered disks fully inside the image
  int expected_clear = 0; // ... and clear of the border by the detector's window (~1.5 r + 5 px)
  double rms_centre = 0;  // RMS |detected - projected centre|
  double rms_centroid = 0;  // RMS |detected - area centroid|
  double max_centre = 0;
};

// A disk fully inside the image and clear of its border by the detector's window (~1.5 r + 5 px).
inline bool ClearOfBorder(const RenderedDisk& d, int width, int height) {
  const double m = 1.5 * std::sqrt(d.area_px / std::numbers::pi) + 5.0;
  const Eigen::Vector2d& c = d.centroid_px;
  return d.inside && c.x() > m && c.y() > m && c.x() < width - 1 - m && c.y() < height - 1 - m;
}

// Compares a detection with the render truth; wrong = detected position farther than half the
// smallest disk radius from the truth of the (row, col) it was given.
inline MatchStats Compare(const DiskGridDetection& det, const RenderResult& truth) {
  MatchStats s;
  double s2c = 0, s2g = 0;
  const int w = truth.image.width, h = truth.image.height;
  for (const RenderedDisk& d : truth.disks) {
    s.expected += d.inside;
    s.expected_clear += ClearOfBorder(d, w, h);
  }
  for (const GridDisk& g : det.grid) {
    if (!g.found) continue;
    const RenderedDisk& d = truth.disks[g.row * det.cols + g.col];
    const double ec = (g.image - d.centre_px).norm(), eg = (g.image - d.centroid_px).norm();
    if (eg > 0.5 * std::sqrt(d.area_px / std::numbers::pi)) {
      ++s.wrong;
      continue;
    }
    ++s.matched;
    s2c += ec * ec;
    s2g += eg * eg;
    s.max_centre = std::max(s.max_centre, ec);
  }
  if (s.matched) {
    s.rms_centre = std::sqrt(s2c / s.matched);
    s.rms_centroid = std::sqrt(s2g / s.matched);
  }
  return s;
}

}  // namespace eyeinhand::testing
