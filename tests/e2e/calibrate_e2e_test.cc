// End-to-end tests of `eyeinhand calibrate` and `eyeinhand pose` through the binary: recovery on
// synthetic noise-free scenes, the output formats, and every bad-input case of docs/cli.md.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"

namespace eyeinhand::e2e {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180.0;

// The report's true camera (RR-0994 §3.2, target/rr0994_setups.h), with a small radial distortion so that kd is recovered too.
Camera TrueRr0994(double kd = 2e-7) { return Camera::Rr0994(400, 500, 121, 141, kd, 256, 256); }

Rigid3 TruePose() {
  return Rigid3::FromRotationVector(Eigen::Vector3d(10, -8, 5) * kDeg, Eigen::Vector3d(5, -3, 900));
}

// The report's target: a 6x8 grid (pitch 40 mm) at 5 positions 50 mm apart along z_o (240 points),
// centred on the object origin.
std::vector<Eigen::Vector3d> GridTarget(int planes = 5, double pitch = 40.0) {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < planes; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 6; ++i) points.emplace_back((i - 2.5) * pitch, (j - 3.5) * pitch, 50.0 * k - 100.0);
  return points;
}

View MakeView(const std::string& name, const Camera& camera, const Rigid3& cam_from_object,
              const std::vector<Eigen::Vector3d>& object_points) {
  View view{name, {}};
  for (const Eigen::Vector3d& x : object_points) {
    Eigen::Vector2d pixel;
    EXPECT_TRUE(camera.Project(cam_from_object * x, &pixel));
    EXPECT_TRUE(pixel.x() > 0 && pixel.x() < camera.width() - 1 && pixel.y() > 0 &&
                pixel.y() < camera.height() - 1)
        << "synthetic point outside the image: " << pixel.transpose();
    view.points.push_back({x, pixel});
  }
  return view;
}

json ObsJson(const Camera& camera, const std::vector<View>& views) {
  Observations obs;
  obs.width = camera.width();
  obs.height = camera.height();
  obs.views = views;
  return ObservationsToJson(obs);
}

// Planar board views (8x6 corners, pitch 30 mm, z = 0) seen from 5 directions.
std::vector<Rigid3> PlanarPoses() {
  return {Rigid3::FromRotationVector(Eigen::Vector3d(20, 0, 0) * kDeg, Eigen::Vector3d(-100, -80, 700)),
          Rigid3::FromRotationVector(Eigen::Vector3d(0, 25, 5) * kDeg, Eigen::Vector3d(-110, -60, 650)),
          Rigid3::FromRotationVector(Eigen::Vector3d(-20, -15, 10) * kDeg, Eigen::Vector3d(-90, -70, 750)),
          Rigid3::FromRotationVector(Eigen::Vector3d(15, -25, -5) * kDeg, Eigen::Vector3d(-80, -90, 700)),
          Rigid3::FromRotationVector(Eigen::Vector3d(-10, 20, 15) * kDeg, Eigen::Vector3d(-100, -75, 800))};
}

std::vector<Eigen::Vector3d> Board() {
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 8; ++i) points.emplace_back(30.0 * i, 30.0 * j, 0.0);
  return points;
}

Camera TrueOpenCv() {
  return Camera::OpenCv({.fx = 820, .fy = 815, .cx = 318, .cy = 242, .k1 = -0.2, .k2 = 0.1,
                         .p1 = 1e-3, .p2 = -5e-4, .width = 640, .height = 480});
}

