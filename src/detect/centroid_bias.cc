#include "eyeinhand/detect/centroid_bias.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "eyeinhand/image/disk_projection.h"

namespace eyeinhand {

std::vector<Eigen::Vector2d> PredictCentroidBias(const Camera& camera, const Rigid3& cam_from_object,
                                                 std::span<const PointObservation> points, double radius) {
  std::vector<Eigen::Vector2d> bias;
  bias.reserve(points.size());
  for (const PointObservation& p : points) {
    const ProjectedDisk d = ProjectDisk(camera, cam_from_object, p.object, radius);
    bias.push_back(d.ok ? d.bias_px() : Eigen::Vector2d::Zero());
  }
  return bias;
}

View CorrectCentroidBias(const View& raw, const Camera& camera, const Rigid3& cam_from_object,
                         double radius) {
  View out = raw;
  const auto bias = PredictCentroidBias(camera, cam_from_object, raw.points, radius);
  for (size_t i = 0; i < out.points.size(); ++i) out.points[i].image -= bias[i];
  return out;
}

bool CentroidBiasOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(radius > 0.0 && std::isfinite(radius))) return fail("radius must be > 0");
  if (max_iterations < 1 || max_iterations > 100) return fail("max_iterations must be in [1, 100]");
  if (!(tolerance_px > 0.0)) return fail("tolerance_px must be > 0");
  return true;
}

namespace {

struct BiasStats {
  double max = 0.0, rms = 0.0, change = 0.0;
};

// Applies the bias predicted from (camera, poses) to the raw views; returns the statistics and the
// largest change from `previous` (same layout; empty on the first call).
BiasStats Correct(const std::vector<View>& raw, const Camera& camera, const std::vector<Rigid3>& poses,
                  double radius, std::vector<std::vector<Eigen::Vector2d>>* previous,
                  std::vector<View>* corrected) {
  BiasStats s;
  double s2 = 0.0;
  int n = 0;
  corrected->assign(raw.begin(), raw.end());
  const bool first = previous->empty();
  previous->resize(raw.size());
  for (size_t v = 0; v < raw.size(); ++v) {
    const auto bias = PredictCentroidBias(camera, poses[v], raw[v].points, radius);
    for (size_t i = 0; i < bias.size(); ++i) {
      (*corrected)[v].points[i].image -= bias[i];
      s.max = std::max(s.max, bias[i].norm());
      s2 += bias[i].squaredNorm();
      ++n;
      if (!first) s.change = std::max(s.change, (bias[i] - (*previous)[v][i]).norm());
    }
    (*previous)[v] = bias;
  }
  if (first) s.change = s.max;
  s.rms = n ? std::sqrt(s2 / n) : 0.0;
  return s;
}

// The loop both fits share (see the top of centroid_bias.h): fit on the raw points, then rounds of
// (correct the points by the bias the current fit predicts, refit from it) until no bias changes
// by tolerance_px. fit(views, start) fits `views` (from `start` when it is not null);
// state(fit) gives the camera and the per-view poses the bias is predicted at. `what` names the
// fit in messages ("calibration on", "pose from").
template <typename Out, typename FitFn, typename StateFn>
Out RunBiasLoop(const std::vector<View>& raw_views, const CentroidBiasOptions& bias_options,
                const std::string& what, const FitFn& fit, const StateFn& state,
                std::vector<View>* corrected_views) {
  Out out;
  std::string why;
  if (!bias_options.IsValid(&why)) {
    out.message = "centroid bias options: " + why;
    return out;
  }
  out.raw = fit(raw_views, nullptr);
  if (!out.raw.IsUsable()) {
    out.status = out.raw.status;
    out.message = what + " the raw centroids: " + out.raw.message;
    return out;
  }
  out.corrected = out.raw;
  *corrected_views = raw_views;
  std::vector<std::vector<Eigen::Vector2d>> previous;
  for (int k = 1; k <= bias_options.max_iterations; ++k) {
    const auto [camera, poses] = state(out.corrected);
    const BiasStats s = Correct(raw_views, camera, poses, bias_options.radius, &previous, corrected_views);
    out.max_bias_px = s.max;
    out.rms_bias_px = s.rms;
    out.last_change_px = s.change;
    out.iterations = k;
    if (k > 1 && s.change < bias_options.tolerance_px) break;
    auto next = fit(*corrected_views, &out.corrected);
    if (!next.IsUsable()) {
      out.status = next.status;
      out.message = what + " the corrected points (round " + std::to_string(k) + "): " + next.message;
      return out;
    }
    out.corrected = std::move(next);
  }
  if (out.last_change_px >= bias_options.tolerance_px) {
    out.status = Status::kNoConvergence;
    out.message = "the bias still changed by " + std::to_string(out.last_change_px) + " px after " +
                  std::to_string(out.iterations) + " rounds";
    return out;
  }
  out.status = Status::kOk;
  return out;
}

}  // namespace

BiasCorrectedCalibration CalibrateWithCentroidBias(const std::vector<View>& raw_views, int width,
                                                   int height, const CentroidBiasOptions& bias_options,
                                                   const CalibrationOptions& options) {
  auto fit = [&](const std::vector<View>& views, const CalibrationResult* start) {
    if (!start) return CalibrateCamera(views, width, height, options);
    CalibrationOptions o = options;
    o.initial_camera = start->camera;
    return CalibrateCamera(views, width, height, o);
  };
  auto state = [](const CalibrationResult& r) {
    std::vector<Rigid3> poses;
    for (const auto& v : r.views) poses.push_back(v.cam_from_object);
    return std::pair<const Camera&, std::vector<Rigid3>>(r.camera, std::move(poses));
  };
  std::vector<View> corrected_views;
  BiasCorrectedCalibration out = RunBiasLoop<BiasCorrectedCalibration>(
      raw_views, bias_options, "calibration on", fit, state, &corrected_views);
  out.corrected_views = std::move(corrected_views);
  return out;
}

BiasCorrectedPose EstimatePoseWithCentroidBias(const Camera& camera, const View& raw_view,
                                               const CentroidBiasOptions& bias_options,
                                               const PoseOptions& options) {
  auto fit = [&](const std::vector<View>& views, const PoseResult*) {
    return EstimatePose(camera, views[0].points, options);
  };
  auto state = [&](const PoseResult& r) {
    return std::pair<const Camera&, std::vector<Rigid3>>(camera, {r.cam_from_object});
  };
  std::vector<View> corrected;
  BiasCorrectedPose out =
      RunBiasLoop<BiasCorrectedPose>({raw_view}, bias_options, "pose from", fit, state, &corrected);
  if (!corrected.empty()) out.corrected_view = std::move(corrected[0]);
  return out;
}

}  // namespace eyeinhand
