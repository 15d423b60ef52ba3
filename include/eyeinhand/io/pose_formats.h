// Pose files users have (docs/formats.md, "Pose input"): a pose object in JSON with its rotation
// named explicitly, ViSP vpPoseVector YAML, and time-stamped pose streams (CSV / TUM), plus the
// hand-eye data they make (HandEyeData, as DATA.json would give).
//
// Pose object (JSON): "translation": [x, y, z] and exactly one rotation field:
//   "matrix": 4x4 row-major (then no "translation")   "rotation_matrix": 3x3 row-major
//   "rotation_vector": [rad x3]   "rotation_vector_deg": [deg x3]
//   "quaternion_xyzw": [x, y, z, w]   "quaternion_wxyz": [w, x, y, z]   (Hamilton, normalised here;
//   a norm off 1 by more than 1e-3 is an error: not a unit quaternion)
// Unknown keys are errors.
//
// Pose stream: one pose per line, `t x y z qx qy qz qw` (TUM: whitespace-separated; CSV: comma-
// separated, spaces allowed), t in seconds, Hamilton quaternion x, y, z, w. Lines starting with '#'
// and blank lines are skipped; a first line that is not numbers is a header only with
// `allow_header`. Lines need not be in time order (loggers re-send and reorder samples: the stream
// is sorted, the lines out of order counted); a time stamp given twice must carry the same pose (to
// 1e-9), the repeat is dropped (counted), another pose is an error. Errors: "FILE: line N: ...".
#pragma once

#include <string>
#include <vector>

#include "eyeinhand/geometry/pose_stream.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/json_util.h"

namespace eyeinhand {

Rigid3 PoseObjectFromJson(const JsonField& field);

// ViSP vpPoseVector YAML (rows: 6, cols: 1, data: [[tx], [ty], [tz], [tux], [tuy], [tuz]]; metres
// and a theta-u rotation vector in radians), read with yaml-cpp; translations times `scale`.
Rigid3 ReadVispPoseYaml(const std::string& path, double scale = 1.0);

enum class PoseStreamFormat { kCsv, kTum };
struct PoseStream {
  std::vector<StampedPose> poses;  // strictly increasing times
  int duplicates_dropped = 0;
  int out_of_order = 0;  // lines not later than the line before
};
PoseStream ReadPoseStream(const std::string& path, PoseStreamFormat format, double scale = 1.0,
                          bool allow_header = true);

// Hand-eye data from files other than DATA.json (the `handeye --poses-format` options, docs/cli.md).
struct PoseInputOptions {
  std::string format;        // "visp", "moveit", "csv", "tum"
  std::string robot_poses;   // visp: pattern with %d (base_from_wrist); csv/tum: the robot stream
  std::string camera_poses;  // visp: pattern with %d (cam_from_object); csv/tum: the camera stream
  std::string poses;         // moveit: pose_samples.json
  double scale = 1.0;        // multiplies every translation (1000: metres -> millimetres)
  bool camera_stream_is_object_from_cam = true;  // csv/tum: the tracker gives the camera in the target
  std::string time_offset = "auto";  // csv/tum: seconds added to the camera stream's times, or "auto"
  double max_gap = 0.1;      // s: no interpolation across a larger gap of the robot stream
  int max_poses = 60;        // csv/tum: the aligned pairs thinned evenly to at most this many
};
struct PoseInputReport {
  int pairs_aligned = 0;          // csv/tum: pairs before thinning
  double time_offset = 0.0;       // csv/tum: applied (estimated or given)
  double offset_correlation = 0;  // csv/tum with "auto"
  bool estimated = false;
};
// Throws InputError naming the file/option. The poses are named "pose<i>".
HandEyeData ReadPoseInput(const PoseInputOptions& options, PoseInputReport* report = nullptr);

}  // namespace eyeinhand
