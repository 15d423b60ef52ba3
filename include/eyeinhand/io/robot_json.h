// ROBOT.json (a 6R arm) and IDENTIFY.json (data for `eyeinhand identify`); docs/formats.md.
//
// ROBOT.json, per-joint form (lengths in mm, angles in degrees):
//   {"name": "my-arm",
//    "joints": [{"name": "q1", "translation": [x, y, z],
//                "rotation_vector_deg": [rx, ry, rz]  |  "rotation_matrix": [[...], [...], [...]],
//                "axis": [0, 0, 1], "zero_deg": 0}, ... 6 joints],
//    "last_from_wrist": {"rotation_vector_deg": [...], "translation": [...]}}     (optional)
// each joint = fixed transform (frame i in frame i-1 at the zero) then a rotation about `axis`.
// DH form: {"name": ..., "dh": "standard" | "modified",
//           "rows": [{"a": .., "alpha_deg": .., "d": .., "offset_deg": ..}, ... 6 rows]}.
// Errors are one-line InputError "FILE: field 'joints[2].axis': ..." (io/json_util.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "eyeinhand/io/json_util.h"
#include "eyeinhand/robot/identification.h"
#include "eyeinhand/robot/robot_model.h"

namespace eyeinhand {

RobotModel RobotFromJson(const JsonField& root);
// A preset name ("aid-v5", "kuka-kr6-r900") or a ROBOT.json path. Throws InputError
// "unknown robot 'x' (presets: ...; or a .json file)".
RobotModel ReadRobot(const std::string& preset_or_path);
// Per-joint form.
nlohmann::json RobotToJson(const RobotModel& robot);

// A rigid transform {"rotation_vector_deg", "translation"} (or "matrix" 4x4 row-major).
Rigid3 TransformFromJson(const JsonField& field);
nlohmann::json TransformToJson(const Rigid3& t);

// IDENTIFY.json:
//   {"robot": "aid-v5" | {ROBOT.json object}, "camera": {CAMERA.json object},
//    "object_points": [[x, y, z], ...],
//    "configurations": [{"joints_deg": [6 numbers],
//                        "image_points": [[u, v] | null, ...],          (as many as object_points)
//                        "cam_from_object": {"rotation_vector_deg", "translation"}}, ...],   (either or both)
//    "initial": {"wrist_from_cam": {...}, "base_from_object": {...}},
//    "pixel_sigma": 0.2, "pose_sigma": 1.0,                                  (optional)
//    "truth": {...}}                                                         (optional, ignored)
struct IdentifyData {
  IdentificationProblem problem;
  double pixel_sigma = 1.0;
  double pose_sigma = 1.0;
  bool has_pixel_sigma = false;
};
IdentifyData ReadIdentifyData(const std::string& path);
nlohmann::json IdentifyDataToJson(const IdentificationProblem& problem, double pixel_sigma,
                                  const nlohmann::json& truth = nullptr);

nlohmann::json IdentificationResultToJson(const IdentificationResult& result);

}  // namespace eyeinhand
