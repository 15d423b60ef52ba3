// eyeinhand calibrate OBS.json: intrinsics + one pose per view, RR-0994 (3.6)-(3.15) (docs/cli.md).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/point_set.h"
#include "eyeinhand/calib/projection_uncertainty.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand::cli {
namespace {

std::string ParamList(CameraModelId model) {
  std::string list;
  for (std::string_view n : CameraParamNames(model)) list += (list.empty() ? "" : ", ") + std::string(n);
  return list;
}

// --fix NAME[=VALUE]: NaN means "at its initial value".
void ParseFixes(const std::vector<std::string>& fixes, CameraModelId model,
                std::map<std::string, std::optional<double>>* fixed) {
  const std::string model_name(CameraModelName(model));
  for (const std::string& f : fixes) {
    const auto eq = f.find('=');
    const std::string name = f.substr(0, eq);
    std::optional<double> value;  // --fix name: at the initial estimate
    if (eq != std::string::npos) {
      const std::string text = f.substr(eq + 1);
      const char* end = text.data() + text.size();
      double number = 0.0;
      const auto [ptr, ec] = std::from_chars(text.data(), end, number);
      if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(number)) {
        throw CommandError{kExitBadInput, "--fix " + f + ": '" + text + "' is not a finite number"};
      }
      value = number;
    }
    bool known = false;
    for (std::string_view n : CameraParamNames(model)) known |= n == name;
    if (!known) {
      throw CommandError{kExitBadInput, "--fix " + f + ": unknown parameter '" + name +
                                            "' for model " + model_name + " (its parameters: " +
                                            ParamList(model) + ")"};
    }
    if (!fixed->emplace(name, value).second) {
      throw CommandError{kExitBadInput, "--fix: parameter '" + name + "' given twice"};
    }
  }
}

std::string Fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

void PrintText(const std::string& obs_path, const CalibrationResult& r,
               const CalibrationOptions& options) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::cout << "calibration of " << obs_path << ": model " << CameraModelName(r.camera.model())
            << ", " << r.views.size() << (r.views.size() == 1 ? " view, " : " views, ")
            << r.num_points << " points, image " << r.camera.width() << "x" << r.camera.height()
            << (r.linear_only ? ", linear step only" : "") << "\n";
  std::cout << "status: " << StatusName(r.status) << ": "
            << (r.message.empty() ? std::to_string(r.iterations) + " iterations" : OneLine(r.message))
            << "\n\n";
  std::printf("%-10s %22s %14s\n", "parameter", "value", "sd");
  const auto names = r.camera.ParamNames();
  for (int i = 0; i < r.camera.NumParams(); ++i) {
    const std::string name(names[i]);
    const auto defaults = CameraDefaultFixedParams(r.camera.model());
    const bool is_fixed =
        options.fixed.count(name) > 0 ||
        (std::find(defaults.begin(), defaults.end(), name) != defaults.end() &&
         options.freed.count(name) == 0);
    const double sd = i < static_cast<int>(r.stddev.size()) ? r.stddev[i] : std::nan("");
    std::printf("%-10s %22.12g %14s\n", name.c_str(), r.camera.params()[i],
                is_fixed ? "(fixed)" : Fmt("%.6g", sd).c_str());
  }
  std::printf("\nrms %.6g px, max %.6g px, C2 %.6g px^2, sigma %.6g px, dof %d\n", r.rms_px,
              r.max_px, r.c2, r.sigma_px, r.dof);
  if (r.weighted)
    std::printf("weighted by image_cov: C2_w %.6g, sigma_w %.6g (the factor on image_cov)\n",
                r.weighted_c2, r.weighted_sigma);
  std::printf("\n%-16s %7s %10s %10s  %-36s %s\n", "view", "points", "rms_px", "max_px",
              "rotation_vector_deg", "translation");
  for (const ViewCalibration& v : r.views) {
    const Eigen::Vector3d rv = v.cam_from_object.RotationVector() * kDeg;
    const Eigen::Vector3d& t = v.cam_from_object.translation;
    char rot[64], tr[64];
    std::snprintf(rot, sizeof rot, "%.6g %.6g %.6g", rv.x(), rv.y(), rv.z());
    std::snprintf(tr, sizeof tr, "%.6g %.6g %.6g", t.x(), t.y(), t.z());
    std::printf("%-16s %7d %10.4g %10.4g  %-36s %s\n", v.name.c_str(), v.num_points, v.rms_px,
                v.max_px, rot, tr);
  }
}

