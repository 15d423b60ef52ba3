#include "report/html_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/error.h"
#include "report/svg_plot.h"

namespace eyeinhand::report {
namespace {

// ---------------------------------------------------------------------------------------------
// Small helpers

// The keys each writer of a result emits. The report reads its input as strictly as every other
// reader: an unknown key is an error naming it and the nearest known one (a result of another
// version or another tool is refused, not half-plotted). X.json goes through its own codec
// (HandEyeFileFromJson).
const std::initializer_list<std::string_view> kCalibrationKeys = {
    "c2", "camera", "covariance", "dof", "equal_focal", "fixed", "iterations", "linear_only", "max_px", "message",
    "nearly_undetermined", "num_free_params", "num_points", "observations", "projection_uncertainty",
    "remaining_decrease_c2", "rms_px", "sigma_px", "status", "stddev", "views"};
const std::initializer_list<std::string_view> kProjectionUncertaintyKeys = {"at_infinity", "distance", "grid",
                                                                            "median_sd_px", "worst_pixel", "worst_sd_px"};
const std::initializer_list<std::string_view> kProjectionGridKeys = {"cols", "pixels", "rows", "sd_px"};
const std::initializer_list<std::string_view> kCalibrationViewKeys = {
    "cam_from_object", "max_px", "name", "num_points", "residuals_px", "rms_px", "rotation_vector_deg", "stddev",
    "translation"};
const std::initializer_list<std::string_view> kHandEyeResidualKeys = {
    "loo_rotation_deg", "loo_translation", "name", "outlier", "rms_px", "rotation_deg", "translation", "used"};
const std::initializer_list<std::string_view> kValidationKeys = {
    "chain", "cross_validation", "data", "distance_to_calibrated_base_from_object", "handeye", "mount",
    "predicted_rms_rotation_deg", "predicted_rms_translation_mm", "seconds"};
const std::initializer_list<std::string_view> kChainKeys = {
    "max_rotation_deg", "max_translation", "mean_base_from_object", "message", "poses", "rms_px", "rms_rotation_deg",
    "rms_translation", "status"};
const std::initializer_list<std::string_view> kChainPoseKeys = {"base_from_object", "name", "rms_px", "rotation_deg",
                                                                "translation"};
const std::initializer_list<std::string_view> kCrossValidationKeys = {"folds", "message", "rms_px", "rms_rotation_deg",
                                                                      "rms_translation", "status"};
const std::initializer_list<std::string_view> kFoldKeys = {"max_px", "rms_px", "rms_rotation_deg", "rms_translation",
                                                           "status", "test", "train", "wrist_from_cam"};
const std::initializer_list<std::string_view> kZerosKeys = {
    "check_2_5", "defects", "defect_run", "errors_deg", "general_identification", "identified_zeros_deg", "images",
    "moves", "noise_px", "nominal_zeros_deg", "note", "predicted_sd_deg", "procedures", "robot", "seconds", "seed",
    "true_zeros_deg"};
const std::initializer_list<std::string_view> kProcedureKeys = {
    "discrepancy_max_px", "discrepancy_rms_px", "fitted_discrepancy_max_px", "images", "images_per_configuration",
    "iterations", "joints", "message", "moves", "noise_px", "slopes_px_per_deg", "status", "upstream_zeros"};
const std::initializer_list<std::string_view> kProcedureJointKeys = {
    "error_deg", "identified_deg", "name", "predicted_sd_deg", "search_sd_deg", "true_deg"};
const std::initializer_list<std::string_view> kSimulateKeys = {"elapsed_s", "noise_convention", "scene", "seed",
                                                               "tables", "trials"};
const std::initializer_list<std::string_view> kSimulateTableKeys = {"blocks", "id", "noise_convention", "title"};
const std::initializer_list<std::string_view> kSimulateBlockKeys = {"eps", "failures", "noise_sigma", "params", "trials"};
const std::initializer_list<std::string_view> kSimulateParamKeys = {
    "crlb_sd", "max", "mean", "min", "name", "report", "reported_sd", "samples", "sd", "truth"};
const std::initializer_list<std::string_view> kDemoKeys = {
    "all_within", "camera", "estimates", "files", "handeye", "image_noise", "seconds", "seed", "status", "target",
    "validation", "zeros", "zeros_noise_px"};
const std::initializer_list<std::string_view> kDemoEstimateKeys = {
    "checked", "estimate", "name", "report", "sd", "stage", "tolerance", "truth", "unit", "within"};

// A number of the JSON, or NaN for null / absent.
double NumberOr(const JsonField& parent, std::string_view key) {
  const std::optional<JsonField> f = parent.Find(key);
  if (!f || f->IsNull()) return NAN;
  return f->Number();
}

std::string Cell(double x) {
  return "<td data-value=\"" + ExactNum(x) + "\">" + Num(x) + "</td>";
}

std::string TextCell(const std::string& s) { return "<td>" + HtmlEscape(s) + "</td>"; }

std::string Header(const std::vector<std::string>& names) {
  std::string out = "<tr>";
  for (const std::string& n : names) out += "<th>" + HtmlEscape(n) + "</th>";
  return out + "</tr>";
}

// A key-value table: one row per entry, the value exact in data-value; data-key names the row.
struct KeyValue {
  std::string key;
  std::string label;
  double value;
};

std::string KeyValueTable(const std::string& cls, const std::vector<KeyValue>& rows) {
  std::string out = "<table class=\"" + cls + "\">";
  for (const KeyValue& r : rows)
    out += "<tr data-key=\"" + HtmlEscape(r.key) + "\"><th>" + HtmlEscape(r.label) + "</th>" + Cell(r.value) + "</tr>";
  return out + "</table>\n";
}

// A 1-2-5 number near x (for arrow scales).
double Nice(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= x * 0.999) return m * p;
  }
  return 10.0 * p;
}

// Plot size for an image of w x h pixels drawn `width` wide (plus the axes' margins).
int HeightForImage(int width, double w, double h) {
  return static_cast<int>(std::lround((width - 70) * h / w)) + 52;
}

std::string Section(ResultKind kind, const std::string& file, const std::string& title, const std::string& body) {
  return "<section class=\"result\" data-kind=\"" + std::string(ResultKindName(kind)) + "\" data-source=\"" +
         HtmlEscape(file) + "\">\n<h2>" + HtmlEscape(title) + "</h2>\n<p class=\"source\">from " +
         HtmlEscape(file) + "</p>\n" + body + "</section>\n";
}

std::string Plots(const std::string& figures) { return "<div class=\"plots\">\n" + figures + "</div>\n"; }

