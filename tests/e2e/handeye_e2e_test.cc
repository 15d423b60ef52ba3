// eyeinhand handeye / validate end to end on simulated scenes (RR-0994 §4.2 protocol).
#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/sim/handeye_sim.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

std::string WriteData(const fs::path& dir, const HandEyeSimScene& s, bool with_camera, const char* name = "data.json") {
  const std::string path = (dir / name).string();
  WriteFile(path, HandEyeDataToJson(s.poses, with_camera ? &s.camera : nullptr).dump());
  return path;
}

HandEyeSimScene PoseScene() {
  HandEyeSimOptions o;
  o.num_poses = 10;
  o.camera_rotation_sd_deg = 0.05;
  o.camera_translation_sd = 0.2;
  o.robot_rotation_sd_deg = 0.02;
  o.robot_translation_sd = 0.1;
  return SimulateHandEye(o);
}

TEST(HandEyeCli, JsonResultAndOutFile) {
  const auto dir = TempDir("handeye");
  const HandEyeSimScene s = PoseScene();
  const std::string data = WriteData(dir, s, false);
  const std::string out = (dir / "x.json").string();
  const CliResult r = RunCli("handeye " + data + " --format json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "refine");
  EXPECT_EQ(j["status"], "ok");
  ASSERT_TRUE(j["stddev"].is_object());
  EXPECT_EQ(j["residuals"].size(), 10u);
  const HandEyeFile x = ReadHandEyeFile(out);
  EXPECT_LT(TranslationDistance(x.wrist_from_cam, s.wrist_from_cam), 2.0);
  EXPECT_LT(DegFromRad(RotationDistance(x.wrist_from_cam, s.wrist_from_cam)), 0.2);

  // validate with the result: chain spread small, cross-validation present.
  const CliResult v = RunCli("validate " + data + " --handeye " + out + " --format json");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const auto vj = nlohmann::json::parse(v.out);
  EXPECT_LT(vj["chain"]["max_translation"].get<double>(), 3.0);
  EXPECT_EQ(vj["cross_validation"]["status"], "ok");
  EXPECT_EQ(vj["cross_validation"]["folds"].size(), 2u);
  fs::remove_all(dir);
}

TEST(HandEyeCli, AllMethodsText) {
  const auto dir = TempDir("handeye_all");
  const std::string data = WriteData(dir, PoseScene(), false);
  const CliResult r = RunCli("handeye " + data + " --method all --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* m : {"tsai", "park", "daniilidis", "shah", "refine"}) EXPECT_EQ(j["methods"][m]["status"], "ok") << m;
  // No pure translations in this set: the translations method reports degenerate, the rest work.
  EXPECT_EQ(j["methods"]["translations"]["status"], "degenerate");
  const CliResult t = RunCli("handeye " + data + " --method tsai");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("tsai"), std::string::npos);
  EXPECT_NE(t.out.find("pose1"), std::string::npos);
  fs::remove_all(dir);
}

// DATA.json of 8 wrist-rotation poses with target points (0.3 px) and a camera, robot noise
// robot_sd (degrees and mm); no cam_from_object: the CLI estimates them from the points.
std::string WritePointsData(const fs::path& dir, double robot_sd) {
  HandEyeSimOptions o;
  o.protocol = HandEyeProtocol::kWristRotations;
  o.num_poses = 8;
  o.max_rotation_deg = 6.0;
  o.with_points = true;
  o.pixel_sd = 0.3;
  o.robot_rotation_sd_deg = robot_sd;
  o.robot_translation_sd = robot_sd;
  HandEyeSimScene s = SimulateHandEye(o);
  for (auto& p : s.poses) p.cam_from_object.reset();
  return WriteData(dir, s, true);
}

TEST(HandEyeCli, PointsWithCamera) {
  const auto dir = TempDir("handeye_pts");
  const std::string data = WritePointsData(dir, 0.0);
  const CliResult r = RunCli("handeye " + data + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["refined_on_points"].get<bool>());
  EXPECT_EQ(j["poses_from_points"], 8);
  EXPECT_LT(j["rms_px"].get<double>(), 0.6);
  // The reported covariance is the larger, in every direction, of the noise model's and the
  // per-station sandwich, both written beside it: C - M and C - V positive semi-definite.
  auto matrix = [&](const char* key) {
    Eigen::Matrix<double, 6, 6> m;
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) m(a, b) = j[key][a][b].get<double>();
    return m;
  };
  const Eigen::Matrix<double, 6, 6> c = matrix("covariance"), model = matrix("model_covariance"),
                                    robust = matrix("robust_covariance");
  for (const Eigen::Matrix<double, 6, 6>* other : {&model, &robust}) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(c - *other);
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * c.trace());
  }
  // And no larger: in the model's metric (L^-1 . L^-T, model = L L^T) each direction takes the
  // model's or the sandwich's value, so the excesses over the two have disjoint supports:
  // (C - M)~ (C - V)~ = 0.
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(model);
  ASSERT_EQ(llt.info(), Eigen::Success);
  auto whiten = [&](const Eigen::Matrix<double, 6, 6>& m) -> Eigen::Matrix<double, 6, 6> {
    const Eigen::Matrix<double, 6, 6> half = llt.matrixL().solve(m);
    return llt.matrixL().solve(half.transpose());
  };
  const Eigen::Matrix<double, 6, 6> over_model = whiten(c - model), over_robust = whiten(c - robust);
  EXPECT_LE((over_model * over_robust).norm(), 1e-8 * (1.0 + over_model.norm()) * (1.0 + over_robust.norm()))
      << over_model.norm() << " " << over_robust.norm();
  // X.json with both reads back (validate).
  const std::string x = (dir / "x.json").string();
  ASSERT_EQ(RunCli("handeye " + data + " --out " + x).exit_code, 0);
  const CliResult v = RunCli("validate " + data + " --handeye " + x);
  EXPECT_EQ(v.exit_code, 0) << v.err;
  fs::remove_all(dir);
}

