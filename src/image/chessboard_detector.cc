#include "eyeinhand/image/chessboard_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace eyeinhand {
namespace {

constexpr int kBorder = 3;  // pixels next to the image border carry no response
constexpr int kMaxRefineRadius = 30;

struct Candidate {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double response = 0.0;
  double hxx = 0.0, hxy = 0.0, hyy = 0.0;  // Hessian of the smoothed image
  Eigen::Vector2d e1 = Eigen::Vector2d::UnitX(), e2 = Eigen::Vector2d::UnitY();  // edge directions
  Eigen::Vector2d bisector = Eigen::Vector2d::UnitX();  // direction where d^T H d is largest
  int grid = -1;                                        // attempt that claimed it
};

double Quad(const Candidate& c, const Eigen::Vector2d& d) {
  return c.hxx * d.x() * d.x() + 2.0 * c.hxy * d.x() * d.y() + c.hyy * d.y() * d.y();
}

// Edge neighbours of a chessboard corner have the opposite saddle polarity, diagonal ones the same.
bool OppositePolarity(const Candidate& a, const Candidate& b) { return Quad(b, a.bisector) < 0.0; }

double AbsCos(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return std::abs(u.dot(v)) / (u.norm() * v.norm()); }

// Smoothed image (binomial 1 4 6 4 1 / 16 in x and y), scaled to 0..255 whatever the bit depth.
struct Smoothed {
  int w = 0, h = 0;
  std::vector<float> v;
  float at(int x, int y) const { return v[static_cast<size_t>(y) * w + x]; }
  double Bilinear(double x, double y) const {
    x = std::clamp(x, 0.0, w - 1.001);
    y = std::clamp(y, 0.0, h - 1.001);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = v.data() + static_cast<size_t>(y0) * w + x0;
    const float* r1 = r0 + w;
    return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  }
};

Smoothed Smooth(const GrayImage& img) {
  Smoothed s;
  s.w = img.width;
  s.h = img.height;
  const int w = s.w, h = s.h;
  const float scale = 255.0f / img.max_value / 256.0f;
  std::vector<float> tmp(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const uint16_t* in = img.Row(y);
    float* out = tmp.data() + static_cast<size_t>(y) * w;
    auto px = [&](int x) { return static_cast<float>(in[std::clamp(x, 0, w - 1)]); };
    for (int x = 0; x < std::min(2, w); ++x) out[x] = px(x - 2) + 4 * px(x - 1) + 6 * px(x) + 4 * px(x + 1) + px(x + 2);
    for (int x = 2; x < w - 2; ++x)
      out[x] = static_cast<float>(in[x - 2]) + 4.0f * in[x - 1] + 6.0f * in[x] + 4.0f * in[x + 1] + in[x + 2];
    for (int x = std::max(2, w - 2); x < w; ++x) out[x] = px(x - 2) + 4 * px(x - 1) + 6 * px(x) + 4 * px(x + 1) + px(x + 2);
  }
  s.v.resize(tmp.size());
  for (int y = 0; y < h; ++y) {
    const float* r[5];
    for (int k = 0; k < 5; ++k) r[k] = tmp.data() + static_cast<size_t>(std::clamp(y + k - 2, 0, h - 1)) * w;
    float* out = s.v.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) out[x] = scale * (r[0][x] + 4.0f * r[1][x] + 6.0f * r[2][x] + 4.0f * r[3][x] + r[4][x]);
  }
  return s;
}