// Bars per item (pose, fold, ...) with optional markers: values[i] at x = i.
std::string BarPlot(const std::string& kind, const std::vector<std::string>& names, const std::vector<double>& values,
                    const std::vector<bool>& highlight, const std::string& y_label, const std::string& caption,
                    const std::vector<double>& markers = {}, double guide = NAN, const std::string& marker_title = "") {
  std::vector<double> all = values;
  all.insert(all.end(), markers.begin(), markers.end());
  all.push_back(0.0);
  if (std::isfinite(guide)) all.push_back(guide);
  Range y = RangeOf(all, 0.0);
  y.lo = std::min(0.0, y.lo);
  y.hi = y.hi + 0.08 * (y.hi - y.lo);
  const int n = static_cast<int>(values.size());
  SvgPlot plot(kind, std::max(360, std::min(900, 40 + 26 * n)), 240, {-0.6, n - 0.4}, y);
  plot.Axes("", y_label);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) continue;
    const bool hl = i < static_cast<int>(highlight.size()) && highlight[i];
    plot.Bar(i - 0.35, i + 0.35, 0.0, values[i], hl ? "#d62728" : "#1f77b4", names[i] + ": " + Num(values[i]));
  }
  for (int i = 0; i < static_cast<int>(markers.size()) && i < n; ++i) {
    if (std::isfinite(markers[i]))
      plot.Point(i, markers[i], 3.5, "#111", names[i] + " " + marker_title + ": " + Num(markers[i]));
  }
  if (std::isfinite(guide)) plot.GuideLine(-0.6, guide, n - 0.4, guide, "#2ca02c");
  return plot.Figure(caption);
}

// ---------------------------------------------------------------------------------------------
// Calibration (RESULT.json)

struct ViewPoints {
  std::string name;
  std::vector<double> u, v, du, dv;  // du/dv NaN where the point was behind the camera
};

