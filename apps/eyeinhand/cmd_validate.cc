// eyeinhand validate DATA.json --handeye X.json: the chain check of RR-0994 ch. 5 (5.1) and a
// two-fold cross-validation (docs/cli.md).
#include <cstdio>
#include <iostream>
#include <string>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/validation.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/json_util.h"

namespace eyeinhand::cli {
namespace {

struct ValidateArgs {
  std::string data_path;
  std::string handeye_path;
  std::string method = "refine";
  std::string out;
  std::string format;
  bool no_cross_validation = false;
};

int RunValidate(const ValidateArgs& a) {
  const HandEyeFile x = ReadHandEyeFile(a.handeye_path);
  const HandEyeData data = ReadHandEyeData(a.data_path);
  const Camera* camera = data.camera ? &*data.camera : nullptr;

  const ChainValidation v = ValidateChain(data.poses, x.wrist_from_cam, camera, x.mount);
  if (!v.IsUsable())
    throw CommandError{v.status == Status::kInvalidInput ? kExitBadInput : kExitFailed,
                       a.data_path + ": " + OneLine(v.message)};
  nlohmann::json j;
  j["data"] = a.data_path;
  j["handeye"] = a.handeye_path;
  j["mount"] = std::string(HandEyeMountName(x.mount));
  j["chain"] = ChainValidationToJson(v);
  if (x.base_from_object) {
    j["distance_to_calibrated_base_from_object"] = {
        {"rotation_deg", JsonNumber(DegFromRad(RotationDistance(v.mean_base_from_object, *x.base_from_object)))},
        {"translation", JsonNumber(TranslationDistance(v.mean_base_from_object, *x.base_from_object))}};
  }
  CrossValidation cv;
  const bool run_cv = !a.no_cross_validation && data.poses.size() >= 6;
  if (run_cv) {
    HandEyeOptions o;
    o.method = *HandEyeMethodFromName(a.method);
    o.mount = x.mount;
    cv = CrossValidateHandEye(data.poses, o, camera);
    j["cross_validation"] = CrossValidationToJson(cv);
    if (run_cv && !cv.IsUsable())
      throw CommandError{kExitFailed, a.data_path + ": cross-validation: " + OneLine(cv.message)};
  } else {
    j["cross_validation"] = nullptr;
  }

  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::cout << "validation of " << a.handeye_path << " on " << a.data_path << " (RR-0994 (5.1)): "
              << OneLine(v.message) << "\n";
    const Eigen::Vector3d mt = v.mean_base_from_object.translation;
    const Eigen::Vector3d mr = v.mean_base_from_object.RotationVector() * DegFromRad(1.0);
    std::printf("mean base_from_object: rotation_vector_deg (%.5f %.5f %.5f) translation (%.4f %.4f %.4f)\n",
                mr.x(), mr.y(), mr.z(), mt.x(), mt.y(), mt.z());
    std::printf("\n%-16s %12s %12s %10s  %s\n", "pose", "rot_deg", "trans", "rms_px", "base_from_object translation");
    for (const ChainPoseValidation& p : v.poses) {
      const Eigen::Vector3d& t = p.base_from_object.translation;
      char px[32] = "-";
      if (p.rms_px) std::snprintf(px, sizeof px, "%.4g", *p.rms_px);
      std::printf("%-16s %12.4g %12.4g %10s  %.4f %.4f %.4f\n", p.name.c_str(), p.rotation_deg, p.translation, px,
                  t.x(), t.y(), t.z());
    }
    if (run_cv) std::cout << "\ncross-validation (" << a.method << "): " << OneLine(cv.message) << "\n";
    else std::cout << "\ncross-validation skipped (needs >= 6 poses)\n";
  }
  if (!a.out.empty()) WriteFileAtomically(a.out, j.dump(2) + "\n");
  return kExitOk;
}

EYEINHAND_REGISTER_COMMAND(kValidateRegistered,
                           Command{"validate", "validate the chain base_from_wrist * wrist_from_cam * "
                                               "cam_from_object (RR-0994 ch. 5)",
                                   [](CLI::App& sub) -> std::function<int()> {
                                     auto a = std::make_shared<ValidateArgs>();
                                     sub.add_option("DATA.json", a->data_path, "poses (as for handeye)")->required();
                                     sub.add_option("--handeye", a->handeye_path, "X.json from eyeinhand handeye")
                                         ->required();
                                     sub.add_option("--method", a->method, "solver used by the cross-validation")
                                         ->check(CLI::IsMember({"tsai", "park", "daniilidis", "shah", "refine"}))
                                         ->capture_default_str();
                                     sub.add_flag("--no-cross-validation", a->no_cross_validation,
                                                  "only the chain check");
                                     MarkOutput(sub.add_option("--out", a->out, "write the validation JSON here"));
                                     AddFormatOption(sub, &a->format);
                                     return [a] { return RunValidate(*a); };
                                   }});

}  // namespace
}  // namespace eyeinhand::cli