// --robot-rotation-model: per-axis writes the robot rotation sd about each base axis, whose RMS is
// robot_rotation_deg; isotropic writes none; an unknown name is bad input.
TEST(HandEyeCli, RobotRotationModelOption) {
  const auto dir = TempDir("handeye_rot_model");
  const std::string data = WritePointsData(dir, 0.2);
  const CliResult per_axis = RunCli("handeye " + data + " --robot-rotation-model per-axis --format json");
  ASSERT_EQ(per_axis.exit_code, 0) << per_axis.err;
  const auto j = nlohmann::json::parse(per_axis.out);
  ASSERT_TRUE(j["refined_on_points"].get<bool>());
  const nlohmann::json& axes = j["noise"]["robot_rotation_base_axes_deg"];
  ASSERT_EQ(axes.size(), 3u) << j["noise"].dump();
  double ss = 0.0;
  for (const auto& a : axes) ss += a.get<double>() * a.get<double>();
  EXPECT_NEAR(std::sqrt(ss / 3.0), j["noise"]["robot_rotation_deg"].get<double>(),
              1e-9 * j["noise"]["robot_rotation_deg"].get<double>());
  const CliResult iso = RunCli("handeye " + data + " --robot-rotation-model isotropic --format json");
  ASSERT_EQ(iso.exit_code, 0) << iso.err;
  EXPECT_FALSE(nlohmann::json::parse(iso.out)["noise"].contains("robot_rotation_base_axes_deg"));
  const CliResult bad = RunCli("handeye " + data + " --robot-rotation-model sideways");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(bad.out.empty());
  fs::remove_all(dir);
}

TEST(HandEyeCli, DegenerateExitsThree) {
  const auto dir = TempDir("handeye_deg");
  HandEyeSimScene s = PoseScene();
  s.poses.resize(2);
  const std::string data = WriteData(dir, s, false);
  const std::string out = (dir / "x.json").string();
  WriteFile(out, "stale");
  const CliResult r = RunCli("handeye " + data + " --out " + out);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(LineCount(r.err), 1);
  EXPECT_NE(r.err.find("at least 3 poses"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(out), "stale");  // the previous output is kept
  EXPECT_TRUE(r.out.empty()) << r.out;
  fs::remove_all(dir);
}

TEST(HandEyeCli, BadInputExitsTwo) {
  const auto dir = TempDir("handeye_bad");
  const std::string data = (dir / "d.json").string();
  WriteFile(data, R"({"poses": [{"base_from_wrist": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})");
  const CliResult r = RunCli("handeye " + data);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(LineCount(r.err), 1);
  EXPECT_NE(r.err.find("poses[0]"), std::string::npos) << r.err;
  const CliResult m = RunCli("handeye " + data + " --method bogus");
  EXPECT_EQ(m.exit_code, 2);
  const CliResult v = RunCli("validate " + data + " --handeye " + (dir / "missing.json").string());
  EXPECT_EQ(v.exit_code, 2);
  fs::remove_all(dir);
}

// The mutation campaign's DATA.json with one translation set to 1e308: every method and validate
// exit 2 naming the pose, nothing on stdout (tsai printed an infinite translation with exit 0).
TEST(HandEyeCli, HugeTranslationIsBadInput) {
  const auto dir = TempDir("handeye_huge");
  HandEyeSimScene s = PoseScene();
  const std::string good = WriteData(dir, s, false, "good.json");
  ASSERT_EQ(RunCli("handeye " + good + " --method tsai --out " + (dir / "x.json").string()).exit_code, 0);
  s.poses[2].base_from_wrist.translation.y() = 1e308;
  const std::string data = WriteData(dir, s, false);
  for (const char* method : {"tsai", "park", "shah", "refine"}) {
    const CliResult r = RunCli("handeye " + data + " --method " + method);
    EXPECT_EQ(r.exit_code, 2) << method << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << method << ": " << r.out;
    EXPECT_EQ(LineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("1e+308 is beyond the limit"), std::string::npos) << r.err;
  }
  const CliResult v = RunCli("validate " + data + " --handeye " + (dir / "x.json").string());
  EXPECT_EQ(v.exit_code, 2) << v.err;
  EXPECT_TRUE(v.out.empty()) << v.out;
  EXPECT_NE(v.err.find("beyond the limit"), std::string::npos) << v.err;
  fs::remove_all(dir);
}

TEST(HandEyeCli, Help) {
  EXPECT_EQ(RunCli("handeye --help").exit_code, 0);
  EXPECT_EQ(RunCli("validate --help").exit_code, 0);
}

}  // namespace
}  // namespace eyeinhand::e2e
