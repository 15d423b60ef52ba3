// Inline SVG plots for the HTML report (apps/report): a plot maps a data rectangle onto a fixed
// pixel area with axes, and collects marks (points, arrows, bars, lines). Every data element is a
// "mark" (class="mark"), so tests and the browser check can count what a plot shows. No script, no
// external resource: the SVG is text to paste into the page.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace eyeinhand::report {

// "&<>\"'" escaped for HTML text and attribute values.
std::string HtmlEscape(std::string_view text);
// A number for display (%.6g), and exactly (%.17g: parses back to the same double).
std::string Num(double x);
std::string ExactNum(double x);

// A colour of a categorical palette (index modulo its size).
const char* PaletteColour(int index);

struct Range {
  double lo = 0.0, hi = 1.0;
};

// The smallest range holding every value (with `pad` of its width on each side); [v - 1, v + 1]
// for a single value, [0, 1] for none.
Range RangeOf(const std::vector<double>& values, double pad = 0.05);

class SvgPlot {
 public:
  // `kind` names the plot (data-plot attribute); `x`/`y` the data range; with `y_down` the y axis
  // grows downwards (image coordinates). `equal_aspect`: one data unit is as long on both axes (the
  // area is shrunk to fit).
  SvgPlot(std::string kind, int width, int height, Range x, Range y, bool y_down = false,
          bool equal_aspect = false);

  double X(double x) const;  // data -> pixel
  double Y(double y) const;

  // Frame, ticks and labels.
  void Axes(const std::string& x_label, const std::string& y_label);
  // Marks. Colours are CSS colours; `title` is a tooltip (<title>).
  void Point(double x, double y, double radius_px, const char* colour, const std::string& title = "");
  void Arrow(double x, double y, double dx, double dy, const char* colour, const std::string& title = "");
  // A bar from y = base to y = top over [x0, x1].
  void Bar(double x0, double x1, double base, double top, const char* colour, const std::string& title = "");
  void Polyline(const std::vector<double>& xs, const std::vector<double>& ys, const char* colour,
                double width_px = 1.5, bool dashed = false);
  // Vertical error bar with caps at x over [y0, y1].
  void ErrorBar(double x, double y0, double y1, const char* colour);
  // Not marks: guides and text.
  void Rect(double x0, double y0, double x1, double y1, const char* fill, const char* stroke,
            double opacity = 1.0);
  void GuideLine(double x0, double y0, double x1, double y1, const char* colour, bool dashed = true);
  void Text(double x, double y, const std::string& text, const char* anchor = "middle", int size_px = 11);
  void Legend(const std::vector<std::pair<std::string, const char*>>& entries);

  int marks() const { return marks_; }
  // <figure class="plot" data-plot=KIND data-marks=N><svg>...</svg><figcaption>...</figcaption>.
  std::string Figure(const std::string& caption, const std::string& id = "") const;

 private:
  std::string kind_;
  int width_, height_;
  Range x_, y_;
  bool y_down_;
  double left_, right_, top_, bottom_;  // plot area in pixels
  std::string body_;
  int marks_ = 0;
};

// The bin of `x` among `bins` equal bins over `range`, clamped to [0, bins - 1] (0 for NaN); safe for
// any double and any range (no conversion of an out-of-range value to int).
int BinIndex(double x, Range range, int bins);

// A histogram of `values` in `bins` equal bins over `range`: counts per bin.
std::vector<int> Histogram(const std::vector<double>& values, Range range, int bins);

}  // namespace eyeinhand::report