std::string CalibrationSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  root.AllowOnly(kCalibrationKeys, "a calibration result (RESULT.json)");
  const Camera camera = CameraFromJson(root["camera"]);
  const double w = camera.width(), h = camera.height();
  const double sigma = root["sigma_px"].Number();
  const JsonField views = root["views"].RequireArray();
  std::string body;

  // Summary.
  body += "<p class=\"summary\">" + HtmlEscape(root["camera"]["model"].String()) + " camera, " +
          std::to_string(camera.width()) + " x " + std::to_string(camera.height()) + " px; " +
          std::to_string(views.Size()) + (views.Size() == 1 ? " view, " : " views, ") +
          std::to_string(root["num_points"].Int()) + " points; RMS " + Num(root["rms_px"].Number()) +
          " px, fitted noise sigma " + Num(sigma) + " px per coordinate (RR-0994 (3.15): sqrt(C2 / dof), dof " +
          std::to_string(root["dof"].Int()) + ").</p>\n";
  body += KeyValueTable("summary-table", {{"rms_px", "RMS residual (px)", root["rms_px"].Number()},
                                          {"max_px", "largest residual (px)", root["max_px"].Number()},
                                          {"sigma_px", "fitted noise sigma (px)", sigma},
                                          {"c2", "C2 (px^2)", root["c2"].Number()},
                                          {"dof", "degrees of freedom", root["dof"].Number()},
                                          {"iterations", "iterations", root["iterations"].Number()}});

  // Points and residuals of every view.
  std::vector<ViewPoints> points;
  for (std::size_t i = 0; i < views.Size(); ++i) {
    const JsonField v = views[i];
    v.AllowOnly(kCalibrationViewKeys, "a view");
    ViewPoints vp;
    vp.name = v["name"].String();
    if (const std::optional<JsonField> r = v.Find("residuals_px")) {
      for (std::size_t k = 0; k < r->Size(); ++k) {
        const JsonField p = (*r)[k].RequireArray();
        if (p.Size() != 4) p.Fail("expected [u, v, du, dv]");
        vp.u.push_back(p[0].Number());
        vp.v.push_back(p[1].Number());
        vp.du.push_back(p[2].IsNull() ? NAN : p[2].Number());
        vp.dv.push_back(p[3].IsNull() ? NAN : p[3].Number());
      }
    }
    points.push_back(std::move(vp));
  }
  const bool have_points = std::any_of(points.begin(), points.end(), [](const ViewPoints& p) { return !p.u.empty(); });

  std::string figures;
  if (have_points) {
    // Residual vectors over the image, one plot per view, one arrow scale for all.
    double max_r = 0.0;
    for (const ViewPoints& vp : points)
      for (std::size_t k = 0; k < vp.u.size(); ++k)
        if (std::isfinite(vp.du[k])) max_r = std::max(max_r, std::hypot(vp.du[k], vp.dv[k]));
    const double scale = Nice(0.06 * std::max(w, h) / std::max(max_r, 1e-12));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const ViewPoints& vp = points[i];
      if (vp.u.empty()) continue;
      SvgPlot plot("residual-vectors", 360, HeightForImage(360, w, h), {-0.5, w - 0.5}, {-0.5, h - 0.5}, true, true);
      plot.Rect(-0.5, -0.5, w - 0.5, h - 0.5, "#f4f4f4", "none");
      plot.Axes("u (px)", "v (px)");
      double ss = 0.0;
      int n = 0;
      for (std::size_t k = 0; k < vp.u.size(); ++k) {
        if (!std::isfinite(vp.du[k])) continue;
        plot.Arrow(vp.u[k], vp.v[k], scale * vp.du[k], scale * vp.dv[k], "#d62728",
                   "(" + Num(vp.u[k]) + ", " + Num(vp.v[k]) + "): residual (" + Num(vp.du[k]) + ", " +
                       Num(vp.dv[k]) + ") px");
        ss += vp.du[k] * vp.du[k] + vp.dv[k] * vp.dv[k];
        ++n;
      }
      figures += plot.Figure("Residuals (measured - modelled) of view '" + vp.name + "': " + std::to_string(n) +
                                 " points, RMS " + Num(n > 0 ? std::sqrt(ss / n) : 0.0) + " px; arrows x" +
                                 Num(scale),
                             "residuals-" + std::to_string(i));
    }

    // Histogram of the residual coordinates against the fitted noise N(0, sigma).
    std::vector<double> r;
    for (const ViewPoints& vp : points)
      for (std::size_t k = 0; k < vp.du.size(); ++k)
        if (std::isfinite(vp.du[k])) {
          r.push_back(vp.du[k]);
          r.push_back(vp.dv[k]);
        }
    double amax = 4.0 * sigma;
    for (double x : r) amax = std::max(amax, std::abs(x));
    if (!(amax > 0.0)) amax = 1.0;
    const Range xr{-amax * 1.02, amax * 1.02};
    const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(r.size()))), 10, 60);
    const std::vector<int> counts = Histogram(r, xr, bins);
    const double bw = (xr.hi - xr.lo) / bins;
    std::vector<double> gx, gy;
    for (int k = 0; k <= 200; ++k) {
      const double x = xr.lo + (xr.hi - xr.lo) * k / 200.0;
      gx.push_back(x);
      gy.push_back(sigma > 0.0 ? r.size() * bw * std::exp(-0.5 * x * x / (sigma * sigma)) /
                                     (sigma * std::sqrt(2.0 * std::numbers::pi))
                               : 0.0);
    }
    double top = *std::max_element(gy.begin(), gy.end());
    for (int c : counts) top = std::max(top, static_cast<double>(c));
    SvgPlot hist("residual-histogram", 420, 260, xr, {0.0, top * 1.1 + 1e-9});
    hist.Axes("residual coordinate du, dv (px)", "count");
    for (int k = 0; k < bins; ++k)
      if (counts[k] > 0)
        hist.Bar(xr.lo + k * bw, xr.lo + (k + 1) * bw, 0.0, counts[k], "#9ecae1",
                 std::to_string(counts[k]) + " in [" + Num(xr.lo + k * bw) + ", " + Num(xr.lo + (k + 1) * bw) + ")");
    hist.Polyline(gx, gy, "#d62728", 2.0);
    hist.Legend({{"residuals", "#9ecae1"}, {"N(0, sigma_px)", "#d62728"}});
    double ss = 0.0;
    for (double x : r) ss += x * x;
    figures += hist.Figure("Histogram of the " + std::to_string(r.size()) +
                               " residual coordinates against the fitted noise N(0, " + Num(sigma) +
                               " px); their RMS is " + Num(r.empty() ? 0.0 : std::sqrt(ss / r.size())) + " px",
                           "residual-histogram");
  }

  // Distortion field: where the model moves the pinhole image of a point (arrows scaled).
  {
    const int nx = 16, ny = std::max(2, static_cast<int>(std::lround(16 * h / w)));
    const Eigen::Matrix3d k_inv = camera.K().inverse();
    std::vector<double> xs, ys, dxs, dys;
    double max_d = 0.0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double u = -0.5 + w * (i + 0.5) / nx, v = -0.5 + h * (j + 0.5) / ny;
        const Eigen::Vector3d m = k_inv * Eigen::Vector3d(u, v, 1.0);
        const Eigen::Vector2d d = camera.ImageFromNormalized(m.head<2>() / m.z()) - Eigen::Vector2d(u, v);
        if (!d.allFinite()) continue;
        xs.push_back(u);
        ys.push_back(v);
        dxs.push_back(d.x());
        dys.push_back(d.y());
        max_d = std::max(max_d, d.norm());
      }
    // The largest displacement at the image corners (beyond the grid).
    double corner = 0.0;
    for (double u : {-0.5, w - 0.5})
      for (double v : {-0.5, h - 0.5}) {
        const Eigen::Vector3d m = k_inv * Eigen::Vector3d(u, v, 1.0);
        const Eigen::Vector2d d = camera.ImageFromNormalized(m.head<2>() / m.z()) - Eigen::Vector2d(u, v);
        if (d.allFinite()) corner = std::max(corner, d.norm());
      }
    // Below 1e-6 px the model does not distort (rounding of the inverse of K only).
    constexpr double kNoDistortionPx = 1e-6;
    const bool distorts = max_d > kNoDistortionPx;
    const double scale = distorts ? Nice(0.5 * w / nx / max_d) : 1.0;
    SvgPlot plot("distortion-field", 360, HeightForImage(360, w, h), {-0.5, w - 0.5}, {-0.5, h - 0.5}, true, true);
    plot.Rect(-0.5, -0.5, w - 0.5, h - 0.5, "#f4f4f4", "none");
    plot.Axes("u (px)", "v (px)");
    plot.Point(camera.cx(), camera.cy(), 3.0, "#2ca02c", "principal point (" + Num(camera.cx()) + ", " + Num(camera.cy()) + ")");
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (!distorts || std::hypot(dxs[k], dys[k]) * scale < 0.5)
        plot.Point(xs[k], ys[k], 1.0, "#555", "no visible displacement");
      else
        plot.Arrow(xs[k], ys[k], scale * dxs[k], scale * dys[k], "#9467bd",
                   "(" + Num(xs[k]) + ", " + Num(ys[k]) + "): displaced (" + Num(dxs[k]) + ", " + Num(dys[k]) + ") px");
    }
    const std::string model = root["camera"]["model"].String();
    figures += plot.Figure(
        distorts ? "Distortion field of the fitted " + model +
                       " model: displacement of the distorted image from the pinhole image, up to " + Num(max_d) +
                       " px on this grid and " + Num(corner) + " px at the corners; arrows x" + Num(scale) +
                       " (dots: less than half a pixel drawn); green: principal point"
                 : "Distortion field of the fitted " + model +
                       " model: no distortion (every point stays on its pinhole image); green: principal point",
        "distortion-field");
  }

  // Projection uncertainty over the image (calibrate's grid): a heat map, one cell per grid pixel.
  if (const std::optional<JsonField> pu = root.Find("projection_uncertainty")) {
    pu->AllowOnly(kProjectionUncertaintyKeys, "the projection uncertainty");
    const JsonField grid = (*pu)["grid"];
    grid.AllowOnly(kProjectionGridKeys, "the projection uncertainty grid");
    const int cols = grid["cols"].Int(), rows = grid["rows"].Int();
    const JsonField px = grid["pixels"].RequireArray(), sd = grid["sd_px"].RequireArray();
    if (cols < 2 || rows < 2 || px.Size() != static_cast<std::size_t>(cols) * rows || sd.Size() != px.Size())
      grid.Fail("expected cols x rows (at least 2 x 2) pixels and sd_px");
    std::vector<double> us, vs, sds;
    double top = 0.0, bottom = INFINITY;
    for (std::size_t k = 0; k < px.Size(); ++k) {
      const Eigen::Vector2d q = px[k].Vector<2>();
      us.push_back(q.x());
      vs.push_back(q.y());
      sds.push_back(sd[k].IsNull() ? NAN : sd[k].Number());
      if (std::isfinite(sds.back()) && sds.back() > 0.0) {
        top = std::max(top, sds.back());
        bottom = std::min(bottom, sds.back());
      }
    }
    // Logarithmic colour scale: the corners are often 10-100 times worse than the centre.
    const double log_span = top > bottom ? std::log(top / bottom) : 0.0;
    const std::string at =
        (*pu)["at_infinity"].Bool() ? "at infinity" : "at distance " + Num((*pu)["distance"].Number());
    SvgPlot plot("projection-uncertainty", 360, HeightForImage(360, w, h), {-0.5, w - 0.5}, {-0.5, h - 0.5}, true, true);
    const double cw = w / (cols - 1), ch = h / (rows - 1);
    for (std::size_t k = 0; k < us.size(); ++k) {
      // White (the best value) to dark red (the worst), on log(sd).
      const double a = std::isfinite(sds[k]) && sds[k] > 0.0 && log_span > 0.0
                           ? std::clamp(std::log(sds[k] / bottom) / log_span, 0.0, 1.0)
                           : 0.0;
      char fill[40];
      std::snprintf(fill, sizeof fill, "rgb(%d, %d, %d)", 255 - static_cast<int>(75 * a), 255 - static_cast<int>(230 * a),
                    255 - static_cast<int>(225 * a));
      plot.Rect(std::max(-0.5, us[k] - 0.5 * cw), std::max(-0.5, vs[k] - 0.5 * ch), std::min(w - 0.5, us[k] + 0.5 * cw),
                std::min(h - 0.5, vs[k] + 0.5 * ch), std::isfinite(sds[k]) ? fill : "#ccc", "none");
      plot.Point(us[k], vs[k], 1.0, "#555",
                 "(" + Num(us[k]) + ", " + Num(vs[k]) + "): sd " + (std::isfinite(sds[k]) ? Num(sds[k]) + " px" : "none"));
    }
    plot.Axes("u (px)", "v (px)");
    figures += plot.Figure("Projection uncertainty " + at + " (intrinsics and poses): sd of the projection in its worst "
                               "direction, median " + Num((*pu)["median_sd_px"].Number()) + " px, worst " +
                               Num((*pu)["worst_sd_px"].Number()) + " px; logarithmic colours from " +
                               Num(std::isfinite(bottom) ? bottom : 0.0) + " px (white) to the worst (dark red); "
                               "grey: no ray",
                           "projection-uncertainty");
  }

  // Coverage of the image by the points of all views, and the share of an 8 x 8 grid of cells hit.
  if (have_points) {
    SvgPlot plot("coverage", 360, HeightForImage(360, w, h), {-0.5, w - 0.5}, {-0.5, h - 0.5}, true, true);
    constexpr int kCells = 8;
    int cells[kCells][kCells] = {};
    for (const ViewPoints& vp : points)
      for (std::size_t k = 0; k < vp.u.size(); ++k) {
        const int cx = BinIndex(vp.u[k], {-0.5, w - 0.5}, kCells);
        const int cy = BinIndex(vp.v[k], {-0.5, h - 0.5}, kCells);
        ++cells[cy][cx];
      }
    int hit = 0;
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        hit += cells[j][i] > 0;
        plot.Rect(-0.5 + w * i / kCells, -0.5 + h * j / kCells, -0.5 + w * (i + 1) / kCells,
                  -0.5 + h * (j + 1) / kCells, cells[j][i] > 0 ? "#c7e9c0" : "#fde0dd", "#ddd");
      }
    plot.Axes("u (px)", "v (px)");
    int n = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      for (std::size_t k = 0; k < points[i].u.size(); ++k, ++n)
        plot.Point(points[i].u[k], points[i].v[k], 1.6, PaletteColour(static_cast<int>(i)), points[i].name);
    figures += plot.Figure("Coverage: the " + std::to_string(n) + " measured points of " +
                               std::to_string(points.size()) + " view(s), coloured by view; " + std::to_string(hit) +
                               " of the " + std::to_string(kCells * kCells) +
                               " cells of an 8 x 8 grid hold a point (green; red: none)",
                           "coverage");
  }
  body += Plots(figures);
  if (!have_points)
    body += "<p class=\"note\">This RESULT.json has no <code>residuals_px</code> (written by an older eyeinhand): "
            "no residual or coverage plots.</p>\n";

  // Parameters with standard deviations, and their correlations.
  const auto names = camera.ParamNames();
  const JsonField sd = root["stddev"];
  std::string table = "<table class=\"params\">" + Header({"parameter", "value", "sd"});
  for (int i = 0; i < camera.NumParams(); ++i) {
    const std::string name(names[i]);
    table += "<tr data-param=\"" + name + "\"><th>" + name + "</th>" + Cell(camera.params()[i]) +
             Cell(NumberOr(sd, name)) + "</tr>";
  }
  table += "</table>\n";
  body += "<h3>Camera parameters (one standard deviation)</h3>\n" + table;
  if (const std::optional<JsonField> cov = root.Find("covariance"); cov && !cov->IsNull()) {
    const JsonField pn = (*cov)["parameters"];
    const int n = static_cast<int>(pn.Size());
    std::vector<std::string> cov_names;
    for (int i = 0; i < n; ++i) cov_names.push_back(pn[i].String());
    const Eigen::MatrixXd c = (*cov)["matrix"].Matrix(n, n);
    std::vector<std::string> head = {""};
    head.insert(head.end(), cov_names.begin(), cov_names.end());
    std::string corr = "<table class=\"correlations\">" + Header(head);
    for (int i = 0; i < n; ++i) {
      corr += "<tr><th>" + HtmlEscape(cov_names[i]) + "</th>";
      for (int j = 0; j < n; ++j) {
        const double d = std::sqrt(c(i, i) * c(j, j));
        const double r = d > 0.0 ? c(i, j) / d : NAN;
        const double a = std::isfinite(r) ? std::min(1.0, std::abs(r)) : 0.0;
        char style[80];
        std::snprintf(style, sizeof style, "background: rgba(%s, %.2f)", r >= 0 ? "214, 39, 40" : "31, 119, 180",
                      i == j ? 0.0 : 0.8 * a);
        corr += "<td data-corr=\"" + HtmlEscape(cov_names[i] + "," + cov_names[j]) + "\" data-value=\"" +
                ExactNum(r) + "\" style=\"" + style + "\">" + (std::isfinite(r) ? Num(std::round(r * 1000) / 1000) : "-") +
                "</td>";
      }
      corr += "</tr>";
    }
    corr += "</table>\n";
    body += "<h3>Correlations of the camera parameters</h3>\n" + corr;
  }

  // Views.
  std::string vt = "<table class=\"views\">" + Header({"view", "points", "RMS (px)", "max (px)", "rotation_vector_deg",
                                                       "translation"});
  for (std::size_t i = 0; i < views.Size(); ++i) {
    const JsonField v = views[i];
    const Eigen::Vector3d r = v["rotation_vector_deg"].Vector<3>(), t = v["translation"].Vector<3>();
    vt += "<tr data-view=\"" + HtmlEscape(v["name"].String()) + "\">" + TextCell(v["name"].String()) +
          Cell(v["num_points"].Number()) + Cell(v["rms_px"].Number()) + Cell(v["max_px"].Number()) +
          TextCell(Num(r.x()) + " " + Num(r.y()) + " " + Num(r.z())) +
          TextCell(Num(t.x()) + " " + Num(t.y()) + " " + Num(t.z())) + "</tr>";
  }
  body += "<h3>Views</h3>\n" + vt + "</table>\n";
  return Section(ResultKind::kCalibration, doc.file, "Camera calibration", body);
}