void PrintUncertainty(const ProjectionUncertaintyGrid& g, bool default_distance) {
  const std::string at = std::isinf(g.distance) ? std::string("infinity")
                                                : Fmt("%.6g", g.distance) +
                                                      (default_distance ? " (median view distance)" : "");
  std::printf("\nprojection sd (intrinsics and poses, %d x %d grid, points at %s): median %.3g px, "
              "worst %.3g px at (%.0f, %.0f)\n",
              g.cols, g.rows, at.c_str(), g.median_sd_px, g.worst_sd_px, g.worst_pixel.x(),
              g.worst_pixel.y());
}

// --uncertainty-distance: a positive finite number or "inf" / "infinity".
double ParseDistance(const std::string& text) {
  if (text == "inf" || text == "infinity") return std::numeric_limits<double>::infinity();
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value) || !(value > 0.0)) {
    throw CommandError{kExitBadInput, "--uncertainty-distance " + text +
                                          ": not a positive number (or 'inf')"};
  }
  return value;
}

struct CalibrateArgs {
  std::string obs_path;
  std::string model = "rr0994";
  bool linear_only = false;
  std::vector<std::string> fix;
  std::vector<std::string> free;
  std::vector<std::string> compare_models;
  bool equal_focal = false;
  bool ignore_image_cov = false;
  std::string uncertainty_distance;
  std::string out;
  std::string write_format;
  std::string format;
};

// Leave-one-view-out cross-validation: the RMS over every view of its points reprojected with
// the intrinsics calibrated from the other views (its pose fitted with those intrinsics).
// NaN with fewer than 3 views or when a fold fails.
double CrossValidationRms(const std::vector<View>& views, int width, int height,
                          const CalibrationOptions& options) {
  if (views.size() < 3) return std::nan("");
  double c2 = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < views.size(); ++j) {
    std::vector<View> train;
    for (std::size_t k = 0; k < views.size(); ++k)
      if (k != j) train.push_back(views[k]);
    CalibrationOptions o = options;
    o.compute_covariance = false;
    const CalibrationResult r = CalibrateCamera(train, width, height, o);
    if (!r.IsUsable()) return std::nan("");
    PoseOptions po;
    po.use_image_cov = options.use_image_cov;
    po.compute_covariance = false;
    const PoseResult pose = EstimatePose(r.camera, views[j].points, po);
    if (!pose.IsUsable()) return std::nan("");
    c2 += pose.c2;
    n += static_cast<int>(views[j].points.size());
  }
  return std::sqrt(c2 / n);
}

// calibrate --compare-models a,b,...: one line per model (each with its default fixed
// parameters and the --fix / --free names it has).
int RunCompareModels(const CalibrateArgs& a) {
  std::vector<CameraModelId> models;
  for (const std::string& name : a.compare_models) {
    const auto id = CameraModelFromName(name);
    if (!id)
      throw CommandError{kExitBadInput, "--compare-models: unknown model '" + name +
                                            "' (expected " + CameraModelNameList() + ")"};
    models.push_back(*id);
  }
  const Observations obs = ReadObservations(a.obs_path);
  std::printf("%-16s %5s %6s %12s %12s %14s %12s  %s\n", "model", "free", "dof", "rms_px", "sigma_px",
              "cv_rms_px", "proj_sd_px", "status");
  for (CameraModelId model : models) {
    CalibrationOptions options;
    options.model = model;
    options.equal_focal = a.equal_focal;
    options.use_image_cov = !a.ignore_image_cov;
    const auto names = CameraParamNames(model);
    auto has = [&](const std::string& n) {
      return std::find(names.begin(), names.end(), n) != names.end();
    };
    std::vector<std::string> own_fixes;
    for (const std::string& f : a.fix)
      if (has(f.substr(0, f.find('=')))) own_fixes.push_back(f);
    ParseFixes(own_fixes, model, &options.fixed);
    const auto defaults = CameraDefaultFixedParams(model);
    for (const std::string& n : a.free)
      if (std::find(defaults.begin(), defaults.end(), n) != defaults.end()) options.freed.insert(n);
    std::string why;
    if (!options.IsValid(&why)) throw CommandError{kExitBadInput, OneLine(why)};
    const CalibrationResult r = CalibrateCamera(obs.views, obs.width, obs.height, options);
    if (!r.IsUsable()) {
      std::printf("%-16s %5s %6s %12s %12s %14s %12s  %s\n", std::string(CameraModelName(model)).c_str(),
                  "-", "-", "-", "-", "-", "-", OneLine(r.message).c_str());
      continue;
    }
    const double cv = CrossValidationRms(obs.views, obs.width, obs.height, options);
    const ProjectionUncertaintyGrid grid = ResultProjectionUncertainty(r, obs.views);
    std::printf("%-16s %5d %6d %12.6g %12.6g %14s %12s  %s\n", std::string(CameraModelName(model)).c_str(),
                r.num_free_params - 6 * static_cast<int>(r.views.size()), r.dof, r.rms_px,
                r.sigma_px, std::isnan(cv) ? "n/a" : Fmt("%.6g", cv).c_str(),
                grid.IsUsable() ? Fmt("%.4g", grid.median_sd_px).c_str() : "n/a", "ok");
  }
  std::printf("\nsigma_px = sqrt(C2 / dof), dof = 2 N - free parameters; cv_rms_px: each view "
              "reprojected with the intrinsics of the others (its pose refitted), RMS over all "
              "points (needs >= 3 views); proj_sd_px: median projection sd over the image at the "
              "median view distance (intrinsics and poses; the line of calibrate)\n");
  return kExitOk;
}

