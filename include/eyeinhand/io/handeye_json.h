// Hand-eye files (docs/formats.md, "Hand-eye"): DATA.json (poses), X.json (a hand-eye result),
// and readers for published data sets (ViSP vpPoseVector YAML, MoveIt pose_samples.json).
//
// DATA.json:
//   {"poses": [{"name": "...",
//               "base_from_wrist": 4x4 row-major | "joints": [6 radians] | "joints_deg": [6 degrees],
//               "cam_from_object": 4x4 row-major | "points": [{"object": [x,y,z], "image": [u,v]}, ...]},
//              ...],
//    "robot": "aid-v5" | "kuka-kr6-r900"        (needed with joints; a preset name)
//    "camera": CAMERA.json object               (needed with points)}
// A pose may give both cam_from_object and points (the points are then used by the refinement and
// the reprojection residuals). A pose with points only gets its cam_from_object from
// EstimatePose (RR-0994 (3.16) + nonlinear refinement) with the camera. 4x4 matrices: last row
// 0 0 0 1; rotation block orthonormal to 1e-4 (robot controllers print few digits), then projected
// onto SO(3). Names default to "pose<i>" and must be unique.
//
// X.json (HandEyeResultToJson): "method", "mount", "status", "message", "wrist_from_cam" (4x4;
// eye-to-hand: "base_from_cam"),
// "rotation_vector_deg", "translation", "stddev": {"rotation_deg": [3], "translation": [3]} (null
// for the linear solvers), "covariance" (6x6, rotation rad / translation units, or null),
// "base_from_object" (4x4; eye-to-hand: "wrist_from_object") with its "rotation_vector_deg" /
// "translation", "noise" (refine: the noise levels used or estimated), conditioning figures,
// "residuals" (per pose), "outliers", RMS figures, refined "camera" when the intrinsics were freed.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/handeye/validation.h"
#include "eyeinhand/io/json_util.h"

namespace eyeinhand {

struct HandEyeData {
  std::string file;            // where it was read from (error messages)
  // Every pose has cam_from_object, or image points it can be estimated from (>= 6 points and a
  // camera): see EstimateMissingCamFromObject.
  std::vector<HandEyePose> poses;
  std::optional<Camera> camera;
  std::string robot;           // preset name when joints were given
  int num_from_points = 0;     // poses whose cam_from_object came from EstimatePose
  double max_pose_rms_px = 0;  // worst EstimatePose RMS among them
};

// Reads and checks DATA.json (HandEyeDataFromJson), then estimates the missing cam_from_object
// (EstimateMissingCamFromObject). Throws InputError "FILE: field 'poses[2].joints': ...".
HandEyeData ReadHandEyeData(const std::string& path);
// Most poses a DATA.json may hold (the solvers' time and memory grow linearly with the count: a
// few kB a pose).
constexpr std::size_t kMaxHandEyePoses = 100000;
// The JSON codec alone: poses given by image points only keep cam_from_object empty.
HandEyeData HandEyeDataFromJson(const JsonField& root);
// The pose of each view given by image points only, by EstimatePose with data->camera (not part of
// the codec: a calibration step). Throws InputError "FILE: field 'poses[i].points': cannot estimate
// cam_from_object from the points: ..." when one cannot be estimated.
void EstimateMissingCamFromObject(HandEyeData* data);
// DATA.json of poses (base_from_wrist, cam_from_object when present, points when present).
nlohmann::json HandEyeDataToJson(const std::vector<HandEyePose>& poses, const Camera* camera = nullptr);


nlohmann::json HandEyeResultToJson(const HandEyeResult& result);
nlohmann::json ChainValidationToJson(const ChainValidation& validation);
nlohmann::json CrossValidationToJson(const CrossValidation& cross_validation);

// X.json as written by `eyeinhand handeye --out` (reads "wrist_from_cam", else
// "rotation_vector_deg" + "translation"; "base_from_object" when present; "method").
struct HandEyeFile {
  HandEyeMount mount = HandEyeMount::kEyeInHand;  // "mount", else eye-to-hand when "base_from_cam"
  Rigid3 wrist_from_cam;                          // X: wrist_from_cam, or base_from_cam (eye-to-hand)
  std::optional<Rigid3> base_from_object;         // Z: base_from_object, or wrist_from_object
  std::string method;
};
HandEyeFile ReadHandEyeFile(const std::string& path);
HandEyeFile HandEyeFileFromJson(const JsonField& root);

// MoveIt calibration pose_samples.json: a list of [eef_wrt_world 4x4, obj_wrt_sensor 4x4] pairs
// (base_from_wrist, cam_from_object), translations multiplied by `scale`.
std::vector<std::pair<Rigid3, Rigid3>> ReadMoveitPoseSamples(const std::string& path, double scale = 1.0);

}  // namespace eyeinhand