// ---------------------------------------------------------------------------------------------
// Hand-eye (X.json)

std::string HandEyeSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  const HandEyeFile file = HandEyeFileFromJson(root);  // the X.json codec: keys, mount, transforms
  const bool eye_to_hand = file.mount == HandEyeMount::kEyeToHand;
  std::string body;
  body += "<p class=\"summary\">method " + HtmlEscape(root["method"].String()) + " on " +
          std::to_string(root["num_poses"].Int()) + " poses: " + HtmlEscape(root["message"].String()) + "</p>\n";
  const Eigen::Vector3d r = root["rotation_vector_deg"].Vector<3>(), t = root["translation"].Vector<3>();
  std::string pose =
      "<table class=\"handeye\">" + Header({eye_to_hand ? "base_from_cam" : "wrist_from_cam", "x", "y", "z"});
  const std::optional<JsonField> sd = root.Find("stddev");
  const bool have_sd = sd && !sd->IsNull();
  const Eigen::Vector3d sr = have_sd ? (*sd)["rotation_deg"].Vector<3>() : Eigen::Vector3d::Constant(NAN);
  const Eigen::Vector3d st = have_sd ? (*sd)["translation"].Vector<3>() : Eigen::Vector3d::Constant(NAN);
  pose += "<tr data-key=\"rotation_vector_deg\"><th>rotation vector (deg)</th>" + Cell(r.x()) + Cell(r.y()) +
          Cell(r.z()) + "</tr>";
  pose += "<tr data-key=\"stddev.rotation_deg\"><th>sd (deg)</th>" + Cell(sr.x()) + Cell(sr.y()) + Cell(sr.z()) + "</tr>";
  pose += "<tr data-key=\"translation\"><th>translation</th>" + Cell(t.x()) + Cell(t.y()) + Cell(t.z()) + "</tr>";
  pose += "<tr data-key=\"stddev.translation\"><th>sd</th>" + Cell(st.x()) + Cell(st.y()) + Cell(st.z()) + "</tr>";
  body += pose + "</table>\n";
  body += KeyValueTable("summary-table", {{"rms_rotation_deg", "chain RMS rotation (deg)", NumberOr(root, "rms_rotation_deg")},
                                          {"rms_translation", "chain RMS translation", NumberOr(root, "rms_translation")},
                                          {"rms_px", "reprojection RMS (px)", NumberOr(root, "rms_px")},
                                          {"variance_factor", "variance factor", NumberOr(root, "variance_factor")},
                                          {"rotation_condition", "rotation condition", NumberOr(root, "rotation_condition")},
                                          {"translation_condition", "translation condition",
                                           NumberOr(root, "translation_condition")}});
  // --method all: every solver's answer side by side.
  if (const std::optional<JsonField> methods = root.Find("methods"); methods && methods->IsObject()) {
    std::string mt = "<table class=\"methods\">" + Header({"method", "status", "rotation_vector_deg", "", "",
                                                            "translation", "", "", "chain RMS rotation (deg)",
                                                            "chain RMS translation"});
    for (const std::string& name : methods->Keys()) {
      const JsonField me = (*methods)[name];
      const std::string status = me["status"].String();
      if (status != "ok") {  // a solver the data does not suit: its reason
        mt += "<tr data-method=\"" + HtmlEscape(name) + "\">" + TextCell(name) + TextCell(status) +
              "<td colspan=\"8\">" + HtmlEscape(me["message"].String()) + "</td></tr>";
        continue;
      }
      const Eigen::Vector3d mr = me["rotation_vector_deg"].Vector<3>(), mtr = me["translation"].Vector<3>();
      mt += "<tr data-method=\"" + HtmlEscape(name) + "\">" + TextCell(name) + TextCell(status) + Cell(mr.x()) + Cell(mr.y()) +
            Cell(mr.z()) + Cell(mtr.x()) + Cell(mtr.y()) + Cell(mtr.z()) + Cell(NumberOr(me, "rms_rotation_deg")) +
            Cell(NumberOr(me, "rms_translation")) + "</tr>";
    }
    body += "<h3>Every solver (--method all)</h3>\n" + mt + "</table>\n";
  }
  std::string figures;
  if (const std::optional<JsonField> res = root.Find("residuals"); res && !res->IsNull()) {
    std::vector<std::string> names;
    std::vector<double> rot, tr, loo_rot, loo_tr, px;
    std::vector<bool> outlier;
    for (std::size_t i = 0; i < res->Size(); ++i) {
      const JsonField p = (*res)[i];
      p.AllowOnly(kHandEyeResidualKeys, "a pose residual");
      names.push_back(p["name"].String());
      rot.push_back(p["rotation_deg"].Number());
      tr.push_back(p["translation"].Number());
      loo_rot.push_back(NumberOr(p, "loo_rotation_deg"));
      loo_tr.push_back(NumberOr(p, "loo_translation"));
      px.push_back(NumberOr(p, "rms_px"));
      outlier.push_back(p["outlier"].Bool());
    }
    const std::string which = " per pose (red: flagged outlier; dots: leave-one-out)";
    figures += BarPlot("chain-spread-rotation", names, rot, outlier, "rotation (deg)",
                       (eye_to_hand ? "Chain spread: rotation of each pose's wrist_from_base * base_from_cam * "
                                      "cam_from_object from wrist_from_object"
                                    : "Chain spread: rotation of each pose's base_from_wrist * wrist_from_cam * "
                                      "cam_from_object from base_from_object") + which, loo_rot, NAN, "leave-one-out");
    figures += BarPlot("chain-spread-translation", names, tr, outlier, "translation",
                       "Chain spread: translation of each pose's chain from base_from_object" + which, loo_tr, NAN,
                       "leave-one-out");
    figures += BarPlot("leave-one-out-rotation", names, loo_rot, outlier, "rotation (deg)",
                       "Leave-one-out prediction: rotation distance of each pose's chain when the hand-eye "
                       "transform is solved without it (dots: with it)", rot, NAN, "in-sample");
    figures += BarPlot("leave-one-out-translation", names, loo_tr, outlier, "translation",
                       "Leave-one-out prediction: translation distance without the pose (dots: with it)", tr, NAN,
                       "in-sample");
    if (std::any_of(px.begin(), px.end(), [](double x) { return std::isfinite(x); }))
      figures += BarPlot("reprojection", names, px, outlier, "RMS (px)",
                         "Reprojection RMS of each pose's points through the chain");
    std::string table = "<table class=\"poses\">" + Header({"pose", "rotation (deg)", "translation", "leave-one-out rotation (deg)",
                                                            "leave-one-out translation", "RMS (px)", "outlier"});
    for (std::size_t i = 0; i < names.size(); ++i)
      table += "<tr data-pose=\"" + HtmlEscape(names[i]) + "\">" + TextCell(names[i]) + Cell(rot[i]) + Cell(tr[i]) +
               Cell(loo_rot[i]) + Cell(loo_tr[i]) + Cell(px[i]) + TextCell(outlier[i] ? "yes" : "") + "</tr>";
    body += Plots(figures) + "<h3>Poses</h3>\n" + table + "</table>\n";
  }
  return Section(ResultKind::kHandEye, doc.file, "Hand-eye calibration", body);
}

