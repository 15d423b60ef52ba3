#include "eyeinhand/image/render.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "eyeinhand/image/disk_projection.h"

namespace eyeinhand {
namespace {

// v clamped to [lo, hi] in double, then converted: a projected coordinate far outside the image
// (a disk seen at a grazing angle just in front of the camera) does not fit an int. NaN gives lo.
int ClampedIndex(double v, int lo, int hi) {
  return v > lo ? static_cast<int>(std::min(v, static_cast<double>(hi))) : lo;
}

// Largest image RenderTarget makes: it holds about 18 bytes per pixel while rendering (~600 MB).
constexpr long long kMaxRenderPixels = 1LL << 25;

using Poly = std::vector<Eigen::Vector2d>;

// Sutherland-Hodgman against one axis-aligned half-plane: keep coord(axis) <= / >= bound.
Poly ClipAxis(const Poly& in, int axis, double bound, bool keep_below) {
  Poly out;
  if (in.empty()) return out;
  out.reserve(in.size() + 4);
  auto inside = [&](const Eigen::Vector2d& p) { return keep_below ? p[axis] <= bound : p[axis] >= bound; };
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d& a = in[i];
    const Eigen::Vector2d& b = in[(i + 1) % in.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (bound - a[axis]) / (b[axis] - a[axis]);
      Eigen::Vector2d p = a + t * (b - a);
      p[axis] = bound;
      out.push_back(p);
    }
  }
  return out;
}

// Signed area of the segment p0 -> p1 accumulated into cells (font-rs style, R. Levien): after a
// prefix sum along each row, cell (x, y) holds the signed coverage of the unit square
// [x, x+1] x [y, y+1]. Coordinates: 0 <= x <= w, 0 <= y <= h; `acc` is (w + 2) x h.
void AccumulateLine(Eigen::Vector2d p0, Eigen::Vector2d p1, int w, int h, double* acc) {
  if (p0.y() == p1.y()) return;
  double dir = 1.0;
  if (p0.y() > p1.y()) {
    std::swap(p0, p1);
    dir = -1.0;
  }
  const int stride = w + 2;
  const double dxdy = (p1.x() - p0.x()) / (p1.y() - p0.y());
  // The end points lie in [0, w] x [0, h] (the polygon is clipped); x at each row boundary is
  // computed from p0 (not accumulated) and clamped to [0, w], so rounding never indexes outside
  // the row (cells 0 .. w + 1).
  auto x_at = [&](double y) { return std::clamp(p0.x() + dxdy * (y - p0.y()), 0.0, static_cast<double>(w)); };
  double x = std::clamp(p0.x(), 0.0, static_cast<double>(w));
  const int y_begin = std::max(0, static_cast<int>(std::floor(p0.y())));
  const int y_end = std::min(h, static_cast<int>(std::ceil(p1.y())));
  for (int y = y_begin; y < y_end; ++y) {
    double* line = acc + static_cast<size_t>(y) * stride;
    const double y_next = std::min<double>(y + 1, p1.y());
    const double dy = y_next - std::max<double>(y, p0.y());
    const double xnext = y_next == p1.y() ? std::clamp(p1.x(), 0.0, static_cast<double>(w)) : x_at(y_next);
    const double d = dy * dir;
    const double x0 = std::min(x, xnext), x1 = std::max(x, xnext);
    const double x0floor = std::floor(x0);
    const int x0i = static_cast<int>(x0floor);
    const double x1ceil = std::ceil(x1);
    const int x1i = static_cast<int>(x1ceil);
    if (x1i <= x0i + 1) {
      const double xmf = 0.5 * (x + xnext) - x0floor;
      line[x0i] += d - d * xmf;
      line[x0i + 1] += d * xmf;
    } else {
      const double s = 1.0 / (x1 - x0);
      const double x0f = x0 - x0floor;
      const double a0 = 0.5 * s * (1.0 - x0f) * (1.0 - x0f);
      const double x1f = x1 - x1ceil + 1.0;
      const double am = 0.5 * s * x1f * x1f;
      line[x0i] += d * a0;
      if (x1i == x0i + 2) {
        line[x0i + 1] += d * (1.0 - a0 - am);
      } else {
        const double a1 = s * (1.5 - x0f);
        line[x0i + 1] += d * (a1 - a0);
        for (int xi = x0i + 2; xi < x1i - 1; ++xi) line[xi] += d * s;
        const double a2 = a1 + (x1i - x0i - 3) * s;
        line[x1i - 1] += d * (1.0 - a2 - am);
      }
      line[x1i] += d * am;
    }
    x = xnext;
  }
}

void GaussianBlur(double sigma, int w, int h, std::vector<double>* img) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.5 * sigma)));
  std::vector<double> k(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k) v /= sum;
  auto mirror = [](int i, int n) {
    while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
    return i;
  };
  std::vector<double> tmp(img->size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * (*img)[static_cast<size_t>(y) * w + mirror(x + i, w)];
      tmp[static_cast<size_t>(y) * w + x] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * tmp[static_cast<size_t>(mirror(y + i, h)) * w + x];
      (*img)[static_cast<size_t>(y) * w + x] = s;
    }
}

