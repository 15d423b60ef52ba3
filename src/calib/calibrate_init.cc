// The linear initial estimate of the calibration (calib_internal.h: InitializeCalibration).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "calib_internal.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/homography.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/calib/point_set.h"

namespace eyeinhand::internal {
namespace {

CalibrationStart Fail(Status status, std::string message) {
  return FailedResult<CalibrationStart>(status, std::move(message));
}

std::string ViewLabel(const View& view, size_t index) {
  return view.name.empty() ? "view " + std::to_string(index) : "view '" + view.name + "'";
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool IsWideAngleModel(CameraModelId model) {
  return model == CameraModelId::kFisheye || model == CameraModelId::kDoubleSphere ||
         model == CameraModelId::kEucm;
}

}  // namespace

// Checks the views and computes the linear initial estimate: Lagrange (3.6)-(3.14) when some view
// has >= 6 non-coplanar points, otherwise (planar views) the generic ray model for the wide-angle
// models (wide_angle_init.cc) or Zhang's homography method; then every view's pose by the
// linear pose method (3.16) with those intrinsics.
CalibrationStart InitializeCalibration(const std::vector<View>& views, int width, int height,
                          const CalibrationOptions& options) {
  if (views.empty()) return Fail(Status::kInvalidInput, "no views");
  std::vector<int> non_planar, planar;
  for (size_t j = 0; j < views.size(); ++j) {
    const View& view = views[j];
    const PointSetShape shape = AnalysePointSet(view.points);
    const std::string label = ViewLabel(view, j);
    if (!shape.all_finite) return Fail(Status::kInvalidInput, label + ": a point is not finite");
    if (view.points.size() < 4)
      return Fail(Status::kInvalidInput, label + " has " + std::to_string(view.points.size()) +
                                             " points: at least 4 (coplanar) or 6 are needed");
    if (shape.collinear) return Fail(Status::kDegenerate, label + ": the object points are collinear");
    if (shape.coplanar) {
      planar.push_back(static_cast<int>(j));
    } else if (view.points.size() >= 6) {
      non_planar.push_back(static_cast<int>(j));
    } else {
      return Fail(Status::kInvalidInput,
                  label + " has " + std::to_string(view.points.size()) +
                      " non-coplanar points: at least 6 are needed");
    }
  }

  CalibrationStart init;
  std::optional<Rigid3> lagrange_pose;
  std::optional<PlanarInitResult> zhang_start;  // its poses serve when the start is its pinhole
  if (options.initial_camera) {
    std::string why;
    if (!options.initial_camera->IsValid(&why)) return Fail(Status::kInvalidInput, "initial camera: " + why);
    init.camera = *options.initial_camera;
    init.camera = Camera(options.model, width, height, init.camera.params());
  } else {
    std::vector<double> pinhole(4);
    WideAngleStart wide;
    if (!non_planar.empty()) {
      std::vector<std::vector<double>> per_view(4);
      std::string last_error;
      Status last_status = Status::kOk;
      for (int j : non_planar) {
        const LinearCalibrationResult lin = CalibrateLinear(views[j].points, width, height);
        if (!lin.IsUsable()) {
          last_error = ViewLabel(views[j], j) + ": " + lin.message;
          last_status = lin.status;
          continue;
        }
        for (int i = 0; i < 4; ++i) per_view[i].push_back(lin.camera.params()[i]);
        // One view: its Lagrange pose (3.14) goes with these intrinsics, no need for (3.16).
        if (views.size() == 1) lagrange_pose = lin.cam_from_object;
      }
      if (per_view[0].empty()) return Fail(last_status, last_error);
      for (int i = 0; i < 4; ++i) pinhole[i] = Median(per_view[i]);
    } else if (IsWideAngleModel(options.model) &&
               (wide = InitializeWideAngleFromPlanarViews(views, options.model, width,
                                                                   height))
                       .status == Status::kOk) {
      // The wide-angle models start from the generic ray model, not from a pinhole guess.
    } else {
      std::vector<View> planar_views;
      for (int j : planar) planar_views.push_back(views[j]);
      zhang_start =
          InitializeFromPlanarViews(planar_views, options.model, width, height, options.equal_focal);
      if (!zhang_start->IsUsable()) return Fail(zhang_start->status, zhang_start->message);
      for (int i = 0; i < 4; ++i) pinhole[i] = zhang_start->camera.params()[i];
    }
    if (wide.status == Status::kOk) {
      init.camera = wide.camera;
    } else {
      std::vector<double> params(NumCameraParams(options.model), 0.0);
      std::copy(pinhole.begin(), pinhole.end(), params.begin());
      // The start of the model's own parameters: the pinhole (eucm alpha = 0 with beta = 1,
      // double-sphere alpha = xi = 0, distortion 0).
      if (options.model == CameraModelId::kEucm) params[EucmModel::kBeta] = 1.0;
      init.camera = Camera(options.model, width, height, params);
    }
  }
  // Fixed values and the equal-focal constraint apply to the starting point.
  const std::span<double> p = init.camera.mutable_params();
  if (options.equal_focal) p[0] = p[1] = 0.5 * (p[0] + p[1]);
  for (const auto& [name, value] : options.fixed)
    if (value) p[init.camera.ParamIndex(name)] = *value;
  std::string why;
  if (!init.camera.IsValid(&why)) return Fail(Status::kDegenerate, "initial estimate: " + why);

  init.cam_from_object.resize(views.size());
  if (lagrange_pose) {
    init.cam_from_object[0] = *lagrange_pose;
    return init;
  }
  // Every view is planar and the start is Zhang's pinhole itself (no distortion, no fixed value
  // that changes it): his poses are the linear poses of these intrinsics (the same homographies,
  // up to rounding), so the per-view linear pose would repeat them.
  if (zhang_start && zhang_start->cam_from_object.size() == views.size() &&
      init.camera.params() == zhang_start->camera.params()) {
    init.cam_from_object = zhang_start->cam_from_object;
    return init;
  }
  for (size_t j = 0; j < views.size(); ++j) {
    const LinearPoseResult pose = EstimatePoseLinear(init.camera, views[j].points);
    if (!pose.IsUsable()) return Fail(pose.status, ViewLabel(views[j], j) + ": " + pose.message);
    init.cam_from_object[j] = pose.cam_from_object;
  }
  return init;
}

}  // namespace eyeinhand::internal