class CalibrateE2e : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = TempDir("calibrate"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& content) const {
    WriteFile(Path(name), content);
    return Path(name);
  }
  std::string WriteJson(const std::string& name, const json& j) const { return Write(name, j.dump(1)); }

  // The single-view report scene.
  std::string ReportObs(const Camera& camera = TrueRr0994()) const {
    return WriteJson("obs.json", ObsJson(camera, {MakeView("grid", camera, TruePose(), GridTarget())}));
  }

  // Runs a command that must fail: exit `code`, nothing on stdout, exactly one line on stderr that
  // contains every `needle`, and the previous file at --out left byte-identical.
  void ExpectFailure(const std::string& args, int code, const std::vector<std::string>& needles) {
    const std::string out = Path("stale_out.json");
    WriteFile(out, "{\"stale\": true}\n");
    const CliResult r = RunCli(args + " --out " + out);
    EXPECT_EQ(r.exit_code, code) << args << "\nstderr: " << r.err;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(LineCount(r.err), 1) << args << "\nstderr: " << r.err;
    for (const std::string& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
    EXPECT_EQ(ReadFile(out), "{\"stale\": true}\n") << args << ": previous output changed";
    // Same with --format json: still nothing on stdout.
    const CliResult rj = RunCli(args + " --format json");
    EXPECT_EQ(rj.exit_code, code) << args;
    EXPECT_EQ(rj.out, "") << args;
    EXPECT_EQ(LineCount(rj.err), 1) << rj.err;
  }

  fs::path dir_;
};

void ExpectCameraNear(const Camera& got, const Camera& want, double rel, double abs_distortion) {
  ASSERT_EQ(got.model(), want.model());
  ASSERT_EQ(got.NumParams(), want.NumParams());
  for (int i = 0; i < want.NumParams(); ++i) {
    const double tol = i < 4 ? rel * std::abs(want.params()[i]) : abs_distortion;
    EXPECT_NEAR(got.params()[i], want.params()[i], tol) << want.ParamNames()[i];
  }
  EXPECT_EQ(got.width(), want.width());
  EXPECT_EQ(got.height(), want.height());
}

void ExpectPoseNear(const Rigid3& got, const Rigid3& want, double tol) {
  EXPECT_LT(RotationDistance(got, want), tol);
  EXPECT_LT(TranslationDistance(got, want), tol * want.translation.norm());
}

json ParseOutput(const std::string& text) {
  // The whole of stdout must be one JSON value.
  return json::parse(text);
}

// ---------------------------------------------------------------------------------------------
// Success

