// The difference between two calibrations of the same camera as a field over the image (after
// mrcal's projection diff).
//
// Two calibrations of one camera place its frame differently (each is only known through its own
// views), so their projections differ by a rotation of the camera frame that carries no
// information about the lens. The comparison takes a grid of pixels q_k, unprojects them with A
// (unit rays u_k = ray_A(q_k)), fits the rotation that best maps A's rays onto B's,
//
//   R = argmin_R  sum_k | project_B(R u_k) - q_k |^2     (Gauss-Newton on R exp(Skew(w))),
//
// and reports per pixel the difference d_k = | project_B(R u_k) - q_k | (px). With a rotation
// only, the distance of the points does not matter (a rotation about the camera centre maps a ray
// to a ray). Without the fit, R = I: d_k = | project_B(ray_A(q_k)) - q_k |.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct ProjectionDiffOptions {
  // The grid: cols x rows pixels from (0, 0) to (width - 1, height - 1), row by row; rows = 0
  // takes the image's aspect ratio (at least 2).
  int cols = 40;
  int rows = 0;
  // Fit the rotation R (else R = I).
  bool fit_rotation = true;
  int max_iterations = 50;

  // 2 <= cols <= 1000, rows = 0 or 2 <= rows <= 1000, max_iterations >= 1.
  bool IsValid(std::string* why = nullptr) const;
};

struct ProjectionDiff : ResultStatus {
  int cols = 0;
  int rows = 0;
  std::vector<Eigen::Vector2d> pixels;
  // Per pixel, | project_B(R u_k) - q_k | (px); NaN where A has no ray or B does not project it
  // (such pixels take no part in the fit).
  std::vector<double> diff_px;
  Eigen::Matrix3d b_from_a = Eigen::Matrix3d::Identity();  // the fitted R
  double rotation_deg = 0.0;  // its angle
  int num_valid = 0;
  double rms_px = 0.0;
  double median_px = 0.0;
  double worst_px = 0.0;
  Eigen::Vector2d worst_pixel = Eigen::Vector2d::Zero();
  int iterations = 0;
};

// A and B must have the same image size (else kInvalidInput); kDegenerate when fewer than 3 pixels
// are seen by both or the fit does not converge.
ProjectionDiff CompareProjections(const Camera& a, const Camera& b,
                                  const ProjectionDiffOptions& options = {});

// The same on given pixels and rays (unit or not; a ray with z <= 0 is skipped): the fit and the
// per-pixel differences of B against them. CompareProjections calls it with the grid and A's rays.
ProjectionDiff CompareProjectionsOnRays(std::span<const Eigen::Vector2d> pixels,
                                        std::span<const Eigen::Vector3d> rays, const Camera& b,
                                        const ProjectionDiffOptions& options = {});

}  // namespace eyeinhand
