// eyeinhand pose --camera CAMERA.json OBS.json: cam_from_object of every view with known
// intrinsics, RR-0994 (3.16) then nonlinear refinement (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/point_set.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand::cli {
namespace {

struct PoseArgs {
  std::string camera_path;
  std::string obs_path;
  bool linear_only = false;
  std::string out;
  std::string format;
};

void PrintText(const PoseArgs& a, const Camera& camera, const std::vector<View>& views,
               const std::vector<PoseResult>& poses) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::cout << "pose of " << views.size() << (views.size() == 1 ? " view" : " views") << " of "
            << a.obs_path << " with camera " << a.camera_path << " (model "
            << CameraModelName(camera.model()) << ")"
            << (a.linear_only ? ", linear step only" : "") << "\n";
  for (std::size_t i = 0; i < views.size(); ++i) {
    const PoseResult& p = poses[i];
    const Eigen::Vector3d rv = p.cam_from_object.RotationVector() * kDeg;
    const Eigen::Vector3d& t = p.cam_from_object.translation;
    std::cout << "\nview " << views[i].name << ": " << views[i].points.size() << " points, rms "
              << p.rms_px << " px, max " << p.max_px << " px, " << p.iterations << " iterations\n";
    std::printf("  %-22s %22s %14s\n", "cam_from_object", "value", "sd");
    const char* rnames[3] = {"rotation_vector_deg.x", "rotation_vector_deg.y", "rotation_vector_deg.z"};
    const char* tnames[3] = {"translation.x", "translation.y", "translation.z"};
    for (int k = 0; k < 3; ++k) std::printf("  %-22s %22.12g %14.6g\n", rnames[k], rv[k], p.stddev[k] * kDeg);
    for (int k = 0; k < 3; ++k) std::printf("  %-22s %22.12g %14.6g\n", tnames[k], t[k], p.stddev[3 + k]);
  }
}

int RunPose(const PoseArgs& a) {
  {
    const Camera camera = ReadCameraFile(a.camera_path);
    const Observations obs = ReadObservations(a.obs_path);
    if (obs.width != camera.width() || obs.height != camera.height()) {
      throw CommandError{kExitBadInput,
                         a.obs_path + ": field 'image_size': [" + std::to_string(obs.width) + ", " +
                             std::to_string(obs.height) + "] differs from the camera's [" +
                             std::to_string(camera.width()) + ", " + std::to_string(camera.height()) +
                             "] (" + a.camera_path + ")"};
    }
    PoseOptions options;
    options.linear_only = a.linear_only;
    std::vector<PoseResult> poses;
    for (const View& v : obs.views) {
      const std::string where = a.obs_path + ": view '" + v.name + "': ";
      if (AnalysePointSet(v.points).collinear) {
        throw CommandError{kExitFailed, where + "degenerate: the object points are collinear"};
      }
      PoseResult p = EstimatePose(camera, v.points, options);
      if (!p.IsUsable()) {
        const int code = p.status == Status::kInvalidInput ? kExitBadInput : kExitFailed;
        throw CommandError{code, where + "pose failed (" + std::string(StatusName(p.status)) +
                                     "): " + OneLine(p.message)};
      }
      const std::string behind = DescribePointBehindCamera(v, p.cam_from_object);
      if (!behind.empty()) throw CommandError{kExitFailed, where + "degenerate: " + behind + " in the solution"};
      poses.push_back(std::move(p));
    }
    nlohmann::json j = PoseResultToJson(obs.views, poses, options);
    j["camera"] = CameraToJson(camera);
    j["observations"] = a.obs_path;
    if (!a.out.empty()) WriteFileAtomically(a.out, j.dump(2) + "\n");
    if (a.format == "json") {
      PrintJson(j);
    } else {
      PrintText(a, camera, obs.views, poses);
      if (!a.out.empty()) std::cout << "\nwrote " << a.out << "\n";
    }
    return kExitOk;
  }
}

Command MakePoseCommand() {
  return {"pose",
          "Pose of the target in every view (cam_from_object) with a known camera, RR-0994 (3.16)",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<PoseArgs>();
            sub.add_option("--camera", a->camera_path,
                           "Camera file: CAMERA.json, RESULT.json, OpenCV YAML/XML, ROS camera_info, ViSP XML or Kalibr camchain (docs/formats.md)")
                ->required();
            sub.add_option("OBS.json", a->obs_path, "Observations (docs/formats.md)")->required();
            sub.add_flag("--linear-only", a->linear_only, "Stop after the linear step (3.16)");
            MarkOutput(sub.add_option("--out", a->out, "Write POSE.json here (atomically)"));
            AddFormatOption(sub, &a->format);
            return [a] { return RunPose(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kPoseRegistered, MakePoseCommand());

}  // namespace
}  // namespace eyeinhand::cli
