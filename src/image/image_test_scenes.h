// Scenes shared by the image module's tests (not installed): the report's camera and pose
// (SPEC-NOTES, RR-0994 §3.5) and helpers to compare a detection with the renderer's truth.
#pragma once

#include <cmath>
#include <numbers>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/disk_target.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand::testing {

inline Camera ReportCamera() { return Camera::Rr0994(400.0, 500.0, 121.0, 141.0, 0.0, 256, 256); }

inline Rigid3 ReportPose() {
  const Eigen::Vector3d t_deg(14.912, 16.920, 31.362);
  return Rigid3::FromRotationVector(t_deg * (std::numbers::pi / 180.0), {-100.0, -120.0, 500.0});
}

inline DiskGridTarget ReportTarget() {
  DiskGridTarget t;
  t.rows = 6;
  t.cols = 8;
  t.pitch = 32.0;
  t.radius = 8.0;
  t.stage_z = {0.0, 50.0, 100.0, 150.0, 200.0};
  return t;
}

struct MatchStats {
  int matched = 0;        // found disks with the right (row, col)
  int wrong = 0;          // found disks whose (row, col) is not the rendered one
  int expected = 0;       // rendered disks fully inside the image
  double rms_centre = 0;  // RMS |detected - projected centre|
  double rms_centroid = 0;  // RMS |detected - area centroid|
  double max_centre = 0;
};

// Compares a detection with the render truth; wrong = detected position farther than half the
// smallest disk radius from the truth of the (row, col) it was given.
inline MatchStats Compare(const DiskGridDetection& det, const RenderResult& truth) {
  MatchStats s;
  double s2c = 0, s2g = 0;
  for (const RenderedDisk& d : truth.disks) s.expected += d.inside;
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
