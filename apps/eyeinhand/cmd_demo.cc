// eyeinhand demo [--target disks|chessboard] [--out DIR]: RR-0994 end to end on a simulated cell,
// through rendered images and detection: joint zeros (ch. 2), camera calibration from the 5 stage images (ch. 3), hand-eye
// from wrist rotations (ch. 4), validation (ch. 5); every estimate beside the simulated truth and the
// report's figure (demo/demo.h, docs/demo.md). Progress lines go to stderr, the summary to stdout.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/io/robot_json.h"
#include "demo/demo.h"
#include "report/html_report.h"
#include "zeros_json.h"

namespace eyeinhand::cli {
namespace {

struct DemoArgs {
  std::string out;
  std::string format = "text";
  std::string target = "disks";
  uint64_t seed = 1;
  double noise = 2.0;
  double zeros_noise = 0.1;
  int poses = 8;
  double rotation_deg = 5.0;
  double target_distance = 750.0;
  bool no_defect_run = false;
  bool quiet = false;
};

size_t NumPoints(const std::vector<View>& views) {
  size_t n = 0;
  for (const View& v : views) n += v.points.size();
  return n;
}

nlohmann::json DegArray(const JointVector& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < kNumJoints; ++i) a.push_back(JsonNumber(DegFromRad(q[i])));
  return a;
}

nlohmann::json ZeroReportJson(const JointZeroReport& rep, const JointVector& nominal, const JointVector& truth) {
  return {{"nominal_zeros_deg", DegArray(nominal)},
          {"true_zeros_deg", DegArray(truth)},
          {"identified_zeros_deg", DegArray(rep.zeros)},
          {"procedures",
           {{"q0_5 (2.2)", SearchJson(rep.q5, truth)},
            {"q0_2,q0_3 (2.3)", SearchJson(rep.q23, truth)},
            {"q0_4 (2.4)-(2.6)", SearchJson(rep.q4, truth)}}},
          {"check_2_5",
           {{"num_solutions", rep.check.num_solutions}, {"max_discrepancy_px", JsonNumber(rep.check.max_discrepancy_px)}}},
          {"moves", rep.moves},
          {"images", rep.images},
          {"note", "q0_1 and q0_6 stay nominal: the camera cannot identify them (RR-0994 ch. 2)"}};
}

nlohmann::json EstimateJson(const DemoEstimate& e) {
  return {{"stage", e.stage},       {"name", e.name},   {"unit", e.unit},           {"estimate", JsonNumber(e.estimate)},
          {"truth", JsonNumber(e.truth)},  {"sd", JsonNumber(e.sd)},  {"tolerance", JsonNumber(e.tolerance)}, {"checked", e.checked},
          {"within", e.within},     {"report", e.report}};
}

nlohmann::json SummaryJson(const DemoResult& r, const DemoArgs& a, const std::vector<std::string>& files) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(r.status));
  j["seed"] = a.seed;
  j["target"] = a.target;
  j["image_noise"] = a.noise;
  j["zeros_noise_px"] = a.zeros_noise;
  j["seconds"] = JsonNumber(r.seconds);
  j["all_within"] = r.all_within;
  nlohmann::json est = nlohmann::json::array();
  for (const DemoEstimate& e : r.estimates) est.push_back(EstimateJson(e));
  j["estimates"] = est;
  const DemoZerosStage& z = r.zeros;
  j["zeros"] = ZeroReportJson(z.report, z.nominal, z.truth);
  j["zeros"]["seconds"] = JsonNumber(z.seconds);
  if (z.has_defect_run) j["zeros"]["defect_run"] = ZeroReportJson(z.defect_report, z.nominal, z.defect_truth);
  const DemoCameraStage& c = r.camera;
  nlohmann::json missing = nlohmann::json::array();
  for (const auto& m : c.missing) missing.push_back({{"stage", m.stage}, {"row", m.row}, {"col", m.col}});
  j["camera"] = {{"images", c.NumImages()},
                 {"points", NumPoints(c.raw_views)},
                 {"missing", missing},
                 {"raw_c2", JsonNumber(c.calibration.raw.c2)},
                 {"c2", JsonNumber(c.calibration.corrected.c2)},
                 {"sigma_px", JsonNumber(c.calibration.corrected.sigma_px)},
                 {"bias_rounds", c.calibration.iterations},
                 {"bias_rms_px", JsonNumber(c.calibration.rms_bias_px)},
                 {"bias_max_px", JsonNumber(c.calibration.max_bias_px)},
                 {"raw_centre_error_rms_px", JsonNumber(c.raw_centroid_rms_px)},
                 {"corrected_centre_error_rms_px", JsonNumber(c.corrected_centroid_rms_px)},
                 {"true_camera", CameraToJson(c.true_camera)},
                 {"camera", CameraToJson(c.calibration.corrected.camera)},
                 {"seconds", JsonNumber(c.seconds)}};
  const DemoHandEyeStage& h = r.handeye;
  nlohmann::json poses = nlohmann::json::array();
  for (size_t i = 0; i < h.poses.size(); ++i)
    poses.push_back({{"name", h.handeye_poses[i].name},
                     {"joints_deg", DegArray(h.joints[i])},
                     {"pose_rms_px", JsonNumber(h.poses[i].corrected.rms_px)},
                     {"bias_rms_px", JsonNumber(h.poses[i].rms_bias_px)}});
  j["handeye"] = {{"poses", poses},
                  {"true_wrist_from_cam", TransformToJson(h.true_wrist_from_cam)},
                  {"mounted_wrist_from_cam", TransformToJson(h.mounted_wrist_from_cam)},
                  {"rotation_sd_deg", JsonArray(h.rotation_sd_deg)},
                  {"translation_sd", JsonArray(h.translation_sd)},
                  {"sd_note", "refinement covariance + calibrated-camera covariance propagated"},
                  {"tsai", HandEyeResultToJson(h.tsai)},
                  {"refined", HandEyeResultToJson(h.refined)},
                  {"seconds", JsonNumber(h.seconds)}};
  const DemoValidationStage& v = r.validation;
  j["validation"] = {{"chain", ChainValidationToJson(v.chain)},
                     {"cross_validation", CrossValidationToJson(v.cross)},
                     {"predicted_rms_translation_mm", JsonNumber(v.predicted_rms_translation_mm)},
                     {"predicted_rms_rotation_deg", JsonNumber(v.predicted_rms_rotation_deg)},
                     {"seconds", JsonNumber(v.seconds)}};
  if (!files.empty()) j["files"] = files;
  return j;
}

