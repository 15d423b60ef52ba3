// AprilGrid detection (target/aprilgrid.h, Kalibr's layout): tags found by the AprilRobotics
// apriltag library (tag36h11), each tag's four corners refined by our own edge-model fit, labelled
// with the grid's corner indices so that every view shares the one object frame.
//
// Refinement (docs/image.md): each corner is the intersection of the two outer edges of the tag's
// black border that meet there. Each edge is fitted on its half next to the corner, from the pixels
// within a band of about half a code bit across it, by a Gauss-Newton fit of a blurred step
//   I(p) = a + b Phi((n . p - rho) / s)     (n unit normal pointing out of the tag)
// over the line (angle, rho), the two grey levels and the blur s. Because the model is fitted to the
// grey levels themselves, blur and noise move the line only by the fit's random error, and only the
// edge's half next to the corner is used so that lens distortion (curved edges) biases it little.
//
// Tags whose id is outside the grid, or that appear twice, are rejected (stray tags); corners whose
// fit fails, or moves farther than max_refine_shift_px from the apriltag corner, are dropped, as are
// corners within border_margin_px of the image border. Partial views give the corners seen.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/target/aprilgrid.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct AprilGridDetectorOptions {
  bool refine = true;                // false: apriltag's corners as they are
  double quad_decimate = 2.0;        // apriltag's quad_decimate (1 = full resolution)
  double max_refine_shift_px = 2.0;  // refined corner farther than this from apriltag's: dropped
  double border_margin_px = 2.0;     // corners nearer the image border are dropped
  int max_hamming = 1;               // bit errors corrected in a tag code
  bool IsValid(std::string* why = nullptr) const;
};

struct AprilGridCorner {
  int index = 0;   // corner index of the grid (AprilGridTarget::CornerIndex)
  int tag_id = 0;
  int k = 0;       // 0 bottom-left, 1 bottom-right, 2 top-right, 3 top-left of the tag
  Eigen::Vector3d object = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();      // refined (or apriltag's when refine = false)
  Eigen::Vector2d apriltag_px = Eigen::Vector2d::Zero();  // apriltag's corner, in our pixel convention
  double edge_sd_px = 0.0;  // larger of the two edge lines' standard errors at the corner (fit)
};

struct AprilGridDetection : ResultStatus {
  std::vector<AprilGridCorner> corners;  // ascending index
  std::vector<int> tag_ids;              // tags used, ascending
  std::vector<int> rejected_ids;         // ids outside the grid or seen twice
  int dropped_corners = 0;               // of the tags used: failed fits, border, shift
};

// kOk with at least one corner; no tag of the grid found is kDegenerate (with the reason); bad
// options or target kInvalidInput.
AprilGridDetection DetectAprilGrid(const GrayImage& image, const AprilGridTarget& target,
                                   const AprilGridDetectorOptions& options = {});

}  // namespace eyeinhand
