// calibrate's projection uncertainty grid (RESULT.json "projection_uncertainty", the text line,
// the report's heat map) and `eyeinhand diff` on the command line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <string>

#include "board_views.h"
#include "cli_runner.h"
#include "eyeinhand/calib/projection_diff.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/observations_json.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const Camera kTruth(CameraModelId::kOpenCv, 640, 480, {520, 522, 318, 243, -0.25, 0.1, 0, 0, 0, 0});

// Six views of the board about 500 mm away, 0.3 px Gaussian noise.
Observations PlanarViews(unsigned seed) { return BoardViews(kTruth, 6, 500.0, 25.0, 0.3, 180.0, seed); }

TEST(UncertaintyCli, CalibrateWritesTheProjectionUncertaintyGridAndReportPlotsIt) {
  const fs::path dir = TempDir("uncertainty");
  const std::string obs = (dir / "obs.json").string(), result = (dir / "result.json").string();
  WriteFile(obs, ObservationsToJson(PlanarViews(3)).dump() + "\n");
  const CliResult r = RunCli("calibrate --model opencv --fix k3,p1,p2 " + obs + " --out " + result);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(ReadFile(result));
  ASSERT_TRUE(j.contains("projection_uncertainty"));
  const json& pu = j["projection_uncertainty"];
  EXPECT_FALSE(pu["at_infinity"].get<bool>());
  // The median view distance: the boards' centres are about 500 mm away.
  EXPECT_NEAR(pu["distance"].get<double>(), 500.0, 30.0);
  EXPECT_EQ(pu["grid"]["cols"], 16);
  EXPECT_EQ(pu["grid"]["rows"], 12);
  const json& sd = pu["grid"]["sd_px"];
  ASSERT_EQ(sd.size(), 192u);
  ASSERT_EQ(pu["grid"]["pixels"].size(), 192u);
  EXPECT_EQ(pu["grid"]["pixels"][191], json::array({639.0, 479.0}));
  std::vector<double> values;
  for (const json& v : sd) values.push_back(v.get<double>());
  std::sort(values.begin(), values.end());
  EXPECT_DOUBLE_EQ(pu["worst_sd_px"].get<double>(), values.back());
  EXPECT_DOUBLE_EQ(pu["median_sd_px"].get<double>(), 0.5 * (values[95] + values[96]));
  // Where the boards were the projection is known to a fraction of the 0.3 px noise; the corners,
  // which no board reached, are known worse.
  EXPECT_GT(values.front(), 0.0);
  EXPECT_LT(values.front(), 0.3);
  EXPECT_GT(values.back(), 2 * values.front());
  // The text line carries the same median and worst values.
  char line[200];
  std::snprintf(line, sizeof line, "median %.3g px, worst %.3g px", pu["median_sd_px"].get<double>(),
                pu["worst_sd_px"].get<double>());
  EXPECT_NE(r.out.find("projection sd (intrinsics and poses, 16 x 12 grid, points at "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(line), std::string::npos) << r.out;

  // At infinity: a direction per pixel (no translation share).
  const CliResult inf = RunCli("calibrate --model opencv --fix k3,p1,p2 " + obs + " --uncertainty-distance inf --format json");
  ASSERT_EQ(inf.exit_code, 0) << inf.err;
  const json ji = json::parse(inf.out);
  EXPECT_TRUE(ji["projection_uncertainty"]["at_infinity"].get<bool>());
  EXPECT_TRUE(ji["projection_uncertainty"]["distance"].is_null());
  EXPECT_NE(ji["projection_uncertainty"]["worst_sd_px"], pu["worst_sd_px"]);

  // Bad distance: exit 2, one line, no file.
  const std::string never = (dir / "never.json").string();
  for (const std::string bad : {"-3", "0", "abc", "nan"}) {
    const CliResult b = RunCli("calibrate --model opencv " + obs + " --uncertainty-distance " + bad + " --out " + never);
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_EQ(LineCount(b.err), 1) << b.err;
    EXPECT_NE(b.err.find("--uncertainty-distance"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(never));
  }

  // The report reads the key strictly and draws one cell per grid pixel.
  const std::string html = (dir / "report.html").string();
  const CliResult rep = RunCli("report " + result + " --out " + html);
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string page = ReadFile(html);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(page, m, std::regex("data-plot=\"projection-uncertainty\" data-marks=\"([0-9]+)\"")));
  EXPECT_EQ(m[1], "192");
  // An unknown key inside it is refused, naming it.
  json tampered = j;
  tampered["projection_uncertainty"]["grid"]["sd"] = 1;
  const std::string bad_result = (dir / "tampered.json").string();
  WriteFile(bad_result, tampered.dump());
  const CliResult rb = RunCli("report " + bad_result + " --out " + (dir / "bad.html").string());
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.err.find("'sd'"), std::string::npos) << rb.err;
  EXPECT_FALSE(fs::exists(dir / "bad.html"));
  fs::remove_all(dir);
}

