#include "eyeinhand/image/chessboard_detector.h"

#include <Eigen/Dense>
#include <unsupported/Eigen/SpecialFunctions>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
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
  std::unique_ptr<float[]> buffer;  // w * h samples, left uninitialised until written
  const float* v_data() const { return buffer.get(); }
  float at(int x, int y) const { return buffer[static_cast<size_t>(y) * w + x]; }
  double Bilinear(double x, double y) const {
    x = std::clamp(x, 0.0, w - 1.001);
    y = std::clamp(y, 0.0, h - 1.001);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = buffer.get() + static_cast<size_t>(y0) * w + x0;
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
  std::unique_ptr<float[]> tmp_buffer(new float[static_cast<size_t>(w) * h]);
  float* const tmp_data = tmp_buffer.get();
  for (int y = 0; y < h; ++y) {
    const uint16_t* in = img.Row(y);
    float* out = tmp_data + static_cast<size_t>(y) * w;
    auto px = [&](int x) { return static_cast<float>(in[std::clamp(x, 0, w - 1)]); };
    for (int x = 0; x < std::min(2, w); ++x) out[x] = px(x - 2) + 4 * px(x - 1) + 6 * px(x) + 4 * px(x + 1) + px(x + 2);
    for (int x = 2; x < w - 2; ++x)
      out[x] = static_cast<float>(in[x - 2]) + 4.0f * in[x - 1] + 6.0f * in[x] + 4.0f * in[x + 1] + in[x + 2];
    for (int x = std::max(2, w - 2); x < w; ++x) out[x] = px(x - 2) + 4 * px(x - 1) + 6 * px(x) + 4 * px(x + 1) + px(x + 2);
  }
  s.buffer.reset(new float[static_cast<size_t>(w) * h]);
  for (int y = 0; y < h; ++y) {
    const float* r[5];
    for (int k = 0; k < 5; ++k) r[k] = tmp_data + static_cast<size_t>(std::clamp(y + k - 2, 0, h - 1)) * w;
    float* out = s.buffer.get() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) out[x] = scale * (r[0][x] + 4.0f * r[1][x] + 6.0f * r[2][x] + 4.0f * r[3][x] + r[4][x]);
  }
  return s;
}