// Saddle candidates: local maxima of R = Ixy^2 - Ixx Iyy (differences over 2 px).
std::vector<Candidate> FindCandidates(const Smoothed& s, double min_fraction) {
  const int w = s.w, h = s.h;
  std::vector<Candidate> out;
  if (w < 2 * kBorder + 3 || h < 2 * kBorder + 3) return out;
  std::vector<float> R(static_cast<size_t>(w) * h, 0.0f);
  float rmax = 0.0f;
  for (int y = kBorder; y < h - kBorder; ++y) {
    const float* m2 = s.v.data() + static_cast<size_t>(y - 2) * w;
    const float* m1 = m2 + w;
    const float* c0 = m1 + w;
    const float* p1 = c0 + w;
    const float* p2 = p1 + w;
    float* r = R.data() + static_cast<size_t>(y) * w;
    for (int x = kBorder; x < w - kBorder; ++x) {
      const float ixx = c0[x + 2] + c0[x - 2] - 2.0f * c0[x];
      const float iyy = p2[x] + m2[x] - 2.0f * c0[x];
      const float ixy = p1[x + 1] + m1[x - 1] - p1[x - 1] - m1[x + 1];
      const float v = ixy * ixy - ixx * iyy;
      r[x] = v;
      rmax = std::max(rmax, v);
    }
  }
  if (!(rmax > 0.0f)) return out;
  // Absolute floor: a saddle of 8 grey levels of contrast at the smoothing scale.
  const float thr = std::max(static_cast<float>(min_fraction) * rmax, 4.0f);
  for (int y = kBorder + 1; y < h - kBorder - 1; ++y) {
    const float* r = R.data() + static_cast<size_t>(y) * w;
    for (int x = kBorder + 1; x < w - kBorder - 1; ++x) {
      const float v = r[x];
      if (v < thr) continue;
      const float* ru = r - w;
      const float* rd = r + w;
      if (!(v > r[x - 1] && v >= r[x + 1] && v > ru[x - 1] && v > ru[x] && v > ru[x + 1] && v >= rd[x - 1] &&
            v >= rd[x] && v >= rd[x + 1]))
        continue;
      Candidate c;
      const double dxx = r[x + 1] + r[x - 1] - 2.0 * v, dyy = rd[x] + ru[x] - 2.0 * v;
      const double ox = dxx < 0.0 ? std::clamp(-0.5 * (r[x + 1] - r[x - 1]) / dxx, -0.5, 0.5) : 0.0;
      const double oy = dyy < 0.0 ? std::clamp(-0.5 * (rd[x] - ru[x]) / dyy, -0.5, 0.5) : 0.0;
      c.p = Eigen::Vector2d(x + ox, y + oy);
      c.response = v;
      const float* m2 = s.v.data() + static_cast<size_t>(y - 2) * w;
      const float* m1 = m2 + w;
      const float* c0 = m1 + w;
      const float* p1 = c0 + w;
      const float* p2 = p1 + w;
      c.hxx = c0[x + 2] + c0[x - 2] - 2.0 * c0[x];
      c.hyy = p2[x] + m2[x] - 2.0 * c0[x];
      c.hxy = p1[x + 1] + m1[x - 1] - p1[x - 1] - m1[x + 1];
      // Null directions of d^T H d: q(phi) = a + rho cos(2 phi - psi).
      const double a = 0.5 * (c.hxx + c.hyy), b = 0.5 * (c.hxx - c.hyy), cc = c.hxy;
      const double rho = std::hypot(b, cc), psi = std::atan2(cc, b);
      if (!(rho > std::abs(a))) continue;
      const double half = std::acos(-a / rho);
      // Edges at least ~15 degrees apart.
      if (half < 0.26 || half > std::numbers::pi - 0.26) continue;
      const double f1 = 0.5 * (psi + half), f2 = 0.5 * (psi - half);
      c.e1 = Eigen::Vector2d(std::cos(f1), std::sin(f1));
      c.e2 = Eigen::Vector2d(std::cos(f2), std::sin(f2));
      c.bisector = Eigen::Vector2d(std::cos(0.5 * psi), std::sin(0.5 * psi));
      out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.response > b.response; });
  constexpr size_t kMaxCandidates = 4000;
  if (out.size() > kMaxCandidates) out.resize(kMaxCandidates);
  return out;
}

// Bucket grid over the candidates for nearest-point queries.
class Buckets {
 public:
  Buckets(const std::vector<Candidate>& c, int w, int h) : c_(c) {
    nx_ = w / kCell + 1;
    ny_ = h / kCell + 1;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (const auto& q : c) ++start_[Cell(q.p) + 1];
    for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    idx_.resize(c.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < c.size(); ++i) idx_[fill[Cell(c[i].p)]++] = static_cast<int>(i);
  }
  template <class F>
  void ForEachNear(const Eigen::Vector2d& p, double radius, F&& f) const {
    const int x0 = std::clamp(static_cast<int>((p.x() - radius) / kCell), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>((p.x() + radius) / kCell), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>((p.y() - radius) / kCell), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>((p.y() + radius) / kCell), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const size_t cell = static_cast<size_t>(y) * nx_ + x;
        for (int k = start_[cell]; k < start_[cell + 1]; ++k)
          if ((c_[idx_[k]].p - p).squaredNorm() <= radius * radius) f(idx_[k]);
      }
  }

 private:
  static constexpr int kCell = 8;
  size_t Cell(const Eigen::Vector2d& p) const {
    const int x = std::clamp(static_cast<int>(p.x() / kCell), 0, nx_ - 1);
    const int y = std::clamp(static_cast<int>(p.y() / kCell), 0, ny_ - 1);
    return static_cast<size_t>(y) * nx_ + x;
  }
  const std::vector<Candidate>& c_;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, idx_;
};

// Point symmetry of an X-junction: I(p + v) ~ I(p - v), while the samples alternate dark/light.
bool LooksLikeXJunction(const Smoothed& s, const Eigen::Vector2d& p, double radius) {
  constexpr int kN = 8;
  double asym = 0.0, lo = 1e30, hi = -1e30;
  for (int k = 0; k < kN; ++k) {
    const double t = std::numbers::pi * (k + 0.5) / kN;
    const Eigen::Vector2d v = radius * Eigen::Vector2d(std::cos(t), std::sin(t));
    const double a = s.Bilinear(p.x() + v.x(), p.y() + v.y()), b = s.Bilinear(p.x() - v.x(), p.y() - v.y());
    asym += std::abs(a - b);
    lo = std::min({lo, a, b});
    hi = std::max({hi, a, b});
  }
  const double contrast = hi - lo;
  return contrast > 4.0 && asym / kN < 0.3 * contrast;
}

struct Grid {
  int half = 0;  // positions i, j in [-half, half]
  std::vector<int> at;
  int count = 0;
  explicit Grid(int h) : half(h), at(static_cast<size_t>(2 * h + 1) * (2 * h + 1), -1) {}
  bool InRange(int i, int j) const { return std::abs(i) <= half && std::abs(j) <= half; }
  int Get(int i, int j) const { return InRange(i, j) ? at[static_cast<size_t>(j + half) * (2 * half + 1) + i + half] : -1; }
  void Set(int i, int j, int k) {
    at[static_cast<size_t>(j + half) * (2 * half + 1) + i + half] = k;
    ++count;
  }
};