// Radiometry: illumination gain, blur, noise, rounding to the bit depth. `img` holds the grey
// level (fraction of white) before the gain.
GrayImage FinishImage(std::vector<double> img, int w, int h, const RenderOptions& options) {
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double gain = 1.0 + options.gradient.x() * (x - 0.5 * w) / w +
                          options.gradient.y() * (y - 0.5 * h) / h;
      img[static_cast<size_t>(y) * w + x] *= gain;
    }
  if (options.blur_sigma_px > 0.0) GaussianBlur(options.blur_sigma_px, w, h, &img);
  const int max_value = options.bit_depth == 16 ? 65535 : 255;
  GrayImage out(w, h, max_value);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i < img.size(); ++i) {
    double v = img[i] * max_value;
    if (options.noise_sigma > 0.0) v += options.noise_sigma * normal(rng);
    out.pixels[i] = static_cast<uint16_t>(std::clamp(std::lround(v), 0L, static_cast<long>(max_value)));
  }
  return out;
}

// Appends the image of the object-plane segment a -> b (b excluded) to `out`, bisecting until the
// projected midpoint of each piece is within `tol` px of its chord. False if a point is behind.
bool ProjectEdge(const Camera& camera, const Rigid3& cam_from_object, const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b, const Eigen::Vector2d& pa, const Eigen::Vector2d& pb, double tol,
                 int depth, std::vector<Eigen::Vector2d>* out) {
  const Eigen::Vector2d m = 0.5 * (a + b);
  Eigen::Vector2d pm;
  if (!camera.Project(cam_from_object * Eigen::Vector3d(m.x(), m.y(), 0.0), &pm)) return false;
  if (depth >= 20 || (pm - 0.5 * (pa + pb)).norm() <= tol) {
    out->push_back(pa);
    return true;
  }
  return ProjectEdge(camera, cam_from_object, a, m, pa, pm, tol, depth + 1, out) &&
         ProjectEdge(camera, cam_from_object, m, b, pm, pb, tol, depth + 1, out);
}

bool CheckCommon(const Camera& camera, const RenderOptions& options, int* w, int* h, std::string* message) {
  std::string why;
  if (!options.IsValid(&why)) {
    *message = "render options: " + why;
    return false;
  }
  if (!camera.IsValid(&why)) {
    *message = "camera: " + why;
    return false;
  }
  *w = options.width > 0 ? options.width : camera.width();
  *h = options.height > 0 ? options.height : camera.height();
  if (*w <= 0 || *h <= 0) {
    *message = "image size is zero";
    return false;
  }
  return true;
}

}  // namespace

PlanarRenderResult RenderPlanarPolygons(const Camera& camera, const Rigid3& cam_from_object,
                                        const std::vector<PlanarPolygon>& polygons,
                                        const RenderOptions& options) {
  PlanarRenderResult r;
  int w = 0, h = 0;
  if (!CheckCommon(camera, options, &w, &h, &r.message)) return r;
  std::vector<double> base(static_cast<size_t>(w) * h, options.background);
  std::vector<double> coverage(base.size());
  std::vector<Eigen::Vector2d> projected, image_poly;
  for (size_t k = 0; k < polygons.size(); ++k) {
    const PlanarPolygon& poly = polygons[k];
    if (poly.vertices.size() < 3) continue;
    if (!(poly.level >= 0.0 && poly.level <= 1.0)) {
      r.message = "polygon " + std::to_string(k) + ": level must be in [0, 1]";
      return r;
    }
    const size_t n = poly.vertices.size();
    projected.resize(n);
    for (size_t i = 0; i < n; ++i)
      if (!camera.Project(cam_from_object * Eigen::Vector3d(poly.vertices[i].x(), poly.vertices[i].y(), 0.0),
                          &projected[i])) {
        r.message = "polygon " + std::to_string(k) + " is not in front of the camera";
        return r;
      }
    image_poly.clear();
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i + 1) % n;
      if (!ProjectEdge(camera, cam_from_object, poly.vertices[i], poly.vertices[j], projected[i], projected[j],
                       options.max_chord_error_px, 0, &image_poly)) {
        r.message = "polygon " + std::to_string(k) + " is not in front of the camera";
        return r;
      }
    }
    // Coverage of this polygon alone (so that the clamp to 1 acts per polygon), then its level.
    // Only the polygon's bounding box is touched (and zeroed again).
    AccumulatePolygonCoverage(image_poly, w, h, &coverage);
    Eigen::Vector2d lo = image_poly[0], hi = image_poly[0];
    for (const auto& q : image_poly) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const int x0 = ClampedIndex(std::floor(lo.x()) - 1, 0, w);
    const int x1 = ClampedIndex(std::ceil(hi.x()) + 2, 0, w);
    const int y0 = ClampedIndex(std::floor(lo.y()) - 1, 0, h);
    const int y1 = ClampedIndex(std::ceil(hi.y()) + 2, 0, h);
    const double d = poly.level - options.background;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        double& c = coverage[static_cast<size_t>(y) * w + x];
        base[static_cast<size_t>(y) * w + x] += d * std::min(1.0, c);
        c = 0.0;
      }
  }
  r.image = FinishImage(std::move(base), w, h, options);
  r.status = Status::kOk;
  return r;
}

