// eyeinhand detect IMG... --target TARGET.json --out OBS.json: disk centres of the target in each
// image, identified in the grid, as OBS.json (one view per image, or one merged view for the stage
// images of one pose); optional centroid bias correction with a known camera (docs/cli.md).
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.h"
#include "progress_line.h"
#include "command.h"
#include "eyeinhand/detect/centroid_bias.h"
#include "eyeinhand/detect/target_view.h"
#include "eyeinhand/image/aprilgrid_detector.h"
#include "eyeinhand/image/circles_asymmetric_detector.h"
#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/image/disk_projection.h"
#include "eyeinhand/image/draw.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/target/rr0994_setups.h"

namespace eyeinhand::cli {
namespace {

struct DetectArgs {
  std::vector<std::string> images;
  std::string target_path, out, format, merge, camera_path, pose_path;
  std::vector<int> stages;
  std::vector<double> hint;
  bool correct_bias = false;
  bool bright = false;
  bool quiet = false;
  int window_margin = 3;
  bool allow_partial = false;
  std::string draw_dir;
};

// Reads image `i` of the command; the first one sets the observations' size, the others must match it.
GrayImage ReadSameSizeImage(const std::string& path, size_t i, Observations* obs) {
  ImageReadResult img = ReadImage(path);
  if (!img.IsUsable()) throw CommandError{kExitBadInput, img.message};
  if (i == 0) {
    obs->width = img.image.width;
    obs->height = img.image.height;
  } else if (img.image.width != obs->width || img.image.height != obs->height) {
    throw CommandError{kExitBadInput, path + ": image size " + std::to_string(img.image.width) + "x" +
                                          std::to_string(img.image.height) + " differs from the first image's"};
  }
  return std::move(img.image);
}

// The view name of image `i`: the file's stem, made unique among the views so far.
std::string UniqueViewName(const std::string& path, size_t i, const Observations& obs) {
  std::string name = std::filesystem::path(path).stem().string();
  for (const View& v : obs.views)
    if (v.name == name) name += "_" + std::to_string(i);
  return name;
}

// An AprilGrid (TARGET.json "type": "aprilgrid"): one view per image with the corners seen, labelled
// by the grid; views with fewer than kMinPointsPerView corners are left out and reported.
// The disk detector's options from --bright, --window-margin and --x-axis-hint.
DiskDetectorOptions DiskOptions(const DetectArgs& a) {
  DiskDetectorOptions o;
  o.dark_disks = !a.bright;
  o.window_margin_px = a.window_margin;
  if (!a.hint.empty()) {
    if (a.hint.size() != 2) throw CommandError{kExitBadInput, "--x-axis-hint: expected DX,DY"};
    o.x_axis_hint = Eigen::Vector2d(a.hint[0], a.hint[1]);
  }
  return o;
}

// The end every target's path shares: OBS.json to --out (atomically), then `write_more` (other
// files), then the report: JSON {images, observations, out, and the keys of `extra`}, or the text
// lines of `print_text`.
void WriteObservationsAndReport(const DetectArgs& a, const Observations& obs,
                                const nlohmann::json& per_image, const nlohmann::json& extra,
                                const std::function<void()>& print_text,
                                const std::function<void()>& write_more = nullptr) {
  const nlohmann::json obs_json = ObservationsToJson(obs);
  if (!a.out.empty()) WriteFileAtomically(a.out, obs_json.dump(2) + "\n");
  if (write_more) write_more();
  if (a.format == "json") {
    nlohmann::json j = {{"images", per_image}, {"observations", obs_json}};
    for (const auto& [key, value] : extra.items()) j[key] = value;
    if (!a.out.empty()) j["out"] = a.out;
    PrintJson(j);
  } else {
    print_text();
  }
}

int RunDetectAprilGrid(const DetectArgs& a, const AprilGridTarget& target) {
  if (!a.stages.empty() || !a.merge.empty() || !a.pose_path.empty() || a.correct_bias || !a.hint.empty() || a.bright)
    throw CommandError{kExitBadInput, a.target_path + ": an aprilgrid target takes none of --stages, --merge, "
                                                      "--pose, --correct-bias, --x-axis-hint, --bright-disks"};
  Observations obs;
  nlohmann::json per_image = nlohmann::json::array();
  for (size_t i = 0; i < a.images.size(); ++i) {
    const std::string& path = a.images[i];
    const GrayImage image = ReadSameSizeImage(path, i, &obs);
    const AprilGridDetection d = DetectAprilGrid(image, target);
    if (d.status == Status::kInvalidInput) throw CommandError{kExitBadInput, path + ": " + d.message};
    nlohmann::json corners = nlohmann::json::array();
    for (const AprilGridCorner& c : d.corners)
      corners.push_back({{"index", c.index}, {"tag", c.tag_id}, {"image", {c.pixel.x(), c.pixel.y()}},
                         {"edge_sd_px", c.edge_sd_px}});
    nlohmann::json s = {{"image", path}, {"tags", d.tag_ids}, {"rejected_tags", d.rejected_ids},
                        {"found", d.corners.size()}, {"dropped", d.dropped_corners}, {"corners", corners}};
    if (!d.IsUsable()) s["reason"] = d.message;
    else if (static_cast<int>(d.corners.size()) < kMinPointsPerView)
      s["reason"] = "fewer than " + std::to_string(kMinPointsPerView) + " corners: view left out";
    per_image.push_back(s);
    if (!d.IsUsable() || static_cast<int>(d.corners.size()) < kMinPointsPerView) continue;
    View v;
    v.name = UniqueViewName(path, i, obs);
    for (const AprilGridCorner& c : d.corners) v.points.push_back({c.object, c.pixel});
    obs.views.push_back(v);
  }
  if (obs.views.empty())
    throw CommandError{kExitFailed, "no image shows at least " + std::to_string(kMinPointsPerView) +
                                        " corners of the AprilGrid (" + per_image.back().value("reason", "") + ")"};
  WriteObservationsAndReport(a, obs, per_image, nlohmann::json::object(), [&] {
    for (const auto& s : per_image) {
      std::cout << s["image"].get<std::string>() << ": " << s["tags"].size() << " of " << target.NumTags()
                << " tags, " << s["found"].get<size_t>() << " corners";
      if (!s["rejected_tags"].empty()) std::cout << ", " << s["rejected_tags"].size() << " stray tags";
      if (s.contains("reason")) std::cout << " (" << s["reason"].get<std::string>() << ")";
      std::cout << "\n";
    }
    if (!a.out.empty()) std::cout << "wrote " << a.out << " (" << obs.views.size() << (obs.views.size() == 1 ? " view" : " views") << ")\n";
  });
  return kExitOk;
}

// OpenCV's asymmetric circle grid: one view per image, the whole grid required.
int RunDetectCirclesAsymmetric(const DetectArgs& a, const AsymmetricCircleGridTarget& target) {
  if (!a.stages.empty() || !a.merge.empty() || !a.pose_path.empty() || a.correct_bias)
    throw CommandError{kExitBadInput, a.target_path + ": a circles-asymmetric target takes none of --stages, "
                                                      "--merge, --pose, --correct-bias"};
  const DiskDetectorOptions o = DiskOptions(a);
  Observations obs;
  nlohmann::json per_image = nlohmann::json::array();
  for (size_t i = 0; i < a.images.size(); ++i) {
    const std::string& path = a.images[i];
    const GrayImage image = ReadSameSizeImage(path, i, &obs);
    const CirclesAsymmetricDetection d = DetectCirclesAsymmetric(image, target, o);
    if (!d.IsUsable())
      throw CommandError{d.status == Status::kInvalidInput ? kExitBadInput : kExitFailed,
                         path + ": detection failed (" + std::string(StatusName(d.status)) + "): " + d.message};
    per_image.push_back({{"image", path}, {"found", d.centres.size()}, {"symmetric_ambiguity", d.symmetric_ambiguity}});
    View v;
    v.name = UniqueViewName(path, i, obs);
    for (int k = 0; k < target.NumDisks(); ++k) v.points.push_back({target.Centre(k), d.centres[k]});
    obs.views.push_back(v);
  }
  WriteObservationsAndReport(a, obs, per_image, nlohmann::json::object(), [&] {
    for (const auto& s : per_image)
      std::cout << s["image"].get<std::string>() << ": " << s["found"].get<size_t>() << " disks"
                << (s["symmetric_ambiguity"].get<bool>() ? " (180-degree symmetric grid: labelled by --x-axis-hint)" : "")
                << "\n";
    if (!a.out.empty()) std::cout << "wrote " << a.out << " (" << obs.views.size() << " views)\n";
  });
  return kExitOk;
}

// Chessboard targets: one view per image where the board was found; images without it are
// reported (with the reason) and skipped; no view at all is exit 3.
int RunChessboardDetect(const DetectArgs& a, const TargetSpec& spec) {
  const ChessboardTarget& target = spec.chessboard;
  if (!a.stages.empty() || !a.merge.empty() || a.correct_bias || !a.pose_path.empty() || !a.hint.empty() || a.bright)
    throw CommandError{kExitBadInput,
                       "--stages, --merge, --correct-bias, --pose, --x-axis-hint and --bright-disks are for disk targets"};
  ChessboardDetectorOptions o;
  o.allow_partial = a.allow_partial;
  if (!a.draw_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.draw_dir, ec);
    if (ec || !std::filesystem::is_directory(a.draw_dir, ec))
      throw CommandError{kExitBadInput, "--draw: cannot create directory " + a.draw_dir};
  }
  Observations obs;
  nlohmann::json per_image = nlohmann::json::array();
  std::vector<std::pair<std::string, std::string>> drawings;  // path, PNG bytes
  for (size_t i = 0; i < a.images.size(); ++i) {
    const std::string& path = a.images[i];
    const GrayImage image = ReadSameSizeImage(path, i, &obs);
    const std::string name = UniqueViewName(path, i, obs);
    ChessboardViewDetection dv = DetectChessboardView(image, target, name, o);
    const ChessboardDetection& d = dv.detection;
    nlohmann::json summary = ChessboardDetectionToJson(d, target);
    summary["image"] = path;
    if (d.IsUsable() && static_cast<int>(d.corners.size()) < kMinPointsPerView) {
      summary["status"] = "degenerate";
      summary["reason"] = "only " + std::to_string(d.corners.size()) + " corners (need " + std::to_string(kMinPointsPerView) + ")";
    } else if (d.IsUsable()) {
      summary["view"] = name;
      obs.views.push_back(std::move(dv.view));
    }
    per_image.push_back(summary);
    if (!a.draw_dir.empty()) {
      RgbImage canvas = ToRgb(image);
      if (d.IsUsable()) DrawChessboard(&canvas, d);
      const RgbEncodeResult png = EncodeRgbPng(canvas);
      if (!png.IsUsable()) throw CommandError{kExitFailed, path + ": drawing: " + png.message};
      std::string out = (std::filesystem::path(a.draw_dir) / (name + "_detect.png")).string();
      for (const std::string& in : a.images) {
        std::error_code ec;
        if (std::filesystem::exists(out, ec) && std::filesystem::equivalent(in, out, ec))
          throw CommandError{kExitBadInput, "--draw: " + out + " is an input image; choose another directory"};
      }
      drawings.emplace_back(out, png.bytes);
    }
  }
  if (obs.views.empty()) {
    std::string why;
    for (const auto& s : per_image) why += "\n  " + s["image"].get<std::string>() + ": " + s["reason"].get<std::string>();
    throw CommandError{kExitFailed, "no chessboard found in any image:" + why};
  }
  nlohmann::json extra = nlohmann::json::object();
  if (!drawings.empty()) extra["drawn"] = a.draw_dir;
  const auto write_drawings = [&] {
    for (const auto& [out, bytes] : drawings) WriteFileAtomically(out, bytes);
  };
  WriteObservationsAndReport(a, obs, per_image, extra, [&] {
    for (const auto& s : per_image) {
      std::cout << s["image"].get<std::string>() << ": ";
      if (s.contains("view")) {
        std::cout << s["found"].get<int>() << " of " << s["expected"].get<int>() << " corners"
                  << (s["partial"].get<bool>() ? " (partial)" : "") << ", median sd "
                  << s["quality"]["median_sd_px"].get<double>() << " px (max " << s["quality"]["max_sd_px"].get<double>()
                  << "), contrast " << s["quality"]["median_contrast"].get<double>() << ", edge width "
                  << s["quality"]["median_edge_width_px"].get<double>() << " px";
        if (s["ambiguous"].get<bool>()) std::cout << "; ambiguous: " << s["ambiguity"].get<std::string>();
        std::cout << "\n";
      } else {
        std::cout << "no board: " << s["reason"].get<std::string>() << "\n";
      }
    }
    if (!a.out.empty())
      std::cout << "wrote " << a.out << " (" << obs.views.size() << " of " << a.images.size() << " images)\n";
    if (!drawings.empty()) std::cout << "drew " << drawings.size() << " images in " << a.draw_dir << "\n";
  }, write_drawings);
  return kExitOk;
}

int RunDetect(const DetectArgs& a) {
  {
    if (!a.target_path.empty()) {
      const JsonDocument doc = ReadJsonFile(a.target_path);
      const JsonField root(doc.json, doc.file);
      if (TargetIsAprilGrid(root)) return RunDetectAprilGrid(a, AprilGridTargetFromJson(root));
      if (TargetIsCirclesAsymmetric(root)) return RunDetectCirclesAsymmetric(a, CirclesAsymmetricTargetFromJson(root));
      const TargetSpec spec = TargetSpecFromJson(root);
      if (spec.type == TargetSpec::Type::kChessboard) return RunChessboardDetect(a, spec);
    }
    if (a.allow_partial || !a.draw_dir.empty())
      throw CommandError{kExitBadInput, "--allow-partial and --draw are for chessboard targets"};
    const DiskGridTarget target = a.target_path.empty() ? DefaultDiskGridTarget() : ReadTarget(a.target_path);
    if (!a.stages.empty() && a.stages.size() != a.images.size())
      throw CommandError{kExitBadInput, "--stages: " + std::to_string(a.stages.size()) + " values for " +
                                            std::to_string(a.images.size()) + " images"};
    for (int s : a.stages)
      if (s < 0 || s >= static_cast<int>(target.stage_z.size()))
        throw CommandError{kExitBadInput, "--stages: stage " + std::to_string(s) + " out of range (the target has " +
                                              std::to_string(target.stage_z.size()) + " stage positions)"};
    if ((a.correct_bias || !a.pose_path.empty()) && a.camera_path.empty())
      throw CommandError{kExitBadInput, "--correct-bias and --pose need --camera"};
    std::optional<Camera> camera;
    if (!a.camera_path.empty()) camera = ReadCameraFile(a.camera_path);
    std::optional<Rigid3> pose;
    if (!a.pose_path.empty()) {
      const JsonDocument d = ReadJsonFile(a.pose_path);
      pose = PoseFromJson(JsonField(d.json, d.file));
    }
    DiskDetectorOptions o = DiskOptions(a);
    std::string why;
    if (!o.IsValid(&why)) throw CommandError{kExitBadInput, "detector options: " + why};

    Observations obs;
    nlohmann::json per_image = nlohmann::json::array();
    std::vector<View> views;
    ProgressLine progress("detect", a.quiet);
    for (size_t i = 0; i < a.images.size(); ++i) {
      progress.Update(static_cast<long>(i), static_cast<long>(a.images.size()));
      const std::string& path = a.images[i];
      const GrayImage image = ReadSameSizeImage(path, i, &obs);
      if (camera && (camera->width() != obs.width || camera->height() != obs.height))
        throw CommandError{kExitBadInput, path + ": image size differs from the camera's (" + a.camera_path + ")"};
      const int stage = a.stages.empty() ? 0 : a.stages[i];
      DiskDetectorOptions oi = o;
      if (camera && pose) oi.predicted_px = PredictedGridPixels(*camera, *pose, target, stage);
      const std::string name = std::filesystem::path(path).stem().string();
      const ViewDetection d = DetectTargetView(image, target, stage, name, oi);
      nlohmann::json summary = DetectionToJson(d.detection);
      summary["image"] = path;
      summary["stage"] = stage;
      per_image.push_back(summary);
      if (!d.IsUsable()) {
        const int code = d.status == Status::kInvalidInput ? kExitBadInput : kExitFailed;
        throw CommandError{code, path + ": detection failed (" + std::string(StatusName(d.status)) + "): " + d.message};
      }
      if (static_cast<int>(d.view.points.size()) < kMinPointsPerView)
        throw CommandError{kExitFailed, path + ": only " + std::to_string(d.view.points.size()) +
                                            " disks found (need " + std::to_string(kMinPointsPerView) + ")"};
      views.push_back(d.view);
    }
    progress.Finish();
    if (!a.merge.empty()) {
      View merged;
      merged.name = a.merge;
      for (const View& v : views) merged.points.insert(merged.points.end(), v.points.begin(), v.points.end());
      views = {merged};
    } else {
      for (size_t i = 0; i < views.size(); ++i)
        for (size_t j = 0; j < i; ++j)
          if (views[i].name == views[j].name) views[i].name += "_" + std::to_string(i);
    }
    nlohmann::json bias = nlohmann::json::array();
    if (a.correct_bias) {
      CentroidBiasOptions bo;
      bo.radius = target.radius;
      for (View& v : views) {
        const BiasCorrectedPose r = EstimatePoseWithCentroidBias(*camera, v, bo);
        if (!r.IsUsable())
          throw CommandError{kExitFailed, "view '" + v.name + "': bias correction failed (" +
                                              std::string(StatusName(r.status)) + "): " + r.message};
        v = r.corrected_view;
        bias.push_back({{"view", v.name}, {"rms_bias_px", r.rms_bias_px}, {"max_bias_px", r.max_bias_px},
                        {"rounds", r.iterations}, {"pose_rms_px_raw", r.raw.rms_px},
                        {"pose_rms_px_corrected", r.corrected.rms_px}});
      }
    }
    obs.views = views;
    nlohmann::json extra = nlohmann::json::object();
    if (a.correct_bias) extra["bias_correction"] = bias;
    WriteObservationsAndReport(a, obs, per_image, extra, [&] {
      for (const auto& s : per_image) {
        std::cout << s["image"].get<std::string>() << ": stage " << s["stage"].get<int>() << ", threshold "
                  << s["threshold"].get<int>() << ", " << s["found"].get<int>() << " of "
                  << target.rows * target.cols << " disks";
        if (!s["missing"].empty()) std::cout << ", missing (row, col):";
        for (const auto& m : s["missing"]) std::cout << " (" << m[0] << "," << m[1] << ")";
        std::cout << ", " << s["rejected"].size() << " blobs rejected\n";
      }
      for (const auto& b : bias)
        std::cout << "view " << b["view"].get<std::string>() << ": centroid bias RMS "
                  << b["rms_bias_px"].get<double>() << " px (max " << b["max_bias_px"].get<double>()
                  << ") removed, pose residual " << b["pose_rms_px_raw"].get<double>() << " -> "
                  << b["pose_rms_px_corrected"].get<double>() << " px\n";
      if (!a.out.empty()) std::cout << "wrote " << a.out << " (" << views.size() << (views.size() == 1 ? " view" : " views") << ")\n";
    });
    return kExitOk;
  }
}

Command MakeDetectCommand() {
  return {"detect", "Detect a disk grid, chessboard, AprilGrid or asymmetric circle grid in images; write OBS.json",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<DetectArgs>();
            sub.add_option("IMG", a->images, "Images (JPEG, TIFF, PNG, BMP, PGM/PPM; 8/16-bit; colour converted to gray)")->required();
            sub.add_option("--target", a->target_path, "TARGET.json (default: the report's 6x8 grid)");
            MarkOutput(sub.add_option("--out", a->out, "OBS.json to write (atomically)"));
            sub.add_option("--stages", a->stages, "Stage index of each image, comma-separated (default 0 for all)")
                ->delimiter(',');
            sub.add_option("--merge", a->merge, "Put all images into one view of this name (the stage images of one pose)");
            sub.add_option("--camera", a->camera_path, "Camera file: CAMERA.json, RESULT.json, OpenCV YAML/XML, ROS camera_info, ViSP XML or Kalibr camchain (docs/formats.md), for --pose and --correct-bias");
            sub.add_option("--pose", a->pose_path, "Approximate POSE.json: predicts the disks (partial or rotated views)");
            sub.add_flag("--correct-bias", a->correct_bias,
                         "Remove the perspective/distortion centroid bias (pose per view estimated with --camera)");
            sub.add_option("--x-axis-hint", a->hint, "Image direction DX,DY of the target's +x_o axis (default 1,0)")
                ->delimiter(',');
            sub.add_option("--window-margin", a->window_margin, "Centroid window margin in px (default 3; raise for blur)");
            sub.add_flag("--bright-disks", a->bright, "Bright disks on a dark background");
            sub.add_flag("--allow-partial", a->allow_partial,
                         "Chessboard: accept part of the board when its visible borders fix the labels");
            MarkOutput(sub.add_option("--draw", a->draw_dir, "Chessboard: write IMAGE_detect.png with the corners and labels into DIR"), true);
            AddFormatOption(sub, &a->format);
            sub.add_flag("--quiet", a->quiet, "No progress line on stderr (shown only on a terminal)");
            return [a] { return RunDetect(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kDetectRegistered, MakeDetectCommand());

}  // namespace
}  // namespace eyeinhand::cli
