// Detection of the disks of a rows x cols grid target in a grayscale image, and their identification.
//
//  1. Threshold: Otsu's between-class variance maximum on a 256-bin histogram (subsampled 4x4 for
//     images above 512k pixels), or a fixed level.
//  2. Connected components (8-connected) of the dark (or bright) pixels, by runs (each row as a bit
//     mask, runs read with bit scans) and union-find;
//     per component area, bounding box and second moments of the mask.
//  3. Rejection of non-disk blobs: too small or too large, touching the image border (a cut disk has
//     a biased centroid), or not elliptic: the image of a disk is an ellipse (to first order), whose
//     area equals 4 pi sqrt(det S) for the mask covariance S; |area / (4 pi sqrt det S) - 1| and the
//     axis ratio sqrt(l_max / l_min) are bounded.
//  4. Sub-pixel centre of gravity (RR-0994 fig. 3.5: image points are the centres of gravity of the
//     disks' images), intensity-weighted with the background removed:
//        w(x, y) = B(x, y) - I(x, y)      (I - B for bright disks)
//        c = sum w (x, y) / sum w        over the blob's ellipse grown by window_margin_px,
//     where B is a plane fitted by least squares (one 3-MAD rejection pass) to a 2 px ring outside
//     the window (illumination gradients), pixels near other blobs left out. Near the image border
//     the window and ring are clipped to the image and the plane is fitted to the part of the ring
//     inside (a constant if that part cannot tell a gradient); the blob is rejected as cut only
//     when its image reaches the border: two window pixels on the border (or one by more than two
//     dead bands, below) above the background. So a disk with one pixel of background between it
//     and the border is measured as accurately as in the middle of the image. Dead band: with s the
//     ring's robust noise sd and C the disk contrast (mean w deep inside the blob), w < 3 s + 0.5
//     is set to 0 and w > C - (3 s + 0.5) to C, so that the noise of the many pure-background and
//     pure-disk pixels does not enter the centroid (it halves the error at noise sd 2), while the
//     partially covered boundary pixels keep their linear weight. Without noise this is the area
//     centroid of the disk's image; the perspective/distortion bias (image/disk_projection.h) is
//     corrected in detect/centroid_bias.h.
//  5. Grid identification: the lattice is grown from a seed blob by predicting each neighbour
//     (second differences along a lattice line, else the local lattice vectors) and accepting the
//     nearest blob within 40% of the local spacing; this follows perspective and distortion. The
//     lattice (i, j) is then placed in the target's (row, col) by one of the 4 proper symmetries of
//     the square lattice (the view is not mirrored: the camera sees the target's front, det > 0)
//     plus an offset. A placement is consistent only if every grid disk it calls missing would be
//     predicted (homography of the found disks) outside the image or cut by its border: a disk
//     predicted well inside the image would have been seen. A rows x cols grid of identical disks is
//     symmetric under a 180 degree rotation, so the remaining choice is made, in this order, by
//     `predicted_px` (expected image positions, e.g. from an approximate pose: the placement with the
//     smallest squared distance) or by `x_axis_hint` (the image direction in which the target's +x_o,
//     i.e. increasing col, points; default image +x: valid for image rotations within +-90 degrees).
//     Placements still ambiguous (e.g. a partial view whose position in the grid cannot be told) fail
//     with kDegenerate: missing disks are reported, never guessed.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct DiskDetectorOptions {
  bool dark_disks = true;     // dark disks on a bright background (false: bright on dark)
  int threshold = -1;         // grey level (in the image's max_value scale); -1 = Otsu
  int min_area_px = 8;        // blob mask area bounds
  double max_area_fraction = 0.05;  // of the image area
  double max_ellipse_misfit = 0.25; // |area / (4 pi sqrt det S) - 1|
  double max_axis_ratio = 6.0;
  int window_margin_px = 3;   // centroid window = bounding box + margin (raise with blur)
  double match_tolerance = 0.4;     // of the local lattice spacing
  // Image direction of the target's +x_o axis (increasing col); resolves the 180 degree symmetry.
  Eigen::Vector2d x_axis_hint = Eigen::Vector2d(1.0, 0.0);
  // Optional expected pixel of every grid disk (rows * cols, row-major; e.g. from an approximate
  // pose); when given it chooses the placement instead of x_axis_hint and the border rule.
  std::vector<Eigen::Vector2d> predicted_px;
  bool identify_grid = true;  // false: blobs only

  bool IsValid(std::string* why = nullptr) const;
};

struct DetectedBlob {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // background-subtracted, intensity-weighted
  int area_px = 0;                                     // mask pixels
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;      // mask bounding box
  double axis_ratio = 1.0;
  double ellipse_misfit = 0.0;
  bool accepted = false;       // passed the disk tests
  std::string reject_reason;   // empty when accepted
  int row = -1, col = -1;      // grid position when identified
};

struct GridDisk {
  int row = 0, col = 0;
  bool found = false;
  Eigen::Vector2d image = Eigen::Vector2d::Zero();  // centroid (pixel) when found
  int blob = -1;                                    // index into blobs
};

struct DiskGridDetection : ResultStatus {
  int threshold = 0;
  std::vector<DetectedBlob> blobs;  // every component of plausible size, accepted or not
  std::vector<GridDisk> grid;       // rows * cols, row-major (when identified)
  int num_found = 0;
  int rows = 0, cols = 0;
  std::vector<std::pair<int, int>> Missing() const;  // (row, col) of the disks not found
};

// Otsu threshold of the image (grey level in max_value units; pixels < threshold are dark).
int OtsuThreshold(const GrayImage& image);

DiskGridDetection DetectDiskGrid(const GrayImage& image, int rows, int cols,
                                 const DiskDetectorOptions& options = {});

}  // namespace eyeinhand