struct GrownGrid {
  std::vector<std::array<int, 3>> nodes;  // i, j, candidate
  int imin = 0, imax = -1, jmin = 0, jmax = -1;
};

class GridGrower {
 public:
  GridGrower(const Smoothed& s, std::vector<Candidate>& c, const Buckets& b, int max_extent)
      : s_(s), c_(c), b_(b), max_extent_(max_extent) {}

  // Grows from seed `k`; attempt number `tag` marks the candidates it claims.
  GrownGrid Grow(int k, int tag) {
    GrownGrid out;
    Grid g(max_extent_ + 1);
    const Candidate& seed = c_[k];
    // The nearest candidate along each of +-e1, +-e2 with the opposite polarity.
    int nb[4];
    const Eigen::Vector2d dirs[4] = {seed.e1, -seed.e1, seed.e2, -seed.e2};
    for (int d = 0; d < 4; ++d) {
      nb[d] = -1;
      double best = 1e30;
      b_.ForEachNear(seed.p, kSeedRadius, [&](int q) {
        if (q == k || c_[q].grid == tag) return;
        const Eigen::Vector2d v = c_[q].p - seed.p;
        const double n = v.norm();
        if (n < 4.0 || v.dot(dirs[d]) < 0.94 * n || n >= best) return;
        if (!OppositePolarity(seed, c_[q]) || c_[q].response < 0.25 * seed.response) return;
        if (std::max(AbsCos(v, c_[q].e1), AbsCos(v, c_[q].e2)) < 0.9) return;
        best = n;
        nb[d] = q;
      });
      if (nb[d] < 0) return out;
    }
    auto dist = [&](int a) { return (c_[a].p - seed.p).norm(); };
    for (int d = 0; d < 4; d += 2) {
      const double r = dist(nb[d]) / dist(nb[d + 1]);
      if (r < 0.6 || r > 1.0 / 0.6) return out;
    }
    Claim(&g, 0, 0, k, tag);
    Claim(&g, 1, 0, nb[0], tag);
    Claim(&g, -1, 0, nb[1], tag);
    Claim(&g, 0, 1, nb[2], tag);
    Claim(&g, 0, -1, nb[3], tag);
    // Grow until no position can be filled.
    for (bool changed = true; changed;) {
      changed = false;
      std::vector<std::array<int, 2>> frontier;
      for (const auto& n : nodes_)
        for (const auto& d : kSteps) {
          const int i = n[0] + d[0], j = n[1] + d[1];
          if (g.InRange(i, j) && g.Get(i, j) < 0) frontier.push_back({i, j});
        }
      for (const auto& f : frontier) {
        if (g.Get(f[0], f[1]) >= 0) continue;
        if (TryFill(&g, f[0], f[1], tag)) changed = true;
      }
    }
    out.nodes = nodes_;
    nodes_.clear();
    out.imin = out.jmin = std::numeric_limits<int>::max();
    out.imax = out.jmax = std::numeric_limits<int>::min();
    for (const auto& n : out.nodes) {
      out.imin = std::min(out.imin, n[0]);
      out.imax = std::max(out.imax, n[0]);
      out.jmin = std::min(out.jmin, n[1]);
      out.jmax = std::max(out.jmax, n[1]);
    }
    return out;
  }

 private:
  static constexpr double kSeedRadius = 200.0;
  static constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

  void Claim(Grid* g, int i, int j, int k, int tag) {
    g->Set(i, j, k);
    c_[k].grid = tag;
    nodes_.push_back({i, j, k});
  }

  // Predicted position of (i, j) and the spacing there, from assigned neighbours.
  bool Predict(const Grid& g, int i, int j, Eigen::Vector2d* p, double* spacing, int* from) const {
    auto P = [&](int a, int b) -> const Eigen::Vector2d* {
      const int k = g.Get(a, b);
      return k >= 0 ? &c_[k].p : nullptr;
    };
    // Along a line: quadratic extrapolation from three, else linear from two.
    for (const auto& d : kSteps) {
      const auto* a = P(i - d[0], j - d[1]);
      const auto* b = P(i - 2 * d[0], j - 2 * d[1]);
      if (!a || !b) continue;
      const auto* c = P(i - 3 * d[0], j - 3 * d[1]);
      *p = c ? Eigen::Vector2d(3.0 * *a - 3.0 * *b + *c) : Eigen::Vector2d(2.0 * *a - *b);
      *spacing = (*a - *b).norm();
      *from = g.Get(i - d[0], j - d[1]);
      return true;
    }
    // Parallelogram from an edge neighbour on each axis and their diagonal.
    for (int si = -1; si <= 1; si += 2)
      for (int sj = -1; sj <= 1; sj += 2) {
        const auto* a = P(i + si, j);
        const auto* b = P(i, j + sj);
        const auto* c = P(i + si, j + sj);
        if (!a || !b || !c) continue;
        *p = *a + *b - *c;
        *spacing = std::min((*a - *c).norm(), (*b - *c).norm());
        *from = g.Get(i + si, j);
        return true;
      }
    return false;
  }

