#include "report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace eyeinhand::report {

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Num(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string ExactNum(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

const char* PaletteColour(int index) {
  static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  constexpr int n = sizeof kColours / sizeof kColours[0];
  return kColours[((index % n) + n) % n];
}

Range RangeOf(const std::vector<double>& values, double pad) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(lo <= hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
    const double h = std::max(1.0, std::abs(lo)) * 0.5;
    return {lo - h, hi + h};
  }
  const double p = (hi - lo) * pad;
  return {lo - p, hi + p};
}

namespace {

std::string F(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}

std::string TitleElement(const std::string& title) {
  return title.empty() ? "" : "<title>" + HtmlEscape(title) + "</title>";
}

// Tick positions: a step of 1, 2 or 5 times a power of ten giving about `target` ticks.
std::vector<double> Ticks(Range r, int target) {
  std::vector<double> ticks;
  const double span = r.hi - r.lo;
  if (!(span > 0.0) || !std::isfinite(span)) return ticks;
  const double raw = span / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = p;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * p;
    if (step >= raw) break;
  }
  for (double t = std::ceil(r.lo / step) * step; t <= r.hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

}  // namespace

SvgPlot::SvgPlot(std::string kind, int width, int height, Range x, Range y, bool y_down, bool equal_aspect)
    : kind_(std::move(kind)), width_(width), height_(height), x_(x), y_(y), y_down_(y_down) {
  left_ = 58.0;
  right_ = width - 12.0;
  top_ = 12.0;
  bottom_ = height - 40.0;
  if (equal_aspect) {
    const double sx = (right_ - left_) / (x_.hi - x_.lo);
    const double sy = (bottom_ - top_) / (y_.hi - y_.lo);
    if (sx > sy) right_ = left_ + sy * (x_.hi - x_.lo);
    else bottom_ = top_ + sx * (y_.hi - y_.lo);
  }
}

double SvgPlot::X(double x) const { return left_ + (x - x_.lo) / (x_.hi - x_.lo) * (right_ - left_); }

double SvgPlot::Y(double y) const {
  const double f = (y - y_.lo) / (y_.hi - y_.lo);
  return y_down_ ? top_ + f * (bottom_ - top_) : bottom_ - f * (bottom_ - top_);
}

void SvgPlot::Axes(const std::string& x_label, const std::string& y_label) {
  body_ += "<rect class=\"frame\" x=\"" + F(left_) + "\" y=\"" + F(top_) + "\" width=\"" + F(right_ - left_) +
           "\" height=\"" + F(bottom_ - top_) + "\" fill=\"none\" stroke=\"#444\"/>";
  for (double t : Ticks(x_, 6)) {
    const double px = X(t);
    body_ += "<line x1=\"" + F(px) + "\" y1=\"" + F(bottom_) + "\" x2=\"" + F(px) + "\" y2=\"" + F(bottom_ + 4) +
             "\" stroke=\"#444\"/>";
    body_ += "<text x=\"" + F(px) + "\" y=\"" + F(bottom_ + 15) + "\" font-size=\"10\" text-anchor=\"middle\">" +
             Num(t) + "</text>";
  }
  for (double t : Ticks(y_, 5)) {
    const double py = Y(t);
    body_ += "<line x1=\"" + F(left_ - 4) + "\" y1=\"" + F(py) + "\" x2=\"" + F(left_) + "\" y2=\"" + F(py) +
             "\" stroke=\"#444\"/>";
    body_ += "<text x=\"" + F(left_ - 6) + "\" y=\"" + F(py + 3) + "\" font-size=\"10\" text-anchor=\"end\">" +
             Num(t) + "</text>";
  }
  body_ += "<text x=\"" + F((left_ + right_) / 2) + "\" y=\"" + F(bottom_ + 32) +
           "\" font-size=\"11\" text-anchor=\"middle\">" + HtmlEscape(x_label) + "</text>";
  body_ += "<text transform=\"translate(12," + F((top_ + bottom_) / 2) +
           ") rotate(-90)\" font-size=\"11\" text-anchor=\"middle\">" + HtmlEscape(y_label) + "</text>";
}

void SvgPlot::Point(double x, double y, double radius_px, const char* colour, const std::string& title) {
  body_ += "<circle class=\"mark\" cx=\"" + F(X(x)) + "\" cy=\"" + F(Y(y)) + "\" r=\"" + F(radius_px) +
           "\" fill=\"" + colour + "\">" + TitleElement(title) + "</circle>";
  ++marks_;
}

void SvgPlot::Arrow(double x, double y, double dx, double dy, const char* colour, const std::string& title) {
  const double x0 = X(x), y0 = Y(y), x1 = X(x + dx), y1 = Y(y + dy);
  std::string path = "M" + F(x0) + " " + F(y0) + "L" + F(x1) + " " + F(y1);
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len > 3.0) {  // a head of 3 px on arrows long enough to show one
    const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
    const double h = std::min(4.0, 0.4 * len);
    path += "M" + F(x1 - h * ux - 0.5 * h * uy) + " " + F(y1 - h * uy + 0.5 * h * ux) + "L" + F(x1) + " " + F(y1) +
            "L" + F(x1 - h * ux + 0.5 * h * uy) + " " + F(y1 - h * uy - 0.5 * h * ux);
  }
  body_ += "<path class=\"mark\" d=\"" + path + "\" stroke=\"" + colour +
           "\" stroke-width=\"1.2\" fill=\"none\" stroke-linecap=\"round\">" + TitleElement(title) + "</path>";
  ++marks_;
}

void SvgPlot::Bar(double x0, double x1, double base, double top, const char* colour, const std::string& title) {
  const double px0 = X(x0), px1 = X(x1), py0 = Y(base), py1 = Y(top);
  body_ += "<rect class=\"mark\" x=\"" + F(std::min(px0, px1)) + "\" y=\"" + F(std::min(py0, py1)) + "\" width=\"" +
           F(std::abs(px1 - px0)) + "\" height=\"" + F(std::max(0.5, std::abs(py1 - py0))) + "\" fill=\"" + colour +
           "\">" + TitleElement(title) + "</rect>";
  ++marks_;
}

void SvgPlot::Polyline(const std::vector<double>& xs, const std::vector<double>& ys, const char* colour,
                       double width_px, bool dashed) {
  std::string points;
  for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
    points += F(X(xs[i])) + "," + F(Y(ys[i])) + " ";
  }
  body_ += "<polyline class=\"mark\" points=\"" + points + "\" fill=\"none\" stroke=\"" + colour +
           "\" stroke-width=\"" + F(width_px) + "\"" + (dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>";
  ++marks_;
}

void SvgPlot::ErrorBar(double x, double y0, double y1, const char* colour) {
  const double px = X(x), a = Y(y0), b = Y(y1);
  body_ += "<path class=\"mark\" d=\"M" + F(px) + " " + F(a) + "L" + F(px) + " " + F(b) + "M" + F(px - 4) + " " +
           F(a) + "L" + F(px + 4) + " " + F(a) + "M" + F(px - 4) + " " + F(b) + "L" + F(px + 4) + " " + F(b) +
           "\" stroke=\"" + colour + "\" stroke-width=\"1.2\" fill=\"none\"/>";
  ++marks_;
}

void SvgPlot::Rect(double x0, double y0, double x1, double y1, const char* fill, const char* stroke, double opacity) {
  const double px0 = X(x0), px1 = X(x1), py0 = Y(y0), py1 = Y(y1);
  body_ += "<rect x=\"" + F(std::min(px0, px1)) + "\" y=\"" + F(std::min(py0, py1)) + "\" width=\"" +
           F(std::abs(px1 - px0)) + "\" height=\"" + F(std::abs(py1 - py0)) + "\" fill=\"" + fill + "\" stroke=\"" +
           stroke + "\" fill-opacity=\"" + F(opacity) + "\"/>";
}

void SvgPlot::GuideLine(double x0, double y0, double x1, double y1, const char* colour, bool dashed) {
  body_ += "<line x1=\"" + F(X(x0)) + "\" y1=\"" + F(Y(y0)) + "\" x2=\"" + F(X(x1)) + "\" y2=\"" + F(Y(y1)) +
           "\" stroke=\"" + colour + "\"" + (dashed ? " stroke-dasharray=\"4 3\"" : "") + "/>";
}

void SvgPlot::Text(double x, double y, const std::string& text, const char* anchor, int size_px) {
  body_ += "<text x=\"" + F(X(x)) + "\" y=\"" + F(Y(y)) + "\" font-size=\"" + std::to_string(size_px) +
           "\" text-anchor=\"" + anchor + "\">" + HtmlEscape(text) + "</text>";
}

void SvgPlot::Legend(const std::vector<std::pair<std::string, const char*>>& entries) {
  double y = top_ + 14;
  for (const auto& [label, colour] : entries) {
    body_ += "<rect x=\"" + F(right_ - 150) + "\" y=\"" + F(y - 8) + "\" width=\"10\" height=\"10\" fill=\"" +
             colour + "\"/><text x=\"" + F(right_ - 135) + "\" y=\"" + F(y + 1) + "\" font-size=\"10\">" +
             HtmlEscape(label) + "</text>";
    y += 14;
  }
}

std::string SvgPlot::Figure(const std::string& caption, const std::string& id) const {
  std::string out = "<figure class=\"plot\" data-plot=\"" + HtmlEscape(kind_) + "\" data-marks=\"" +
                    std::to_string(marks_) + "\"";
  if (!id.empty()) out += " id=\"" + HtmlEscape(id) + "\"";
  out += "><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width_) + "\" height=\"" +
         std::to_string(height_) + "\" viewBox=\"0 0 " + std::to_string(width_) + " " + std::to_string(height_) +
         "\" font-family=\"sans-serif\">" + body_ + "</svg><figcaption>" + HtmlEscape(caption) +
         "</figcaption></figure>\n";
  return out;
}

int BinIndex(double x, Range range, int bins) {
  // Halves first: hi - lo overflows for a range of +-1e308.
  const double fraction = (0.5 * x - 0.5 * range.lo) / (0.5 * range.hi - 0.5 * range.lo);
  const double last = std::max(bins, 1) - 1.0;
  if (!(fraction > 0.0)) return 0;  // also NaN: an empty or inverted range, or x NaN
  return static_cast<int>(std::min(fraction * (last + 1.0), last));
}

std::vector<int> Histogram(const std::vector<double>& values, Range range, int bins) {
  std::vector<int> counts(std::max(bins, 1), 0);
  for (double v : values) {
    if (!std::isfinite(v) || v < range.lo || v > range.hi) continue;
    ++counts[BinIndex(v, range, bins)];
  }
  return counts;
}

}  // namespace eyeinhand::report
