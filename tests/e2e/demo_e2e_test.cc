// `eyeinhand demo`: the whole report end to end on the simulated cell, run once for the suite (text
// output, --out): every estimate the tool checks lies within 3 of its own predicted standard
// deviations of the simulated truth (the tool's own check, re-done here from demo.json), the text
// summary and the output files agree with it, and a broken stage fails with exit 3 and a message
// naming the stage.
#include <gtest/gtest.h>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "cli_runner.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/observations_json.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

struct Dir : ScopedTempDir {
  Dir() : ScopedTempDir("demo") {}
};

// Numerical floor of the ch. 2 searches (1e-9 rad windows): 1e-6 deg.
constexpr double kNoiseFreeFloorDeg = 1e-6;

// The default run (seed 1, 0.1 px on the ch. 2 cell, 2 grey levels of image noise), once: its JSON
// (demo.json, the same object as --format json), its text summary and its files.
TEST(DemoE2e, DefaultRunWithinPredictedSdTextAndFilesAgree) {
  Dir d;
  const std::string out = (d.dir / "out").string();
  auto path = [&](const std::string& name) { return (fs::path(out) / name).string(); };
  const CliResult r = RunCli("demo --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  // One progress line per stage on stderr.
  for (const char* tag : {"[1/4] joint zeros", "[2/4] camera calibration", "[3/4] hand-eye", "[4/4] validation"})
    EXPECT_NE(r.err.find(tag), std::string::npos) << tag << "\n" << r.err;
  const nlohmann::json j = nlohmann::json::parse(ReadFile(path("demo.json")));
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_TRUE(j.at("all_within").get<bool>());

  std::set<std::string> checked;
  for (const auto& e : j.at("estimates")) {
    if (!e.at("checked").get<bool>()) continue;
    const std::string name = e.at("stage").get<std::string>() + "/" + e.at("name").get<std::string>();
    checked.insert(name);
    const double est = e.at("estimate").get<double>(), truth = e.at("truth").get<double>();
    const double sd = e.at("sd").get<double>();
    ASSERT_TRUE(std::isfinite(est) && std::isfinite(truth) && std::isfinite(sd)) << name;
    // Every stage carries noise by default (pixel noise on the ch. 2 cell, sensor noise in the
    // images): every predicted sd is positive and the error within 3 sd. The rotation rows compare
    // the left perturbation log(R_est R_true^T) with the sd, as the tool does; the tolerance column
    // says the same (3 sd + the numerical floor of the noise-free searches, 1e-6 deg).
    EXPECT_GT(sd, 0.0) << name;
    EXPECT_LE(e.at("tolerance").get<double>(), 3.0 * sd + kNoiseFreeFloorDeg) << name;
    if (e.at("name").get<std::string>().find("wrist_from_cam.r") == 0) continue;  // "within" above
    EXPECT_LE(std::abs(est - truth), e.at("tolerance").get<double>()) << name << ": " << est << " vs " << truth
                                                                       << " sd " << sd;
  }
  for (const char* name : {"zeros/q0_2", "zeros/q0_3", "zeros/q0_4", "zeros/q0_5", "camera/fx", "camera/fy",
                           "camera/cx", "camera/cy", "camera/kd", "handeye/wrist_from_cam.rx",
                           "handeye/wrist_from_cam.ry", "handeye/wrist_from_cam.rz", "handeye/wrist_from_cam.tx",
                           "handeye/wrist_from_cam.ty", "handeye/wrist_from_cam.tz", "validation/chain.rms_translation",
                           "validation/chain.rms_rotation"})
    EXPECT_TRUE(checked.count(name)) << name << " is not checked";

  // The detection and the bias correction worked: all 240 disks are detected, also the 3 of stage 0
  // that lie 6.5-7.7 px from the image border, and the corrected centres are nearer the true
  // projections than the raw centroids.
  const auto& cam = j.at("camera");
  EXPECT_EQ(cam.at("points").get<size_t>(), 240u);
  EXPECT_TRUE(cam.at("missing").empty());
  EXPECT_LT(cam.at("corrected_centre_error_rms_px").get<double>(), cam.at("raw_centre_error_rms_px").get<double>());

  // The text summary on stdout.
  EXPECT_NE(r.out.find("summary: 17 of 17 estimates within 3 sd"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Fx=387"), std::string::npos);

  // Files exist, parse and agree with the summary.
  for (int k = 0; k < 5; ++k) {
    const ImageReadResult img = ReadImage(path("stage" + std::to_string(k) + ".png"));
    ASSERT_TRUE(img.IsUsable()) << img.message;
    EXPECT_EQ(img.image.width, 256);
    EXPECT_EQ(img.image.height, 256);
  }
  for (int i = 1; i <= 8; ++i) EXPECT_TRUE(ReadImage(path("pose" + std::to_string(i) + ".png")).IsUsable()) << i;
  const Observations obs = ReadObservations(path("OBS.json"));
  EXPECT_EQ(obs.NumPoints(), cam.at("points").get<int>());
  EXPECT_EQ(obs.views.size(), 1u);
  const Camera camera = ReadCamera(path("CAMERA.json"));
  EXPECT_NEAR(camera.fx(), cam.at("camera").at("fx").get<double>(), 1e-9);
  const HandEyeFile x = ReadHandEyeFile(path("X.json"));
  for (const auto& e : j.at("estimates"))
    if (e.at("name") == "wrist_from_cam.tz") EXPECT_NEAR(x.wrist_from_cam.translation.z(), e.at("estimate").get<double>(), 1e-6);
  const HandEyeData data = ReadHandEyeData(path("DATA.json"));
  EXPECT_EQ(data.poses.size(), 8u);
  EXPECT_EQ(ReadObservations(path("HANDEYE_OBS.json")).views.size(), 8u);
  for (const char* name : {"RESULT.json", "zeros.json", "validation.json"}) {
    const std::string text = ReadFile(path(name));
    EXPECT_TRUE(nlohmann::json::accept(text)) << name;
  }
}

// The chessboard path through the CLI: 12 board images and their corners in OBS.json; `calibrate`
// on that OBS.json with the demo's model gives the demo's camera (the same solver on the same
// points: to its convergence tolerance, far below 1e-3 sd).
TEST(DemoE2e, ChessboardPathWritesTheBoardImagesAndAnObsJsonThatCalibrateReproduces) {
  Dir d;
  const std::string out = (d.dir / "out").string();
  auto path = [&](const std::string& name) { return (fs::path(out) / name).string(); };
  const CliResult r = RunCli("demo --quiet --target chessboard --no-defect-run --format json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["target"], "chessboard");
  EXPECT_TRUE(summary["all_within"].get<bool>());
  for (int k = 1; k <= 12; ++k) EXPECT_TRUE(fs::exists(path("board" + std::to_string(k) + ".png"))) << k;
  EXPECT_FALSE(fs::exists(path("stage0.png")));
  const Observations obs = ReadObservations(path("OBS.json"));
  ASSERT_EQ(obs.views.size(), 12u);
  for (const View& v : obs.views) EXPECT_EQ(v.points.size(), 54u) << v.name;
  const std::string again = (d.dir / "again.json").string();
  const CliResult c = RunCli("calibrate --model opencv --fix k3 --out " + again + " " + path("OBS.json"));
  ASSERT_EQ(c.exit_code, 0) << c.err << c.out;
  const nlohmann::json a = nlohmann::json::parse(ReadFile(path("RESULT.json")));
  const nlohmann::json b = nlohmann::json::parse(ReadFile(again));
  ASSERT_EQ(a["camera"]["model"], "opencv");
  for (const char* p : {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"}) {
    const double sd = a["stddev"][p].get<double>();
    ASSERT_GT(sd, 0.0) << p;
    EXPECT_NEAR(b["camera"][p].get<double>(), a["camera"][p].get<double>(), 1e-3 * sd) << p;
  }
  // The demo's RESULT.json holds the projection uncertainty grid calibrate writes, at the median
  // distance from the camera to the views' point centroids (computed here from the poses).
  ASSERT_TRUE(a.contains("projection_uncertainty"));
  const nlohmann::json& pa = a["projection_uncertainty"];
  const nlohmann::json& pb = b["projection_uncertainty"];
  std::vector<double> distances;
  for (std::size_t i = 0; i < obs.views.size(); ++i) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const PointObservation& p : obs.views[i].points) centroid += p.object;
    centroid /= static_cast<double>(obs.views[i].points.size());
    const nlohmann::json& m = a["views"][i]["cam_from_object"];
    Eigen::Vector3d in_cam;
    for (int r = 0; r < 3; ++r) {
      in_cam[r] = m[r][3].get<double>();
      for (int c = 0; c < 3; ++c) in_cam[r] += m[r][c].get<double>() * centroid[c];
    }
    distances.push_back(in_cam.norm());
  }
  std::sort(distances.begin(), distances.end());
  EXPECT_NEAR(pa["distance"].get<double>(), 0.5 * (distances[5] + distances[6]), 1e-9 * distances[5]);
  EXPECT_FALSE(pa["at_infinity"].get<bool>());
  ASSERT_EQ(pa["grid"]["cols"], 16);
  ASSERT_EQ(pa["grid"]["sd_px"].size(), pb["grid"]["sd_px"].size());
  double worst = 0.0;
  for (std::size_t k = 0; k < pa["grid"]["sd_px"].size(); ++k) {
    const double sa = pa["grid"]["sd_px"][k].get<double>(), sb = pb["grid"]["sd_px"][k].get<double>();
    worst = std::max(worst, sa);
    // The two fits agree to 1e-3 sd, a relative change of the parameters of 1e-3 sd / value (below
    // 1e-5 here), which moves the sd grid by as little: 1e-6 of it.
    EXPECT_NEAR(sa, sb, 1e-6 * sb) << k;
  }
  EXPECT_EQ(worst, pa["worst_sd_px"].get<double>());
  // Nothing nearly undetermined with k1 k2 p1 p2; the rational model's numerator and denominator
  // are, on these 12 views with a lens of k1 k2 only: RESULT.json names them (k4 among them).
  EXPECT_TRUE(b["nearly_undetermined"].empty());
  EXPECT_EQ(b["remaining_decrease_c2"].get<double>(), 0.0);
  const std::string rational = (d.dir / "rational.json").string();
  ASSERT_EQ(RunCli("calibrate --model opencv-rational --out " + rational + " " + path("OBS.json")).exit_code, 0);
  const nlohmann::json rj = nlohmann::json::parse(ReadFile(rational));
  const std::vector<std::string> flagged = rj["nearly_undetermined"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(flagged.begin(), flagged.end(), "k4"), flagged.end()) << rj["nearly_undetermined"];
  EXPECT_NE(rj["message"].get<std::string>().find("nearly undetermined"), std::string::npos);
  // The corners carry image_cov: --ignore-image-cov gives exactly the fit of the same points with
  // every image_cov removed, and that fit differs from the weighted one.
  nlohmann::json stripped = nlohmann::json::parse(ReadFile(path("OBS.json")));
  int with_cov = 0;
  for (auto& v : stripped["views"])
    for (auto& p : v["points"]) with_cov += p.erase("image_cov") > 0;
  ASSERT_GT(with_cov, 0);
  const std::string stripped_path = (d.dir / "stripped.json").string();
  WriteFile(stripped_path, stripped.dump());
  const std::string ignored = (d.dir / "ignored.json").string(), plain = (d.dir / "plain.json").string();
  ASSERT_EQ(RunCli("calibrate --model opencv --fix k3 --ignore-image-cov --out " + ignored + " " + path("OBS.json")).exit_code, 0);
  ASSERT_EQ(RunCli("calibrate --model opencv --fix k3 --out " + plain + " " + stripped_path).exit_code, 0);
  const nlohmann::json ig = nlohmann::json::parse(ReadFile(ignored)), pl = nlohmann::json::parse(ReadFile(plain));
  EXPECT_EQ(ig["camera"], pl["camera"]);
  EXPECT_NE(ig["camera"], a["camera"]);
}

TEST(DemoE2e, BadOptionsExit2) {
  Dir d;
  EXPECT_EQ(RunCli("demo --poses 3").exit_code, 2);
  EXPECT_EQ(RunCli("demo --noise -1").exit_code, 2);
  const std::string file = (d.dir / "file").string();
  WriteFile(file, "x");
  const CliResult r = RunCli("demo --out " + file);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
}

// A broken stage fails loudly: the target too near for the wrist rotations leaves the image in the
// hand-eye stage; exit 3 naming the stage, the previous output file untouched and no new one.
TEST(DemoE2e, BrokenStageExit3NamesTheStageAndLeavesNoOutput) {
  Dir d;
  const std::string out = (d.dir / "out").string();
  fs::create_directories(out);
  WriteFile((fs::path(out) / "X.json").string(), "stale");
  const CliResult r = RunCli("demo --quiet --no-defect-run --target-distance-mm 400 --rotation-deg 8 --out " + out);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("stage 'handeye'"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile((fs::path(out) / "X.json").string()), "stale");
  EXPECT_FALSE(fs::exists(fs::path(out) / "stage0.png"));
}

}  // namespace
}  // namespace eyeinhand::e2e