// Saddle candidates: local maxima of R = Ixy^2 - Ixx Iyy (differences over 2 px).
std::vector<Candidate> FindCandidates(const Smoothed& s, double min_fraction) {
  const int w = s.w, h = s.h;
  std::vector<Candidate> out;
  if (w < 2 * kBorder + 3 || h < 2 * kBorder + 3) return out;
  // Only the interior [kBorder, w - kBorder) x [kBorder, h - kBorder) is written and read.
  std::unique_ptr<float[]> R(new float[static_cast<size_t>(w) * h]);
  float rmax = 0.0f;
  for (int y = kBorder; y < h - kBorder; ++y) {
    const float* m2 = s.v_data() + static_cast<size_t>(y - 2) * w;
    const float* m1 = m2 + w;
    const float* c0 = m1 + w;
    const float* p1 = c0 + w;
    const float* p2 = p1 + w;
    // The row's interior as arrays (Eigen vectorises the element-wise expression).
    const int x0 = kBorder, nx = w - 2 * kBorder;
    using Row = Eigen::Map<const Eigen::ArrayXf>;
    auto at = [&](const float* row, int dx) { return Row(row + x0 + dx, nx); };
    Eigen::Map<Eigen::ArrayXf> r(R.get() + static_cast<size_t>(y) * w + x0, nx);
    r = (at(p1, 1) + at(m1, -1) - at(p1, -1) - at(m1, 1)).square() -
        (at(c0, 2) + at(c0, -2) - 2.0f * at(c0, 0)) * (at(p2, 0) + at(m2, 0) - 2.0f * at(c0, 0));
    rmax = std::max(rmax, r.maxCoeff());
  }
  if (!(rmax > 0.0f)) return out;
  // Absolute floor: a saddle of 8 grey levels of contrast at the smoothing scale.
  const float thr = std::max(static_cast<float>(min_fraction) * rmax, 4.0f);
  for (int y = kBorder + 1; y < h - kBorder - 1; ++y) {
    const float* r = R.get() + static_cast<size_t>(y) * w;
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
      const float* m2 = s.v_data() + static_cast<size_t>(y - 2) * w;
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

// Bounds of the nodes.
void UpdateExtent(GrownGrid* g) {
  g->imin = g->jmin = std::numeric_limits<int>::max();
  g->imax = g->jmax = std::numeric_limits<int>::min();
  for (const auto& n : g->nodes) {
    g->imin = std::min(g->imin, n[0]);
    g->imax = std::max(g->imax, n[0]);
    g->jmin = std::min(g->jmin, n[1]);
    g->jmax = std::max(g->jmax, n[1]);
  }
}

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
    UpdateExtent(&out);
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
// Subpixel saddle model (header, step 4), evaluated in float over arrays of the window's pixels
// (Eigen vectorises the element-wise maths and the normal-equation products).

using ArrayF = Eigen::Array<float, Eigen::Dynamic, 1>;
using MatJ = Eigen::Matrix<float, Eigen::Dynamic, 9>;

struct RefineWork {
  ArrayF I, ex, ey;  // samples (0..255) and offsets from the window centre c
  ArrayF wt, res, s1, s2, d1, d2, dBd1, dBw1, dBd2, dBw2, ta, tb, ea, eb, tt, dx, dy;
  ArrayF wt_kept;   // weights and Jacobian of the last accepted evaluation (swapped in, O(1))
  MatJ J, WJ, J_kept;
  std::vector<ArrayF*> All() {
    return {&I, &ex, &ey, &wt, &res, &s1, &s2, &d1, &d2, &dBd1, &dBw1, &dBd2, &dBw2, &ta, &tb, &ea, &eb, &tt, &dx, &dy, &wt_kept};
  }
  void Resize(Eigen::Index n) {
    for (ArrayF* a : All()) a->resize(n);
    J.resize(n, 9);
    WJ.resize(n, 9);
    J_kept.resize(n, 9);
  }
  void Keep() {
    wt.swap(wt_kept);
    J.swap(J_kept);
  }
};

// Edge profile: a step blurred by a Gaussian (sd sigma = w / sqrt 2) and averaged over a pixel width
// along the normal, B(d) = int_{d-1/2}^{d+1/2} erf(t / w) dt = w [F((d + 1/2)/w) - F((d - 1/2)/w)],
// F(x) = x erf(x) + exp(-x^2) / sqrt(pi). It tends to the area-sampled ramp as w -> 0, and for
// perpendicular edges the product of two of them is the blurred, pixel-averaged X-junction exactly.
// Writes B, dB/dd = erf(a) - erf(b) and dB/dw = (exp(-a^2) - exp(-b^2)) / sqrt(pi).
void PixelStep(const ArrayF& d, float w, ArrayF* B, ArrayF* dBd, ArrayF* dBw, RefineWork* wk) {
  const float iw = 1.0f / w, isqpi = static_cast<float>(1.0 / std::sqrt(std::numbers::pi));
  ArrayF &a = wk->ta, &b = wk->tb, &ea = wk->ea, &eb = wk->eb;
  a = (d + 0.5f) * iw;
  b = (d - 0.5f) * iw;
  ea = (-a.square()).exp();
  eb = (-b.square()).exp();
  *dBw = isqpi * (ea - eb);
  a = a.erf();  // a, b now hold erf(a), erf(b); B = w [a erf(a) - b erf(b)] + w dB/dw
  b = b.erf();
  *dBd = a - b;
  *B = (d + 0.5f) * a - (d - 0.5f) * b + w * *dBw;
}

struct SaddleParams {
  Eigen::Vector2d p;
  double t1, t2, m, gx, gy, A, w;
  void Add(const Eigen::Matrix<double, 9, 1>& s) {
    p += s.head<2>();
    t1 += s[2];
    t2 += s[3];
    m += s[4];
    gx += s[5];
    gy += s[6];
    A += s[7];
    w += s[8];
  }
};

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

namespace {

bool RefineCorner(const GrayImage& image, const Eigen::Vector2d& initial, int radius_px, ChessboardCorner* corner,
                  int max_iterations, RefineWork* work) {
  const int R = std::clamp(radius_px, 2, kMaxRefineRadius);
  // Weights (1 - r^2 / taper^2)^2 about the current estimate: they fall smoothly to zero, so the sums
  // over the pixel grid stay close to the point-symmetric integrals whatever the subpixel phase.
  const double taper = R + 1.0;
  const float inv_rho2 = static_cast<float>(1.0 / (taper * taper));
  // Gathered: every pixel within the taper of any p less than 1/2 px (per axis) from the centre c.
  const int G = R + 2;
  const int r2max = static_cast<int>(std::floor((taper + std::sqrt(0.5)) * (taper + std::sqrt(0.5))));
  const double scale = 255.0 / image.max_value;
  constexpr double kMinWidth = 0.05;  // px; the pixel average keeps the profile smooth below it
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  auto inside = [&](const Eigen::Vector2d& q) {
    return q.x() >= G + 1 && q.y() >= G + 1 && q.x() <= image.width - G - 2 && q.y() <= image.height - G - 2;
  };
  if (!inside(initial)) return false;
  RefineWork& wk = *work;
  // The window: pixels within R + 1/2 of its centre c (the rounded estimate), gathered once.
  Eigen::Vector2i c(static_cast<int>(std::lround(initial.x())), static_cast<int>(std::lround(initial.y())));
  auto gather = [&] {
    Eigen::Index n = 0;
    wk.Resize((2 * G + 1) * (2 * G + 1));
    for (int y = -G; y <= G; ++y) {
      const uint16_t* row = image.Row(c.y() + y);
      for (int x = -G; x <= G; ++x) {
        if (x * x + y * y > r2max) continue;
        wk.I[n] = static_cast<float>(row[c.x() + x] * scale);
        wk.ex[n] = static_cast<float>(x);
        wk.ey[n] = static_cast<float>(y);
        ++n;
      }
    }
    for (ArrayF* a : {&wk.I, &wk.ex, &wk.ey}) a->conservativeResize(n);
    for (ArrayF* a : wk.All()) a->resize(n);
    wk.J.resize(n, 9);
    wk.WJ.resize(n, 9);
    wk.J_kept.resize(n, 9);
  };
  gather();
  const Eigen::Index n = wk.I.size();
  // Initial edge normals from the Hessian of a 3 x 3 box-smoothed window (header, step 1).
  double hxx = 0, hxy = 0, hyy = 0;
  {
    auto I = [&](int x, int y) {
      double s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += image(x + dx, y + dy);
      return s * scale / 9.0;
    };
    const int d = std::clamp(R / 2, 1, R - 1);
    hxx = I(c.x() + d, c.y()) + I(c.x() - d, c.y()) - 2 * I(c.x(), c.y());
    hyy = I(c.x(), c.y() + d) + I(c.x(), c.y() - d) - 2 * I(c.x(), c.y());
    hxy = 0.25 * (I(c.x() + d, c.y() + d) + I(c.x() - d, c.y() - d) - I(c.x() + d, c.y() - d) - I(c.x() - d, c.y() + d));
  }
  const double a = 0.5 * (hxx + hyy), b = 0.5 * (hxx - hyy), rho = std::hypot(b, hxy), psi = std::atan2(hxy, b);
  if (!(rho > std::abs(a))) return false;
  const double half = std::acos(-a / rho);
  SaddleParams P;
  P.p = initial;
  // Edge directions at 0.5 (psi +- half); the normals are at +90 degrees.
  P.t1 = 0.5 * (psi + half) + 0.5 * std::numbers::pi;
  P.t2 = 0.5 * (psi - half) + 0.5 * std::numbers::pi;
  P.gx = P.gy = 0.0;
  P.w = 0.7;
  {
    // Level and contrast: the means of the samples below and above the overall mean.
    const double mean = wk.I.mean();
    double lo = 0, hi = 0;
    int nlo = 0, nhi = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (wk.I[k] < mean) {
        lo += wk.I[k];
        ++nlo;
      } else {
        hi += wk.I[k];
        ++nhi;
      }
    }
    if (nlo == 0 || nhi == 0) return false;
    P.m = mean;
    P.A = 0.5 * (hi / nhi - lo / nlo);
    const Eigen::Vector2d n1(std::cos(P.t1), std::sin(P.t1)), n2(std::cos(P.t2), std::sin(P.t2));
    const double h12 = n1.x() * (hxx * n2.x() + hxy * n2.y()) + n1.y() * (hxy * n2.x() + hyy * n2.y());
    if (h12 < 0) P.A = -P.A;
  }
  if (!(std::abs(P.A) > 2.0)) return false;

  // Weighted cost of the parameters with the weights centred at `wc`; with H, the normal equations.
  auto evaluate = [&](const SaddleParams& q, const Eigen::Vector2d& wc, Mat9* H, Vec9* g, double* wsum) {
    const float px = static_cast<float>(q.p.x() - c.x()), py = static_cast<float>(q.p.y() - c.y());
    const float cx = static_cast<float>(wc.x() - c.x()), cy = static_cast<float>(wc.y() - c.y());
    wk.wt = (1.0f - ((wk.ex - cx).square() + (wk.ey - cy).square()) * inv_rho2).max(0.0f).square();
    const float n1x = static_cast<float>(std::cos(q.t1)), n1y = static_cast<float>(std::sin(q.t1));
    const float n2x = static_cast<float>(std::cos(q.t2)), n2y = static_cast<float>(std::sin(q.t2));
    // d_k = n_k . (x - p)
    wk.dx = wk.ex - px;
    wk.dy = wk.ey - py;
    wk.d1 = n1x * wk.dx + n1y * wk.dy;
    wk.d2 = n2x * wk.dx + n2y * wk.dy;
    const float w = static_cast<float>(q.w);
    ArrayF &dBd1 = wk.dBd1, &dBw1 = wk.dBw1, &dBd2 = wk.dBd2, &dBw2 = wk.dBw2;
    PixelStep(wk.d1, w, &wk.s1, &dBd1, &dBw1, &wk);
    PixelStep(wk.d2, w, &wk.s2, &dBd2, &dBw2, &wk);
    const float A = static_cast<float>(q.A);
    wk.res = wk.I - (static_cast<float>(q.m) + static_cast<float>(q.gx) * wk.ex + static_cast<float>(q.gy) * wk.ey +
                     A * wk.s1 * wk.s2);
    if (wsum) *wsum = wk.wt.sum();
    const double cost = (wk.wt * wk.res.square()).sum();
    if (!H) return cost;
    ArrayF &a1 = wk.ta, &a2 = wk.tb;
    a1 = A * dBd1 * wk.s2;
    a2 = A * wk.s1 * dBd2;
    wk.J.col(0) = (-(a1 * n1x + a2 * n2x)).matrix();
    wk.J.col(1) = (-(a1 * n1y + a2 * n2y)).matrix();
    // d d_k / d t_k = (-sin t_k, cos t_k) . (x - p)
    wk.J.col(2) = (a1 * (n1x * wk.dy - n1y * wk.dx)).matrix();
    wk.J.col(3) = (a2 * (n2x * wk.dy - n2y * wk.dx)).matrix();
    wk.J.col(4).setOnes();
    wk.J.col(5) = wk.ex.matrix();
    wk.J.col(6) = wk.ey.matrix();
    wk.J.col(7) = (wk.s1 * wk.s2).matrix();
    wk.J.col(8) = (A * (dBw1 * wk.s2 + wk.s1 * dBw2)).matrix();
    wk.WJ = wk.J.array().colwise() * wk.wt;
    auto normal = [&](Mat9* M) {
      for (int u = 0; u < 9; ++u)
        for (int v = u; v < 9; ++v) (*M)(u, v) = (*M)(v, u) = wk.WJ.col(u).dot(wk.J.col(v));
    };
    normal(H);
    for (int u = 0; u < 9; ++u) (*g)[u] = wk.WJ.col(u).dot(wk.res.matrix());
    return cost;
  };

  // Levenberg-Marquardt with the weights centred on the current estimate at every evaluation (so
  // the converged window is point-symmetric about the corner); the pixel set is fixed until the
  // estimate leaves the central pixel's neighbourhood. Costs are compared per unit weight.
  Mat9 H;
  Vec9 g;
  double cost = 0, wsum = 0;
  bool converged = false;
  cost = evaluate(P, P.p, &H, &g, &wsum);
  wk.Keep();
  double lambda = 1e-3;
  double last_move = 1e30;  // position change of the last accepted step
  for (int it = 0; it < max_iterations; ++it) {
    Mat9 Hd = H;
    Hd.diagonal() *= (1.0 + lambda);
    Hd.diagonal().array() += 1e-9;
    const Vec9 step = Hd.ldlt().solve(g);
    if (!step.allFinite()) return false;
    SaddleParams Q = P;
    Q.Add(step);
    Q.w = std::max(Q.w, kMinWidth);
    if (!(Q.w < 2.0 * R) || (Q.p - initial).norm() > 0.5 * R + 1.0 || !inside(Q.p)) {
      lambda *= 10.0;
      if (lambda > 1e6) return false;
      continue;
    }
    if ((Q.p - c.cast<double>()).cwiseAbs().maxCoeff() > 0.5) {
      // Move the window's pixels with the estimate; the costs are then re-based.
      c = Eigen::Vector2i(static_cast<int>(std::lround(Q.p.x())), static_cast<int>(std::lround(Q.p.y())));
      gather();
      P = Q;
      cost = evaluate(P, P.p, &H, &g, &wsum);
      wk.Keep();
      continue;
    }
    Mat9 nH;
    Vec9 ng;
    double nwsum = 0;
    const double ncost = evaluate(Q, Q.p, &nH, &ng, &nwsum);
    const double small = step.head<2>().norm();
    if (ncost / nwsum <= cost / wsum) {
      const bool flat = cost / wsum - ncost / nwsum <= 1e-7 * cost / wsum;
      P = Q;
      H = nH;
      g = ng;
      cost = ncost;
      wsum = nwsum;
      wk.Keep();
      lambda = std::max(1e-7, lambda * 0.2);
      last_move = small;
      if (small < 1e-3 || (flat && small < 1e-2)) {
        converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e6 || small < 1e-4) {
        converged = small < 1e-2;
        break;
      }
    }
  }
  // Out of iterations while p and w trade small steps (a misfitting window): p is settled when its
  // last accepted step is far below any position uncertainty the fit can report.
  if (!converged && last_move < 1e-2) converged = true;
  // Edges must stay distinct.
  const double sin12 = std::abs(std::sin(P.t1 - P.t2));
  if (!converged || sin12 < 0.2 || wk.I.size() <= 12) return false;
  // H, cost and the kept Jacobian and weights are those of P.
  Mat9 H2;
  wk.WJ = wk.J_kept.array().colwise() * wk.wt_kept.square();
  for (int u = 0; u < 9; ++u)
    for (int v = u; v < 9; ++v) H2(u, v) = H2(v, u) = wk.WJ.col(u).dot(wk.J_kept.col(v));
  Eigen::LDLT<Mat9> ldlt(H);
  if (ldlt.info() != Eigen::Success) return false;
  const Mat9 Hi = ldlt.solve(Mat9::Identity());
  // Residual variance per pixel; the sandwich accounts for the weights not being 1 / variance.
  const double n_px = static_cast<double>(wk.I.size());
  const double dof = std::max(1.0, n_px - 9.0);
  const double sigma2 = cost / wsum * n_px / dof;
  const Mat9 cov = sigma2 * Hi * H2 * Hi;
  corner->px = P.p;
  corner->covariance = cov.topLeftCorner<2, 2>();
  corner->contrast = 2.0 * std::abs(P.A) / scale;
  corner->edge_width = P.w / std::sqrt(2.0);  // the Gaussian blur sd
  corner->refined = true;
  return corner->covariance.allFinite();
}

}  // namespace

bool RefineChessboardCorner(const GrayImage& image, const Eigen::Vector2d& initial, int radius_px,
                            ChessboardCorner* corner, int max_iterations) {
  RefineWork work;
  return RefineCorner(image, initial, radius_px, corner, max_iterations, &work);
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

void TrimToBoard(const std::vector<Candidate>& cand, const ChessboardTarget& target, GrownGrid* g) {
  const int ni = g->imax - g->imin + 1, nj = g->jmax - g->jmin + 1;
  if ((ni <= target.cols && nj <= target.rows) || (ni <= target.rows && nj <= target.cols)) return;
  // Summed-area tables of the node count and response over the grid's extent.
  const size_t stride = static_cast<size_t>(ni) + 1;
  std::vector<double> count(stride * (nj + 1), 0.0), resp(stride * (nj + 1), 0.0);
  for (const auto& n : g->nodes) {
    const size_t at = static_cast<size_t>(n[1] - g->jmin + 1) * stride + (n[0] - g->imin + 1);
    count[at] += 1.0;
    resp[at] += cand[n[2]].response;
  }
  for (int j = 1; j <= nj; ++j)
    for (int i = 1; i <= ni; ++i) {
      const size_t at = static_cast<size_t>(j) * stride + i;
      count[at] += count[at - 1] + count[at - stride] - count[at - stride - 1];
      resp[at] += resp[at - 1] + resp[at - stride] - resp[at - stride - 1];
    }
  auto box = [&](const std::vector<double>& t, int i0, int j0, int wi, int wj) {
    const size_t a = static_cast<size_t>(j0) * stride + i0, b = static_cast<size_t>(j0 + wj) * stride + i0;
    return t[b + wi] - t[b] - t[a + wi] + t[a];
  };
  double best_count = -1.0, best_resp = -1.0;
  int bi = 0, bj = 0, bwi = 0, bwj = 0;
  for (const auto& dims : {std::array<int, 2>{target.cols, target.rows}, {target.rows, target.cols}}) {
    const int wi = std::min(ni, dims[0]), wj = std::min(nj, dims[1]);
    for (int j0 = 0; j0 + wj <= nj; ++j0)
      for (int i0 = 0; i0 + wi <= ni; ++i0) {
        const double c = box(count, i0, j0, wi, wj), r = box(resp, i0, j0, wi, wj);
        if (c > best_count || (c == best_count && r > best_resp)) {
          best_count = c;
          best_resp = r;
          bi = i0;
          bj = j0;
          bwi = wi;
          bwj = wj;
        }
      }
  }
  std::vector<std::array<int, 3>> kept;
  for (const auto& n : g->nodes) {
    const int i = n[0] - g->imin, j = n[1] - g->jmin;
    if (i >= bi && i < bi + bwi && j >= bj && j < bj + bwj) kept.push_back(n);
  }
  g->nodes = std::move(kept);
  UpdateExtent(g);
}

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
  // A grid larger than the board has grown onto outer (L-shaped) corners or clutter: keep the
  // board-sized window (either orientation) that holds the most corners, ties broken by the summed
  // saddle response.
  const int grown_i = best.nodes.empty() ? 0 : best.imax - best.imin + 1;
  const int grown_j = best.nodes.empty() ? 0 : best.jmax - best.jmin + 1;
  if (!best.nodes.empty()) TrimToBoard(cand, target, &best);
  const bool trimmed = grown_i != best.imax - best.imin + 1 || grown_j != best.jmax - best.jmin + 1;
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
    if (trimmed)
      det.message += " (the grid of corners seen was " + std::to_string(grown_i) + " x " + std::to_string(grown_j) +
                     ": wrong rows/cols in TARGET.json?)";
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
  RefineWork work;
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
      if (!RefineCorner(image, cand[a].p, radius, &c, options.max_refine_iterations, &work)) c.refined = false;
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