// The format of --out: --write-format, else the extension (.json RESULT.json, .yml/.yaml OpenCV
// YAML, .xml OpenCV XML).
CameraFormat OutFormat(const CalibrateArgs& a) {
  if (!a.write_format.empty()) return *CameraFormatFromName(a.write_format);
  const auto f = CameraFormatFromExtension(a.out);
  if (!f) {
    throw CommandError{kExitBadInput, "--out " + a.out + ": unknown extension (.json, .yml, .yaml, "
                                      ".xml); name the format with --write-format (" +
                                      CameraFormatNames() + ")"};
  }
  return *f;
}

int RunCalibrate(const CalibrateArgs& a) {
  if (!a.write_format.empty() && a.out.empty()) {
    throw CommandError{kExitBadInput, "--write-format needs --out"};
  }
  const CameraFormat out_format = a.out.empty() ? CameraFormat::kJson : OutFormat(a);
  {
    const CameraModelId model = *CameraModelFromName(a.model);
    CalibrationOptions options;
    options.model = model;
    options.linear_only = a.linear_only;
    options.equal_focal = a.equal_focal;
    options.use_image_cov = !a.ignore_image_cov;
    // --compare-models applies each --fix / --free name to the models that have it.
    if (!a.compare_models.empty()) return RunCompareModels(a);
    ParseFixes(a.fix, model, &options.fixed);
    for (const std::string& name : a.free) options.freed.insert(name);
    if (a.linear_only) {
      if (model != CameraModelId::kRr0994) {
        throw CommandError{kExitBadInput,
                           "--linear-only: only for --model rr0994 (the linear step has no "
                           "distortion; the opencv model needs the nonlinear step)"};
      }
      if (a.equal_focal) {
        throw CommandError{kExitBadInput, "--equal-focal cannot be combined with --linear-only"};
      }
      for (const auto& [name, value] : options.fixed) {
        if (name != "kd" || value.value_or(0.0) != 0.0) {
          throw CommandError{kExitBadInput,
                             "--fix " + name + ": cannot be combined with --linear-only (the linear "
                             "step estimates fx, fy, cx, cy with kd = 0)"};
        }
      }
    }
    std::string why;
    if (!options.IsValid(&why)) throw CommandError{kExitBadInput, OneLine(why)};
    const double given_distance =
        a.uncertainty_distance.empty() ? 0.0 : ParseDistance(a.uncertainty_distance);
    if (a.linear_only && given_distance > 0.0) {
      throw CommandError{kExitBadInput, "--uncertainty-distance cannot be combined with --linear-only "
                                        "(the linear step has no covariance)"};
    }

    const Observations obs = ReadObservations(a.obs_path);
    for (const View& v : obs.views) {
      const PointSetShape shape = AnalysePointSet(v.points);
      if (shape.collinear) {
        throw CommandError{kExitFailed, a.obs_path + ": view '" + v.name +
                                            "': degenerate: the object points are collinear"};
      }
      if (a.linear_only && obs.views.size() == 1 && shape.coplanar) {
        throw CommandError{kExitFailed,
                           a.obs_path + ": view '" + v.name +
                               "': degenerate: the object points are coplanar; the linear 3-D "
                               "method (--linear-only) needs non-coplanar points"};
      }
    }

    const CalibrationResult result = CalibrateCamera(obs.views, obs.width, obs.height, options);
    if (!result.IsUsable()) {
      const int code = result.status == Status::kInvalidInput ? kExitBadInput : kExitFailed;
      throw CommandError{code, a.obs_path + ": calibration failed (" +
                                   std::string(StatusName(result.status)) + "): " +
                                   OneLine(result.message)};
    }
    for (std::size_t i = 0; i < result.views.size() && i < obs.views.size(); ++i) {
      const std::string behind = DescribePointBehindCamera(obs.views[i], result.views[i].cam_from_object);
      if (!behind.empty()) {
        throw CommandError{kExitFailed, a.obs_path + ": view '" + obs.views[i].name +
                                            "': degenerate: " + behind + " in the solution"};
      }
    }

    // The projection sd over the image, when there is a covariance (not after --linear-only).
    const ProjectionUncertaintyGrid grid = ResultProjectionUncertainty(result, obs.views, given_distance);
    nlohmann::json j = CalibrationResultToJson(result, options, obs.views, grid);
    j["observations"] = a.obs_path;
    if (!a.out.empty()) {
      // RESULT.json, or the camera alone in another tool's format (an error, and no file, when the
      // format cannot hold the model).
      WriteFileAtomically(a.out, out_format == CameraFormat::kJson
                                     ? j.dump(2) + "\n"
                                     : CameraToText(result.camera, out_format, a.out));
    }
    if (a.format == "json") {
      PrintJson(j);
    } else {
      PrintText(a.obs_path, result, options);
      if (grid.IsUsable()) PrintUncertainty(grid, given_distance == 0.0);
      if (!a.out.empty()) std::cout << "\nwrote " << a.out << "\n";
    }
    return kExitOk;
  }
}