std::vector<std::string> WriteOutputs(const DemoResult& r, const DemoArgs& a) {
  namespace fs = std::filesystem;
  const fs::path dir(a.out);
  std::vector<std::string> files;
  auto write = [&](const std::string& name, const std::string& content) {
    WriteFileAtomically((dir / name).string(), content);
    files.push_back((dir / name).string());
  };
  auto write_image = [&](const std::string& name, const GrayImage& image) {
    const ImageEncodeResult enc = EncodeImage(image, ImageFormat::kPng);
    if (!enc.IsUsable()) throw CommandError{kExitFailed, name + ": " + enc.message};
    write(name, enc.bytes);
  };
  for (size_t k = 0; k < r.camera.images.size(); ++k) write_image("stage" + std::to_string(k) + ".png", r.camera.images[k].image);
  for (size_t k = 0; k < r.camera.board_images.size(); ++k)
    write_image(r.camera.raw_views.at(k).name + ".png", r.camera.board_images[k].image);
  for (size_t i = 0; i < r.handeye.images.size(); ++i) write_image("pose" + std::to_string(i + 1) + ".png", r.handeye.images[i]);
  const Camera& cam = r.camera.calibration.corrected.camera;
  Observations obs;
  obs.width = cam.width();
  obs.height = cam.height();
  obs.views = r.camera.raw_views;
  write("OBS.json", ObservationsToJson(obs).dump(1) + "\n");
  // The JSON files, kept for the report page built from the same content.
  std::vector<JsonDocument> stages;
  auto write_json = [&](const std::string& name, nlohmann::json j) {
    write(name, j.dump(1) + "\n");
    stages.push_back({name, std::move(j)});
  };
  write_json("RESULT.json", CalibrationResultToJson(r.camera.calibration.corrected, r.camera.calibration_options,
                                                    r.camera.calibration.corrected_views));
  write("CAMERA.json", CameraToJson(cam).dump(1) + "\n");
  Observations hobs;
  hobs.width = cam.width();
  hobs.height = cam.height();
  hobs.views = r.handeye.views;
  write("HANDEYE_OBS.json", hobs.views.empty() ? "{}\n" : ObservationsToJson(hobs).dump(1) + "\n");
  write("DATA.json", HandEyeDataToJson(r.handeye.handeye_poses, &cam).dump(1) + "\n");
  write_json("X.json", HandEyeResultToJson(r.handeye.refined));
  nlohmann::json zeros = ZeroReportJson(r.zeros.report, r.zeros.nominal, r.zeros.truth);
  zeros["robot"] = RobotToJson(r.zeros.identified_model);
  write_json("zeros.json", std::move(zeros));
  write_json("validation.json", nlohmann::json({{"chain", ChainValidationToJson(r.validation.chain)},
                                                {"cross_validation", CrossValidationToJson(r.validation.cross)}}));
  // demo.json lists every file, itself and report.html included.
  files.push_back((dir / "demo.json").string());
  files.push_back((dir / "report.html").string());
  JsonDocument summary{"demo.json", SummaryJson(r, a, files)};
  files.resize(files.size() - 2);
  write("demo.json", summary.json.dump(1) + "\n");
  // The report: the summary, then the stages in the order the demo runs them.
  std::vector<JsonDocument> page = {summary};
  for (const char* name : {"zeros.json", "RESULT.json", "X.json", "validation.json"})
    for (const JsonDocument& d : stages)
      if (d.file == name) page.push_back(d);
  write("report.html", report::ReportPage("eyeinhand demo", page));
  return files;
}

