// eyeinhand handeye DATA.json: the wrist-to-camera transform M_p^c, RR-0994 ch. 4 (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "progress_line.h"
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
  std::string mount = "eye-in-hand";
  std::string robot_rotation_model = "select";
  std::vector<double> robot_noise, camera_noise;
  std::optional<double> target_noise_deg;
  HandEyeInputFix fix;
  bool no_convention_check = false;
  std::string write_format = "json";
  std::string units = "mm";
  std::optional<std::string> parent_frame;  // default: DefaultParentFrame(mount)
  std::string child_frame = "camera_optical_frame";
  PoseInputOptions pose_input;  // --poses-format instead of DATA.json
  bool quiet = false;
};

std::string ParentFrame(const HandEyeArgs& a) {
  if (a.parent_frame) return *a.parent_frame;
  return DefaultParentFrame(HandEyeMountFromName(a.mount).value_or(HandEyeMount::kEyeInHand));
}

// The file --out receives: X.json, or wrist_from_cam for ROS (static transform + URDF joint) or
// ViSP (vpPoseVector YAML), in metres (docs/formats.md).
std::string OutText(const HandEyeArgs& a, const nlohmann::json& j, const Rigid3& wrist_from_cam) {
  const HandEyeFormat f = *HandEyeFormatFromName(a.write_format);
  const double metres = *MetresPerUnit(a.units);
  if (f == HandEyeFormat::kRos) return RosStaticTransformText(wrist_from_cam, metres, ParentFrame(a), a.child_frame);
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
  std::printf("%-12s %-8s %s rotation_vector_deg (%.5f %.5f %.5f) |%.4f| translation (%.4f %.4f %.4f)",
              std::string(HandEyeMethodName(r.method)).c_str(), std::string(StatusName(r.status)).c_str(),
              r.mount == HandEyeMount::kEyeToHand ? "base_from_cam" : "wrist_from_cam", rv.x(), rv.y(), rv.z(),
              rv.norm(), t.x(), t.y(), t.z());
  if (r.has_covariance)
    std::printf("  sd (%.3g %.3g %.3g) deg, (%.3g %.3g %.3g)", r.rotation_sd_deg.x(), r.rotation_sd_deg.y(),
                r.rotation_sd_deg.z(), r.translation_sd.x(), r.translation_sd.y(), r.translation_sd.z());
  std::printf("\n");
}