TEST_F(CalibrateE2e, RecoversTheReportCameraExactly) {
  const Camera truth = TrueRr0994();
  const std::string obs = ReportObs(truth);
  const std::string out = Path("result.json");
  const CliResult r = RunCli("calibrate " + obs + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("parameter"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("kd"), std::string::npos);
  EXPECT_NE(r.out.find("grid"), std::string::npos);
  const json result = json::parse(ReadFile(out));
  const Camera cam = CameraFromJson(JsonField(result["camera"], out));
  // Noise-free: relative 1e-9 on every parameter (kd relative to its true value).
  ExpectCameraNear(cam, truth, 1e-9, 1e-9 * std::abs(truth.params()[4]));
  ASSERT_EQ(result["views"].size(), 1u);
  EXPECT_EQ(result["views"][0]["name"], "grid");
  ExpectPoseNear(PoseFromJson(JsonField(result["views"][0], out)), TruePose(), 1e-9);
  EXPECT_LT(result["rms_px"].get<double>(), 1e-6);
  EXPECT_EQ(result["status"], "ok");
  EXPECT_EQ(result["dof"], 2 * 240 - (5 + 6));
  EXPECT_EQ(result["linear_only"], false);
}

TEST_F(CalibrateE2e, SeveralNonCoplanarViewsShareTheIntrinsics) {
  const Camera truth = TrueRr0994();
  const std::vector<Rigid3> poses = {
      TruePose(),
      Rigid3::FromRotationVector(Eigen::Vector3d(-12, 6, 30) * kDeg, Eigen::Vector3d(-10, 8, 950)),
      Rigid3::FromRotationVector(Eigen::Vector3d(5, 15, -20) * kDeg, Eigen::Vector3d(12, 4, 1000))};
  std::vector<View> views;
  for (std::size_t i = 0; i < poses.size(); ++i) views.push_back(MakeView("", truth, poses[i], GridTarget(2)));
  json obs_json = ObsJson(truth, views);
  for (auto& v : obs_json["views"]) v.erase("name");  // default names view0, view1, ...
  const std::string obs = WriteJson("multi.json", obs_json);
  const CliResult r = RunCli("calibrate " + obs + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = ParseOutput(r.out);
  ExpectCameraNear(CameraFromJson(JsonField(j["camera"], "stdout")), truth, 1e-9, 1e-9 * truth.params()[4]);
  ASSERT_EQ(j["views"].size(), 3u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(j["views"][i]["name"], "view" + std::to_string(i));
    EXPECT_EQ(j["views"][i]["num_points"], 96);
    ExpectPoseNear(PoseFromJson(JsonField(j["views"][i], "stdout")), poses[i], 1e-9);
  }
  EXPECT_EQ(j["dof"], 2 * 288 - (5 + 3 * 6));
}

TEST_F(CalibrateE2e, FormatJsonIsOneObjectWithTheDocumentedFields) {
  const std::string obs = ReportObs();
  const std::string out = Path("result.json");
  const CliResult r = RunCli("calibrate " + obs + " --format json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = ParseOutput(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j, json::parse(ReadFile(out)));  // the same content as RESULT.json
  for (const char* key : {"camera", "stddev", "views", "rms_px", "max_px", "c2", "sigma_px", "dof",
                          "iterations", "status", "message", "fixed", "linear_only"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"model", "fx", "fy", "cx", "cy", "kd", "image_size"}) {
    EXPECT_TRUE(j["camera"].contains(key)) << key;
  }
  for (const char* key : {"fx", "fy", "cx", "cy", "kd"}) {
    ASSERT_TRUE(j["stddev"].contains(key)) << key;
    EXPECT_TRUE(j["stddev"][key].is_number()) << key;
  }
  const json& v = j["views"][0];
  for (const char* key : {"name", "rotation_vector_deg", "translation", "rms_px", "max_px", "stddev",
                          "cam_from_object"}) {
    EXPECT_TRUE(v.contains(key)) << key;
  }
  EXPECT_EQ(v["stddev"]["rotation_vector_deg"].size(), 3u);
  EXPECT_EQ(v["stddev"]["translation"].size(), 3u);
  EXPECT_EQ(j["camera"]["model"], "rr0994");
  EXPECT_EQ(j["camera"]["image_size"], json({256, 256}));
}

TEST_F(CalibrateE2e, PoseWithTheCalibratedCameraRecoversThePoses) {
  const Camera truth = TrueRr0994();
  const std::string obs = ReportObs(truth);
  const std::string result = Path("result.json");
  ASSERT_EQ(RunCli("calibrate " + obs + " --out " + result).exit_code, 0);
  // Three new views of the grid.
  const std::vector<Rigid3> poses = {
      TruePose(),
      Rigid3::FromRotationVector(Eigen::Vector3d(-12, 6, 30) * kDeg, Eigen::Vector3d(-10, 8, 950)),
      Rigid3::FromRotationVector(Eigen::Vector3d(5, 15, -20) * kDeg, Eigen::Vector3d(12, 4, 1000))};
  std::vector<View> views;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    views.push_back(MakeView("p" + std::to_string(i), truth, poses[i], GridTarget(2)));
  }
  const std::string obs2 = WriteJson("obs2.json", ObsJson(truth, views));
  // The whole RESULT.json as --camera, and the camera object alone (CAMERA.json).
  const std::string camera = WriteJson("camera.json", json::parse(ReadFile(result))["camera"]);
  for (const std::string& cam : {result, camera}) {
    const std::string out = Path("pose.json");
    const CliResult r = RunCli("pose --camera " + cam + " " + obs2 + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find("p2"), std::string::npos) << r.out;
    const json j = json::parse(ReadFile(out));
    ASSERT_EQ(j["views"].size(), 3u);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      EXPECT_EQ(j["views"][i]["name"], "p" + std::to_string(i));
      ExpectPoseNear(PoseFromJson(JsonField(j["views"][i], out)), poses[i], 1e-8);
      const Eigen::Matrix4d m = JsonField(j["views"][i]["cam_from_object"], out).Matrix(4, 4);
      EXPECT_LT((m - poses[i].ToMatrix()).norm(), 1e-6 * poses[i].translation.norm());
      EXPECT_EQ(j["views"][i]["stddev"]["translation"].size(), 3u);
      EXPECT_LT(j["views"][i]["rms_px"].get<double>(), 1e-6);
    }
    EXPECT_FALSE(j.contains("rotation_vector_deg"));  // several views: no top-level pose
  }
  // A single view: the pose is also at the top level (for `eyeinhand render --pose`).
  const std::string single = WriteJson("single.json", ObsJson(truth, {views[1]}));
  const CliResult r = RunCli("pose --camera " + camera + " " + single + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = ParseOutput(r.out);
  ExpectPoseNear(PoseFromJson(JsonField(j, "stdout")), poses[1], 1e-8);
  // Linear step only (3.16): exact without noise for a distortion-free camera.
  const Camera pinhole = TrueRr0994(0.0);
  const std::string pin_cam = WriteJson("pin.json", CameraToJson(pinhole));
  const std::string pin_obs =
      WriteJson("pin_obs.json", ObsJson(pinhole, {MakeView("a", pinhole, poses[2], GridTarget(3))}));
  const CliResult lin = RunCli("pose --camera " + pin_cam + " " + pin_obs + " --linear-only --format json");
  ASSERT_EQ(lin.exit_code, 0) << lin.err;
  const json jl = ParseOutput(lin.out);
  EXPECT_EQ(jl["linear_only"], true);
  ExpectPoseNear(PoseFromJson(JsonField(jl, "stdout")), poses[2], 1e-8);
}

TEST_F(CalibrateE2e, LinearOnlyIsExactForADistortionFreeCamera) {
  const Camera truth = TrueRr0994(0.0);
  const std::string obs = ReportObs(truth);
  const CliResult r = RunCli("calibrate " + obs + " --linear-only --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = ParseOutput(r.out);
  EXPECT_EQ(j["linear_only"], true);
  EXPECT_EQ(j["camera"]["kd"], 0.0);
  ExpectCameraNear(CameraFromJson(JsonField(j["camera"], "stdout")), truth, 1e-9, 0.0);
  ExpectPoseNear(PoseFromJson(JsonField(j["views"][0], "stdout")), TruePose(), 1e-9);
}

TEST_F(CalibrateE2e, FixAndEqualFocal) {
  // Fx = Fy in the truth, so --equal-focal recovers it exactly.
  const Camera truth = Camera::Rr0994(450, 450, 121, 141, 2e-7, 256, 256);
  const std::string obs = ReportObs(truth);
  {
    const CliResult r = RunCli("calibrate " + obs + " --equal-focal --format json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = ParseOutput(r.out);
    EXPECT_EQ(j["camera"]["fx"], j["camera"]["fy"]);
    EXPECT_EQ(j["equal_focal"], true);
    ExpectCameraNear(CameraFromJson(JsonField(j["camera"], "stdout")), truth, 1e-9, 1e-16);
  }
  {
    // cx held at its true value, kd held at 0 (the truth has kd != 0: the fit is no longer exact).
    const CliResult r = RunCli("calibrate " + obs + " --fix cx=121 --fix kd --format json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = ParseOutput(r.out);
    EXPECT_EQ(j["camera"]["cx"], 121.0);
    EXPECT_EQ(j["camera"]["kd"], 0.0);
    EXPECT_EQ(j["fixed"], json({{"cx", 121.0}, {"kd", 0.0}}));
    EXPECT_EQ(j["stddev"]["cx"], 0.0);
    EXPECT_EQ(j["stddev"]["kd"], 0.0);
    EXPECT_GT(j["rms_px"].get<double>(), 1e-3);  // kd = 2e-7 ignored: a visible residual
    EXPECT_EQ(j["dof"], 2 * 240 - (3 + 6));
  }
  {
    // Comma-separated list, text output marks the fixed ones.
    const CliResult r = RunCli("calibrate " + obs + " --fix kd,cy=141");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("(fixed)"), std::string::npos) << r.out;
  }
}

TEST_F(CalibrateE2e, OpenCvModelOnPlanarViews) {
  const Camera truth = TrueOpenCv();
  std::vector<View> views;
  const auto poses = PlanarPoses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    views.push_back(MakeView("board" + std::to_string(i), truth, poses[i], Board()));
  }
  const std::string obs = WriteJson("planar.json", ObsJson(truth, views));
  const CliResult r = RunCli("calibrate " + obs + " --model opencv --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = ParseOutput(r.out);
  EXPECT_EQ(j["camera"]["model"], "opencv");
  for (const char* key : {"k1", "k2", "p1", "p2", "k3"}) {
    EXPECT_TRUE(j["camera"].contains(key)) << key;
    EXPECT_TRUE(j["stddev"].contains(key)) << key;
  }
  // Noise-free: exact up to the conditioning of k1..k3 on a 48-point board.
  ExpectCameraNear(CameraFromJson(JsonField(j["camera"], "stdout")), truth, 1e-8, 1e-7);
  ASSERT_EQ(j["views"].size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ExpectPoseNear(PoseFromJson(JsonField(j["views"][i], "stdout")), poses[i], 1e-8);
  }
  // --fix k3 holds k3 at 0.
  const CliResult rf = RunCli("calibrate " + obs + " --model opencv --fix k3 --format json");
  ASSERT_EQ(rf.exit_code, 0) << rf.err;
  EXPECT_EQ(ParseOutput(rf.out)["camera"]["k3"], 0.0);
  // Pose of planar views with the calibrated opencv camera.
  const std::string result = WriteJson("planar_result.json", j);
  const CliResult rp = RunCli("pose --camera " + result + " " + obs + " --format json");
  ASSERT_EQ(rp.exit_code, 0) << rp.err;
  const json jp = ParseOutput(rp.out);
  ASSERT_EQ(jp["views"].size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ExpectPoseNear(PoseFromJson(JsonField(jp["views"][i], "stdout")), poses[i], 1e-8);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, one line naming the file and the field or condition.

TEST_F(CalibrateE2e, UnreadableAndMalformedFiles) {
  const std::string missing = Path("missing.json");
  ExpectFailure("calibrate " + missing, 2, {missing + ": cannot open"});
  ExpectFailure("calibrate " + dir_.string(), 2, {dir_.string() + ": cannot open"});
  const std::string bad = Write("bad.json", "{\"image_size\": [256, 256],\n \"views\": [}\n");
  ExpectFailure("calibrate " + bad, 2, {bad + ": malformed JSON at line 2, column 12"});
  const std::string empty = Write("empty.json", "");
  ExpectFailure("calibrate " + empty, 2, {empty + ": malformed JSON at line 1"});
}

TEST_F(CalibrateE2e, MissingFieldsAndWrongTypes) {
  const json good = ObsJson(TrueRr0994(), {MakeView("grid", TrueRr0994(), TruePose(), GridTarget())});
  struct Case {
    std::function<void(json&)> edit;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("image_size"); }, "top level: missing 'image_size'"},
      {[](json& j) { j.erase("views"); }, "top level: missing 'views'"},
      {[](json& j) { j["views"][0].erase("points"); }, "field 'views[0]': missing 'points'"},
      {[](json& j) { j["views"][0]["points"][7].erase("object"); }, "field 'views[0].points[7]': missing 'object'"},
      {[](json& j) { j["views"][0]["points"][9].erase("image"); }, "field 'views[0].points[9]': missing 'image'"},
      {[](json& j) { j["views"][0]["points"][7]["image"] = {"12", 3}; },
       "field 'views[0].points[7].image': expected 2 finite numbers"},
      {[](json& j) { j["views"][0]["points"][7]["object"] = {1, 2}; },
       "field 'views[0].points[7].object': expected 3 finite numbers"},
      {[](json& j) { j["views"] = "grid"; }, "field 'views': expected an array"},
      {[](json& j) { j["views"] = json::array(); }, "field 'views': no views"},
      {[](json& j) { j["image_size"] = {0, 256}; }, "field 'image_size': expected 2 positive integers"},
      {[](json& j) { j["image_size"] = {256, -256}; }, "field 'image_size': expected 2 positive integers"},
      {[](json& j) { j["views"][0]["points"][3]["image"] = {300.0, 20.0}; },
       "field 'views[0].points[3].image': (300, 20) is outside the 256x256 image"},
      {[](json& j) { j["views"].push_back(j["views"][0]); }, "field 'views[1].name': duplicate view name 'grid'"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    json j = good;
    cases[i].edit(j);
    const std::string obs = WriteJson("case" + std::to_string(i) + ".json", j);
    ExpectFailure("calibrate " + obs, 2, {obs + ": " + cases[i].needle});
  }
}

TEST_F(CalibrateE2e, NonFiniteNumbers) {
  json j = ObsJson(TrueRr0994(), {MakeView("grid", TrueRr0994(), TruePose(), GridTarget())});
  j["views"][0]["points"][11]["object"][1] = 98765.25;
  const std::string text = j.dump(1);
  for (const char* literal : {"1e400", "-1e999", "NaN", "Infinity"}) {
    std::string bad = text;
    bad.replace(bad.find("98765.25"), 8, literal);
    const std::string obs = Write("nonfinite.json", bad);
    if (literal[0] == 'N' || literal[0] == 'I') {
      ExpectFailure("calibrate " + obs, 2, {obs + ": malformed JSON at line "});
    } else {
      ExpectFailure("calibrate " + obs, 2,
                    {obs + ": field 'views[0].points[11].object[1]': number " + std::string(literal) +
                     " is out of range"});
    }
  }
  std::string quoted = text;
  quoted.replace(quoted.find("98765.25"), 8, "\"98765.25\"");
  const std::string obs = Write("string.json", quoted);
  ExpectFailure("calibrate " + obs, 2, {obs + ": field 'views[0].points[11].object': expected 3 finite numbers"});
}

TEST_F(CalibrateE2e, AViewWithTooFewPointsAmongFullViews) {
  const Camera truth = TrueOpenCv();
  std::vector<View> views;
  const auto poses = PlanarPoses();
  for (std::size_t i = 0; i < poses.size(); ++i) views.push_back(MakeView("board" + std::to_string(i), truth, poses[i], Board()));
  views[3].points.resize(5);  // 5 points among views of 48
  const std::string obs = WriteJson("few.json", ObsJson(truth, views));
  ExpectFailure("calibrate " + obs + " --model opencv", 2,
                {obs + ": field 'views[3].points': view 'board3' has 5 points, at least 6 are needed"});
  ExpectFailure("pose --camera " + WriteJson("cam.json", CameraToJson(truth)) + " " + obs, 2,
                {obs + ": field 'views[3].points'", "board3"});
}

TEST_F(CalibrateE2e, BadOptions) {
  const std::string obs = ReportObs();
  ExpectFailure("calibrate " + obs + " --fix foo", 2, {"--fix foo: unknown parameter 'foo' for model rr0994"});
  ExpectFailure("calibrate " + obs + " --model opencv --fix kd", 2, {"unknown parameter 'kd' for model opencv"});
  ExpectFailure("calibrate " + obs + " --fix cx=abc", 2, {"--fix cx=abc: 'abc' is not a finite number"});
  ExpectFailure("calibrate " + obs + " --fix cx=1,cx=2", 2, {"'cx' given twice"});
  ExpectFailure("calibrate " + obs + " --model opencv --linear-only", 2, {"--linear-only: only for --model rr0994"});
  ExpectFailure("calibrate " + obs + " --linear-only --fix cx=3", 2, {"--fix cx: cannot be combined with --linear-only"});
  // Usage errors from the option parser are bad input too.
  const CliResult r = RunCli("calibrate " + obs + " --model pinhole");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(CalibrateE2e, RefusesToOverwriteTheInput) {
  const std::string obs = ReportObs();
  const std::string before = ReadFile(obs);
  const CliResult r = RunCli("calibrate " + obs + " --out " + obs);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(LineCount(r.err), 1);
  EXPECT_NE(r.err.find("is the input file"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(obs), before);
  // Through another spelling of the same path.
  const CliResult r2 = RunCli("calibrate " + obs + " --out " + dir_.string() + "/./obs.json");
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_EQ(ReadFile(obs), before);
  const std::string cam = WriteJson("cam.json", CameraToJson(TrueRr0994()));
  const std::string cam_before = ReadFile(cam);
  const CliResult r3 = RunCli("pose --camera " + cam + " " + obs + " --out " + cam);
  EXPECT_EQ(r3.exit_code, 2);
  EXPECT_EQ(ReadFile(cam), cam_before);
}

TEST_F(CalibrateE2e, UnwritableOutput) {
  const std::string obs = ReportObs();
  const std::string missing_dir = Path("no/such/dir/result.json");
  CliResult r = RunCli("calibrate " + obs + " --out " + missing_dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(missing_dir + ": folder '" + Path("no/such/dir") + "' does not exist"), std::string::npos)
      << r.err;
  // --out naming an (empty) folder: an error, and the folder is not deleted.
  const fs::path folder = dir_ / "folder";
  fs::create_directories(folder);
  r = RunCli("calibrate " + obs + " --out " + folder.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::is_directory(folder));
  // No temporary file left beside the target.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().filename().string().rfind(".", 0) == 0;
  EXPECT_EQ(files, 0);
}

TEST_F(CalibrateE2e, BadCameraFile) {
  const std::string obs = ReportObs();
  json cam = CameraToJson(TrueRr0994());
  cam.erase("fx");
  const std::string no_fx = WriteJson("nofx.json", cam);
  ExpectFailure("pose --camera " + no_fx + " " + obs, 2, {no_fx + ": top level: missing 'fx'"});
  const std::string wrapped = WriteJson("wrapped.json", json({{"camera", cam}}));
  ExpectFailure("pose --camera " + wrapped + " " + obs, 2, {wrapped + ": field 'camera': missing 'fx'"});
  ExpectFailure("pose --camera " + Path("nocam.json") + " " + obs, 2, {Path("nocam.json") + ": cannot open"});
  // Image sizes differ.
  const std::string other = WriteJson("other.json", CameraToJson(Camera::Rr0994(400, 500, 121, 141, 0, 320, 240)));
  ExpectFailure("pose --camera " + other + " " + obs, 2, {obs + ": field 'image_size'", "differs from the camera's"});
}

// ---------------------------------------------------------------------------------------------
// Degenerate data: exit 3, one line saying which.

TEST_F(CalibrateE2e, CoplanarPointsToTheLinear3dMethod) {
  const Camera truth = TrueRr0994(0.0);
  const std::string obs = WriteJson("flat.json", ObsJson(truth, {MakeView("flat", truth, TruePose(), GridTarget(1))}));
  ExpectFailure("calibrate " + obs + " --linear-only", 3, {obs, "'flat'", "coplanar"});
}

TEST_F(CalibrateE2e, CollinearPoints) {
  const Camera truth = TrueRr0994(0.0);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 12; ++i) line.emplace_back(10.0 * i - 60.0, 5.0 * i - 30.0, 2.0 * i - 12.0);
  const std::string obs = WriteJson("line.json", ObsJson(truth, {MakeView("line", truth, TruePose(), line)}));
  ExpectFailure("calibrate " + obs, 3, {obs, "'line'", "collinear"});
  ExpectFailure("calibrate " + obs + " --linear-only", 3, {obs, "collinear"});
  const std::string cam = WriteJson("cam.json", CameraToJson(truth));
  ExpectFailure("pose --camera " + cam + " " + obs, 3, {obs, "'line'", "collinear"});
}

TEST_F(CalibrateE2e, PointsBehindTheCamera) {
  // Mirror some points through the camera centre: x_in_cam -> -x_in_cam projects to the same pixel
  // with a pinhole, so the projective equations still hold exactly but those points lie behind.
  const Camera truth = TrueRr0994(0.0);
  View view = MakeView("mirror", truth, TruePose(), GridTarget());
  const Rigid3 object_from_cam = TruePose().Inverse();
  for (std::size_t i = 0; i < view.points.size(); i += 2) {
    view.points[i].object = object_from_cam * (-(TruePose() * view.points[i].object));
  }
  const std::string obs = WriteJson("behind.json", ObsJson(truth, {view}));
  const std::string cam = WriteJson("cam.json", CameraToJson(truth));
  for (const std::string& args : {"calibrate " + obs, "calibrate " + obs + " --linear-only",
                                  "pose --camera " + cam + " " + obs,
                                  "pose --camera " + cam + " " + obs + " --linear-only"}) {
    SCOPED_TRACE(args);
    ExpectFailure(args, 3, {obs, "behind"});
  }
}

}  // namespace
}  // namespace eyeinhand::e2e