void PrintText(const DemoResult& r, const std::vector<std::string>& files) {
  const DemoZerosStage& z = r.zeros;
  std::printf("\n== 1. joint zeros (ch. 2): %d moves, %d images; left: q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px; "
              "sec. 2.5 check %.3g px over %d IK solutions\n",
              z.report.moves, z.report.images, z.report.q5.discrepancy_max_px, z.report.q23.discrepancy_max_px,
              z.report.q4.discrepancy_max_px, z.report.check.max_discrepancy_px, z.report.check.num_solutions);
  if (z.has_defect_run) {
    std::printf("   non-concurrent axes (report-like defects): left q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px; "
                "zero errors (deg)",
                z.defect_report.q5.discrepancy_max_px, z.defect_report.q23.discrepancy_max_px,
                z.defect_report.q4.discrepancy_max_px);
    for (int i = 1; i <= 4; ++i)
      std::printf(" q0_%d %+.2e", i + 1, DegFromRad(z.defect_report.zeros[i] - z.defect_truth[i]));
    std::printf("  (report: q0_5 exact, ~1 px for q0_2/q0_3)\n");
  }
  const DemoCameraStage& c = r.camera;
  if (!c.board_images.empty()) {
    std::printf("== 2. camera (ch. 3): %d images of the %dx%d chessboard, %zu corners; C2 %.4g px^2, sigma %.4f px; "
                "corner error vs truth %.4f px RMS\n",
                c.NumImages(), c.board.rows, c.board.cols, NumPoints(c.raw_views), c.calibration.corrected.c2,
                c.calibration.corrected.sigma_px, c.raw_centroid_rms_px);
  } else {
    std::printf("== 2. camera (ch. 3): %zu images, %zu points (%zu disks missing: cut by the image border or not found); C2 raw %.4g -> bias-corrected %.4g px^2 (%d rounds, bias RMS %.3g px, "
                "max %.3g px); centre error vs truth %.4f -> %.4f px RMS\n",
                static_cast<size_t>(c.NumImages()), NumPoints(c.raw_views), c.missing.size(), c.calibration.raw.c2, c.calibration.corrected.c2,
                c.calibration.iterations, c.calibration.rms_bias_px, c.calibration.max_bias_px, c.raw_centroid_rms_px,
                c.corrected_centroid_rms_px);
  }
  const DemoHandEyeStage& h = r.handeye;
  std::printf("== 3. hand-eye (ch. 4): %zu poses (wrist rotations); refined %.3g px RMS, %d pairs used; sd = refinement "
              "(camera exact: %.3g %.3g %.3g mm) + calibrated camera propagated -> %.3g %.3g %.3g mm\n",
              h.handeye_poses.size(), h.refined.rms_px.value_or(0.0), h.refined.num_pairs_used, h.refined.translation_sd.x(),
              h.refined.translation_sd.y(), h.refined.translation_sd.z(), h.translation_sd.x(), h.translation_sd.y(),
              h.translation_sd.z());
  const DemoValidationStage& v = r.validation;
  std::printf("== 4. validation (ch. 5): distance of each pose's M_r^o to the mean (report: 1-3 mm, 0.2 deg on the real cell)\n");
  std::printf("   %-8s %10s %10s %10s\n", "pose", "deg", "mm", "px");
  for (const ChainPoseValidation& p : v.chain.poses)
    std::printf("   %-8s %10.4f %10.4f %10.4f\n", p.name.c_str(), p.rotation_deg, p.translation, p.rms_px.value_or(0.0));
  std::printf("   RMS %.4f deg, %.4f mm (predicted from the pose covariances %.4f deg, %.4f mm); cross-validation %.4f px, "
              "%.4f deg, %.4f mm RMS\n",
              v.chain.rms_rotation_deg, v.chain.rms_translation, v.predicted_rms_rotation_deg,
              v.predicted_rms_translation_mm, v.cross.rms_px.value_or(0.0), v.cross.rms_rotation_deg, v.cross.rms_translation);
  std::printf("\n%-10s %-26s %14s %14s %10s %10s %7s %-4s %s\n", "stage", "quantity", "estimate", "truth", "error", "sd",
              "err/sd", "ok", "report");
  for (const DemoEstimate& e : r.estimates) {
    const double err = e.estimate - e.truth;
    char ratio[32] = "-";
    if (e.checked && e.sd > 0) std::snprintf(ratio, sizeof ratio, "%.2f", std::abs(err) / e.sd);
    std::printf("%-10s %-26s %14.7g %14.7g %10.3g %10.3g %7s %-4s %s\n", e.stage.c_str(), (e.name + " " + e.unit).c_str(),
                e.estimate, e.truth, err, e.sd, ratio, e.checked ? (e.within ? "yes" : "NO") : "-", e.report.c_str());
  }
  int checked = 0, within = 0;
  for (const DemoEstimate& e : r.estimates) {
    checked += e.checked;
    within += e.checked && e.within;
  }
  std::printf("\nsummary: %d of %d estimates within 3 sd of the simulated truth; %.2f s (zeros %.2f, camera %.2f, "
              "hand-eye %.2f, validation %.2f)\n",
              within, checked, r.seconds, z.seconds, c.seconds, h.seconds, v.seconds);
  if (!files.empty()) std::printf("wrote %zu files into %s\n", files.size(),
                                  std::filesystem::path(files.front()).parent_path().string().c_str());
}