// ---------------------------------------------------------------------------------------------
// Validation (validate --out / demo validation.json)

std::string ValidationSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  root.AllowOnly(kValidationKeys, "a validation result");
  const JsonField chain = root["chain"];
  chain.AllowOnly(kChainKeys, "the chain validation");
  std::string body = "<p class=\"summary\">RR-0994 (5.1): " + HtmlEscape(chain["message"].String()) + "</p>\n";
  body += KeyValueTable("summary-table", {{"chain.rms_rotation_deg", "chain RMS rotation (deg)", chain["rms_rotation_deg"].Number()},
                                          {"chain.rms_translation", "chain RMS translation", chain["rms_translation"].Number()},
                                          {"chain.max_rotation_deg", "largest rotation (deg)", chain["max_rotation_deg"].Number()},
                                          {"chain.max_translation", "largest translation", chain["max_translation"].Number()},
                                          {"chain.rms_px", "reprojection RMS (px)", NumberOr(chain, "rms_px")}});
  const JsonField poses = chain["poses"];
  const Eigen::Matrix4d mean = chain["mean_base_from_object"].Matrix(4, 4);
  std::vector<std::string> names;
  std::vector<double> rot, tr, dx, dy, dz;
  for (std::size_t i = 0; i < poses.Size(); ++i) {
    const JsonField p = poses[i];
    p.AllowOnly(kChainPoseKeys, "a pose of the chain");
    names.push_back(p["name"].String());
    rot.push_back(p["rotation_deg"].Number());
    tr.push_back(p["translation"].Number());
    const Eigen::Matrix4d b = p["base_from_object"].Matrix(4, 4);
    const Eigen::Vector3d d = b.block<3, 1>(0, 3) - mean.block<3, 1>(0, 3);
    dx.push_back(d.x());
    dy.push_back(d.y());
    dz.push_back(d.z());
  }
  std::string figures;
  figures += BarPlot("chain-spread-rotation", names, rot, {}, "rotation (deg)",
                     "Chain spread: rotation of each pose's base_from_object from their mean (green: RMS)", {},
                     chain["rms_rotation_deg"].Number());
  figures += BarPlot("chain-spread-translation", names, tr, {}, "translation",
                     "Chain spread: translation of each pose's base_from_object from their mean (green: RMS)", {},
                     chain["rms_translation"].Number());
  {
    std::vector<double> all = dx;
    all.insert(all.end(), dy.begin(), dy.end());
    all.insert(all.end(), dz.begin(), dz.end());
    Range r = RangeOf(all, 0.1);
    const double a = std::max(std::abs(r.lo), std::abs(r.hi));
    SvgPlot plot("chain-positions", 300, 300, {-a, a}, {-a, a}, false, true);
    plot.Axes("x - mean (blue), y - mean (orange)", "z - mean");
    for (std::size_t i = 0; i < names.size(); ++i) {
      plot.Point(dx[i], dz[i], 3.0, "#1f77b4", names[i] + ": x " + Num(dx[i]) + ", z " + Num(dz[i]));
      plot.Point(dy[i], dz[i], 3.0, "#ff7f0e", names[i] + ": y " + Num(dy[i]) + ", z " + Num(dz[i]));
    }
    figures += plot.Figure("Where each pose puts the target: base_from_object translation minus the mean, "
                           "x and y against z");
  }
  std::string table = "<table class=\"poses\">" + Header({"pose", "rotation (deg)", "translation", "RMS (px)"});
  for (std::size_t i = 0; i < poses.Size(); ++i)
    table += "<tr data-pose=\"" + HtmlEscape(names[i]) + "\">" + TextCell(names[i]) + Cell(rot[i]) + Cell(tr[i]) +
             Cell(NumberOr(poses[i], "rms_px")) + "</tr>";
  table += "</table>\n";

  std::string cv_html;
  if (const std::optional<JsonField> cv = root.Find("cross_validation"); cv && !cv->IsNull()) {
    cv->AllowOnly(kCrossValidationKeys, "the cross-validation");
    const JsonField folds = (*cv)["folds"];
    std::vector<std::string> fold_names;
    std::vector<double> frot, ftr, fpx;
    std::string ft = "<table class=\"folds\">" + Header({"fold", "trained on", "tested on", "RMS rotation (deg)",
                                                         "RMS translation", "RMS (px)"});
    for (std::size_t i = 0; i < folds.Size(); ++i) {
      const JsonField f = folds[i];
      f.AllowOnly(kFoldKeys, "a cross-validation fold");
      fold_names.push_back("fold " + std::to_string(i + 1));
      frot.push_back(f["rms_rotation_deg"].Number());
      ftr.push_back(f["rms_translation"].Number());
      fpx.push_back(NumberOr(f, "rms_px"));
      auto list = [](const JsonField& a) {
        std::string s;
        for (std::size_t k = 0; k < a.Size(); ++k) {
          if (k > 0) s += ' ';
          s += a[k].json().is_string() ? a[k].String() : Num(a[k].Number());
        }
        return s;
      };
      ft += "<tr data-fold=\"" + std::to_string(i) + "\">" + TextCell(fold_names.back()) + TextCell(list(f["train"])) +
            TextCell(list(f["test"])) + Cell(frot.back()) + Cell(ftr.back()) + Cell(fpx.back()) + "</tr>";
    }
    figures += BarPlot("held-out-rotation", fold_names, frot, {}, "RMS rotation (deg)",
                       "Held-out prediction (two-fold cross-validation): chain rotation RMS of the poses a fold "
                       "did not see (green: in-sample RMS)", {}, chain["rms_rotation_deg"].Number());
    figures += BarPlot("held-out-translation", fold_names, ftr, {}, "RMS translation",
                       "Held-out prediction: chain translation RMS of the unseen poses (green: in-sample RMS)", {},
                       chain["rms_translation"].Number());
    cv_html = "<h3>Cross-validation</h3>\n<p>" + HtmlEscape((*cv)["message"].String()) + "</p>\n" + ft + "</table>\n";
  }
  body += Plots(figures) + "<h3>Poses</h3>\n" + table + cv_html;
  return Section(ResultKind::kValidation, doc.file, "Validation of the chain", body);
}