std::vector<PlanarPolygon> ChessboardPolygons(const ChessboardTarget& target, double black) {
  std::vector<PlanarPolygon> out;
  const double s = target.square;
  for (int j = -1; j < target.rows; ++j)
    for (int i = -1; i < target.cols; ++i)
      if (ChessboardTarget::SquareIsBlack(i, j))
        out.push_back({{{i * s, j * s}, {(i + 1) * s, j * s}, {(i + 1) * s, (j + 1) * s}, {i * s, (j + 1) * s}}, black});
  return out;
}

ChessboardRenderResult RenderChessboard(const Camera& camera, const Rigid3& cam_from_object,
                                        const ChessboardTarget& target, const RenderOptions& options) {
  ChessboardRenderResult r;
  if (target.rows < 2 || target.cols < 2 || !(target.square > 0.0) || !std::isfinite(target.square)) {
    r.message = "chessboard: need rows, cols >= 2 and square > 0";
    return r;
  }
  const PlanarRenderResult p =
      RenderPlanarPolygons(camera, cam_from_object, ChessboardPolygons(target, options.disk), options);
  r.message = p.message;
  if (!p.IsUsable()) return r;
  r.image = p.image;
  const double m = r.inside_margin_px;
  for (int row = 0; row < target.rows; ++row)
    for (int col = 0; col < target.cols; ++col) {
      RenderedCorner c;
      c.row = row;
      c.col = col;
      c.object = target.Corner(row, col);
      c.in_front = camera.Project(cam_from_object * c.object, &c.px);
      c.inside = c.in_front && c.px.x() >= m && c.px.y() >= m && c.px.x() <= r.image.width - 1 - m &&
                 c.px.y() <= r.image.height - 1 - m;
      r.corners.push_back(c);
    }
  r.status = Status::kOk;
  return r;
}

bool RenderOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 0 || height < 0 || width > 32768 || height > 32768) return fail("image size out of range");
  if (static_cast<long long>(width) * height > kMaxRenderPixels)
    return fail("image size above the limit of " + std::to_string(kMaxRenderPixels) + " pixels");
  if (bit_depth != 8 && bit_depth != 16) return fail("bit_depth must be 8 or 16");
  if (!(background >= 0.0 && background <= 1.0 && disk >= 0.0 && disk <= 1.0))
    return fail("background and disk levels must be in [0, 1]");
  if (!gradient.allFinite() || std::abs(gradient.x()) >= 1.0 || std::abs(gradient.y()) >= 1.0)
    return fail("gradient components must be in (-1, 1)");
  if (!(blur_sigma_px >= 0.0 && blur_sigma_px <= 50.0)) return fail("blur_sigma_px must be in [0, 50]");
  if (!(noise_sigma >= 0.0 && std::isfinite(noise_sigma))) return fail("noise_sigma must be >= 0");
  if (!(max_chord_error_px > 0.0)) return fail("max_chord_error_px must be > 0");
  return true;
}