int RunDemoCommand(const DemoArgs& a) {
  DemoOptions o;
  o.seed = a.seed;
  o.target = a.target == "chessboard" ? DemoTarget::kChessboard : DemoTarget::kDisks;
  o.image_noise = a.noise;
  o.zeros_noise_px = a.zeros_noise;
  o.handeye_poses = a.poses;
  o.wrist_rotation_deg = a.rotation_deg;
  o.target_distance_mm = a.target_distance;
  o.defect_run = !a.no_defect_run;
  std::string why;
  if (!o.IsValid(&why)) throw CommandError{kExitBadInput, "options: " + why};
  if (!a.out.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(a.out, ec) && !fs::is_directory(a.out, ec))
      throw CommandError{kExitBadInput, "--out " + a.out + ": exists and is not a folder"};
    fs::create_directories(a.out, ec);
    if (ec) throw CommandError{kExitBadInput, "--out " + a.out + ": cannot create the folder: " + ec.message()};
  }
  if (!a.quiet) o.progress = [](const std::string& line) { std::cerr << line << "\n" << std::flush; };
  const DemoResult r = RunDemo(o);
  if (!r.IsUsable())
    throw CommandError{kExitFailed, "stage '" + r.failed_stage + "' failed (" + std::string(StatusName(r.status)) +
                                        "): " + r.message};
  std::vector<std::string> files;
  if (!a.out.empty()) files = WriteOutputs(r, a);
  if (a.format == "json") {
    PrintJson(SummaryJson(r, a, files));
  } else {
    PrintText(r, files);
  }
  if (!r.all_within) {
    std::string stages;
    for (const DemoEstimate& e : r.estimates)
      if (!e.within) stages += " " + e.stage + "/" + e.name;
    throw CommandError{kExitFailed, "estimates outside 3 sd of the simulated truth:" + stages};
  }
  return kExitOk;
}