int RunHandEye(const HandEyeArgs& a) {
  // From the start: reading and estimating the poses of a large set also takes time.
  ProgressLine progress("handeye", a.quiet);
  if (a.write_format != "json" && a.out.empty()) throw CommandError{kExitBadInput, "--write-format needs --out"};
  RosStaticTransformText(Rigid3(), 1.0, ParentFrame(a), a.child_frame);  // checks the frame names now
  HandEyeOptions options;
  const bool all = a.method == "all";
  if (!all) options.method = *HandEyeMethodFromName(a.method);
  options.reject_outliers = a.reject_outliers;
  options.use_points = !a.no_points;
  options.refine_intrinsics = a.refine_intrinsics;
  options.min_pair_rotation = RadFromDeg(a.min_pair_rotation_deg);
  options.mount = *HandEyeMountFromName(a.mount);
  options.robot_rotation_model = *HandEyeRobotRotationModelFromName(a.robot_rotation_model);  // CLI11 checked it
  if (!a.robot_noise.empty()) {
    if (a.robot_noise.size() != 2) throw CommandError{kExitBadInput, "--robot-noise: expected DEG,LENGTH"};
    options.noise.robot_rotation = RadFromDeg(a.robot_noise[0]);
    options.noise.robot_translation = a.robot_noise[1];
  }
  if (!a.camera_noise.empty()) {
    if (a.camera_noise.size() != 2) throw CommandError{kExitBadInput, "--camera-noise: expected DEG,LENGTH"};
    options.noise.camera_rotation = RadFromDeg(a.camera_noise[0]);
    options.noise.camera_translation = a.camera_noise[1];
    // Given camera noise without a target rotation: that source is taken as absent.
    if (!a.target_noise_deg) options.noise.target_rotation = 0.0;
  }
  if (a.target_noise_deg) options.noise.target_rotation = RadFromDeg(*a.target_noise_deg);
  std::string why;
  if (!options.IsValid(&why)) throw CommandError{kExitBadInput, why};
  if (options.refine_intrinsics && options.method != HandEyeMethod::kRefine && !all)
    throw CommandError{kExitBadInput, "--refine-intrinsics needs --method refine (or all)"};

  if (a.data_path.empty() == a.pose_input.format.empty())
    throw CommandError{kExitBadInput, "give DATA.json or --poses-format (one of them)"};
  if (!(a.fix.robot_scale > 0.0) || !std::isfinite(a.fix.robot_scale))
    throw CommandError{kExitBadInput, "--robot-scale: expected a finite number > 0"};
  HandEyeData data = a.data_path.empty() ? ReadPoseInput(a.pose_input) : ReadHandEyeData(a.data_path);
  const std::string source = a.data_path.empty() ? a.pose_input.format + " poses" : a.data_path;
  data.poses = ApplyInputFix(data.poses, a.fix);
  if (!a.no_convention_check) {
    const ConventionCheck c = CheckConventions(data.poses, options);
    if (c.likely_fix) throw CommandError{kExitFailed, source + ": " + c.message};
  }
  const Camera* camera = data.camera ? &*data.camera : nullptr;
  if (options.refine_intrinsics && (!camera || data.poses.front().points.empty()))
    throw CommandError{kExitBadInput, source + ": --refine-intrinsics needs 'points' and a 'camera'"};

  std::vector<HandEyeResult> results;
  options.progress = progress.Callback();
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
  progress.Finish();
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
      if (primary.method == HandEyeMethod::kRefine) {
        const HandEyeNoiseEstimate& n = primary.noise;
        std::printf("noise (%s): robot %.3g deg, %.3g", n.estimated ? "estimated" : "given",
                    DegFromRad(n.robot_rotation), n.robot_translation);
        if (n.pixel) std::printf("; pixel %.3g px", *n.pixel);
        else
          std::printf("; camera about its centre %.3g deg, target about its origin %.3g deg; translation %.3g",
                      DegFromRad(n.camera_rotation), DegFromRad(n.target_rotation), n.translation);
        std::printf("\n");
      }
      std::printf("rotation condition %.3g, translation condition %.3g, pairs used %d, dropped %d\n",
                  primary.rotation_condition, primary.translation_condition, primary.num_pairs_used,
                  primary.num_pairs_dropped);
      std::printf("\n%-16s %12s %12s %10s %12s %12s %s\n", "pose", "rot_deg", "trans", "rms_px", "loo_rot_deg",
                  "loo_trans", "");
      auto opt = [](const std::optional<double>& v) {
        char buf[32];
        if (!v) return std::string("-");
        std::snprintf(buf, sizeof buf, "%.4g", *v);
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
  sub.add_option("--parent-frame", a->parent_frame,
                 "ROS parent frame (default: tool0, the flange, eye-in-hand; base_link eye-to-hand)");
  sub.add_option("--child-frame", a->child_frame, "ROS child frame (the camera, optical convention)")
      ->capture_default_str();
  sub.add_flag("--quiet", a->quiet, "No progress line on stderr (shown only on a terminal)");
  sub.add_flag("--reject-outliers", a->reject_outliers, "remove flagged outlier poses and solve again");
  sub.add_flag("--no-points", a->no_points, "refine on the poses even when points are given");
  sub.add_flag("--refine-intrinsics", a->refine_intrinsics, "refine the camera parameters too (points)");
  sub.add_option("--min-pair-rotation-deg", a->min_pair_rotation_deg,
                 "drop pose pairs rotating less than this")
      ->capture_default_str();
  sub.add_option("--mount", a->mount, "camera on the wrist (eye-in-hand) or fixed in the base frame (eye-to-hand)")
      ->check(CLI::IsMember({"eye-in-hand", "eye-to-hand"}))
      ->capture_default_str();
  sub.add_option("--robot-rotation-model", a->robot_rotation_model,
                 "robot rotation noise of the points refinement: one variance (isotropic), base x/y and z "
                 "apart (vertical), one per base axis (per-axis), or chosen by the data (select)")
      ->check(CLI::IsMember({"select", "isotropic", "vertical", "per-axis"}))
      ->capture_default_str();
  sub.add_option("--robot-noise", a->robot_noise,
                 "robot pose noise sd, fixed: DEG,LENGTH (rotation about the flange; else estimated)")
      ->delimiter(',');
  sub.add_option("--camera-noise", a->camera_noise,
                 "camera pose noise sd, fixed: DEG,LENGTH (rotation about the camera centre; else estimated)")
      ->delimiter(',');
  sub.add_option("--target-noise", a->target_noise_deg,
                 "camera pose noise sd, fixed: DEG of rotation about the target origin (else estimated)");
  sub.add_flag("--invert-robot-poses", a->fix.invert_robot, "the robot poses are wrist_from_base: invert them");
  sub.add_flag("--invert-camera-poses", a->fix.invert_camera, "the camera poses are object_from_cam: invert them");
  sub.add_flag("--transpose-robot-rotations", a->fix.transpose_robot, "transpose the robot rotation blocks");
  sub.add_flag("--transpose-camera-rotations", a->fix.transpose_camera, "transpose the camera rotation blocks");
  sub.add_option("--robot-scale", a->fix.robot_scale, "multiply the robot translations (e.g. 1000: m to mm)");
  const std::map<std::string, QuaternionMisread> misread = {{"xyzw", QuaternionMisread::kXyzwReadAsWxyz},
                                                            {"wxyz", QuaternionMisread::kWxyzReadAsXyzw}};
  sub.add_option("--robot-quaternions-misread", a->fix.robot_quaternion,
                 "the robot quaternions were stored in this order (xyzw or wxyz) and read in the other: re-read them")
      ->transform(CLI::CheckedTransformer(misread));
  sub.add_option("--camera-quaternions-misread", a->fix.camera_quaternion,
                 "the camera quaternions were stored in this order (xyzw or wxyz) and read in the other: re-read them")
      ->transform(CLI::CheckedTransformer(misread));
  sub.add_flag("--no-convention-check", a->no_convention_check,
               "do not try the usual convention mistakes on an inconsistent chain");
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
