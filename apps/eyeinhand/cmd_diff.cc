// eyeinhand diff A.json B.json: the projection difference of two calibrations of one camera over
// the image, the rotation between their camera frames fitted out (docs/cli.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/calib/projection_diff.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand::cli {
namespace {

struct DiffArgs {
  std::string a_path;
  std::string b_path;
  int cols = 40;
  bool no_fit = false;
  std::string out;
  std::string format;
};

nlohmann::json DiffJson(const DiffArgs& a, const ProjectionDiff& d) {
  nlohmann::json pixels = nlohmann::json::array(), diff = nlohmann::json::array();
  for (std::size_t k = 0; k < d.pixels.size(); ++k) {
    pixels.push_back({JsonNumber(d.pixels[k].x()), JsonNumber(d.pixels[k].y())});
    diff.push_back(JsonNumber(d.diff_px[k]));
  }
  return {{"a", a.a_path},
          {"b", a.b_path},
          {"fit_rotation", !a.no_fit},
          {"b_from_a", JsonMatrix(d.b_from_a)},
          {"rotation_deg", JsonNumber(d.rotation_deg)},
          {"grid", {{"cols", d.cols}, {"rows", d.rows}, {"pixels", std::move(pixels)}, {"diff_px", std::move(diff)}}},
          {"num_valid", d.num_valid},
          {"rms_px", JsonNumber(d.rms_px)},
          {"median_px", JsonNumber(d.median_px)},
          {"worst_px", JsonNumber(d.worst_px)},
          {"worst_pixel", {JsonNumber(d.worst_pixel.x()), JsonNumber(d.worst_pixel.y())}}};
}

int RunDiff(const DiffArgs& a) {
  const Camera camera_a = ReadCameraFile(a.a_path);
  const Camera camera_b = ReadCameraFile(a.b_path);
  ProjectionDiffOptions options;
  options.cols = a.cols;
  options.fit_rotation = !a.no_fit;
  std::string why;
  if (!options.IsValid(&why)) throw CommandError{kExitBadInput, "--cols " + std::to_string(a.cols) + ": " + why};
  const ProjectionDiff d = CompareProjections(camera_a, camera_b, options);
  if (!d.IsUsable()) {
    const int code = d.status == Status::kInvalidInput ? kExitBadInput : kExitFailed;
    throw CommandError{code, a.a_path + ", " + a.b_path + ": " + OneLine(d.message)};
  }
  const nlohmann::json j = DiffJson(a, d);
  if (!a.out.empty()) WriteFileAtomically(a.out, j.dump(2) + "\n");
  if (a.format == "json") {
    PrintJson(j);
    return kExitOk;
  }
  std::cout << "projection difference of " << a.b_path << " (model " << CameraModelName(camera_b.model())
            << ") against " << a.a_path << " (model " << CameraModelName(camera_a.model()) << "), image "
            << camera_a.width() << "x" << camera_a.height() << ", " << d.cols << " x " << d.rows << " grid ("
            << d.num_valid << " of " << d.pixels.size() << " pixels seen by both)\n";
  if (options.fit_rotation) {
    const Eigen::Vector3d axis = d.rotation_deg > 0.0 ? Eigen::Vector3d(VectorFromRotation(d.b_from_a).normalized())
                                                      : Eigen::Vector3d::UnitZ();
    std::printf("fitted rotation b_from_a: %.6g deg about (%.4f, %.4f, %.4f), in %d iterations\n", d.rotation_deg,
                axis.x(), axis.y(), axis.z(), d.iterations);
  } else {
    std::printf("no rotation fitted (--no-fit)\n");
  }
  std::printf("difference: rms %.6g px, median %.6g px, worst %.6g px at (%.0f, %.0f)\n", d.rms_px, d.median_px,
              d.worst_px, d.worst_pixel.x(), d.worst_pixel.y());
  if (!a.out.empty()) std::cout << "\nwrote " << a.out << "\n";
  return kExitOk;
}

Command MakeDiffCommand() {
  return {"diff",
          "Projection difference of two calibrations of one camera over the image, the rotation between "
          "their frames fitted out",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<DiffArgs>();
            sub.add_option("A.json", a->a_path,
                           "First camera: CAMERA.json, RESULT.json or another tool's camera file (docs/formats.md)")
                ->required();
            sub.add_option("B.json", a->b_path, "Second camera, same image size")->required();
            sub.add_option("--cols", a->cols, "Columns of the pixel grid (rows from the aspect ratio)")
                ->capture_default_str();
            sub.add_flag("--no-fit", a->no_fit, "Compare the rays as they are (no rotation fitted)");
            MarkOutput(sub.add_option("--out", a->out, "Write the result as JSON here (atomically)"));
            AddFormatOption(sub, &a->format);
            return [a] { return RunDiff(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kDiffRegistered, MakeDiffCommand());

}  // namespace
}  // namespace eyeinhand::cli
