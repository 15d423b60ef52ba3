// `eyeinhand report` and `demo --out DIR` (DIR/report.html) on the files the tool writes: every
// result kind gives its plots, the tables hold the JSON's numbers exactly, the Monte-Carlo
// histograms hold every trial, and bad input is one line with exit 2 and no page.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli_runner.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

struct Dir : ScopedTempDir {
  Dir() : ScopedTempDir("report") {}
};

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

std::vector<int> Marks(const std::string& html, const std::string& kind) {
  std::vector<int> marks;
  const std::regex re("<figure class=\"plot\" data-plot=\"" + kind + "\" data-marks=\"([0-9]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    marks.push_back(std::stoi((*it)[1]));
  return marks;
}

std::vector<double> RowValues(const std::string& html, const std::string& row_attrs) {
  std::vector<double> values;
  const std::size_t a = html.find("<tr " + row_attrs + ">");
  if (a == std::string::npos) return values;
  const std::string row = html.substr(a, html.find("</tr>", a) - a);
  const std::regex re("data-value=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(row.begin(), row.end(), re); it != std::sregex_iterator(); ++it)
    values.push_back((*it)[1] == "null" ? NAN : std::strtod((*it)[1].str().c_str(), nullptr));
  return values;
}

TEST(ReportE2e, DemoWritesOnePageWithEveryStage) {
  Dir d;
  const fs::path out = d.dir / "out";
  const CliResult r = RunCli("demo --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = ReadFile((out / "report.html").string());
  for (const char* kind : {"demo", "zeros", "calibration", "handeye", "validation"})
    EXPECT_EQ(Count(html, std::string("<section class=\"result\" data-kind=\"") + kind + "\""), 1) << kind;
  for (const char* plot : {"demo-estimates", "zeros-errors", "residual-vectors", "residual-histogram",
                           "distortion-field", "coverage", "chain-spread-rotation", "leave-one-out-translation",
                           "held-out-rotation"})
    EXPECT_FALSE(Marks(html, plot).empty()) << plot;
  // demo.json lists the page; every checked estimate is in the table with the JSON's numbers.
  const nlohmann::json demo = nlohmann::json::parse(ReadFile((out / "demo.json").string()));
  bool listed = false;
  for (const auto& f : demo["files"]) listed |= fs::path(f.get<std::string>()).filename() == "report.html";
  EXPECT_TRUE(listed);
  int checked = 0;
  for (const auto& e : demo["estimates"]) {
    const std::vector<double> row =
        RowValues(html, "data-estimate=\"" + e["stage"].get<std::string>() + "." + e["name"].get<std::string>() + "\"");
    ASSERT_EQ(row.size(), 4u) << e;
    EXPECT_EQ(row[0], e["truth"].get<double>());
    EXPECT_EQ(row[1], e["estimate"].get<double>());
    EXPECT_EQ(row[2], e["sd"].get<double>());
    checked += e["checked"].get<bool>() && e["sd"].get<double>() > 0.0;
  }
  EXPECT_EQ(Marks(html, "demo-estimates"), std::vector<int>{checked});  // one dot per checked estimate

  // `report demo.json` finds the stage files beside it, even after the folder moved.
  const fs::path moved = d.dir / "moved";
  fs::rename(out, moved);
  const CliResult again = RunCli("report " + (moved / "demo.json").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* kind : {"demo", "zeros", "calibration", "handeye", "validation"})
    EXPECT_EQ(Count(again.out, std::string("data-kind=\"") + kind + "\""), 1) << kind;
  EXPECT_EQ(Count(again.out, "<figure class=\"plot\""), Count(html, "<figure class=\"plot\""));
}

TEST(ReportE2e, MonteCarloHistogramsHoldEveryTrialBesideTheCrlb) {
  Dir d;
  const fs::path sim = d.dir / "sim.json", page = d.dir / "sim.html";
  const CliResult s = RunCli("simulate --table 3.1 --trials 25 --format json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  WriteFile(sim.string(), s.out);
  const CliResult r = RunCli("report " + sim.string() + " --out " + page.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = ReadFile(page.string());
  const nlohmann::json j = nlohmann::json::parse(s.out);
  int histograms = 0;
  for (const auto& block : j["tables"][0]["blocks"]) {
    for (const auto& p : block["params"]) {
      ++histograms;
      // Every successful trial is a sample (the summary's mean is theirs).
      const auto& samples = p["samples"];
      EXPECT_EQ(static_cast<int>(samples.size()), block["trials"].get<int>() - block["failures"].get<int>());
      double sum = 0.0;
      for (const auto& x : samples) sum += x.get<double>();
      EXPECT_NEAR(sum / samples.size(), p["mean"].get<double>(), 1e-9 * std::max(1.0, std::abs(p["mean"].get<double>())));
      char eps[40];
      std::snprintf(eps, sizeof eps, "%.17g", block["eps"].get<double>());
      const std::vector<double> row = RowValues(html, "data-table=\"3.1\" data-eps=\"" + std::string(eps) +
                                                          "\" data-param=\"" + p["name"].get<std::string>() + "\"");
      ASSERT_EQ(row.size(), 9u) << p["name"];
      EXPECT_EQ(row[2], p["mean"].get<double>());
      EXPECT_EQ(row[3], p["sd"].get<double>());
      EXPECT_EQ(row[4], p["crlb_sd"].get<double>());
      EXPECT_EQ(row[5], p["sd"].get<double>() / p["crlb_sd"].get<double>());
    }
  }
  const std::vector<int> marks = Marks(html, "mc-histogram");
  EXPECT_EQ(static_cast<int>(marks.size()), histograms);
  for (int m : marks) EXPECT_GE(m, 2);  // bars and the CRLB density
}

TEST(ReportE2e, ZerosFileErrorsWithPredictedSd) {
  Dir d;
  const CliResult z = RunCli("zeros --simulate --configurations 20 --format json");
  ASSERT_EQ(z.exit_code, 0) << z.err;
  const fs::path zeros = d.dir / "zeros.json";
  WriteFile(zeros.string(), z.out);
  const CliResult r = RunCli("report " + zeros.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(z.out);
  int joints = 0;
  for (const auto& [name, proc] : j["procedures"].items()) {
    for (const auto& q : proc["joints"]) {
      ++joints;
      EXPECT_EQ(RowValues(r.out, "data-joint=\"" + q["name"].get<std::string>() + "\""),
                (std::vector<double>{q["identified_deg"], q["true_deg"], q["error_deg"], q["predicted_sd_deg"]}));
    }
  }
  EXPECT_EQ(Marks(r.out, "zeros-errors"), std::vector<int>{2 * joints});  // a dot and a +-3 sd bar each
  EXPECT_EQ(Marks(r.out, "identification-zeros").size(), 1u);
}

TEST(ReportE2e, BadInputIsOneLineExit2AndNoPage) {
  Dir d;
  const fs::path obs = d.dir / "obs.json", page = d.dir / "page.html";
  WriteFile(obs.string(), R"({"image_size": [256, 256], "views": []})");
  CliResult r = RunCli("report " + obs.string() + " --out " + page.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "eyeinhand report: " + obs.string() +
                       ": top level: not a result of eyeinhand (RESULT.json of calibrate, X.json of handeye, the JSON "
                       "of validate, zeros, simulate or demo)\n");
  EXPECT_FALSE(fs::exists(page));
  WriteFile(obs.string(), "{\"c2\": 1,");
  r = RunCli("report " + obs.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_EQ(r.out, "");
  // --out naming the input: refused, the input untouched.
  const std::string before = ReadFile(obs.string());
  r = RunCli("report " + obs.string() + " --out " + obs.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(ReadFile(obs.string()), before);
}

}  // namespace
}  // namespace eyeinhand::e2e