void AccumulatePolygonCoverage(const std::vector<Eigen::Vector2d>& polygon, int width, int height,
                               std::vector<double>* coverage) {
  EYEINHAND_CHECK(coverage->size() == static_cast<size_t>(width) * height, "coverage buffer size");
  // Raster coordinates: pixel i covers [i, i+1].
  Poly p(polygon.size());
  for (size_t i = 0; i < polygon.size(); ++i) p[i] = polygon[i] + Eigen::Vector2d(0.5, 0.5);
  p = ClipAxis(p, 0, 0.0, false);
  p = ClipAxis(p, 0, width, true);
  p = ClipAxis(p, 1, 0.0, false);
  p = ClipAxis(p, 1, height, true);
  if (p.size() < 3) return;
  Eigen::Vector2d lo = p[0], hi = p[0];
  for (const auto& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x())));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y())));
  const int x1 = std::min(width, static_cast<int>(std::ceil(hi.x())));
  const int y1 = std::min(height, static_cast<int>(std::ceil(hi.y())));
  const int bw = x1 - x0, bh = y1 - y0;
  if (bw <= 0 || bh <= 0) return;
  std::vector<double> acc(static_cast<size_t>(bw + 2) * bh, 0.0);
  const Eigen::Vector2d off(x0, y0);
  for (size_t i = 0; i < p.size(); ++i)
    AccumulateLine(p[i] - off, p[(i + 1) % p.size()] - off, bw, bh, acc.data());
  for (int y = 0; y < bh; ++y) {
    double run = 0.0;
    const double* line = acc.data() + static_cast<size_t>(y) * (bw + 2);
    double* out = coverage->data() + static_cast<size_t>(y + y0) * width + x0;
    for (int x = 0; x < bw; ++x) {
      run += line[x];
      out[x] += std::min(1.0, std::abs(run));
    }
  }
}

RenderResult RenderTarget(const Camera& camera, const Rigid3& cam_from_object,
                          const DiskGridTarget& target, int stage, const RenderOptions& options) {
  RenderResult r;
  std::string why;
  if (!options.IsValid(&why)) {
    r.message = "render options: " + why;
    return r;
  }
  if (!camera.IsValid(&why)) {
    r.message = "camera: " + why;
    return r;
  }
  if (target.rows < 1 || target.cols < 1 || !(target.pitch > 0.0) || !(target.radius > 0.0) ||
      2.0 * target.radius >= target.pitch) {
    r.message = "target: need rows, cols >= 1 and 0 < 2 radius < pitch";
    return r;
  }
  if (stage < 0 || stage >= static_cast<int>(target.stage_z.size())) {
    r.message = "stage index " + std::to_string(stage) + " out of range";
    return r;
  }
  const int w = options.width > 0 ? options.width : camera.width();
  const int h = options.height > 0 ? options.height : camera.height();
  if (w <= 0 || h <= 0) {
    r.message = "image size is zero";
    return r;
  }
  if (static_cast<long long>(w) * h > kMaxRenderPixels) {
    r.message = "image size " + std::to_string(w) + "x" + std::to_string(h) + " is above the limit of " +
                std::to_string(kMaxRenderPixels) + " pixels";
    return r;
  }
  std::vector<double> coverage(static_cast<size_t>(w) * h, 0.0);
  std::vector<Eigen::Vector2d> polygon;
  for (int row = 0; row < target.rows; ++row)
    for (int col = 0; col < target.cols; ++col) {
      RenderedDisk d;
      d.stage = stage;
      d.row = row;
      d.col = col;
      d.object = target.Centre(stage, row, col);
      const Eigen::Vector3d c_cam = cam_from_object * d.object;
      if (c_cam.z() > 0.0) {
        const double r_px = target.radius * std::max(camera.fx(), camera.fy()) / c_cam.z();
        const int n = DiskBoundaryVertices(r_px, options.max_chord_error_px);
        d.in_front = camera.Project(c_cam, &d.centre_px) &&
                     ProjectDiskBoundary(camera, cam_from_object, d.object, target.radius, n, &polygon);
      }
      if (d.in_front) {
        const PolygonMoments m = ComputePolygonMoments(polygon);
        d.area_px = std::abs(m.area);
        d.centroid_px = m.centroid;
        Eigen::Vector2d lo = polygon[0], hi = polygon[0];
        for (const auto& q : polygon) {
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
        }
        d.inside = lo.x() >= 0.5 && lo.y() >= 0.5 && hi.x() <= w - 1.5 && hi.y() <= h - 1.5;
        AccumulatePolygonCoverage(polygon, w, h, &coverage);
      }
      r.disks.push_back(d);
    }
  std::vector<double> base(coverage.size());
  for (size_t i = 0; i < base.size(); ++i)
    base[i] = options.background - (options.background - options.disk) * std::min(1.0, coverage[i]);
  r.image = FinishImage(std::move(base), w, h, options);
  r.status = Status::kOk;
  return r;
}

std::vector<RenderResult> RenderStageImages(const Camera& camera, const Rigid3& cam_from_object,
                                            const DiskGridTarget& target, const RenderOptions& options) {
  std::vector<RenderResult> out;
  for (int s = 0; s < static_cast<int>(target.stage_z.size()); ++s) {
    RenderOptions o = options;
    o.seed = options.seed + s;
    out.push_back(RenderTarget(camera, cam_from_object, target, s, o));
  }
  return out;
}

}  // namespace eyeinhand
