// render -> detect round trip through the CLI, and bad images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

struct Files {
  fs::path dir = TempDir("image");
  std::string Path(const std::string& name) const { return (dir / name).string(); }
  ~Files() { fs::remove_all(dir); }
};

void WriteReportInputs(const Files& f) {
  WriteFile(f.Path("cam.json"),
            R"({"model": "rr0994", "fx": 400, "fy": 500, "cx": 121, "cy": 141, "kd": 0, "image_size": [256, 256]})");
  WriteFile(f.Path("pose.json"), R"({"rotation_vector_deg": [14.912, 16.920, 31.362], "translation": [-100, -120, 500]})");
  WriteFile(f.Path("target.json"),
            R"({"rows": 6, "cols": 8, "pitch": 32, "radius": 8, "origin": [0, 0], "stage_z": [0, 50, 100, 150, 200], "units": "mm"})");
}

// Renders the report's 5 stage images, detects them into one view and checks every detected point
// against the truth files: right object point, within 0.05 px of the projected centre (raw), and
// within 0.01 px after the bias correction with the true camera.
TEST(ImageE2e, RenderDetectRoundTrip) {
  Files f;
  WriteReportInputs(f);
  std::string images, stages;
  for (int s = 0; s < 5; ++s) {
    const std::string img = f.Path("s" + std::to_string(s) + ".png");
    const CliResult r = RunCli("render --camera " + f.Path("cam.json") + " --pose " + f.Path("pose.json") +
                               " --target " + f.Path("target.json") + " --stage " + std::to_string(s) + " --out " +
                               img + " --format json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["truth"], img + ".truth.json");
    ASSERT_TRUE(fs::exists(img + ".truth.json"));
    images += " " + img;
    stages += (s ? "," : "") + std::to_string(s);
  }
  for (bool correct : {false, true}) {
    const std::string obs = f.Path(correct ? "obs_c.json" : "obs.json");
    const CliResult r = RunCli("detect" + images + " --stages " + stages + " --merge report --target " +
                               f.Path("target.json") + " --out " + obs + " --format json" +
                               (correct ? " --correct-bias --camera " + f.Path("cam.json") : ""));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto out = nlohmann::json::parse(r.out);
    ASSERT_EQ(out["images"].size(), 5u);
    const auto o = nlohmann::json::parse(ReadFile(obs));
    ASSERT_EQ(o["views"].size(), 1u);
    // Truth lookup by object point.
    std::map<std::tuple<long, long, long>, std::pair<double, double>> truth;
    for (int s = 0; s < 5; ++s) {
      const auto t = nlohmann::json::parse(ReadFile(f.Path("s" + std::to_string(s) + ".png.truth.json")));
      for (const auto& d : t["disks"])
        if (d["in_front"].get<bool>())
          truth[{std::lround(d["object"][0].get<double>()), std::lround(d["object"][1].get<double>()),
                 std::lround(d["object"][2].get<double>())}] = {d["centre"][0], d["centre"][1]};
    }
    double s2 = 0;
    const auto& pts = o["views"][0]["points"];
    EXPECT_GE(pts.size(), 230u);  // 240 minus the disks outside or at the border at stages 0, 1
    for (const auto& p : pts) {
      const auto key = std::make_tuple(std::lround(p["object"][0].get<double>()), std::lround(p["object"][1].get<double>()),
                                       std::lround(p["object"][2].get<double>()));
      ASSERT_TRUE(truth.count(key));
      const auto [u, v] = truth[key];
      s2 += std::pow(p["image"][0].get<double>() - u, 2) + std::pow(p["image"][1].get<double>() - v, 2);
    }
    const double rms = std::sqrt(s2 / pts.size());
    EXPECT_LE(rms, correct ? 0.01 : 0.05) << (correct ? "corrected" : "raw");
  }
}

TEST(ImageE2e, TextOutputAndMissingDisks) {
  Files f;
  WriteReportInputs(f);
  ASSERT_EQ(RunCli("render --camera " + f.Path("cam.json") + " --pose " + f.Path("pose.json") + " --out " +
                   f.Path("s0.pgm") + " --truth " + f.Path("t.json") + " --noise 2 --seed 3")
                .exit_code,
            0);
  ASSERT_TRUE(fs::exists(f.Path("t.json")));
  const CliResult r = RunCli("detect " + f.Path("s0.pgm") + " --out " + f.Path("obs.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("missing (row, col):"), std::string::npos) << r.out;
}

TEST(ImageE2e, BadInputs) {
  Files f;
  WriteReportInputs(f);
  // Not an image, truncated PNG, missing file: exit 2, one line naming the file; the previous
  // output is kept byte-identical.
  WriteFile(f.Path("obs.json"), "stale");
  WriteFile(f.Path("bad.png"), "hello");
  CliResult r = RunCli("detect " + f.Path("bad.png") + " --out " + f.Path("obs.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(LineCount(r.err), 1);
  EXPECT_NE(r.err.find("bad.png: not a JPEG, TIFF, PNG, BMP, PGM or PPM file"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(f.Path("obs.json")), "stale");
  ASSERT_EQ(RunCli("render --camera " + f.Path("cam.json") + " --pose " + f.Path("pose.json") + " --stage 3 --out " +
                   f.Path("ok.png"))
                .exit_code,
            0);
  const std::string png = ReadFile(f.Path("ok.png"));
  WriteFile(f.Path("cut.png"), png.substr(0, png.size() / 2));
  r = RunCli("detect " + f.Path("cut.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.png: cannot decode PNG"), std::string::npos) << r.err;
  r = RunCli("detect " + f.Path("none.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.png: cannot open file"), std::string::npos) << r.err;
  // A blank image: no grid, exit 3.
  WriteFile(f.Path("blank.pgm"), "P5\n64 64\n255\n" + std::string(64 * 64, '\xc8'));
  r = RunCli("detect " + f.Path("blank.pgm"));
  EXPECT_EQ(r.exit_code, 3);
  // Bad TARGET.json field.
  WriteFile(f.Path("t.json"), R"({"rows": 6, "cols": 8, "pitch": 10, "radius": 8})");
  r = RunCli("render --camera " + f.Path("cam.json") + " --pose " + f.Path("pose.json") + " --target " +
             f.Path("t.json") + " --out " + f.Path("x.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("field 'radius'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.Path("x.png")));
  // Unknown output extension.
  r = RunCli("render --camera " + f.Path("cam.json") + " --pose " + f.Path("pose.json") + " --out " + f.Path("x.jpg"));
  EXPECT_EQ(r.exit_code, 2);
  // Stage count mismatch.
  r = RunCli("detect " + f.Path("ok.png") + " --stages 0,1");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace eyeinhand::e2e
