// eyeinhand handeye DATA.json: the wrist-to-camera transform M_p^c, RR-0994 ch. 4 (docs/cli.md).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/io/handeye_formats.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/json_util.h"
#include "pose_input_cli.h"

namespace eyeinhand::cli {
namespace {

struct HandEyeArgs {
  std::string data_path;
  std::string method = "refine";
  std::string out;
  std::string format;
  bool reject_outliers = false;
  bool no_points = false;
  bool refine_intrinsics = false;
  double min_pair_rotation_deg = 2.0;
  std::vector<double> robot_noise, camera_noise;
  std::string write_format = "json";
  std::string units = "mm";
  std::string parent_frame = "tool0", child_frame = "camera_optical_frame";
  PoseInputOptions pose_input;  // --poses-format instead of DATA.json
};

// The file --out receives: X.json, or wrist_from_cam for ROS (static transform + URDF joint) or
// ViSP (vpPoseVector YAML), in metres (docs/formats.md).
std::string OutText(const HandEyeArgs& a, const nlohmann::json& j, const Rigid3& wrist_from_cam) {
  const HandEyeFormat f = *HandEyeFormatFromName(a.write_format);
  const double metres = *MetresPerUnit(a.units);
  if (f == HandEyeFormat::kRos) return RosStaticTransformText(wrist_from_cam, metres, a.parent_frame, a.child_frame);
  if (f == HandEyeFormat::kVisp) return VispPoseVectorYaml(wrist_from_cam, metres);
  return j.dump(2) + "\n";
}

void PrintResult(const HandEyeResult& r) {
  if (!r.IsUsable()) {
    std::printf("%-12s %-8s\n", std::string(HandEyeMethodName(r.method)).c_str(),
                std::string(StatusName(r.status)).c_str());
    return;
  }
  const Eigen::Vector3d rv = r.wrist_from_cam.RotationVector() * DegFromRad(1.0);
  const Eigen::Vector3d& t = r.wrist_from_cam.translation;
  std::printf("%-12s %-8s rotation_vector_deg (%.5f %.5f %.5f) |%.4f| translation (%.4f %.4f %.4f)",
              std::string(HandEyeMethodName(r.method)).c_str(), std::string(StatusName(r.status)).c_str(),
              rv.x(), rv.y(), rv.z(), rv.norm(), t.x(), t.y(), t.z());
  if (r.has_covariance)
    std::printf("  sd (%.3g %.3g %.3g) deg, (%.3g %.3g %.3g)", r.rotation_sd_deg.x(), r.rotation_sd_deg.y(),
                r.rotation_sd_deg.z(), r.translation_sd.x(), r.translation_sd.y(), r.translation_sd.z());
  std::printf("\n");
}

int RunHandEye(const HandEyeArgs& a) {
  if (a.write_format != "json" && a.out.empty()) throw CommandError{kExitBadInput, "--write-format needs --out"};
  RosStaticTransformText(Rigid3(), 1.0, a.parent_frame, a.child_frame);  // checks the frame names now
  HandEyeOptions options;
  const bool all = a.method == "all";
  if (!all) options.method = *HandEyeMethodFromName(a.method);
  options.reject_outliers = a.reject_outliers;
  options.use_points = !a.no_points;
  options.refine_intrinsics = a.refine_intrinsics;
  options.min_pair_rotation_deg = a.min_pair_rotation_deg;
  if (!a.robot_noise.empty()) {
    if (a.robot_noise.size() != 2) throw CommandError{kExitBadInput, "--robot-noise: expected DEG,LENGTH"};
    options.robot_rotation_sd_deg = a.robot_noise[0];
    options.robot_translation_sd = a.robot_noise[1];
  }
  if (!a.camera_noise.empty()) {
    if (a.camera_noise.size() != 2) throw CommandError{kExitBadInput, "--camera-noise: expected DEG,LENGTH"};
    options.camera_rotation_sd_deg = a.camera_noise[0];
    options.camera_translation_sd = a.camera_noise[1];
  }
  std::string why;
  if (!options.IsValid(&why)) throw CommandError{kExitBadInput, why};
  if (options.refine_intrinsics && options.method != HandEyeMethod::kRefine && !all)
    throw CommandError{kExitBadInput, "--refine-intrinsics needs --method refine (or all)"};

  if (a.data_path.empty() == a.pose_input.format.empty())
    throw CommandError{kExitBadInput, "give DATA.json or --poses-format (one of them)"};
  const HandEyeData data = a.data_path.empty() ? ReadPoseInput(a.pose_input) : ReadHandEyeData(a.data_path);
  const std::string source = a.data_path.empty() ? a.pose_input.format + " poses" : a.data_path;
  const Camera* camera = data.camera ? &*data.camera : nullptr;
  if (options.refine_intrinsics && (!camera || data.poses.front().points.empty()))
    throw CommandError{kExitBadInput, source + ": --refine-intrinsics needs 'points' and a 'camera'"};

  std::vector<HandEyeResult> results;
  if (all) {
    for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kTranslations, HandEyeMethod::kParkMartin,
                            HandEyeMethod::kDaniilidis, HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
      HandEyeOptions o = options;
      o.method = m;
      results.push_back(CalibrateHandEye(data.poses, o, camera));
    }
  } else {
    results.push_back(CalibrateHandEye(data.poses, options, camera));
  }
  const HandEyeResult& primary = results.back();
  // On failure: one line on stderr, nothing on stdout, no output file.
  if (!primary.IsUsable()) {
    const int code = primary.status == Status::kInvalidInput ? kExitBadInput : kExitFailed;
    throw CommandError{code, source + ": " + std::string(HandEyeMethodName(primary.method)) + ": " +
                                 std::string(StatusName(primary.status)) + ": " + OneLine(primary.message)};
  }

