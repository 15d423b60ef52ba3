#include "support/datasets.h"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

std::string Label(const std::filesystem::path& file) { return file.string(); }

// A whole token as a finite double.
bool ParseNumber(const std::string& token, double* value) {
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), *value);
  return ec == std::errc() && ptr == token.data() + token.size() && std::isfinite(*value);
}

[[noreturn]] void Fail(const std::filesystem::path& file, const std::string& what) {
  throw InputError(Label(file) + ": " + what);
}

// Numbers of a file, one vector per non-empty line.
std::vector<std::vector<double>> ReadRows(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) Fail(file, "cannot be read");
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::vector<double> row;
    std::string token;
    while (ls >> token) {
      double v = 0.0;
      if (!ParseNumber(token, &v))
        Fail(file, "line " + std::to_string(line_no) + ": '" + token + "' is not a finite number");
      row.push_back(v);
    }
    if (!row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::vector<double> ReadNumbers(const std::filesystem::path& file, bool stop_at_text) {
  std::ifstream in(file);
  if (!in) Fail(file, "cannot be read");
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    double v = 0.0;
    if (!ParseNumber(token, &v)) {
      if (stop_at_text) break;
      Fail(file, "token " + std::to_string(values.size() + 1) + " '" + token +
                     "' is not a finite number");
    }
    values.push_back(v);
  }
  return values;
}

std::vector<View> ReadZhangDataset(const std::filesystem::path& model_file,
                                   const std::vector<std::filesystem::path>& data_files) {
  const std::vector<double> model = ReadNumbers(model_file);
  if (model.empty() || model.size() % 2 != 0)
    Fail(model_file, "expected pairs x y, got " + std::to_string(model.size()) + " numbers");
  std::vector<View> views;
  for (const auto& data_file : data_files) {
    const std::vector<double> image = ReadNumbers(data_file);
    if (image.size() != model.size())
      Fail(data_file, "has " + std::to_string(image.size()) + " numbers, the model file " +
                          std::to_string(model.size()));
    View view;
    view.name = data_file.stem().string();
    for (size_t i = 0; i < model.size(); i += 2) {
      PointObservation p;
      p.object = {model[i], model[i + 1], 0.0};
      p.image = {image[i], image[i + 1]};
      view.points.push_back(p);
    }
    views.push_back(std::move(view));
  }
  return views;
}

View ReadXyzUvTable(const std::filesystem::path& file) {
  const auto rows = ReadRows(file);
  if (rows.empty()) Fail(file, "no points");
  View view;
  view.name = file.stem().string();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != 5)
      Fail(file, "row " + std::to_string(i + 1) + " has " + std::to_string(rows[i].size()) +
                     " numbers, expected 5 (x y z u v)");
    PointObservation p;
    p.object = {rows[i][0], rows[i][1], rows[i][2]};
    p.image = {rows[i][3], rows[i][4]};
    view.points.push_back(p);
  }
  return view;
}