Command MakeDemoCommand() {
  return {"demo",
          "RR-0994 end to end on a simulated cell: joint zeros, camera calibration from rendered images, hand-eye, validation",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<DemoArgs>();
            MarkOutput(sub.add_option("--out", a->out, "Folder for the images (PNG), OBS.json, RESULT.json, CAMERA.json, X.json, "
                                            "DATA.json, zeros.json, validation.json, demo.json"),
                       /*folder=*/true);
            sub.add_option("--target", a->target,
                           "Calibration target of stages 2-4: the report's disk grid, or a 9x6 chessboard seen by a "
                           "640x480 camera with distortion")
                ->check(CLI::IsMember({"disks", "chessboard"}))
                ->capture_default_str();
            sub.add_option("--seed", a->seed, "Random seed (sensor noise)")->capture_default_str();
            sub.add_option("--noise", a->noise, "Sensor noise of the rendered images, sd in grey levels (8-bit)")
                ->capture_default_str();
            sub.add_option("--zeros-noise", a->zeros_noise, "Gaussian noise (px) on the ch. 2 cell's image points")
                ->capture_default_str();
            sub.add_option("--poses", a->poses, "Hand-eye wrist-rotation poses (6..8)")->capture_default_str();
            sub.add_option("--rotation-deg", a->rotation_deg, "Amplitude of the wrist rotations (1..8 deg)")
                ->capture_default_str();
            sub.add_option("--target-distance-mm", a->target_distance,
                           "Camera to target centre at the central hand-eye pose (400..2000 mm)")
                ->capture_default_str();
            sub.add_flag("--no-defect-run", a->no_defect_run,
                         "Skip the ch. 2 run on the cell with non-concurrent axes");
            sub.add_flag("--quiet", a->quiet, "No progress lines on stderr");
            AddFormatOption(sub, &a->format);
            return [a] { return RunDemoCommand(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kDemoRegistered, MakeDemoCommand());

}  // namespace
}  // namespace eyeinhand::cli
