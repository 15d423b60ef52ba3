// The report's content: on results computed by the library (a calibration of the RR-0994 scene
// with Gaussian noise, the demo's hand-eye and validation stages), every plot is present with one
// mark per datum, and every number of the tables is the JSON's, exactly.
#include "report/html_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <regex>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/observations_json.h"
#include "demo/demo.h"
#include "eyeinhand/sim/rr0994_study.h"
#include "eyeinhand/util/error.h"
#include "report/svg_plot.h"

namespace eyeinhand::report {
namespace {

using nlohmann::json;

// The figures of kind `kind` in `html`: their data-marks, in order.
std::vector<int> Figures(const std::string& html, const std::string& kind) {
  std::vector<int> marks;
  const std::regex re("<figure class=\"plot\" data-plot=\"" + kind + "\" data-marks=\"([0-9]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    marks.push_back(std::stoi((*it)[1]));
  return marks;
}

// The markup of the first figure of kind `kind`.
std::string FigureText(const std::string& html, const std::string& kind) {
  const std::size_t a = html.find("data-plot=\"" + kind + "\"");
  if (a == std::string::npos) return "";
  return html.substr(a, html.find("</figure>", a) - a);
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// The data-value cells of the row whose attribute `attr` is `key`, parsed.
std::vector<double> RowValues(const std::string& html, const std::string& attr, const std::string& key) {
  std::vector<double> values;
  const std::size_t a = html.find("<tr " + attr + "=\"" + key + "\"");
  if (a == std::string::npos) return values;
  const std::string row = html.substr(a, html.find("</tr>", a) - a);
  const std::regex re("data-value=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(row.begin(), row.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1];
    values.push_back(v == "null" ? NAN : std::strtod(v.c_str(), nullptr));
  }
  return values;
}

double CellValue(const std::string& html, const std::string& attr, const std::string& key) {
  const std::regex re(attr + "=\"" + key + "\"[^>]*data-value=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(html, m, re)) return NAN;
  return std::strtod(m[1].str().c_str(), nullptr);
}

// A calibration of the report's scene (one view, 5 stage positions) with Gaussian noise.
struct Calibrated {
  std::vector<View> views;
  CalibrationResult result;
  json j;
};

const Calibrated& NoisyCalibration() {
  static const Calibrated c = [] {
    Calibrated c;
    const Rr0994Scene scene = DefaultRr0994Scene();
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.3);
    View v;
    v.name = "grid";
    v.points = scene.ExactObservations();
    for (PointObservation& p : v.points) p.image += Eigen::Vector2d(noise(rng), noise(rng));
    c.views = {v};
    c.result = CalibrateCamera(c.views, scene.camera.width(), scene.camera.height());
    c.j = CalibrationResultToJson(c.result, CalibrationOptions{}, c.views);
    return c;
  }();
  return c;
}

const DemoResult& Demo() {
  static const DemoResult r = RunDemo();
  return r;
}

TEST(Report, CalibrationEveryPlotOneMarkPerPointAndTheTableIsTheJson) {
  const Calibrated& c = NoisyCalibration();
  ASSERT_TRUE(c.result.IsUsable()) << c.result.message;
  const std::string html = ResultSection({"RESULT.json", c.j});
  for (const std::string& kind : ExpectedPlots(ResultKind::kCalibration)) {
    const std::vector<int> f = Figures(html, kind);
    ASSERT_FALSE(f.empty()) << kind;
    EXPECT_GT(f[0], 0) << kind;
  }
  const int n = static_cast<int>(c.views[0].points.size());
  EXPECT_EQ(Figures(html, "residual-vectors"), std::vector<int>{n});  // one arrow per point
  EXPECT_EQ(Figures(html, "coverage"), std::vector<int>{n});          // one dot per point
  // The histogram: bars plus the fitted normal density; 2n coordinates counted in its caption.
  EXPECT_GE(Figures(html, "residual-histogram")[0], 2);
  EXPECT_NE(FigureText(html, "residual-histogram").find("the " + std::to_string(2 * n) + " residual coordinates"),
            std::string::npos);

  // The residuals plotted are measured - modelled: their RMS distance is the view's rms_px.
  const json& res = c.j["views"][0]["residuals_px"];
  ASSERT_EQ(static_cast<int>(res.size()), n);
  double ss = 0.0;
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(res[k][0].get<double>(), c.views[0].points[k].image.x());
    EXPECT_EQ(res[k][1].get<double>(), c.views[0].points[k].image.y());
    ss += std::pow(res[k][2].get<double>(), 2) + std::pow(res[k][3].get<double>(), 2);
  }
  EXPECT_NEAR(std::sqrt(ss / n), c.j["views"][0]["rms_px"].get<double>(), 1e-12);

  // Parameters and sd: exactly the JSON's.
  for (const auto& [name, value] : c.j["camera"].items()) {
    if (!value.is_number() || name == "image_size") continue;
    const std::vector<double> row = RowValues(html, "data-param", name);
    ASSERT_EQ(row.size(), 2u) << name;
    EXPECT_EQ(row[0], value.get<double>()) << name;
    EXPECT_EQ(row[1], c.j["stddev"][name].get<double>()) << name;
  }
  // Correlations from the covariance of the JSON.
  const json& cov = c.j["covariance"];
  const int p = static_cast<int>(cov["parameters"].size());
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < p; ++k) {
      const std::string a = cov["parameters"][i], b = cov["parameters"][k];
      const double cik = cov["matrix"][i][k], cii = cov["matrix"][i][i], ckk = cov["matrix"][k][k];
      EXPECT_NEAR(CellValue(html, "data-corr", a + "," + b), cik / std::sqrt(cii * ckk), 1e-15) << a << "," << b;
    }
  for (const char* key : {"rms_px", "max_px", "sigma_px", "c2"})
    EXPECT_EQ(RowValues(html, "data-key", key), std::vector<double>{c.j[key].get<double>()}) << key;
  EXPECT_EQ(RowValues(html, "data-view", "grid"),
            (std::vector<double>{static_cast<double>(n), c.j["views"][0]["rms_px"].get<double>(),
                                 c.j["views"][0]["max_px"].get<double>()}));
}

TEST(Report, CalibrationWithoutResidualsHasTheDistortionFieldAndSaysWhatIsMissing) {
  json j = NoisyCalibration().j;
  j["views"][0].erase("residuals_px");
  const std::string html = ResultSection({"old.json", j});
  EXPECT_TRUE(Figures(html, "residual-vectors").empty());
  EXPECT_TRUE(Figures(html, "residual-histogram").empty());
  EXPECT_TRUE(Figures(html, "coverage").empty());
  EXPECT_EQ(Figures(html, "distortion-field").size(), 1u);
  EXPECT_NE(html.find("no <code>residuals_px</code>"), std::string::npos);
}

TEST(Report, PointsAndResidualsFarOutsideTheImageStillPlot) {
  // A hand-edited or mutated RESULT.json: a point at 1e306 px and a residual of 1e308 px. The
  // coverage cells and the histogram bins were ints cast from such doubles (undefined behaviour,
  // reported by UBSan in the mutation campaign).
  json j = NoisyCalibration().j;
  json& res = j["views"][0]["residuals_px"];
  const int n = static_cast<int>(res.size());
  res[0][0] = 1e306;
  res[1][1] = -1e306;
  res[2][2] = 1e308;
  const std::string html = ResultSection({"edited.json", j});
  EXPECT_EQ(Figures(html, "coverage"), std::vector<int>{n});
  EXPECT_EQ(Figures(html, "residual-vectors"), std::vector<int>{n});
  EXPECT_GE(Figures(html, "residual-histogram")[0], 2);
}

TEST(Report, DistortionFieldIsTheModelsDisplacement) {
  json j = NoisyCalibration().j;
  // 16 x 16 grid on the 256 x 256 image, plus the principal point: all dots without distortion.
  j["camera"]["kd"] = 0.0;
  std::string f = FigureText(ResultSection({"a.json", j}), "distortion-field");
  EXPECT_EQ(Count(f, "<circle class=\"mark\""), 16 * 16 + 1);
  EXPECT_EQ(Count(f, "<path class=\"mark\""), 0);
  EXPECT_NE(f.find("no distortion"), std::string::npos);
  // RR-0994 eq. (3.4): a pixel at radius r from the principal point moves by kd r^3; the caption
  // states the largest over the corners.
  const double kd = 2e-7, cx = j["camera"]["cx"], cy = j["camera"]["cy"];
  j["camera"]["kd"] = kd;
  f = FigureText(ResultSection({"a.json", j}), "distortion-field");
  EXPECT_EQ(Count(f, "<circle class=\"mark\"") + Count(f, "<path class=\"mark\""), 16 * 16 + 1);
  EXPECT_GT(Count(f, "<path class=\"mark\""), 16 * 16 / 2);
  double corner = 0.0;
  for (double u : {-0.5, 255.5})
    for (double v : {-0.5, 255.5}) corner = std::max(corner, kd * std::pow(std::hypot(u - cx, v - cy), 3));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(f, m, std::regex("px on this grid and ([0-9.e+-]+) px at the corners"))) << f;
  EXPECT_NEAR(std::stod(m[1]), corner, 1e-5 * corner);
}

TEST(Report, HandEyeChainSpreadAndLeaveOneOutPerPose) {
  const DemoResult& d = Demo();
  ASSERT_TRUE(d.IsUsable()) << d.message;
  const json x = HandEyeResultToJson(d.handeye.refined);
  const std::string html = ResultSection({"X.json", x});
  const int n = static_cast<int>(x["residuals"].size());
  ASSERT_GE(n, 6);
  for (const std::string& kind : ExpectedPlots(ResultKind::kHandEye))
    EXPECT_EQ(Figures(html, kind), std::vector<int>{2 * n}) << kind;  // a bar and a dot per pose
  int outliers = 0;
  for (int i = 0; i < n; ++i) {
    const json& r = x["residuals"][i];
    outliers += r["outlier"].get<bool>();
    EXPECT_EQ(RowValues(html, "data-pose", r["name"]),
              (std::vector<double>{r["rotation_deg"], r["translation"], r["loo_rotation_deg"], r["loo_translation"],
                                   r["rms_px"]}));
  }
  // Flagged poses are red in each of the four bar plots.
  EXPECT_EQ(Count(FigureText(html, "chain-spread-rotation"), "fill=\"#d62728\""), outliers);
  EXPECT_EQ(RowValues(html, "data-key", "rotation_vector_deg"),
            (std::vector<double>{x["rotation_vector_deg"][0], x["rotation_vector_deg"][1], x["rotation_vector_deg"][2]}));
  EXPECT_EQ(RowValues(html, "data-key", "stddev.translation"),
            (std::vector<double>{x["stddev"]["translation"][0], x["stddev"]["translation"][1],
                                 x["stddev"]["translation"][2]}));
}

TEST(Report, HandEyeEverySolverSideBySide) {
  const DemoResult& d = Demo();
  ASSERT_TRUE(d.IsUsable()) << d.message;
  json x = HandEyeResultToJson(d.handeye.refined);
  x["methods"] = {{"refine", HandEyeResultToJson(d.handeye.refined)},
                  {"tsai", HandEyeResultToJson(d.handeye.tsai)},
                  {"translations", {{"method", "translations"}, {"status", "degenerate"}, {"message", "no pure translations"}}}};
  const std::string html = ResultSection({"X.json", x});
  EXPECT_NE(html.find("<td>degenerate</td><td colspan=\"8\">no pure translations</td>"), std::string::npos);
  for (const char* m : {"refine", "tsai"}) {
    const json& me = x["methods"][m];
    EXPECT_EQ(RowValues(html, "data-method", m),
              (std::vector<double>{me["rotation_vector_deg"][0], me["rotation_vector_deg"][1], me["rotation_vector_deg"][2],
                                   me["translation"][0], me["translation"][1], me["translation"][2],
                                   me["rms_rotation_deg"], me["rms_translation"]}))
        << m;
  }
}

TEST(Report, ValidationChainSpreadAndHeldOutFolds) {
  const DemoResult& d = Demo();
  ASSERT_TRUE(d.IsUsable()) << d.message;
  const json v = {{"chain", ChainValidationToJson(d.validation.chain)},
                  {"cross_validation", CrossValidationToJson(d.validation.cross)}};
  const std::string html = ResultSection({"validation.json", v});
  const int n = static_cast<int>(v["chain"]["poses"].size());
  EXPECT_EQ(Figures(html, "chain-spread-rotation"), std::vector<int>{n});
  EXPECT_EQ(Figures(html, "chain-spread-translation"), std::vector<int>{n});
  EXPECT_EQ(Figures(html, "chain-positions"), std::vector<int>{2 * n});
  const int folds = static_cast<int>(v["cross_validation"]["folds"].size());
  EXPECT_EQ(Figures(html, "held-out-rotation"), std::vector<int>{folds});
  EXPECT_EQ(Figures(html, "held-out-translation"), std::vector<int>{folds});
  for (const json& p : v["chain"]["poses"])
    EXPECT_EQ(RowValues(html, "data-pose", p["name"]),
              (std::vector<double>{p["rotation_deg"], p["translation"], p["rms_px"]}));
  for (int i = 0; i < folds; ++i) {
    const json& f = v["cross_validation"]["folds"][i];
    EXPECT_EQ(RowValues(html, "data-fold", std::to_string(i)),
              (std::vector<double>{f["rms_rotation_deg"], f["rms_translation"], f["rms_px"]}));
  }
}

TEST(Report, PageLoadsNothing) {
  const std::string page = ReportPage("t <&>", {{"RESULT.json", NoisyCalibration().j}});
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<title>t &lt;&amp;&gt;</title>"), std::string::npos);
  EXPECT_NE(page.find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find(" src="), std::string::npos);
  EXPECT_EQ(page.find(" href="), std::string::npos);
  // The only URL is the SVG namespace.
  EXPECT_EQ(Count(page, "://"), Count(page, "xmlns=\"http://www.w3.org/2000/svg\""));
}

TEST(Report, NotAResultOrAMissingFieldNamesFileAndField) {
  try {
    ResultSection({"obs.json", json{{"image_size", {256, 256}}, {"views", json::array()}}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("obs.json: top level: not a result of eyeinhand", 0), 0u) << e.what();
  }
  json j = NoisyCalibration().j;
  j["views"][0].erase("rms_px");
  try {
    ResultSection({"r.json", j});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "r.json: field 'views[0]': missing 'rms_px'");
  }
  j = NoisyCalibration().j;
  j["views"][0]["residuals_px"][3] = {1.0, 2.0};
  try {
    ResultSection({"r.json", j});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "r.json: field 'views[0].residuals_px[3]': expected [u, v, du, dv]");
  }
}