// ---------------------------------------------------------------------------------------------
// Joint zeros (zeros.json)

std::string ZerosSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  root.AllowOnly(kZerosKeys, "a joint-zero result");
  std::string body;
  std::vector<std::string> names;
  std::vector<double> ident, truth, err, sd;
  std::string table = "<table class=\"zeros\">" + Header({"joint", "procedure", "identified (deg)", "true (deg)",
                                                          "error (deg)", "predicted sd (deg)"});
  const JsonField procs = root["procedures"];
  for (const std::string& proc : procs.Keys()) {
    procs[proc].AllowOnly(kProcedureKeys, "a procedure");
    const JsonField joints = procs[proc]["joints"];
    for (std::size_t i = 0; i < joints.Size(); ++i) {
      const JsonField j = joints[i];
      j.AllowOnly(kProcedureJointKeys, "a joint");
      names.push_back(j["name"].String());
      ident.push_back(j["identified_deg"].Number());
      truth.push_back(NumberOr(j, "true_deg"));
      err.push_back(NumberOr(j, "error_deg"));
      sd.push_back(NumberOr(j, "predicted_sd_deg"));
      table += "<tr data-joint=\"" + HtmlEscape(names.back()) + "\">" + TextCell(names.back()) + TextCell(proc) +
               Cell(ident.back()) + Cell(truth.back()) + Cell(err.back()) + Cell(sd.back()) + "</tr>";
    }
  }
  table += "</table>\n";
  std::string figures;
  if (!names.empty()) {
    const bool have_truth = std::all_of(err.begin(), err.end(), [](double e) { return std::isfinite(e); });
    std::vector<double> y = have_truth ? err : ident, all = y;
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (std::isfinite(sd[i])) {
        all.push_back(y[i] + 3 * sd[i]);
        all.push_back(y[i] - 3 * sd[i]);
      }
    }
    all.push_back(0.0);
    const int n = static_cast<int>(names.size());
    SvgPlot plot("zeros-errors", 420, 260, {-0.6, n - 0.4}, RangeOf(all, 0.1));
    plot.Axes("joint", have_truth ? "identified - true (deg)" : "identified zero (deg)");
    plot.GuideLine(-0.6, 0.0, n - 0.4, 0.0, "#888");
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(sd[i])) plot.ErrorBar(i, y[i] - 3 * sd[i], y[i] + 3 * sd[i], "#1f77b4");
      plot.Point(i, y[i], 3.5, "#d62728", names[i] + ": " + Num(y[i]) + " deg, predicted sd " + Num(sd[i]));
      plot.Text(i, RangeOf(all, 0.1).lo, names[i]);
    }
    figures += plot.Figure(std::string(have_truth ? "Error of each identified joint zero (identified - true)"
                                                  : "Identified joint zeros") +
                           " with +-3 predicted standard deviations (RR-0994 ch. 2)");
  }
  if (const std::optional<JsonField> gi = root.Find("general_identification"); gi && !gi->IsNull()) {
    const JsonField zeros = (*gi)["zeros"];
    std::vector<std::string> zn;
    std::vector<double> zv, zsd;
    for (std::size_t i = 0; i < zeros.Size(); ++i) {
      const JsonField z = zeros[i];
      if (!z["identified"].Bool()) continue;
      zn.push_back(z["name"].String());
      zv.push_back(z["value_deg"].Number() - z["nominal_deg"].Number());
      zsd.push_back(z["sd_deg"].Number());
    }
    if (!zn.empty()) {
      std::vector<double> all = zv;
      for (std::size_t i = 0; i < zv.size(); ++i) {
        all.push_back(zv[i] + 3 * zsd[i]);
        all.push_back(zv[i] - 3 * zsd[i]);
      }
      all.push_back(0.0);
      const int n = static_cast<int>(zn.size());
      SvgPlot plot("identification-zeros", 420, 260, {-0.6, n - 0.4}, RangeOf(all, 0.1));
      plot.Axes("joint", "zero - nominal (deg)");
      for (int i = 0; i < n; ++i) {
        plot.ErrorBar(i, zv[i] - 3 * zsd[i], zv[i] + 3 * zsd[i], "#1f77b4");
        plot.Point(i, zv[i], 3.5, "#2ca02c", zn[i] + ": " + Num(zv[i]) + " deg, sd " + Num(zsd[i]));
        plot.Text(i, RangeOf(all, 0.1).lo, zn[i]);
      }
      figures += plot.Figure("General identification: each identifiable zero minus its nominal value, +-3 sd; " +
                             HtmlEscape((*gi)["message"].String()));
    }
  }
  if (const std::optional<JsonField> c = root.Find("check_2_5"))
    body += KeyValueTable("summary-table", {{"check_2_5.max_discrepancy_px",
                                             "sec. 2.5 check: largest discrepancy (px)",
                                             (*c)["max_discrepancy_px"].Number()},
                                            {"check_2_5.num_solutions", "IK solutions compared",
                                             (*c)["num_solutions"].Number()}});
  body += Plots(figures) + table;
  return Section(ResultKind::kZeros, doc.file, "Joint zeros", body);
}

