#include "eyeinhand/image/aprilgrid_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

namespace eyeinhand {

bool AprilGridDetectorOptions::IsValid(std::string* why) const {
  std::string w;
  if (!(quad_decimate >= 1.0 && quad_decimate <= 8.0)) w = "quad_decimate must be in [1, 8]";
  else if (!(max_refine_shift_px > 0.0)) w = "max_refine_shift_px must be > 0";
  else if (!(border_margin_px >= 0.0)) w = "border_margin_px must be >= 0";
  else if (max_hamming < 0 || max_hamming > 3) w = "max_hamming must be in 0..3";
  if (why) *why = w;
  return w.empty();
}

namespace {

// apriltag's corner coordinates put the centre of pixel (x, y) at (x + 0.5, y + 0.5); ours at (x, y)
// (docs/conventions.md). Measured on rendered grids: aprilgrid_detector_test ApriltagOffset.
constexpr double kApriltagPixelOffset = 0.5;

// Lower bound of the fitted blur s (px). A sharp edge integrated over the pixels is a ramp about one
// pixel wide, not a step: with s free to shrink to 0 the model becomes a step whose cost is flat
// between pixel centres and the line stops moving. An erf of s >= 0.4 follows the ramp, and being
// symmetric about the edge as the ramp is, leaves the line where it is.
const double kMinLogBlur = std::log(0.4);

struct Line {
  Eigen::Vector2d n;  // unit normal, pointing out of the tag (to the white side)
  double rho = 0;     // n . p = rho on the line
  double sd_rho = 0;  // standard error of rho (px)
  bool ok = false;
};

double Sample(const GrayImage& img, int x, int y) { return img(x, y); }

// Fits I = a + b Phi((n . p - rho) / s) to the pixels within `half_width` of the segment from `p0`
// (the corner) to `p1`, at parameters t in [t0, t1] of its length. `out` is the outward normal.
Line FitEdge(const GrayImage& img, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& out,
             double t0, double t1, double half_width) {
  Line line;
  const Eigen::Vector2d d = (p1 - p0).normalized();
  Eigen::Vector2d n(-d.y(), d.x());
  if (n.dot(out) < 0) n = -n;
  const double len = (p1 - p0).norm();
  const Eigen::Vector2d origin = p0 + 0.5 * (t0 + t1) * (p1 - p0);  // for conditioning
  // Pixels of the band: local coordinates (along, across) relative to origin.
  std::vector<Eigen::Vector3d> px;  // (x - ox, y - oy, intensity)
  const Eigen::Vector2d a0 = p0 + t0 * (p1 - p0), a1 = p0 + t1 * (p1 - p0);
  const double reach = half_width + 1.0;
  const int x_lo = std::max(0, static_cast<int>(std::floor(std::min(a0.x(), a1.x()) - reach)));
  const int x_hi = std::min(img.width - 1, static_cast<int>(std::ceil(std::max(a0.x(), a1.x()) + reach)));
  const int y_lo = std::max(0, static_cast<int>(std::floor(std::min(a0.y(), a1.y()) - reach)));
  const int y_hi = std::min(img.height - 1, static_cast<int>(std::ceil(std::max(a0.y(), a1.y()) + reach)));
  double lo = 1e300, hi = -1e300;
  for (int y = y_lo; y <= y_hi; ++y)
    for (int x = x_lo; x <= x_hi; ++x) {
      const Eigen::Vector2d q = Eigen::Vector2d(x, y) - p0;
      const double t = q.dot(d) / len, v = q.dot(n);
      if (t < t0 || t > t1 || std::abs(v) > half_width) continue;
      const double i = Sample(img, x, y);
      px.emplace_back(x - origin.x(), y - origin.y(), i);
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
  if (px.size() < 8 || hi <= lo) return line;
  // Parameters: theta (normal angle), rho (relative to origin), a, b, log s.
  double theta = std::atan2(n.y(), n.x()), rho = (p0 - origin).dot(n), a = lo, b = hi - lo, ls = std::log(0.7);
  double lambda = 1e-3, cost = 1e300;
  auto evaluate = [&](double th, double r, double aa, double bb, double l, Eigen::Matrix<double, 5, 5>* jtj,
                      Eigen::Matrix<double, 5, 1>* jtr) {
    const Eigen::Vector2d nn(std::cos(th), std::sin(th)), dn(-std::sin(th), std::cos(th));
    const double s = std::exp(l);
    double c = 0;
    if (jtj) jtj->setZero(), jtr->setZero();
    for (const Eigen::Vector3d& p : px) {
      const double v = nn.x() * p.x() + nn.y() * p.y() - r, z = v / s;
      const double phi = 0.5 * std::erfc(-z * M_SQRT1_2), g = std::exp(-0.5 * z * z) * 0.3989422804014327;
      const double res = aa + bb * phi - p.z();
      c += res * res;
      if (jtj) {
        const double dv = bb * g / s;
        Eigen::Matrix<double, 5, 1> j;
        j << dv * (dn.x() * p.x() + dn.y() * p.y()), -dv, 1.0, phi, -dv * v;  // d/dlog s = -b g z
        *jtj += j * j.transpose();
        *jtr += j * res;
      }
    }
    return c;
  };
  Eigen::Matrix<double, 5, 5> jtj;
  Eigen::Matrix<double, 5, 1> jtr;
  cost = evaluate(theta, rho, a, b, ls, &jtj, &jtr);
  for (int it = 0; it < 15; ++it) {
    Eigen::Matrix<double, 5, 5> m = jtj;
    for (int k = 0; k < 5; ++k) m(k, k) *= 1.0 + lambda;
    const Eigen::Matrix<double, 5, 1> step = -m.ldlt().solve(jtr);
    if (!step.allFinite()) return line;
    // The trial point's cost and normal equations in one pass: kept when the step is accepted.
    Eigen::Matrix<double, 5, 5> jtj2;
    Eigen::Matrix<double, 5, 1> jtr2;
    const double ls2 = std::clamp(ls + step[4], kMinLogBlur, std::log(8.0));
    const double c2 = evaluate(theta + step[0], rho + step[1], a + step[2], b + step[3], ls2, &jtj2, &jtr2);
    if (c2 < cost) {
      theta += step[0], rho += step[1], a += step[2], b += step[3];
      ls = ls2;
      cost = c2;
      jtj = jtj2;
      jtr = jtr2;
      lambda = std::max(1e-7, lambda * 0.3);
      if (std::abs(step[1]) < 1e-4 && std::abs(step[0]) < 1e-5) break;
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
  if (!(b > 0)) return line;  // the fitted step must go dark -> bright outwards
  line.n = Eigen::Vector2d(std::cos(theta), std::sin(theta));
  line.rho = rho + line.n.dot(origin);
  const double dof = std::max<double>(1, static_cast<double>(px.size()) - 5);
  const Eigen::Matrix<double, 5, 5> cov = jtj.inverse() * (cost / dof);
  line.sd_rho = std::sqrt(std::max(0.0, cov(1, 1)));
  line.ok = std::isfinite(line.rho) && line.n.allFinite();
  return line;
}

bool Intersect(const Line& l1, const Line& l2, Eigen::Vector2d* p) {
  Eigen::Matrix2d m;
  m << l1.n.transpose(), l2.n.transpose();
  if (std::abs(m.determinant()) < 0.05) return false;  // nearly parallel edges
  *p = m.inverse() * Eigen::Vector2d(l1.rho, l2.rho);
  return p->allFinite();
}

struct DetectorDeleter {
  void operator()(apriltag_detector_t* d) const { apriltag_detector_destroy(d); }
};
struct FamilyDeleter {
  void operator()(apriltag_family_t* f) const { tag36h11_destroy(f); }
};

}  // namespace

AprilGridDetection DetectAprilGrid(const GrayImage& image, const AprilGridTarget& target,
                                   const AprilGridDetectorOptions& options) {
  AprilGridDetection r;
  std::string why;
  if (!options.IsValid(&why)) {
    r.message = "AprilGrid detector options: " + why;
    return r;
  }
  if (!target.IsValid(&why)) {
    r.message = "AprilGrid target: " + why;
    return r;
  }
  if (image.empty()) {
    r.message = "empty image";
    return r;
  }
  // 8-bit copy for apriltag; the refinement reads the original samples.
  std::vector<uint8_t> buf(static_cast<size_t>(image.width) * image.height);
  const double to8 = 255.0 / image.max_value;
  for (size_t i = 0; i < buf.size(); ++i)
    buf[i] = static_cast<uint8_t>(std::min(255.0, std::round(image.pixels[i] * to8)));
  image_u8_t im{image.width, image.height, image.width, buf.data()};

  std::unique_ptr<apriltag_family_t, FamilyDeleter> family(tag36h11_create());
  std::unique_ptr<apriltag_detector_t, DetectorDeleter> det(apriltag_detector_create());
  if (!family || !det) {
    r.status = Status::kInvalidInput;
    r.message = "apriltag: out of memory";
    return r;
  }
  apriltag_detector_add_family_bits(det.get(), family.get(), options.max_hamming);
  det->quad_decimate = static_cast<float>(options.quad_decimate);
  det->nthreads = 1;
  det->refine_edges = true;
  zarray_t* found = apriltag_detector_detect(det.get(), &im);

  std::map<int, std::vector<const apriltag_detection_t*>> by_id;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, i, &d);
    by_id[d->id].push_back(d);
  }
  for (const auto& [id, list] : by_id) {
    if (id >= target.NumTags() || list.size() > 1) {
      r.rejected_ids.push_back(id);
      continue;
    }
    const apriltag_detection_t* d = list[0];
    r.tag_ids.push_back(id);
    Eigen::Vector2d q[4];
    for (int k = 0; k < 4; ++k) q[k] = Eigen::Vector2d(d->p[k][0], d->p[k][1]).array() - kApriltagPixelOffset;
    const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    const double side = 0.25 * ((q[1] - q[0]).norm() + (q[2] - q[1]).norm() + (q[3] - q[2]).norm() + (q[0] - q[3]).norm());
    const double bit = side / 8.0;  // the black square is 8 code bits wide (tag36h11)
    const double half_width = std::clamp(0.45 * bit, 1.0, 4.0);
    for (int k = 0; k < 4; ++k) {
      AprilGridCorner c;
      c.tag_id = id;
      c.k = k;
      c.index = target.CornerIndex(id, k);
      c.object = target.Corner(c.index);
      c.apriltag_px = q[k];
      c.pixel = q[k];
      bool ok = true;
      if (options.refine) {
        // Edges from this corner to the next and to the previous one, each on its nearer half,
        // leaving out the part within the band's reach of the other edge.
        const Eigen::Vector2d& next = q[(k + 1) % 4];
        const Eigen::Vector2d& prev = q[(k + 3) % 4];
        const double skip_n = std::min(0.3, (half_width + 1.5) / (next - q[k]).norm());
        const double skip_p = std::min(0.3, (half_width + 1.5) / (prev - q[k]).norm());
        const Eigen::Vector2d mid_n = 0.5 * (q[k] + next), mid_p = 0.5 * (q[k] + prev);
        const Line l1 = FitEdge(image, q[k], next, mid_n - centre, skip_n, 0.55, half_width);
        const Line l2 = FitEdge(image, q[k], prev, mid_p - centre, skip_p, 0.55, half_width);
        Eigen::Vector2d p;
        ok = l1.ok && l2.ok && Intersect(l1, l2, &p) && (p - q[k]).norm() <= options.max_refine_shift_px;
        if (ok) {
          c.pixel = p;
          c.edge_sd_px = std::max(l1.sd_rho, l2.sd_rho);
        }
      }
      const double m = options.border_margin_px;
      ok = ok && c.pixel.x() >= m && c.pixel.y() >= m && c.pixel.x() <= image.width - 1 - m &&
           c.pixel.y() <= image.height - 1 - m;
      if (ok) r.corners.push_back(c);
      else ++r.dropped_corners;
    }
  }
  apriltag_detections_destroy(found);
  std::sort(r.corners.begin(), r.corners.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  if (r.corners.empty()) {
    r.status = Status::kDegenerate;
    r.message = r.tag_ids.empty() ? "no tag of the AprilGrid found (" + std::to_string(r.rejected_ids.size()) +
                                        " other tags)"
                                  : "no usable corner in the tags found";
    return r;
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand
