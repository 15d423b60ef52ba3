// End-to-end: eyeinhand robot fk|ik, zeros --simulate, identify.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace eyeinhand::e2e {
namespace {

TEST(RobotE2e, FkAtZeroStandsStraightUp) {
  const CliResult r = RunCli("robot fk --robot aid-v5 --joints-deg 0,0,0,0,0,0 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto t = j["base_from_wrist"]["translation"];
  EXPECT_NEAR(t[0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(t[2].get<double>(), 1350.0, 1e-9);  // L1 + L2 + L3 = 500 + 450 + 400
}

TEST(RobotE2e, IkReturnsEightSolutionsThatMatch) {
  const CliResult r = RunCli("robot ik --robot aid-v5 --pose 100,50,1100,10,0,20 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["solutions"].size(), 8u);
  for (const auto& s : j["solutions"]) {
    EXPECT_LT(s["fk_error_mm"].get<double>(), 1e-8);
    std::string joints;
    for (const auto& x : s["joints_deg"]) joints += (joints.empty() ? "" : ",") + std::to_string(x.get<double>());
    const CliResult fk = RunCli("robot fk --robot aid-v5 --format json --joints-deg " + joints);
    ASSERT_EQ(fk.exit_code, 0);
    const auto t = nlohmann::json::parse(fk.out)["base_from_wrist"]["translation"];
    EXPECT_NEAR(t[0].get<double>(), 100.0, 1e-3);  // joints printed with 6 decimals
    EXPECT_NEAR(t[2].get<double>(), 1100.0, 1e-3);
  }
}

// The Panda preset and the same arm as URDF (tests/data, written from Franka's DH table) at the
// zero configuration: the flange at (88, 0, 926) mm (hand-derived, docs/robot.md).
TEST(RobotE2e, PandaPresetAndUrdfAgree) {
  const CliResult p = RunCli("robot fk --robot franka-panda --joints-deg 0,0,0,0,0,0,0 --format json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const std::string urdf = std::string(EYEINHAND_TEST_DATA_DIR) + "/panda_on_rail.urdf";
  const CliResult u = RunCli("robot fk --robot " + urdf +
                             " --base-link panda_link0 --tip-link panda_link8 --urdf-scale 1000 --format json "
                             "--joints-deg 10,-20,30,-90,40,100,-60 --jacobian");
  ASSERT_EQ(u.exit_code, 0) << u.err;
  const CliResult p2 = RunCli("robot fk --robot franka-panda --format json --joints-deg 10,-20,30,-90,40,100,-60");
  ASSERT_EQ(p2.exit_code, 0) << p2.err;
  const auto t0 = nlohmann::json::parse(p.out)["base_from_wrist"]["translation"];
  EXPECT_NEAR(t0[0].get<double>(), 88.0, 1e-9);
  EXPECT_NEAR(t0[2].get<double>(), 926.0, 1e-9);
  const auto tu = nlohmann::json::parse(u.out)["base_from_wrist"]["translation"];
  const auto tp = nlohmann::json::parse(p2.out)["base_from_wrist"]["translation"];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tu[i].get<double>(), tp[i].get<double>(), 1e-6);
  EXPECT_EQ(nlohmann::json::parse(u.out)["jacobian"][0].size(), 7u);
}

TEST(RobotE2e, BadInputs) {
  auto expect = [](const std::string& args, int code, const std::string& needle) {
    const CliResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, code) << args << "\n" << r.err;
    EXPECT_EQ(LineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  expect("robot fk --robot puma --joints-deg 0,0,0,0,0,0", 2, "unknown robot 'puma'");
  expect("robot fk --joints-deg 1,2,3", 2, "expected 6");
  expect("robot ik --pose 3000,0,0,0,0,0 --format json", 3, "unreachable");
  const auto dir = TempDir("robot");
  const std::string five = (dir / "five.json").string();
  WriteFile(five, R"({"name": "x", "joints": [{"axis": [0,0,1]}, {"axis": [0,0,1]}, {"axis": [0,0,1]}, {"axis": [0,0,1]}, {"axis": [0,0,1]}]})");
  // A 5-joint arm is an arm: 5 readings are expected for it.
  expect("robot fk --robot " + five + " --joints-deg 0,0,0,0,0,0", 2, "expected 5 comma-separated numbers, got 6");
  expect("robot ik --robot franka-panda --pose 300,0,500,180,0,0", 2, "this arm has 7 joints");
  expect("robot fk --robot aid-v5 --base-link a --tip-link b --joints-deg 0,0,0,0,0,0", 2, ".urdf --robot only");
  const std::string urdf = std::string(EYEINHAND_TEST_DATA_DIR) + "/panda_on_rail.urdf";
  expect("robot fk --robot " + urdf + " --joints-deg 0,0,0,0,0,0,0", 2, "--base-link and --tip-link");
  expect("robot fk --robot " + urdf + " --base-link panda_link0 --tip-link nowhere --joints-deg 0,0,0,0,0,0,0", 2,
         "no link 'nowhere' (--tip-link)");
  const std::string broken = (dir / "broken.json").string();
  WriteFile(broken, R"({"name": "x", "joints": [)");
  expect("robot fk --robot " + broken + " --joints-deg 0,0,0,0,0,0", 2, "malformed JSON");
  const std::string zero_axis = (dir / "axis.json").string();
  WriteFile(zero_axis, R"({"dh": "sideways", "rows": []})");
  expect("robot fk --robot " + zero_axis + " --joints-deg 0,0,0,0,0,0", 2, "'dh'");
  expect("zeros --simulate --defects axis9=1", 2, "unknown key 'axis9'");
  expect("zeros --simulate --true-offsets-deg 1,2", 2, "expected 6");
  expect("zeros --simulate --robot " + five, 2, "this arm has 5 joints");
  expect("identify " + (dir / "missing.json").string(), 2, "cannot open");
  std::filesystem::remove_all(dir);
}

TEST(RobotE2e, ZerosRecoversTheTrueZerosNoiseFree) {
  const CliResult r = RunCli("zeros --simulate --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (int i = 1; i <= 4; ++i) EXPECT_LT(std::abs(j["errors_deg"][i].get<double>()), 1e-6) << i;
  EXPECT_GT(j["moves"].get<int>(), 0);
  EXPECT_EQ(j["check_2_5"]["num_solutions"].get<int>(), 8);
}

TEST(RobotE2e, ZerosWithDefectsLeaveAboutAPixel) {
  const CliResult r = RunCli("zeros --simulate --defects report --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["procedures"]["q0_5 (2.2)"]["discrepancy_max_px"].get<double>(), 1e-4);
  const double q23 = j["procedures"]["q0_2,q0_3 (2.3)"]["discrepancy_max_px"].get<double>();
  EXPECT_GT(q23, 0.5);
  EXPECT_LT(q23, 2.0);
}

TEST(RobotE2e, IdentifyOnSimulatedData) {
  const auto dir = TempDir("identify");
  const std::string data = (dir / "id.json").string();
  const CliResult z = RunCli("zeros --simulate --noise 0.2 --seed 5 --write-identify-data " + data + " --format json");
  ASSERT_EQ(z.exit_code, 0) << z.err;
  const CliResult r = RunCli("identify " + data + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto truth = nlohmann::json::parse(ReadFile(data))["truth"]["true_zeros_deg"];
  for (int i = 1; i <= 4; ++i) {
    const auto& z = j["zeros"][i];
    ASSERT_TRUE(z["identified"].get<bool>());
    EXPECT_LT(std::abs(z["value_deg"].get<double>() - truth[i].get<double>()), 3.0 * z["sd_deg"].get<double>())
        << z["name"];
  }
  EXPECT_FALSE(j["zeros"][0]["identified"].get<bool>());
  EXPECT_FALSE(j["zeros"][5]["identified"].get<bool>());
  EXPECT_EQ(j["observability"]["not_identifiable"].size(), 2u);
  // Requiring q0_1 cannot be met: exit 3 naming it and the rank; the previous --out file is kept.
  const std::string out = (dir / "out.json").string();
  WriteFile(out, "stale");
  const CliResult bad = RunCli("identify " + data + " --require q0_1 --out " + out);
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("q0_1"), std::string::npos);
  EXPECT_NE(bad.err.find("rank"), std::string::npos);
  EXPECT_EQ(ReadFile(out), "stale");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand::e2e