// ---------------------------------------------------------------------------------------------
// Monte Carlo (simulate --format json)

std::string SimulateSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  root.AllowOnly(kSimulateKeys, "a simulate result");
  std::string body = "<p class=\"summary\">" + std::to_string(root["trials"].Int()) +
                     " trials per noise level, seed " + Num(root["seed"].Number()) + ", noise convention " +
                     HtmlEscape(root["noise_convention"].String()) +
                     ". Each histogram shows the estimates of one parameter; the red curve is the normal "
                     "density centred on the truth with the Cramer-Rao standard deviation.</p>\n";
  const JsonField tables = root["tables"];
  for (std::size_t t = 0; t < tables.Size(); ++t) {
    const JsonField table = tables[t];
    table.AllowOnly(kSimulateTableKeys, "a table");
    std::string figures;
    std::string rows = "<table class=\"montecarlo\">" + Header({"eps (px)", "parameter", "truth", "mean", "sd",
                                                                 "CRLB sd", "sd / CRLB", "reported sd", "trials",
                                                                 "failed"});
    const JsonField blocks = table["blocks"];
    for (std::size_t b = 0; b < blocks.Size(); ++b) {
      const JsonField block = blocks[b];
      block.AllowOnly(kSimulateBlockKeys, "a noise level");
      const double eps = block["eps"].Number();
      const JsonField params = block["params"];
      for (std::size_t p = 0; p < params.Size(); ++p) {
        const JsonField par = params[p];
        par.AllowOnly(kSimulateParamKeys, "a parameter");
        const std::string name = par["name"].String();
        const double truth = par["truth"].Number(), crlb = par["crlb_sd"].Number(), sd = par["sd"].Number();
        const double mean = par["mean"].Number();
        rows += "<tr data-table=\"" + HtmlEscape(table["id"].String()) + "\" data-eps=\"" + ExactNum(eps) +
                "\" data-param=\"" + HtmlEscape(name) + "\">" + Cell(eps) + TextCell(name) + Cell(truth) + Cell(mean) +
                Cell(sd) + Cell(crlb) + Cell(crlb > 0 ? sd / crlb : NAN) + Cell(NumberOr(par, "reported_sd")) +
                Cell(block["trials"].Number()) + Cell(block["failures"].Number()) + "</tr>";
        const std::optional<JsonField> s = par.Find("samples");
        if (!s) continue;
        const std::vector<double> samples = s->Numbers();
        if (samples.empty()) continue;
        const double half = std::max({4.0 * crlb, 4.0 * sd, std::abs(mean - truth) + 3.0 * sd, 1e-12});
        Range xr{truth - half, truth + half};
        for (double v : samples) {
          xr.lo = std::min(xr.lo, v);
          xr.hi = std::max(xr.hi, v);
        }
        const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(samples.size())) * 1.5), 8, 40);
        const std::vector<int> counts = Histogram(samples, xr, bins);
        const double bw = (xr.hi - xr.lo) / bins;
        std::vector<double> gx, gy;
        for (int k = 0; k <= 120 && crlb > 0.0; ++k) {
          const double x = xr.lo + (xr.hi - xr.lo) * k / 120.0;
          gx.push_back(x);
          gy.push_back(samples.size() * bw * std::exp(-0.5 * (x - truth) * (x - truth) / (crlb * crlb)) /
                       (crlb * std::sqrt(2.0 * std::numbers::pi)));
        }
        double top = gy.empty() ? 0.0 : *std::max_element(gy.begin(), gy.end());
        for (int c : counts) top = std::max(top, static_cast<double>(c));
        SvgPlot plot("mc-histogram", 250, 170, xr, {0.0, top * 1.1 + 1e-9});
        plot.Axes(name, "trials");
        for (int k = 0; k < bins; ++k)
          if (counts[k] > 0) plot.Bar(xr.lo + k * bw, xr.lo + (k + 1) * bw, 0.0, counts[k], "#9ecae1", std::to_string(counts[k]));
        if (!gx.empty()) plot.Polyline(gx, gy, "#d62728", 1.5);
        plot.GuideLine(truth, 0.0, truth, top * 1.1, "#2ca02c");
        figures += plot.Figure(name + ", eps " + Num(eps) + " px: sd " + Num(sd) + " vs CRLB " + Num(crlb) +
                               " (ratio " + Num(crlb > 0 ? sd / crlb : NAN) + "); green: truth");
      }
    }
    body += "<h3>" + HtmlEscape(table["title"].String()) + "</h3>\n" + Plots(figures) + rows + "</table>\n";
  }
  return Section(ResultKind::kSimulate, doc.file, "Monte-Carlo study (RR-0994 ch. 3)", body);
}

// ---------------------------------------------------------------------------------------------
// Demo (demo.json): every estimate against its truth in standard deviations