// calibrate --compare-models: one row per model; the row of the model that made the data has
// sigma near the 0.3 px noise, the same figures as calibrating with that model alone (its
// projection sd the median of calibrate's grid), and a cross-validation RMS above its RMS; the
// report's one-coefficient model underfits (the truth has k2): larger sigma.
TEST(UncertaintyCli, CompareModelsPrintsEachModelsFitCrossValidationAndProjectionSd) {
  const fs::path dir = TempDir("compare");
  const std::string obs = (dir / "obs.json").string();
  WriteFile(obs, ObservationsToJson(PlanarViews(21)).dump() + "\n");
  const CliResult r = RunCli("calibrate " + obs + " --compare-models opencv,rr0994 --fix k3,p1,p2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::regex row("\n(opencv|rr0994) +([0-9]+) +([0-9]+) +([0-9.e+-]+) +([0-9.e+-]+) +([0-9.e+-]+) +([0-9.e+-]+) +ok");
  std::map<std::string, std::vector<double>> rows;
  for (std::sregex_iterator it(r.out.begin(), r.out.end(), row), end; it != end; ++it) {
    std::vector<double> v;
    for (int k = 2; k <= 7; ++k) v.push_back(std::stod((*it)[k]));
    rows[(*it)[1]] = v;
  }
  ASSERT_EQ(rows.size(), 2u) << r.out;
  const std::vector<double>& cv = rows["opencv"];  // free, dof, rms, sigma, cv_rms, proj_sd
  EXPECT_EQ(cv[0], 6);
  EXPECT_EQ(cv[1], 2 * 6 * 108 - 6 - 36);
  // sigma within 4 standard errors of the noise (1 / sqrt(2 dof) = 1.8 %).
  EXPECT_NEAR(cv[3], 0.3, 4 * 0.3 / std::sqrt(2 * cv[1]));
  EXPECT_GT(cv[4], cv[2]);
  EXPECT_GT(rows["rr0994"][3], cv[3]);
  const json alone = json::parse(RunCli("calibrate " + obs + " --model opencv --fix k3,p1,p2 --format json").out);
  EXPECT_NEAR(cv[2], alone["rms_px"].get<double>(), 1e-5 * cv[2]);
  EXPECT_NEAR(cv[5], alone["projection_uncertainty"]["median_sd_px"].get<double>(), 1e-3 * cv[5]);
  fs::remove_all(dir);
}

TEST(DiffCli, ProjectionDifferenceOfTwoCamerasAndOfTwoCalibrations) {
  const fs::path dir = TempDir("diff");
  std::vector<double> p = kTruth.params();
  p[4] += 0.01;  // k1
  const Camera changed(CameraModelId::kOpenCv, 640, 480, p);
  const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string();
  WriteFile(a, CameraToJson(kTruth).dump() + "\n");
  WriteFile(b, CameraToJson(changed).dump() + "\n");

  // The JSON grid is the library's comparison.
  const std::string out = (dir / "diff.json").string();
  const CliResult r = RunCli("diff " + a + " " + b + " --cols 20 --no-fit --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ProjectionDiffOptions options;
  options.cols = 20;
  options.fit_rotation = false;
  const ProjectionDiff expected = CompareProjections(kTruth, changed, options);
  ASSERT_TRUE(expected.IsUsable());
  const json j = json::parse(ReadFile(out));
  EXPECT_EQ(j["grid"]["cols"], 20);
  EXPECT_EQ(j["grid"]["rows"], 15);
  ASSERT_EQ(j["grid"]["diff_px"].size(), expected.diff_px.size());
  for (std::size_t k = 0; k < expected.diff_px.size(); ++k)
    EXPECT_DOUBLE_EQ(j["grid"]["diff_px"][k].get<double>(), expected.diff_px[k]);
  EXPECT_DOUBLE_EQ(j["rms_px"].get<double>(), expected.rms_px);
  EXPECT_EQ(j["rotation_deg"], 0.0);
  char line[200];
  std::snprintf(line, sizeof line, "difference: rms %.6g px, median %.6g px, worst %.6g px", expected.rms_px,
                expected.median_px, expected.worst_px);
  EXPECT_NE(r.out.find(line), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no rotation fitted"), std::string::npos) << r.out;

  // Two calibrations of one camera from new noise (RESULT.json files): after the rotation, their
  // difference is of the size that the projection uncertainty at infinity (the rotation-only diff
  // compares rays) predicts: per pixel the difference of two independent errors, covariance about
  // 2 Sigma, whose median length is about 1.18 sqrt(2) sd = 1.7 sd for an isotropic Sigma. The
  // field has few degrees of freedom (the intrinsics' errors), so its median is itself uncertain:
  // checked within a factor 3 either way.
  const std::string obs1 = (dir / "obs1.json").string(), obs2 = (dir / "obs2.json").string();
  const std::string r1 = (dir / "r1.json").string(), r2 = (dir / "r2.json").string();
  WriteFile(obs1, ObservationsToJson(PlanarViews(11)).dump() + "\n");
  WriteFile(obs2, ObservationsToJson(PlanarViews(12)).dump() + "\n");
  const std::string inf = " --model opencv --fix k3,p1,p2 --uncertainty-distance inf --out ";
  ASSERT_EQ(RunCli("calibrate " + obs1 + inf + r1).exit_code, 0);
  ASSERT_EQ(RunCli("calibrate " + obs2 + inf + r2).exit_code, 0);
  const CliResult two = RunCli("diff " + r1 + " " + r2 + " --format json");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const json jt = json::parse(two.out);
  const double sd1 = json::parse(ReadFile(r1))["projection_uncertainty"]["median_sd_px"].get<double>();
  const double sd2 = json::parse(ReadFile(r2))["projection_uncertainty"]["median_sd_px"].get<double>();
  const double expected_median = 1.7 * 0.5 * (sd1 + sd2);
  EXPECT_GT(jt["rotation_deg"].get<double>(), 0.0);
  EXPECT_LT(jt["median_px"].get<double>(), 3 * expected_median);
  EXPECT_GT(jt["median_px"].get<double>(), expected_median / 3);
  const json unfitted = json::parse(RunCli("diff " + r1 + " " + r2 + " --no-fit --format json").out);
  EXPECT_LT(jt["rms_px"].get<double>(), unfitted["rms_px"].get<double>());
  EXPECT_NE(RunCli("diff " + r1 + " " + r2).out.find("fitted rotation b_from_a: "), std::string::npos);

  // Bad input: another image size, a bad grid, an unreadable file, --out onto an input.
  const std::string other = (dir / "other.json").string();
  WriteFile(other, CameraToJson(Camera(CameraModelId::kOpenCv, 800, 600, kTruth.params())).dump());
  const std::string never = (dir / "never.json").string();
  for (const std::string& args :
       {"diff " + a + " " + other + " --out " + never, "diff " + a + " " + b + " --cols 1 --out " + never,
        "diff " + a + " " + (dir / "missing.json").string() + " --out " + never, "diff " + a + " " + b + " --out " + a}) {
    const CliResult bad = RunCli(args);
    EXPECT_EQ(bad.exit_code, 2) << args;
    EXPECT_EQ(LineCount(bad.err), 1) << bad.err;
    EXPECT_FALSE(fs::exists(never));
  }
  EXPECT_EQ(ReadFile(a), CameraToJson(kTruth).dump() + "\n");
  EXPECT_NE(RunCli("diff " + a + " " + other).err.find("different image sizes"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
  else std::printf("kept %s\n", dir.c_str());
}

}  // namespace
}  // namespace eyeinhand::e2e