Command MakeCalibrateCommand() {
  return {"calibrate",
          "Calibrate the camera from point correspondences (OBS.json): intrinsics and one pose per "
          "view, RR-0994 ch. 3",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<CalibrateArgs>();
            sub.add_option("OBS.json", a->obs_path, "Observations (docs/formats.md)")->required();
            sub.add_option("--model", a->model, "Camera model")
                ->check(CLI::IsMember(
                    {"rr0994", "opencv", "opencv-rational", "fisheye", "double-sphere", "eucm"}))
                ->capture_default_str();
            sub.add_flag("--linear-only", a->linear_only,
                         "Stop after the linear step, RR-0994 (3.6)-(3.14) (rr0994 only, kd = 0)");
            sub.add_option("--fix", a->fix,
                           "Hold a parameter fixed: NAME (at its initial value; 0 for distortion) "
                           "or NAME=VALUE; repeat or separate by commas")
                ->delimiter(',')
                ->allow_extra_args(false);
            sub.add_option("--free", a->free,
                           "Estimate a parameter the model fixes at 0 by default (skew, s1..s4); "
                           "repeat or separate by commas")
                ->delimiter(',')
                ->allow_extra_args(false);
            sub.add_option("--compare-models", a->compare_models,
                           "Calibrate with each model (comma-separated) and print RMS, sigma and "
                           "a leave-one-view-out cross-validation RMS")
                ->delimiter(',')
                ->allow_extra_args(false);
            sub.add_flag("--equal-focal", a->equal_focal, "One focal length: fx = fy");
            sub.add_flag("--ignore-image-cov", a->ignore_image_cov,
                         "Give every point unit weight (ignore the image_cov of OBS.json)");
            sub.add_option("--uncertainty-distance", a->uncertainty_distance,
                           "Distance (object units, or 'inf') of the points of the projection "
                           "uncertainty grid; default: the median distance of the views");
            MarkOutput(sub.add_option("--out", a->out,
                                      "Write RESULT.json here (atomically); a .yml/.yaml/.xml name writes the "
                                      "camera as OpenCV FileStorage YAML/XML"));
            sub.add_option("--write-format", a->write_format,
                           "Format of --out: json (RESULT.json) or the camera alone as opencv-yaml, "
                           "opencv-xml, ros (camera_info), visp (vpXmlParserCamera), kalibr (camchain)")
                ->check(CLI::IsMember({"json", "opencv-yaml", "opencv-xml", "ros", "visp", "kalibr"}));
            AddFormatOption(sub, &a->format);
            return [a] { return RunCalibrate(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kCalibrateRegistered, MakeCalibrateCommand());

}  // namespace
}  // namespace eyeinhand::cli
