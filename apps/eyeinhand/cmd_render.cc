// eyeinhand render --camera CAMERA.json --pose POSE.json [--target TARGET.json] --out IMG.png:
// a synthetic image of the disk target through the full camera model, exact area coverage, with
// optional blur, noise and illumination gradient, plus its ground truth (docs/cli.md, docs/image.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/target/rr0994_setups.h"

namespace eyeinhand::cli {
namespace {

struct RenderArgs {
  std::string camera_path, pose_path, target_path, out, truth, format;
  int stage = 0;
  int width = 0, height = 0;
  int bit_depth = 8;
  double noise = 0.0, blur = 0.0;
  std::vector<double> gradient;
  uint64_t seed = 1;
  bool bright = false;
};

int RunRender(const RenderArgs& a) {
  const std::string truth_path = a.truth.empty() ? a.out + ".truth.json" : a.truth;
  if (a.truth.empty()) Outputs().Declare(truth_path, "--truth (default)");
  {
    ImageFormat format;
    if (!ImageFormatFromPath(a.out, &format))
      throw CommandError{kExitBadInput, "--out " + a.out + ": unknown image extension (use .png or .pgm)"};
    const Camera camera = ReadCameraFile(a.camera_path);
    const JsonDocument pose_doc = ReadJsonFile(a.pose_path);
    const Rigid3 pose = PoseFromJson(JsonField(pose_doc.json, pose_doc.file));
    const DiskGridTarget target = a.target_path.empty() ? DefaultDiskGridTarget() : ReadTarget(a.target_path);
    if (a.stage < 0 || a.stage >= static_cast<int>(target.stage_z.size()))
      throw CommandError{kExitBadInput, "--stage " + std::to_string(a.stage) + ": the target has " +
                                            std::to_string(target.stage_z.size()) + " stage positions"};
    RenderOptions o;
    o.width = a.width;
    o.height = a.height;
    o.bit_depth = a.bit_depth;
    o.noise_sigma = a.noise;
    o.blur_sigma_px = a.blur;
    o.seed = a.seed;
    if (!a.gradient.empty()) {
      if (a.gradient.size() != 2) throw CommandError{kExitBadInput, "--gradient: expected GX,GY"};
      o.gradient = Eigen::Vector2d(a.gradient[0], a.gradient[1]);
    }
    if (a.bright) std::swap(o.background, o.disk);
    std::string why;
    if (!o.IsValid(&why)) throw CommandError{kExitBadInput, "render options: " + why};
    const RenderResult r = RenderTarget(camera, pose, target, a.stage, o);
    if (!r.IsUsable()) throw CommandError{kExitBadInput, r.message};
    const ImageEncodeResult enc = EncodeImage(r.image, format);
    if (!enc.IsUsable()) throw CommandError{kExitFailed, a.out + ": " + enc.message};
    const nlohmann::json truth = RenderTruthToJson(r, camera, pose, target, a.stage, o, a.out);
    WriteFileAtomically(a.out, enc.bytes);
    WriteFileAtomically(truth_path, truth.dump(2) + "\n");
    int inside = 0, in_front = 0;
    for (const RenderedDisk& d : r.disks) {
      inside += d.inside;
      in_front += d.in_front;
    }
    if (a.format == "json") {
      PrintJson({{"image", a.out}, {"truth", truth_path}, {"image_size", {r.image.width, r.image.height}},
                 {"stage", a.stage}, {"disks", r.disks.size()}, {"inside", inside}, {"in_front", in_front}});
    } else {
      std::cout << "rendered " << r.image.width << "x" << r.image.height << " " << o.bit_depth << "-bit image of "
                << target.rows << "x" << target.cols << " disks (stage " << a.stage << ", z_o = "
                << target.stage_z[a.stage] << "): " << inside << " fully inside the image\n"
                << "wrote " << a.out << " and " << truth_path << "\n";
    }
    return kExitOk;
  }
}

Command MakeRenderCommand() {
  return {"render", "Render a synthetic image of the disk target (and its ground truth)",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<RenderArgs>();
            sub.add_option("--camera", a->camera_path, "Camera file: CAMERA.json, RESULT.json, OpenCV YAML/XML, ROS camera_info, ViSP XML or Kalibr camchain (docs/formats.md)")->required();
            sub.add_option("--pose", a->pose_path,
                           "POSE.json: {\"rotation_vector_deg\", \"translation\"} = cam_from_object")
                ->required();
            sub.add_option("--target", a->target_path, "TARGET.json (default: the report's 6x8 grid, pitch 32 mm, radius 8 mm)");
            sub.add_option("--stage", a->stage, "Stage position index into the target's stage_z (default 0)");
            MarkOutput(sub.add_option("--out", a->out, "Image to write (.png or .pgm)")->required());
            MarkOutput(sub.add_option("--truth", a->truth, "Ground truth JSON (default IMG.truth.json beside --out)"));
            sub.add_option("--width", a->width, "Image width (default: the camera's)");
            sub.add_option("--height", a->height, "Image height (default: the camera's)");
            sub.add_option("--bit-depth", a->bit_depth, "8 or 16 (default 8)");
            sub.add_option("--noise", a->noise, "Sensor noise sigma in grey levels (default 0)");
            sub.add_option("--blur", a->blur, "Gaussian blur sigma in pixels (default 0)");
            sub.add_option("--gradient", a->gradient, "Illumination gain change across the image GX,GY (e.g. 0.2,-0.1)")
                ->delimiter(',');
            sub.add_option("--seed", a->seed, "Noise seed (default 1)");
            sub.add_flag("--bright-disks", a->bright, "Bright disks on a dark background");
            AddFormatOption(sub, &a->format);
            return [a] { return RunRender(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kRenderRegistered, MakeRenderCommand());

}  // namespace
}  // namespace eyeinhand::cli
