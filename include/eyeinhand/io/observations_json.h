// OBS.json, CAMERA.json, RESULT.json and POSE.json (docs/formats.md has the full description and
// examples). Readers throw eyeinhand::InputError with one line "FILE: field 'PATH': condition"
// (json_util.h); writers return nlohmann::json.
//
// OBS.json, point correspondences of one or more views (object units are the user's, mm by default):
//   {"image_size": [w, h],
//    "views": [{"name": "v0", "points": [{"object": [x, y, z], "image": [u, v]}, ...]}, ...]}
// Checked on reading: image_size two positive integers; at least one view; each view at least
// kMinPointsPerView points (a view's count may differ from the others'); names unique (default
// "view<i>", i counted from 0); every number finite; every image point inside the image with a margin
// of one pixel: -1 <= u <= w, -1 <= v <= h (pixel (0, 0) is the centre of the top-left pixel,
// docs/conventions.md; the margin accepts detectors that put the origin at the pixel corner).
// A member that is not one of these is an error that names it and the nearest known key.
//
// CAMERA.json, a camera: {"model": "rr0994", "image_size": [w, h], "fx", "fy", "cx", "cy", "kd"} or
// {"model": "opencv", ..., "k1", "k2", "p1", "p2", "k3"}; missing distortion coefficients are 0.
// ReadCamera also accepts a whole RESULT.json (it reads its "camera" member).
//
// RESULT.json (CalibrationResultToJson) and POSE.json (PoseResultToJson): see docs/formats.md.
// Poses are cam_from_object as "rotation_vector_deg" (degrees, rotation vector t U) + "translation"
// (object units), and "cam_from_object" as a 4x4 row-major matrix.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/projection_uncertainty.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/target/view.h"

namespace eyeinhand {

// Smallest number of points per view accepted in OBS.json (the linear methods, RR-0994 (3.6) and
// (3.16), need 6).
constexpr int kMinPointsPerView = 6;

struct Observations {
  int width = 0;
  int height = 0;
  std::vector<View> views;
  int NumPoints() const;
};

// Reads and checks OBS.json (see above).
Observations ReadObservations(const std::string& path);
Observations ObservationsFromJson(const JsonField& root);
nlohmann::json ObservationsToJson(const Observations& observations);

// A camera object: {"model", "image_size", parameters by name}. Fails on an unknown model, a
// parameter name of the other model, missing fx/fy/cx/cy or image_size, or a camera that is not
// valid (Camera::IsValid: positive focal lengths, finite parameters).
Camera CameraFromJson(const JsonField& camera);
nlohmann::json CameraToJson(const Camera& camera);
// CAMERA.json, or RESULT.json (its "camera" member).
Camera ReadCamera(const std::string& path);

// A pose object: "rotation_vector_deg" + "translation", or else "cam_from_object" (4x4 row-major,
// rotation block orthonormal to 1e-6, last row 0 0 0 1).
Rigid3 PoseFromJson(const JsonField& pose);
// {"rotation_vector_deg", "translation", "cam_from_object"} of a pose.
nlohmann::json PoseToJson(const Rigid3& cam_from_object);

// "" when every object point of `view` is in front of the camera (z > 0 in the camera frame), else a
// description of the first one that is not, e.g. "point 12 (of 48) is behind the camera (z = -3.5)".
std::string DescribePointBehindCamera(const View& view, const Rigid3& cam_from_object);

// RESULT.json: camera, stddev (same keys), per-view poses with standard deviations, residuals,
// C2, sigma, dof, iterations, status, message, fixed parameters, equal_focal, linear_only.
nlohmann::json CalibrationResultToJson(const CalibrationResult& result,
                                       const CalibrationOptions& options);
// The same, with each view's points as "residuals_px": [[u, v, du, dv], ...]: the measured pixel
// and the residual measured - modelled (px) of every point of views[i], which must be the views the
// result was calibrated on, in order (InvalidArgument otherwise), and "projection_uncertainty":
// `uncertainty` when it is usable (absent otherwise).
nlohmann::json CalibrationResultToJson(const CalibrationResult& result,
                                       const CalibrationOptions& options, std::span<const View> views,
                                       const ProjectionUncertaintyGrid& uncertainty);
// RESULT.json in full: the same with ResultProjectionUncertainty(result, views) at the median view
// distance (what `calibrate --out`, the demo and Python's Calibration.to_dict() write).
nlohmann::json CalibrationResultToJson(const CalibrationResult& result,
                                       const CalibrationOptions& options, std::span<const View> views);

// RESULT.json's projection sd grid (calib/projection_uncertainty.h): kResultUncertaintyGridCols
// columns and rows in the image's aspect ratio (at least 2), for points at `distance` (> 0, or
// +infinity), or at MedianViewDistance(result, views) when `distance` is 0. Not usable when the
// result carries no covariance (a linear-only calibration).
inline constexpr int kResultUncertaintyGridCols = 16;
ProjectionUncertaintyGrid ResultProjectionUncertainty(const CalibrationResult& result,
                                                      std::span<const View> views, double distance = 0.0);
// "projection_uncertainty" of RESULT.json (docs/formats.md): distance (null at infinity),
// at_infinity, grid {cols, rows, pixels, sd_px}, median_sd_px, worst_sd_px, worst_pixel.
nlohmann::json ProjectionUncertaintyToJson(const ProjectionUncertaintyGrid& grid);

// POSE.json: one entry per view (views[i] and poses[i] go together); for a single view the pose is
// repeated at the top level ("rotation_vector_deg", "translation", "cam_from_object").
nlohmann::json PoseResultToJson(std::span<const View> views, std::span<const PoseResult> poses,
                                const PoseOptions& options);

}  // namespace eyeinhand
