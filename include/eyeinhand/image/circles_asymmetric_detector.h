// Detection and labelling of OpenCV's asymmetric circle grid (target/circles_asymmetric.h).
// The disks are found and measured by DetectDiskGrid's blob stage (image/disk_detector.h: Otsu,
// components, ellipse tests, background-subtracted centroids; identify_grid = false), so the same
// centroid-bias correction (detect/centroid_bias.h) applies to the view. Labelling: in the grid's
// coordinates (x, y) = (2 j + i mod 2, i) every disk's four nearest neighbours are the diagonal ones,
// so the disks form a square lattice in (u, v) = ((x + y) / 2, (x - y) / 2). That lattice is grown
// from the blob nearest the blobs' mean (predicting each neighbour from the local lattice vectors,
// accepting the nearest blob within match_tolerance of the spacing: follows perspective and
// distortion), then placed on the grid by the one of the 8 lattice symmetries (plus an offset) that
// maps it exactly onto the grid's disk set with a non-mirrored view (the camera sees the front).
// With an even number of rows the grid is symmetric under a 180 degree rotation; the placement whose
// +x_o points along options.x_axis_hint (default image +x) is taken. The whole grid must be seen.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/target/circles_asymmetric.h"

namespace eyeinhand {

struct CirclesAsymmetricDetection : ResultStatus {
  std::vector<Eigen::Vector2d> centres;  // rows * cols, index i * cols + j (when kOk)
  int blobs_accepted = 0;
  bool symmetric_ambiguity = false;       // even rows: resolved by x_axis_hint
};

CirclesAsymmetricDetection DetectCirclesAsymmetric(const GrayImage& image, const AsymmetricCircleGridTarget& target,
                                                   const DiskDetectorOptions& options = {});

}  // namespace eyeinhand