  nlohmann::json j = HandEyeResultToJson(primary);
  j["data"] = source;
  if (data.num_from_points > 0) {
    j["poses_from_points"] = data.num_from_points;
    j["max_pose_rms_px"] = JsonNumber(data.max_pose_rms_px);
  }
  if (all) {
    nlohmann::json methods = nlohmann::json::object();
    for (const HandEyeResult& r : results) {
      nlohmann::json m = HandEyeResultToJson(r);
      m.erase("residuals");
      methods[std::string(HandEyeMethodName(r.method))] = m;
    }
    j["methods"] = methods;
  }

  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::cout << "hand-eye calibration of " << source << ": " << data.poses.size() << " poses";
    if (data.num_from_points > 0) std::cout << " (" << data.num_from_points << " poses estimated from points)";
    std::cout << "\n";
    for (const HandEyeResult& r : results) {
      PrintResult(r);
      if (all) std::cout << "    " << OneLine(r.message) << "\n";
    }
    if (primary.IsUsable()) {
      std::cout << "status: " << OneLine(primary.message) << "\n";
      std::printf("rotation condition %.3g, translation condition %.3g, pairs used %d, dropped %d\n",
                  primary.rotation_condition, primary.translation_condition, primary.num_pairs_used,
                  primary.num_pairs_dropped);
      std::printf("\n%-16s %12s %12s %10s %12s %12s %s\n", "pose", "rot_deg", "trans", "rms_px", "loo_rot_deg",
                  "loo_trans", "");
      auto opt = [](double v) {
        char buf[32];
        if (v < 0.0) return std::string("-");
        std::snprintf(buf, sizeof buf, "%.4g", v);
        return std::string(buf);
      };
      for (const HandEyePoseResidual& p : primary.residuals)
        std::printf("%-16s %12.4g %12.4g %10s %12s %12s %s\n", p.name.c_str(), p.rotation_deg, p.translation,
                    opt(p.rms_px).c_str(), opt(p.loo_rotation_deg).c_str(), opt(p.loo_translation).c_str(),
                    p.outlier ? (p.used ? "OUTLIER" : "OUTLIER (removed)") : "");
      if (!primary.outliers.empty())
        std::cout << primary.outliers.size()
                  << " outlier pose(s) flagged (leave-one-out residual above 4 robust sd)"
                  << (a.reject_outliers ? "; removed" : "; rerun with --reject-outliers to remove them") << "\n";
    }
  }
  if (!a.out.empty()) WriteFileAtomically(a.out, OutText(a, j, primary.wrist_from_cam));
  return kExitOk;
}

CLI::App* Setup(CLI::App& sub, HandEyeArgs* a) {
  sub.add_option("DATA.json", a->data_path, "poses: base_from_wrist (or joints) and cam_from_object (or points)");
  AddPoseInputOptions(sub, &a->pose_input);
  sub.add_option("--method", a->method, "solver")
      ->check(CLI::IsMember({"tsai", "translations", "park", "daniilidis", "shah", "refine", "all"}))
      ->capture_default_str();
  MarkOutput(sub.add_option("--out", a->out, "write X.json (the result) here, or wrist_from_cam in --write-format"));
  sub.add_option("--write-format", a->write_format,
                 "format of --out: json (X.json), ros (static_transform_publisher + URDF joint), "
                 "visp (vpPoseVector YAML)")
      ->check(CLI::IsMember({"json", "ros", "visp"}))
      ->capture_default_str();
  sub.add_option("--units", a->units, "length unit of the data, for the metres of --write-format ros/visp")
      ->check(CLI::IsMember({"m", "cm", "mm", "um", "in"}))
      ->capture_default_str();
  sub.add_option("--parent-frame", a->parent_frame, "ROS parent frame (the wrist/flange)")->capture_default_str();
  sub.add_option("--child-frame", a->child_frame, "ROS child frame (the camera, optical convention)")
      ->capture_default_str();
  sub.add_flag("--reject-outliers", a->reject_outliers, "remove flagged outlier poses and solve again");
  sub.add_flag("--no-points", a->no_points, "refine on the poses even when points are given");
  sub.add_flag("--refine-intrinsics", a->refine_intrinsics, "refine the camera parameters too (points)");
  sub.add_option("--min-pair-rotation-deg", a->min_pair_rotation_deg,
                 "drop pose pairs rotating less than this")
      ->capture_default_str();
  sub.add_option("--robot-noise", a->robot_noise, "robot pose noise sd: DEG,LENGTH (pose refinement)")
      ->delimiter(',');
  sub.add_option("--camera-noise", a->camera_noise, "camera pose noise sd: DEG,LENGTH (pose refinement)")
      ->delimiter(',');
  AddFormatOption(sub, &a->format);
  return &sub;
}

EYEINHAND_REGISTER_COMMAND(kHandEyeRegistered,
                           Command{"handeye", "hand-eye calibration: wrist_from_cam (RR-0994 ch. 4)",
                                   [](CLI::App& sub) -> std::function<int()> {
                                     auto args = std::make_shared<HandEyeArgs>();
                                     Setup(sub, args.get());
                                     return [args] { return RunHandEye(*args); };
                                   }});

}  // namespace
}  // namespace eyeinhand::cli