  bool TryFill(Grid* g, int i, int j, int tag) {
    Eigen::Vector2d pred;
    double spacing = 0.0;
    int from = -1;
    if (!Predict(*g, i, j, &pred, &spacing, &from)) return false;
    if (spacing < 3.0) return false;
    const Candidate& f = c_[from];
    int best = -1;
    double best_d = 0.35 * spacing;
    b_.ForEachNear(pred, best_d, [&](int q) {
      if (c_[q].grid == tag) return;
      const double d = (c_[q].p - pred).norm();
      if (d >= best_d) return;
      if (!OppositePolarity(f, c_[q])) return;
      const Eigen::Vector2d v = c_[q].p - f.p;
      if (std::max(AbsCos(v, c_[q].e1), AbsCos(v, c_[q].e2)) < 0.85) return;
      if (c_[q].response < 0.15 * f.response) return;
      best = q;
      best_d = d;
    });
    if (best < 0) { return false; }
    if (!LooksLikeXJunction(s_, c_[best].p, std::max(2.0, 0.25 * spacing))) return false;
    Claim(g, i, j, best, tag);
    return true;
  }

  const Smoothed& s_;
  std::vector<Candidate>& c_;
  const Buckets& b_;
  int max_extent_;
  std::vector<std::array<int, 3>> nodes_;
};

// ---------------------------------------------------------------------------------------------
// Subpixel saddle model (header, step 4).

inline double Sig(double t, double* ds) {
  const double q = 1.0 / std::sqrt(1.0 + t * t);
  *ds = q * q * q;
  return t * q;
}

}  // namespace

bool ChessboardDetectorOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (min_partial_corners < 4) return fail("min_partial_corners must be >= 4");
  if (!(min_response_fraction >= 0.0 && min_response_fraction < 1.0)) return fail("min_response_fraction must be in [0, 1)");
  if (max_seeds < 1) return fail("max_seeds must be >= 1");
  if (refine_radius_px < 0 || refine_radius_px > 30) return fail("refine_radius_px must be in [0, 30]");
  if (max_refine_iterations < 1 || max_refine_iterations > 100) return fail("max_refine_iterations must be in [1, 100]");
  return true;
}

