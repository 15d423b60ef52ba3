#include "eyeinhand/calib/projection_diff.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "calib_internal.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {

bool ProjectionDiffOptions::IsValid(std::string* why) const {
  std::string reason;
  if (cols < 2 || cols > 1000) reason = "cols must be in [2, 1000]";
  else if (rows != 0 && (rows < 2 || rows > 1000)) reason = "rows must be 0 (from the aspect ratio) or in [2, 1000]";
  else if (max_iterations < 1) reason = "max_iterations must be at least 1";
  if (why != nullptr) *why = reason;
  return reason.empty();
}

namespace {

// Sum of squared pixel differences over the used rays at rotation R; false if one does not project.
bool Cost(std::span<const Eigen::Vector2d> pixels, std::span<const Eigen::Vector3d> rays,
          const std::vector<size_t>& used, const Camera& b, const Eigen::Matrix3d& R, double* c2) {
  double sum = 0.0;
  for (size_t k : used) {
    Eigen::Vector2d q;
    if (!b.Project(R * rays[k], &q)) return false;
    sum += (q - pixels[k]).squaredNorm();
  }
  *c2 = sum;
  return std::isfinite(sum);
}

}  // namespace

ProjectionDiff CompareProjectionsOnRays(std::span<const Eigen::Vector2d> pixels,
                                        std::span<const Eigen::Vector3d> rays, const Camera& b,
                                        const ProjectionDiffOptions& options) {
  ProjectionDiff out;
  if (!options.IsValid(&out.message)) return out;
  if (pixels.size() != rays.size()) {
    out.message = "one ray per pixel is needed";
    return out;
  }
  out.pixels.assign(pixels.begin(), pixels.end());
  std::vector<size_t> used;
  for (size_t k = 0; k < rays.size(); ++k) {
    Eigen::Vector2d q;
    if (rays[k].allFinite() && rays[k].z() > 0.0 && b.Project(rays[k], &q)) used.push_back(k);
  }
  if (used.size() < 3) {
    out.status = Status::kDegenerate;
    out.message = "fewer than 3 pixels are seen by both cameras";
    return out;
  }
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double c2 = 0.0;
  Cost(pixels, rays, used, b, R, &c2);
  if (options.fit_rotation) {
    // Gauss-Newton on R <- exp(Skew(w)) R, halving a step that does not decrease the cost.
    bool converged = false;
    for (int it = 0; it < options.max_iterations && !converged; ++it) {
      out.iterations = it + 1;
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      for (size_t k : used) {
        const Eigen::Vector3d x = R * rays[k];
        Eigen::Vector2d q;
        Eigen::Matrix<double, 2, 3> J_x;
        b.Project(x, &q, &J_x);
        const Eigen::Matrix<double, 2, 3> J = -J_x * Skew(x);
        H.noalias() += J.transpose() * J;
        g.noalias() += J.transpose() * (q - pixels[k]);
      }
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
      if (ldlt.info() != Eigen::Success) break;
      Eigen::Vector3d w = -ldlt.solve(g);
      if (!w.allFinite()) break;
      bool accepted = false;
      for (int halving = 0; halving < 30 && !accepted; ++halving, w *= 0.5) {
        const Eigen::Matrix3d R_new = RotationFromVector(w) * R;
        double c2_new = 0.0;
        if (Cost(pixels, rays, used, b, R_new, &c2_new) && c2_new <= c2) {
          converged = c2 - c2_new <= 1e-14 * c2 + 1e-20 || w.norm() < 1e-12;
          R = R_new;
          c2 = c2_new;
          accepted = true;
        }
      }
      if (!accepted) converged = true;  // no decrease along the Gauss-Newton direction: a minimum
    }
    if (!converged) {
      out.status = Status::kDegenerate;
      out.message = "the rotation fit did not converge in " + std::to_string(options.max_iterations) +
                    " iterations";
      return out;
    }
  }
  out.b_from_a = R;
  out.rotation_deg = AngleBetween(Eigen::Matrix3d::Identity(), R) * 180.0 / std::numbers::pi;
  out.diff_px.assign(pixels.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> values;
  double sum2 = 0.0;
  for (size_t k : used) {
    Eigen::Vector2d q;
    b.Project(R * rays[k], &q);
    const double d = (q - pixels[k]).norm();
    out.diff_px[k] = d;
    values.push_back(d);
    sum2 += d * d;
    if (d > out.worst_px) {
      out.worst_px = d;
      out.worst_pixel = pixels[k];
    }
  }
  out.num_valid = static_cast<int>(values.size());
  out.rms_px = std::sqrt(sum2 / values.size());
  std::sort(values.begin(), values.end());
  const size_t m = values.size();
  out.median_px = m % 2 == 1 ? values[m / 2] : 0.5 * (values[m / 2 - 1] + values[m / 2]);
  out.status = Status::kOk;
  return out;
}

ProjectionDiff CompareProjections(const Camera& a, const Camera& b, const ProjectionDiffOptions& options) {
  ProjectionDiff out;
  if (!options.IsValid(&out.message)) return out;
  if (a.width() != b.width() || a.height() != b.height()) {
    out.message = "the cameras have different image sizes (" + std::to_string(a.width()) + "x" +
                  std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                  std::to_string(b.height()) + ")";
    return out;
  }
  const int cols = options.cols;
  const int rows = options.rows > 0 ? options.rows : internal::ImageGridRows(cols, a.width(), a.height());
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> rays;
  const double w = a.width() - 1.0, h = a.height() - 1.0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      pixels.emplace_back(w * c / (cols - 1), h * r / (rows - 1));
      const std::optional<Eigen::Vector3d> ray = a.RayFromImage(pixels.back());
      rays.push_back(ray ? *ray : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
  ProjectionDiff diff = CompareProjectionsOnRays(pixels, rays, b, options);
  diff.cols = cols;
  diff.rows = rows;
  return diff;
}

}  // namespace eyeinhand