std::string DemoSection(const JsonDocument& doc) {
  const JsonField root(doc.json, doc.file);
  root.AllowOnly(kDemoKeys, "a demo summary (demo.json)");
  std::string body = "<p class=\"summary\">Simulated cell, seed " + Num(root["seed"].Number()) + ": " +
                     (root["all_within"].Bool() ? "every checked estimate is within 3 sd of the truth"
                                                : "some checked estimate is NOT within 3 sd of the truth") +
                     " (" + Num(root["seconds"].Number()) + " s).</p>\n";
  const JsonField est = root["estimates"];
  std::string table = "<table class=\"estimates\">" + Header({"stage", "estimate", "unit", "truth", "value", "sd",
                                                              "(value - truth) / sd", "within 3 sd"});
  std::vector<double> z;
  std::vector<std::string> labels, stages;
  std::vector<bool> within;
  for (std::size_t i = 0; i < est.Size(); ++i) {
    const JsonField e = est[i];
    e.AllowOnly(kDemoEstimateKeys, "an estimate");
    const double truth = NumberOr(e, "truth"), value = e["estimate"].Number(), sd = NumberOr(e, "sd");
    const bool checked = e["checked"].Bool();
    const double zi = sd > 0.0 ? (value - truth) / sd : NAN;
    table += "<tr data-estimate=\"" + HtmlEscape(e["stage"].String() + "." + e["name"].String()) + "\">" +
             TextCell(e["stage"].String()) + TextCell(e["name"].String()) + TextCell(e["unit"].String()) + Cell(truth) +
             Cell(value) + Cell(sd) + Cell(zi) + TextCell(checked ? (e["within"].Bool() ? "yes" : "NO") : "-") + "</tr>";
    if (checked && std::isfinite(zi)) {
      z.push_back(zi);
      labels.push_back(e["stage"].String() + " " + e["name"].String());
      stages.push_back(e["stage"].String());
      within.push_back(e["within"].Bool());
    }
  }
  table += "</table>\n";
  std::string figures;
  if (!z.empty()) {
    std::vector<double> all = z;
    all.push_back(3.5);
    all.push_back(-3.5);
    const Range y = RangeOf(all, 0.05);
    const int n = static_cast<int>(z.size());
    SvgPlot plot("demo-estimates", std::max(420, 30 * n + 80), 260, {-0.6, n - 0.4}, y);
    plot.Axes("checked estimate (coloured by stage)", "(estimate - truth) / sd");
    plot.Rect(-0.6, -3.0, n - 0.4, 3.0, "#e5f5e0", "none", 0.8);
    plot.GuideLine(-0.6, 0.0, n - 0.4, 0.0, "#888");
    std::vector<std::string> stage_order;
    for (int i = 0; i < n; ++i) {
      auto it = std::find(stage_order.begin(), stage_order.end(), stages[i]);
      if (it == stage_order.end()) {
        stage_order.push_back(stages[i]);
        it = stage_order.end() - 1;
      }
      const int s = static_cast<int>(it - stage_order.begin());
      plot.Point(i, z[i], 4.0, within[i] ? PaletteColour(s) : "#d62728", labels[i] + ": " + Num(z[i]) + " sd");
    }
    std::vector<std::pair<std::string, const char*>> legend;
    for (std::size_t s = 0; s < stage_order.size(); ++s) legend.push_back({stage_order[s], PaletteColour(static_cast<int>(s))});
    plot.Legend(legend);
    figures += plot.Figure("Every checked estimate of the demo against its simulated truth, in its own standard "
                           "deviations (green band: +-3 sd)");
  }
  body += Plots(figures) + table;
  return Section(ResultKind::kDemo, doc.file, "Demo: the whole chain on a simulated cell", body);
}

const char kStyle[] = R"(body { font-family: sans-serif; margin: 24px; color: #222; max-width: 1400px; }
h1 { font-size: 22px; } h2 { font-size: 18px; border-bottom: 1px solid #ccc; padding-bottom: 4px; margin-top: 32px; }
h3 { font-size: 15px; } .source { color: #666; font-size: 12px; margin-top: -8px; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
figure.plot { margin: 0; border: 1px solid #ddd; padding: 6px; background: #fff; width: min-content; }
figure.plot figcaption { font-size: 12px; color: #333; }
table { border-collapse: collapse; font-size: 12px; margin: 8px 0; }
th, td { border: 1px solid #ddd; padding: 2px 6px; text-align: right; }
th { background: #f4f4f4; text-align: left; } .note { color: #a33; }
)";

}  // namespace

std::string_view ResultKindName(ResultKind kind) {
  switch (kind) {
    case ResultKind::kCalibration: return "calibration";
    case ResultKind::kHandEye: return "handeye";
    case ResultKind::kValidation: return "validation";
    case ResultKind::kZeros: return "zeros";
    case ResultKind::kSimulate: return "simulate";
    case ResultKind::kDemo: return "demo";
  }
  return "";
}

ResultKind DetectResultKind(const JsonDocument& doc) {
  const nlohmann::json& j = doc.json;
  if (!j.is_object()) JsonField(j, doc.file).Fail("expected an object (a result file of eyeinhand)");
  if (j.contains("estimates") && j.contains("all_within")) return ResultKind::kDemo;
  if (j.contains("tables") && j.contains("trials")) return ResultKind::kSimulate;
  if (j.contains("procedures")) return ResultKind::kZeros;
  if (j.contains("chain")) return ResultKind::kValidation;
  if (j.contains("wrist_from_cam") || j.contains("base_from_cam")) return ResultKind::kHandEye;
  if (j.contains("camera") && j.contains("views") && j.contains("c2")) return ResultKind::kCalibration;
  JsonField(j, doc.file)
      .Fail("not a result of eyeinhand (RESULT.json of calibrate, X.json of handeye, the JSON of validate, zeros, "
            "simulate or demo)");
}

std::vector<std::string> ExpectedPlots(ResultKind kind) {
  switch (kind) {
    case ResultKind::kCalibration: return {"residual-vectors", "residual-histogram", "distortion-field", "coverage"};
    case ResultKind::kHandEye:
      return {"chain-spread-rotation", "chain-spread-translation", "leave-one-out-rotation", "leave-one-out-translation"};
    case ResultKind::kValidation:
      return {"chain-spread-rotation", "chain-spread-translation", "chain-positions", "held-out-rotation",
              "held-out-translation"};
    case ResultKind::kZeros: return {"zeros-errors"};
    case ResultKind::kSimulate: return {"mc-histogram"};
    case ResultKind::kDemo: return {"demo-estimates"};
  }
  return {};
}

std::string ResultSection(const JsonDocument& doc) {
  switch (DetectResultKind(doc)) {
    case ResultKind::kCalibration: return CalibrationSection(doc);
    case ResultKind::kHandEye: return HandEyeSection(doc);
    case ResultKind::kValidation: return ValidationSection(doc);
    case ResultKind::kZeros: return ZerosSection(doc);
    case ResultKind::kSimulate: return SimulateSection(doc);
    case ResultKind::kDemo: return DemoSection(doc);
  }
  return "";
}

std::string ReportPage(const std::string& title, const std::vector<JsonDocument>& docs) {
  std::string sections;
  for (const JsonDocument& d : docs) sections += ResultSection(d);
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; "
         "img-src data:\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<title>" + HtmlEscape(title) + "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n<h1>" +
         HtmlEscape(title) + "</h1>\n" + sections + "</body>\n</html>\n";
}

std::vector<JsonDocument> ReadDemoStageFiles(const std::string& demo_path) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(demo_path).parent_path();
  std::vector<JsonDocument> docs;
  for (const char* name : {"zeros.json", "RESULT.json", "X.json", "validation.json"}) {
    const fs::path p = dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    docs.push_back(ReadJsonFile(p.string()));
  }
  return docs;
}

}  // namespace eyeinhand::report