// The report reads results as strictly as every reader: a key no writer emits (a typo, another
// version, another tool) is an error naming it and the nearest known key, at every level it reads.
TEST(Report, UnknownKeysAreErrorsAtEveryLevel) {
  const DemoResult& d = Demo();
  ASSERT_TRUE(d.IsUsable()) << d.message;
  auto error_of = [](const std::string& file, const json& j) -> std::string {
    try {
      ResultSection({file, j});
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  json j = NoisyCalibration().j;
  ASSERT_EQ(error_of("r.json", j), "no error");
  j["rms_pix"] = 0.1;
  EXPECT_EQ(error_of("r.json", j).rfind("r.json: top level: unknown key 'rms_pix' in a calibration result (RESULT.json) "
                                        "(did you mean 'rms_px'?)", 0), 0u) << error_of("r.json", j);
  j = NoisyCalibration().j;
  j["views"][0]["nam"] = "v";
  EXPECT_NE(error_of("r.json", j).find("field 'views[0]': unknown key 'nam' in a view (did you mean 'name'?)"),
            std::string::npos) << error_of("r.json", j);
  json x = HandEyeResultToJson(d.handeye.refined);
  x["residuals"][1]["loo_rotation"] = 0.0;
  EXPECT_NE(error_of("X.json", x).find("field 'residuals[1]': unknown key 'loo_rotation'"), std::string::npos)
      << error_of("X.json", x);
  x = HandEyeResultToJson(d.handeye.refined);
  x["wrist_from_camera"] = x["wrist_from_cam"];
  EXPECT_NE(error_of("X.json", x).find("unknown key 'wrist_from_camera'"), std::string::npos) << error_of("X.json", x);
  json v = {{"chain", ChainValidationToJson(d.validation.chain)},
            {"cross_validation", CrossValidationToJson(d.validation.cross)}};
  v["cross_validation"]["folds"][0]["rms_pixels"] = 1.0;
  EXPECT_NE(error_of("v.json", v).find("field 'cross_validation.folds[0]': unknown key 'rms_pixels'"), std::string::npos)
      << error_of("v.json", v);
}

// An eye-to-hand X.json (base_from_cam, wrist_from_object) is a hand-eye result too: the table names
// base_from_cam and the chain plots name the eye-to-hand chain.
TEST(Report, EyeToHandResultNamesItsTransforms) {
  const DemoResult& d = Demo();
  ASSERT_TRUE(d.IsUsable()) << d.message;
  HandEyeResult r = d.handeye.refined;
  r.mount = HandEyeMount::kEyeToHand;
  const json x = HandEyeResultToJson(r);
  ASSERT_TRUE(x.contains("base_from_cam"));
  ASSERT_FALSE(x.contains("wrist_from_cam"));
  ASSERT_EQ(DetectResultKind({"X.json", x}), ResultKind::kHandEye);
  const std::string html = ResultSection({"X.json", x});
  EXPECT_NE(html.find("<th>base_from_cam</th>"), std::string::npos);
  EXPECT_NE(html.find("wrist_from_base * base_from_cam * cam_from_object"), std::string::npos);
  EXPECT_EQ(html.find("<th>wrist_from_cam</th>"), std::string::npos);
}

TEST(SvgPlot, MapsTheDataRangeOntoThePlotArea) {
  SvgPlot plot("t", 400, 300, {0.0, 10.0}, {0.0, 5.0});
  EXPECT_LT(plot.X(0.0), plot.X(10.0));
  EXPECT_GT(plot.Y(0.0), plot.Y(5.0));  // y up
  SvgPlot image("t", 400, 300, {0.0, 10.0}, {0.0, 5.0}, /*y_down=*/true, /*equal_aspect=*/true);
  EXPECT_LT(image.Y(0.0), image.Y(5.0));
  EXPECT_NEAR(image.X(10.0) - image.X(0.0), 2.0 * (image.Y(5.0) - image.Y(0.0)), 1e-9);
  EXPECT_EQ(Histogram({0.0, 0.1, 0.5, 0.99, 1.0, 2.0, NAN}, {0.0, 1.0}, 2), (std::vector<int>{2, 3}));
  // Any double lands in a bin: a point at 1e306 px (a mutated file) is in the last cell, not cast to int.
  EXPECT_EQ(BinIndex(0.49, {0.0, 1.0}, 2), 0);
  EXPECT_EQ(BinIndex(0.51, {0.0, 1.0}, 2), 1);
  EXPECT_EQ(BinIndex(1e306, {-0.5, 639.5}, 8), 7);
  EXPECT_EQ(BinIndex(-1e306, {-0.5, 639.5}, 8), 0);
  EXPECT_EQ(BinIndex(INFINITY, {-0.5, 639.5}, 8), 7);
  EXPECT_EQ(BinIndex(NAN, {-0.5, 639.5}, 8), 0);
  EXPECT_EQ(BinIndex(1.0, {-1.5e308, 1.5e308}, 4), 2);  // the range's width overflows a double
  EXPECT_EQ(BinIndex(1.0, {1.0, 1.0}, 4), 0);           // empty range
  EXPECT_EQ(Histogram({-1e308, 1e308}, {-1.5e308, 1.5e308}, 4), (std::vector<int>{1, 0, 0, 1}));
  EXPECT_EQ(HtmlEscape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
  EXPECT_EQ(std::strtod(ExactNum(0.1 + 0.2).c_str(), nullptr), 0.1 + 0.2);
}

}  // namespace
}  // namespace eyeinhand::report