bool RefineChessboardCorner(const GrayImage& image, const Eigen::Vector2d& initial, int radius_px,
                            ChessboardCorner* corner, int max_iterations) {
  const int R = std::clamp(radius_px, 2, kMaxRefineRadius);
  const double sw = 0.5 * R + 0.5;  // Gaussian weight sd
  const double scale = 255.0 / image.max_value;
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  // Parameters: p (2), t1, t2, m, gx, gy, A, w.
  Eigen::Vector2d p = initial;
  auto inside = [&](const Eigen::Vector2d& q) {
    return q.x() >= R + 1 && q.y() >= R + 1 && q.x() <= image.width - R - 2 && q.y() <= image.height - R - 2;
  };
  if (!inside(p)) return false;
  // Initial edge directions from the structure of the window: the Hessian of a smoothed window.
  double hxx = 0, hxy = 0, hyy = 0;
  {
    const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
    auto I = [&](int x, int y) {
      double s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += image(x + dx, y + dy);
      return s * scale / 9.0;
    };
    const int d = std::clamp(R / 2, 1, R - 1);
    hxx = I(cx + d, cy) + I(cx - d, cy) - 2 * I(cx, cy);
    hyy = I(cx, cy + d) + I(cx, cy - d) - 2 * I(cx, cy);
    hxy = 0.25 * (I(cx + d, cy + d) + I(cx - d, cy - d) - I(cx + d, cy - d) - I(cx - d, cy + d));
  }
  const double a = 0.5 * (hxx + hyy), b = 0.5 * (hxx - hyy), rho = std::hypot(b, hxy), psi = std::atan2(hxy, b);
  if (!(rho > std::abs(a))) return false;
  const double half = std::acos(-a / rho);
  // Edge directions f1, f2; the normals are at +90 degrees.
  double t1 = 0.5 * (psi + half) + 0.5 * std::numbers::pi, t2 = 0.5 * (psi - half) + 0.5 * std::numbers::pi;
  double m = 0, gx = 0, gy = 0, A = 0, w = 1.0;
  {
    std::vector<double> v;
    const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
    for (int y = cy - R; y <= cy + R; ++y)
      for (int x = cx - R; x <= cx + R; ++x) v.push_back(image(x, y) * scale);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m = v[v.size() / 2];
    std::nth_element(v.begin(), v.begin() + v.size() * 9 / 10, v.end());
    const double hi = v[v.size() * 9 / 10];
    std::nth_element(v.begin(), v.begin() + v.size() / 10, v.end());
    A = 0.5 * (hi - v[v.size() / 10]);
    const Eigen::Vector2d n1(std::cos(t1), std::sin(t1)), n2(std::cos(t2), std::sin(t2));
    const double h12 = n1.x() * (hxx * n2.x() + hxy * n2.y()) + n1.y() * (hxy * n2.x() + hyy * n2.y());
    if (h12 < 0) A = -A;
  }
  if (!(std::abs(A) > 2.0)) return false;
  Eigen::Vector2d centre = p;  // the gradient term is about this point
  Mat9 JtWJ, JtW2J;
  double chi2 = 0, wsum = 0;
  int n_px = 0;
  bool converged = false;
  double lambda = 1e-3;
  auto evaluate = [&](const Eigen::Vector2d& pp, double tt1, double tt2, double mm, double ggx, double ggy, double AA,
                      double ww, Mat9* H, Vec9* g, Mat9* H2, double* wsum_out, int* n_out) {
    const Eigen::Vector2d n1(std::cos(tt1), std::sin(tt1)), n2(std::cos(tt2), std::sin(tt2));
    const Eigen::Vector2d q1(-n1.y(), n1.x()), q2(-n2.y(), n2.x());
    const int cx = static_cast<int>(std::lround(pp.x())), cy = static_cast<int>(std::lround(pp.y()));
    double hu[45] = {}, gu[9] = {}, h2u[45] = {};
    double c2 = 0, ws = 0;
    int n = 0;
    const double inv2s2 = 0.5 / (sw * sw);
    // Separable Gaussian weights about pp.
    double wx[2 * kMaxRefineRadius + 1], wy[2 * kMaxRefineRadius + 1];
    for (int k = -R; k <= R; ++k) {
      wx[k + R] = std::exp(-(cx + k - pp.x()) * (cx + k - pp.x()) * inv2s2);
      wy[k + R] = std::exp(-(cy + k - pp.y()) * (cy + k - pp.y()) * inv2s2);
    }
    for (int y = cy - R; y <= cy + R; ++y) {
      const uint16_t* row = image.Row(y);
      for (int x = cx - R; x <= cx + R; ++x) {
        const double dx = x - pp.x(), dy = y - pp.y();
        const double r2 = dx * dx + dy * dy;
        if (r2 > (R + 0.5) * (R + 0.5)) continue;
        const double wt = wx[x - cx + R] * wy[y - cy + R];
        const double d1 = n1.x() * dx + n1.y() * dy, d2 = n2.x() * dx + n2.y() * dy;
        double ds1, ds2;
        const double s1 = Sig(d1 / ww, &ds1), s2 = Sig(d2 / ww, &ds2);
        const double ex = x - centre.x(), ey = y - centre.y();
        const double model = mm + ggx * ex + ggy * ey + AA * s1 * s2;
        const double res = row[x] * scale - model;
        c2 += wt * res * res;
        ws += wt;
        ++n;
        if (!H) continue;
        double J[9];
        const double a1 = AA * ds1 * s2 / ww, a2 = AA * s1 * ds2 / ww;
        J[0] = -(a1 * n1.x() + a2 * n2.x());
        J[1] = -(a1 * n1.y() + a2 * n2.y());
        J[2] = a1 * (q1.x() * dx + q1.y() * dy);
        J[3] = a2 * (q2.x() * dx + q2.y() * dy);
        J[4] = 1.0;
        J[5] = ex;
        J[6] = ey;
        J[7] = s1 * s2;
        J[8] = -(a1 * d1 + a2 * d2) / ww;
        double wJ[9];
        for (int u = 0; u < 9; ++u) wJ[u] = wt * J[u];
        int idx = 0;
        for (int u = 0; u < 9; ++u)
          for (int v = u; v < 9; ++v) hu[idx++] += wJ[u] * J[v];
        for (int u = 0; u < 9; ++u) gu[u] += res * wJ[u];
        if (H2) {
          idx = 0;
          for (int u = 0; u < 9; ++u)
            for (int v = u; v < 9; ++v) h2u[idx++] += wt * wJ[u] * J[v];
        }
      }
    }
    if (H) {
      int idx = 0;
      for (int u = 0; u < 9; ++u)
        for (int v = u; v < 9; ++v) (*H)(u, v) = (*H)(v, u) = hu[idx++];
      for (int u = 0; u < 9; ++u) (*g)[u] = gu[u];
    }
    if (H2) {
      int idx = 0;
      for (int u = 0; u < 9; ++u)
        for (int v = u; v < 9; ++v) (*H2)(u, v) = (*H2)(v, u) = h2u[idx++];
    }
    if (wsum_out) *wsum_out = ws;
    if (n_out) *n_out = n;
    return c2;
  };
  Vec9 grad;
  chi2 = evaluate(p, t1, t2, m, gx, gy, A, w, &JtWJ, &grad, nullptr, &wsum, &n_px);
  for (int it = 0; it < max_iterations; ++it) {
    Mat9 Hd = JtWJ;
    Hd.diagonal() *= (1.0 + lambda);
    Hd.diagonal().array() += 1e-9;
    const Vec9 step = Hd.ldlt().solve(grad);
    if (!step.allFinite()) return false;
    const Eigen::Vector2d np = p + step.head<2>();
    const double nw = w + step[8];
    if (!(nw > 0.2 && nw < 2.0 * R) || (np - initial).norm() > 0.5 * R + 1.0 || !inside(np)) {
      lambda *= 10.0;
      if (lambda > 1e6) return false;
      continue;
    }
    Mat9 nH;
    Vec9 ng;
    double nws;
    int nn;
    const double nchi2 = evaluate(np, t1 + step[2], t2 + step[3], m + step[4], gx + step[5], gy + step[6], A + step[7], nw,
                                  &nH, &ng, nullptr, &nws, &nn);
    // Pixel sets move with p; compare costs per unit weight.
    if (nchi2 / nws <= chi2 / wsum * (1.0 + 1e-12)) {
      p = np;
      t1 += step[2];
      t2 += step[3];
      m += step[4];
      gx += step[5];
      gy += step[6];
      A += step[7];
      w = nw;
      JtWJ = nH;
      grad = ng;
      chi2 = nchi2;
      wsum = nws;
      n_px = nn;
      lambda = std::max(1e-6, lambda * 0.3);
      if (step.head<2>().norm() < 1e-3) {
        converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
      if (step.head<2>().norm() < 1e-3) {
        converged = true;
        break;
      }
    }
  }
 
  // Edges must stay distinct.
  const double sin12 = std::abs(std::sin(t1 - t2));
  if (!converged || sin12 < 0.2 || n_px <= 12) { return false; }
  Mat9 H2;
  evaluate(p, t1, t2, m, gx, gy, A, w, &JtWJ, &grad, &H2, &wsum, &n_px);
  Eigen::LDLT<Mat9> ldlt(JtWJ);
  if (ldlt.info() != Eigen::Success) return false;
  const Mat9 Hi = ldlt.solve(Mat9::Identity());
  // Residual variance per pixel; the sandwich accounts for the weights not being 1 / variance.
  const double dof = std::max(1.0, n_px - 9.0);
  const double sigma2 = chi2 / wsum * n_px / dof;
  const Mat9 cov = sigma2 * Hi * H2 * Hi;
  corner->px = p;
  corner->covariance = cov.topLeftCorner<2, 2>();
  corner->contrast = 2.0 * std::abs(A) / scale;
  corner->edge_width = w;
  corner->refined = true;
  return corner->covariance.allFinite();
}

namespace {

struct Labelling {
  bool swap = false;       // grid i runs along the board's rows
  int sc = 1, sr = 1;      // direction of c and r along the grid axes
  int oc = 0, orow = 0;    // board index at the low end of the axis (after the flip)
  // Board (row, col) of grid node (i, j) (relative to imin, jmin).
  void Map(int ii, int jj, int ni, int nj, int* r, int* c) const {
    const int a = swap ? jj : ii, na = swap ? nj : ni;  // axis along the columns
    const int b = swap ? ii : jj, nb = swap ? ni : nj;
    *c = sc > 0 ? oc + a : oc + (na - 1 - a);
    *r = sr > 0 ? orow + b : orow + (nb - 1 - b);
  }
};

}  // namespace

ChessboardDetection DetectChessboard(const GrayImage& image, const ChessboardTarget& target,
                                     const ChessboardDetectorOptions& options) {
  ChessboardDetection det;
  std::string why;
  if (!options.IsValid(&why)) {
    det.message = "detector options: " + why;
    return det;
  }
  if (target.rows < 2 || target.cols < 2 || target.rows > 1000 || target.cols > 1000) {
    det.message = "chessboard: rows and cols must be in [2, 1000]";
    return det;
  }
  if (image.width < 16 || image.height < 16) {
    det.message = "image too small (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")";
    return det;
  }
  det.status = Status::kDegenerate;
  const Smoothed s = Smooth(image);
  std::vector<Candidate> cand = FindCandidates(s, options.min_response_fraction);
  det.candidates = static_cast<int>(cand.size());
  if (cand.size() < 4) {
    det.message = "no chessboard: " + std::to_string(cand.size()) + " saddle points in the image";
    return det;
  }
  const Buckets buckets(cand, image.width, image.height);
  const int max_extent = std::max(target.rows, target.cols) + 1;
  GridGrower grower(s, cand, buckets, max_extent);
  GrownGrid best;
  const int full = target.NumCorners();
  int tries = 0;
  for (size_t k = 0; k < cand.size() && tries < options.max_seeds; ++k) {
    if (cand[k].grid >= 0) continue;
    GrownGrid g = grower.Grow(static_cast<int>(k), static_cast<int>(k));
    if (g.nodes.empty()) continue;
    ++tries;
    if (g.nodes.size() > best.nodes.size()) best = std::move(g);
    if (static_cast<int>(best.nodes.size()) >= full) break;
  }
  // A grid larger than the board has grown onto outer (L-shaped) corners or clutter: drop the
  // outer line of weakest mean response until it fits.
  auto fits_board = [&](const GrownGrid& g) {
    const int a = g.imax - g.imin + 1, b = g.jmax - g.jmin + 1;
    return (a <= target.cols && b <= target.rows) || (a <= target.rows && b <= target.cols);
  };
  while (best.nodes.size() > 4 && !fits_board(best)) {
    double mean[4] = {0, 0, 0, 0};
    int cnt[4] = {0, 0, 0, 0};
    for (const auto& n : best.nodes) {
      const bool on[4] = {n[0] == best.imin, n[0] == best.imax, n[1] == best.jmin, n[1] == best.jmax};
      for (int k = 0; k < 4; ++k)
        if (on[k]) {
          mean[k] += cand[n[2]].response;
          ++cnt[k];
        }
    }
    const bool i_long = best.imax - best.imin >= best.jmax - best.jmin;
    int worst = -1;
    for (int k = 0; k < 4; ++k) {
      if ((k < 2) != i_long) continue;  // shorten the longer axis
      if (worst < 0 || mean[k] / cnt[k] < mean[worst] / cnt[worst]) worst = k;
    }
    std::vector<std::array<int, 3>> kept;
    for (const auto& n : best.nodes) {
      const bool drop = (worst == 0 && n[0] == best.imin) || (worst == 1 && n[0] == best.imax) ||
                        (worst == 2 && n[1] == best.jmin) || (worst == 3 && n[1] == best.jmax);
      if (!drop) kept.push_back(n);
    }
    best.nodes = kept;
    best.imin = best.jmin = std::numeric_limits<int>::max();
    best.imax = best.jmax = std::numeric_limits<int>::min();
    for (const auto& n : best.nodes) {
      best.imin = std::min(best.imin, n[0]);
      best.imax = std::max(best.imax, n[0]);
      best.jmin = std::min(best.jmin, n[1]);
      best.jmax = std::max(best.jmax, n[1]);
    }
  }
  if (best.nodes.size() < 4) {
    det.message = "no chessboard: no grid of saddle points grows from the " + std::to_string(cand.size()) + " candidates";
    return det;
  }
  const int ni = best.imax - best.imin + 1, nj = best.jmax - best.jmin + 1;
  std::vector<int> at(static_cast<size_t>(ni) * nj, -1);
  for (const auto& n : best.nodes) at[static_cast<size_t>(n[1] - best.jmin) * ni + (n[0] - best.imin)] = n[2];
  auto node = [&](int i, int j) { return (i < 0 || j < 0 || i >= ni || j >= nj) ? -1 : at[static_cast<size_t>(j) * ni + i]; };
  const int found = static_cast<int>(best.nodes.size());
  const bool fits = (ni <= target.cols && nj <= target.rows) || (ni <= target.rows && nj <= target.cols);
  auto extent = [&] {
    return std::to_string(found) + " corners in a " + std::to_string(ni) + " x " + std::to_string(nj) + " grid, the board has " +
           std::to_string(target.cols) + " x " + std::to_string(target.rows);
  };
  if (!fits) {
    det.message = "no chessboard: " + extent() + " (wrong rows/cols in TARGET.json?)";
    return det;
  }
  const bool complete = found == full;
  if (!complete && !options.allow_partial) {
    det.message = "board not complete: " + extent() + " (partial views need --allow-partial)";
    return det;
  }
  if (!complete && found < options.min_partial_corners) {
    det.message = "partial board: only " + std::to_string(found) + " corners";
    return det;
  }
  // Orientation of the grid axes in the image.
  Eigen::Vector2d ui = Eigen::Vector2d::Zero(), uj = Eigen::Vector2d::Zero();
  double spacing_sum = 0.0;
  int spacing_n = 0;
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int a = node(i, j);
      if (a < 0) continue;
      if (node(i + 1, j) >= 0) {
        ui += cand[node(i + 1, j)].p - cand[a].p;
        spacing_sum += (cand[node(i + 1, j)].p - cand[a].p).norm();
        ++spacing_n;
      }
      if (node(i, j + 1) >= 0) {
        uj += cand[node(i, j + 1)].p - cand[a].p;
        spacing_sum += (cand[node(i, j + 1)].p - cand[a].p).norm();
        ++spacing_n;
      }
    }
  const double cross = ui.x() * uj.y() - ui.y() * uj.x();
  const double spacing = spacing_n ? spacing_sum / spacing_n : 10.0;
  // Dark parity of the grid's squares.
  double sum[2] = {0, 0};
  int cnt[2] = {0, 0};
  for (int j = 0; j + 1 < nj; ++j)
    for (int i = 0; i + 1 < ni; ++i) {
      const int a = node(i, j), b = node(i + 1, j), c = node(i, j + 1), d = node(i + 1, j + 1);
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;
      const Eigen::Vector2d m = 0.25 * (cand[a].p + cand[b].p + cand[c].p + cand[d].p);
      const int par = (i + j + best.imin + best.jmin) & 1;
      sum[par] += s.Bilinear(m.x(), m.y());
      ++cnt[par];
    }
  if (cnt[0] == 0 || cnt[1] == 0) {
    det.message = "no chessboard: too few complete squares to tell black from white (" + extent() + ")";
    return det;
  }
  const double mean0 = sum[0] / cnt[0], mean1 = sum[1] / cnt[1];
  if (std::abs(mean0 - mean1) < 8.0) {
    det.message = "no chessboard: the squares of the grown grid are not alternately dark and light";
    return det;
  }
  const int dark_parity = mean0 < mean1 ? 0 : 1;
  // Borders: the next line of corners beyond a side would lie inside the image.
  const double margin = std::max(4.0, 0.3 * spacing);
  auto in_image = [&](const Eigen::Vector2d& q) {
    return q.x() >= margin && q.y() >= margin && q.x() <= image.width - 1 - margin && q.y() <= image.height - 1 - margin;
  };
  // side 0: i = 0 (low i), 1: i = ni - 1, 2: j = 0, 3: j = nj - 1
  bool border[4] = {true, true, true, true};
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int a = node(i, j);
      if (a < 0) continue;
      const int sides[4][3] = {{0, -1, 0}, {1, 1, 0}, {2, 0, -1}, {3, 0, 1}};
      for (const auto& sd : sides) {
        const int b = node(i - sd[1], j - sd[2]);
        if (b < 0) continue;
        const bool on_side = (sd[0] == 0 && i == 0) || (sd[0] == 1 && i == ni - 1) || (sd[0] == 2 && j == 0) ||
                             (sd[0] == 3 && j == nj - 1);
        if (!on_side) continue;
        if (!in_image(2.0 * cand[a].p - cand[b].p)) border[sd[0]] = false;
      }
    }
  std::vector<Labelling> ok;
  for (int swap = 0; swap < 2; ++swap)
    for (int sc = -1; sc <= 1; sc += 2)
      for (int sr = -1; sr <= 1; sr += 2) {
        const int na = swap ? nj : ni, nb = swap ? ni : nj;  // along cols, along rows
        if (na > target.cols || nb > target.rows) continue;
        // Proper: det of grid -> (c, r) times the image orientation of the grid axes is positive.
        const int detm = swap ? -sc * sr : sc * sr;
        if (detm * cross <= 0) continue;
        // Which grid sides are the board's low/high columns and rows.
        const bool lo_a = swap ? border[2] : border[0], hi_a = swap ? border[3] : border[1];
        const bool lo_b = swap ? border[0] : border[2], hi_b = swap ? border[1] : border[3];
        for (int oc = 0; oc + na <= target.cols; ++oc) {
          // Column of the grid's low a-side: oc (sc > 0) or oc + na - 1 (sc < 0).
          const bool low_is_0 = sc > 0 ? oc == 0 : oc + na == target.cols;
          const bool high_is_last = sc > 0 ? oc + na == target.cols : oc == 0;
          if (na < target.cols && ((lo_a && !low_is_0) || (hi_a && !high_is_last))) continue;
          for (int orow = 0; orow + nb <= target.rows; ++orow) {
            const bool lb0 = sr > 0 ? orow == 0 : orow + nb == target.rows;
            const bool hbl = sr > 0 ? orow + nb == target.rows : orow == 0;
            if (nb < target.rows && ((lo_b && !lb0) || (hi_b && !hbl))) continue;
            Labelling L{swap == 1, sc, sr, oc, orow};
            // Grid index of board (0, 0) and (1, 1): invert the map along each axis.
            const int a0 = sc > 0 ? -oc : oc + na - 1, a1 = sc > 0 ? 1 - oc : oc + na - 2;
            const int b0 = sr > 0 ? -orow : orow + nb - 1, b1 = sr > 0 ? 1 - orow : orow + nb - 2;
            const int i0 = swap ? b0 : a0, i1 = swap ? b1 : a1, j0 = swap ? a0 : b0, j1 = swap ? a1 : b1;
            const int par = (std::min(i0, i1) + std::min(j0, j1) + best.imin + best.jmin) & 1;
            if (par != dark_parity) continue;
            ok.push_back(L);
          }
        }
      }
  det.labellings = static_cast<int>(ok.size());
  if (ok.empty()) {
    det.message = "no labelling fits: " + extent() + " and its dark squares";
    return det;
  }
  if (ok.size() > 1 && !complete) {
    det.message = "partial board: " + std::to_string(ok.size()) + " labellings fit the visible part (" + extent() +
                  "); show a border of the board";
    return det;
  }
  // Several labellings of a complete view: the board's symmetry; (0, 0) nearest the top-left.
  size_t pick = 0;
  if (ok.size() > 1) {
    det.ambiguous = true;
    double best_score = 1e300;
    for (size_t k = 0; k < ok.size(); ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) {
          int r, c;
          ok[k].Map(i, j, ni, nj, &r, &c);
          if (r != 0 || c != 0 || node(i, j) < 0) continue;
          const double score = cand[node(i, j)].p.x() + cand[node(i, j)].p.y();
          if (score < best_score) {
            best_score = score;
            pick = k;
          }
        }
  }
  const Labelling& L = ok[pick];
  // Refine and label.
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int a = node(i, j);
      if (a < 0) continue;
      double local = 1e30;
      for (const auto& d : {std::array<int, 2>{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int b = node(i + d[0], j + d[1]);
        if (b >= 0) local = std::min(local, (cand[b].p - cand[a].p).norm());
      }
      if (local > 1e29) local = spacing;
      const int radius = options.refine_radius_px > 0 ? options.refine_radius_px
                                                       : std::clamp(static_cast<int>(std::lround(0.3 * local)), 3, 7);
      ChessboardCorner c;
      L.Map(i, j, ni, nj, &c.row, &c.col);
      c.px = cand[a].p;
      c.covariance = Eigen::Matrix2d::Identity() * 0.25;
      if (!RefineChessboardCorner(image, cand[a].p, radius, &c, options.max_refine_iterations)) c.refined = false;
      det.corners.push_back(c);
    }
  std::sort(det.corners.begin(), det.corners.end(),
            [](const ChessboardCorner& a, const ChessboardCorner& b) { return a.row != b.row ? a.row < b.row : a.col < b.col; });
  std::vector<double> sds;
  for (const auto& c : det.corners) sds.push_back(std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c.covariance).eigenvalues()[1]));
  std::sort(sds.begin(), sds.end());
  det.median_sd_px = sds[sds.size() / 2];
  det.max_sd_px = sds.back();
  det.grid_cols = L.swap ? nj : ni;
  det.grid_rows = L.swap ? ni : nj;
  det.partial = !complete;
  det.status = Status::kOk;
  return det;
}

}  // namespace eyeinhand