Eigen::Matrix3d WillsonRotation(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Rigid3 WillsonTsaiCamera::CamFromWorld() const {
  return {WillsonRotation(r.x(), r.y(), r.z()), t};
}

bool WillsonTsaiCamera::Project(const Eigen::Vector3d& x_world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d xc = CamFromWorld() * x_world;
  if (!(xc.z() > 0.0)) return false;
  const double xu = f * xc.x() / xc.z(), yu = f * xc.y() / xc.z();
  // Xu = Xd (1 + kappa1 Rd^2): solve for the distorted radius rd along the same direction.
  const double ru = std::hypot(xu, yu);
  double rd = ru;
  if (kappa1 != 0.0 && ru > 0.0) {
    bool converged = false;
    for (int it = 0; it < 50; ++it) {
      const double g = rd * (1.0 + kappa1 * rd * rd) - ru;
      const double dg = 1.0 + 3.0 * kappa1 * rd * rd;
      if (!(dg > 0.0)) return false;
      const double step = g / dg;
      rd -= step;
      if (std::abs(step) <= 1e-15 * (1.0 + rd)) {
        converged = true;
        break;
      }
    }
    if (!converged) return false;
  }
  const double scale = ru > 0.0 ? rd / ru : 1.0;
  *pixel = {sx * xu * scale / dpx + cx, yu * scale / dpy + cy};
  return true;
}

WillsonTsaiCamera ReadWillsonTsaiCamera(const std::filesystem::path& file) {
  // Skips a header line of text (ecal output) by reading numbers after the first numeric token.
  std::ifstream in(file);
  if (!in) Fail(file, "cannot be read");
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    double x = 0.0;
    if (ParseNumber(token, &x)) v.push_back(x);
  }
  if (v.size() != 19) Fail(file, "expected 19 numbers (dump_cp_cc_data), got " + std::to_string(v.size()));
  WillsonTsaiCamera c;
  c.ncx = v[0], c.nfx = v[1], c.dx = v[2], c.dy = v[3], c.dpx = v[4], c.dpy = v[5];
  c.cx = v[6], c.cy = v[7], c.sx = v[8], c.f = v[9], c.kappa1 = v[10];
  c.t = {v[11], v[12], v[13]};
  c.r = {v[14], v[15], v[16]};
  c.p1 = v[17], c.p2 = v[18];
  if (!(c.dpx > 0.0 && c.dpy > 0.0 && c.f > 0.0)) Fail(file, "dpx, dpy and f must be positive");
  return c;
}

OpenCvCalib1Dataset ReadOpenCvCalib1(const std::filesystem::path& file) {
  const std::vector<double> v = ReadNumbers(file, /*stop_at_text=*/true);
  size_t k = 0;
  auto need = [&](size_t n, const char* what) {
    if (k + n > v.size()) Fail(file, std::string("ends before ") + what);
  };
  auto as_count = [&](double x, const char* what) {
    if (!(x >= 1.0 && x <= 1e6 && x == std::floor(x))) Fail(file, std::string(what) + " is not a positive integer");
    return static_cast<int>(x);
  };
  OpenCvCalib1Dataset d;
  need(6, "the header (size, grid, number of images, value)");
  d.width = as_count(v[0], "image width");
  d.height = as_count(v[1], "image height");
  d.grid_cols = as_count(v[2], "grid columns");
  d.grid_rows = as_count(v[3], "grid rows");
  const int n_views = as_count(v[4], "number of images");
  k = 6;  // v[5]: the unexplained value (INDEX.md)
  const size_t per_view = static_cast<size_t>(d.grid_cols) * d.grid_rows;
  need(n_views * per_view * 5, "the object and image points");
  d.views.resize(n_views);
  for (int j = 0; j < n_views; ++j) {
    d.views[j].name = "image" + std::to_string(j + 1);
    d.views[j].points.resize(per_view);
    for (size_t i = 0; i < per_view; ++i, k += 3)
      d.views[j].points[i].object = {v[k], v[k + 1], v[k + 2]};
  }
  for (int j = 0; j < n_views; ++j)
    for (size_t i = 0; i < per_view; ++i, k += 2) d.views[j].points[i].image = {v[k], v[k + 1]};
  need(8 + 12 * n_views, "the expected fc, cc, kc, rotations and translations");
  d.fc = {v[k], v[k + 1]};
  d.cc = {v[k + 2], v[k + 3]};
  d.kc = {v[k + 4], v[k + 5], v[k + 6], v[k + 7]};
  k += 8;
  d.cam_from_object.resize(n_views);
  for (int j = 0; j < n_views; ++j, k += 9) {
    Eigen::Matrix3d b;
    b << v[k], v[k + 1], v[k + 2], v[k + 3], v[k + 4], v[k + 5], v[k + 6], v[k + 7], v[k + 8];
    d.cam_from_object[j].rotation = b.transpose();
  }
  for (int j = 0; j < n_views; ++j, k += 3) d.cam_from_object[j].translation = {v[k], v[k + 1], v[k + 2]};
  const size_t n_sd = 18 + 6 * static_cast<size_t>(n_views);
  need(n_sd + 2, "the standard deviations and the pixel error");
  d.stddev.assign(v.begin() + k, v.begin() + k + n_sd);
  k += n_sd;
  d.pixel_error = {v[k], v[k + 1]};
  return d;
}

}  // namespace eyeinhand
