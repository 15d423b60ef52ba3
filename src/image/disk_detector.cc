#include "eyeinhand/image/disk_detector.h"

#include "eyeinhand/geometry/homography_dlt.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <span>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace eyeinhand {
namespace {

struct Run {
  int y, x0, x1;  // inclusive
};

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

struct Component {
  long long area = 0;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int x_min = std::numeric_limits<int>::max(), y_min = std::numeric_limits<int>::max();
  int x_max = -1, y_max = -1;
};

// Foreground mask of one row: bit x of words[x / 64] is set when pixel x is foreground (dark:
// value < T; bright: value >= T); bits past the row's end are 0.
void ForegroundBits(const uint16_t* row, int w, int T, bool dark, uint64_t* words) {
  const int nwords = (w + 63) / 64;
  int x = 0;
#if defined(__SSE2__)
  // below = (T - v, saturated) != 0; T is clamped to the 16-bit range (T > 65535: every pixel).
  const __m128i t = _mm_set1_epi16(static_cast<int16_t>(static_cast<uint16_t>(std::min(T, 65535))));
  const __m128i zero = _mm_setzero_si128();
  const bool all_below = T > 65535;
  for (int wi = 0; wi < nwords && x + 64 <= w; ++wi, x += 64) {
    uint64_t not_below = 0;
    for (int k = 0; k < 4; ++k) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 16 * k));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 16 * k + 8));
      const __m128i za = _mm_cmpeq_epi16(_mm_subs_epu16(t, a), zero);  // 0xffff: v >= T
      const __m128i zb = _mm_cmpeq_epi16(_mm_subs_epu16(t, b), zero);
      const uint32_t mm = static_cast<uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(za, zb)));
      not_below |= static_cast<uint64_t>(mm) << (16 * k);
    }
    if (all_below) not_below = 0;
    words[wi] = dark ? ~not_below : not_below;
  }
#endif
  for (int wi = x / 64; wi < nwords; ++wi) {
    uint64_t m = 0;
    const int end = std::min(w, (wi + 1) * 64);
    for (int xx = wi * 64; xx < end; ++xx) {
      const bool fg = dark ? row[xx] < T : row[xx] >= T;
      m |= static_cast<uint64_t>(fg) << (xx - wi * 64);
    }
    words[wi] = m;
  }
}

double SumSquares(long long k) { return k * (k + 1.0) * (2.0 * k + 1.0) / 6.0; }

// Ellipse of a blob's mask: centre, principal axes (columns), semi-axes 2 sqrt(eigenvalue).
struct BlobEllipse {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();
  Eigen::Vector2d semi = Eigen::Vector2d::Zero();
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;
};

// The ellipse grown by `grow` px along both axes as a quadratic form: inside when
// a dx^2 + 2 b dx dy + c dy^2 <= 1, (dx, dy) = (x, y) - centre.
struct GrownEllipse {
  double cx, cy, a, b, c;  // (inv_a = 1 / a below)
  GrownEllipse(const BlobEllipse& e, double grow) : cx(e.centre.x()), cy(e.centre.y()) {
    const double p = 1.0 / ((e.semi.x() + grow) * (e.semi.x() + grow));
    const double q = 1.0 / ((e.semi.y() + grow) * (e.semi.y() + grow));
    const Eigen::Matrix2d& R = e.axes;  // Q = R diag(p, q) R^T
    a = p * R(0, 0) * R(0, 0) + q * R(0, 1) * R(0, 1);
    b = p * R(0, 0) * R(1, 0) + q * R(0, 1) * R(1, 1);
    c = p * R(1, 0) * R(1, 0) + q * R(1, 1) * R(1, 1);
    inv_a = 1.0 / a;
  }
  double inv_a;
  // Half extents of the ellipse along x and y: sqrt of the diagonal of Q^-1.
  double HalfWidth() const { return std::sqrt(c / (a * c - b * b)); }
  double HalfHeight() const { return std::sqrt(a / (a * c - b * b)); }
  // Integer x range [*x0, *x1] of the pixels of row y inside the ellipse (empty: *x0 > *x1):
  // a dx^2 + 2 b dy dx + (c dy^2 - 1) <= 0.
  void RowRange(int y, int* x0, int* x1) const {
    const double dy = y - cy;
    const double disc = b * b * dy * dy - a * (c * dy * dy - 1.0);
    if (disc < 0.0) {
      *x0 = 1;
      *x1 = 0;
      return;
    }
    const double sq = std::sqrt(disc);
    const double mid = cx - b * dy * inv_a, half = sq * inv_a;
    *x0 = CeilInt(mid - half);
    *x1 = FloorInt(mid + half);
  }
  // floor / ceil to int without the libm call (no SSE4.1 round), clamped to +-1e9.
  static int FloorInt(double v) {
    v = std::clamp(v, -1e9, 1e9);
    const int i = static_cast<int>(v);
    return i - (v < i);
  }
  static int CeilInt(double v) {
    v = std::clamp(v, -1e9, 1e9);
    const int i = static_cast<int>(v);
    return i + (v > i);
  }
};

// Buffers reused over the blobs of one image (no allocation per blob).
struct CentroidScratch {
  struct RingPixel {
    float dx, dy, v;
  };
  struct RowSpans {
    int oa, ob, ia, ib, ca, cb;  // outer ellipse (clipped to the image), window, core
  };
  std::vector<RingPixel> ring;
  std::vector<RowSpans> spans;  // per window row
  std::vector<float> residual, select;
  std::vector<GrownEllipse> near;
  std::vector<std::pair<int, int>> cuts;  // excluded x intervals of the window's rows
  std::vector<size_t> cut_begin;          // row y's are cuts[cut_begin[y - y0], cut_begin[y - y0 + 1])
  std::vector<std::pair<int, int>> border_px;  // window pixels on the image border where it is cut
};

// Calls f(x0, x1) for the maximal sub-intervals of [x0, x1] not covered by the intervals in `cut`
// (sorted by start).
template <typename F>
void ForEachSegment(int x0, int x1, std::span<const std::pair<int, int>> cut, F&& f) {
  for (const auto& [c0, c1] : cut) {
    if (c1 < x0) continue;
    if (c0 > x1) break;
    if (c0 > x0) f(x0, c0 - 1);
    x0 = std::max(x0, c1 + 1);
    if (x0 > x1) return;
  }
  if (x0 <= x1) f(x0, x1);
}

// Exact median (the element of rank n / 2) of non-negative values: counted in 1/8 bins first, then
// only the values of the median's bin are ordered.
float MedianOf(const std::vector<float>& v, std::vector<float>* select) {
  constexpr int kBins = 256;
  std::array<uint32_t, kBins> count{};
  // std::min(a, b) returns a unless b < a: a NaN goes to the last bin.
  auto bin = [](float x) { return static_cast<int>(std::min(kBins - 0.5f, x * 8.0f)); };
  for (float x : v) ++count[bin(x)];
  size_t k = v.size() / 2, below = 0;
  int b = 0;
  while (below + count[b] <= k) below += count[b++];
  select->clear();
  for (float x : v)
    if (bin(x) == b) select->push_back(x);
  std::nth_element(select->begin(), select->begin() + (k - below), select->end());
  return (*select)[k - below];
}

// Background-subtracted centroid over the blob's ellipse grown by `margin` px (the window); background
// plane fitted (least squares, one pass of 3-MAD outlier rejection) to the ring between margin and
// margin + 2 px. Pixels within 1.5 px of another blob's ellipse are left out of both. Near the image
// border the window and the ring are clipped to the image and the plane is fitted to the part of the
// ring inside; the blob is rejected when the disk's image reaches the border (see below), since the
// part cut off would bias the centroid. Per row, the pixels of each ellipse come from its analytic
// x-range (RowRange), not from a test per pixel.
bool WeightedCentroid(const GrayImage& img, const std::vector<BlobEllipse>& ellipses, int self,
                      double margin, bool dark, CentroidScratch* scratch, Eigen::Vector2d* centroid,
                      std::string* why) {
  const BlobEllipse& e = ellipses[self];
  const double outer = margin + 2.0;
  const GrownEllipse own_outer(e, outer), own_inner(e, margin), core(e, -1.5);
  const double xc = e.centre.x(), yc = e.centre.y();
  const double ohw = own_outer.HalfWidth(), ohh = own_outer.HalfHeight();
  const int wx0 = std::max(0, static_cast<int>(std::floor(xc - ohw)));
  const int wx1 = std::min(img.width - 1, static_cast<int>(std::ceil(xc + ohw)));
  const int wy0 = std::max(0, static_cast<int>(std::floor(yc - ohh)));
  const int wy1 = std::min(img.height - 1, static_cast<int>(std::ceil(yc + ohh)));
  std::vector<GrownEllipse>& near = scratch->near;
  near.clear();
  for (int k = 0; k < static_cast<int>(ellipses.size()); ++k) {
    const BlobEllipse& o = ellipses[k];
    if (k != self && o.x_max + 3 >= wx0 && o.x_min - 3 <= wx1 && o.y_max + 3 >= wy0 && o.y_min - 3 <= wy1) {
      const GrownEllipse g(o, 1.5);
      if (o.semi.x() > 1e8) {  // a "too large" region: no ellipse, every row tested
        near.push_back(g);
        continue;
      }
      const double hw = g.HalfWidth(), hh = g.HalfHeight();
      if (g.cx + hw >= wx0 && g.cx - hw <= wx1 && g.cy + hh >= wy0 && g.cy - hh <= wy1) near.push_back(g);
    }
  }
  // Excluded intervals of each window row (pixels near other blobs), sorted; computed once.
  auto& cuts = scratch->cuts;
  auto& cut_begin = scratch->cut_begin;
  cuts.clear();
  cut_begin.assign(wy1 - wy0 + 2, 0);
  auto& border_px = scratch->border_px;
  border_px.clear();
  int r0, r1;
  own_inner.RowRange(-1, &r0, &r1);
  const bool cut_top = r0 <= r1;
  own_inner.RowRange(img.height, &r0, &r1);
  const bool cut_bottom = r0 <= r1;
  // Disk level from the pixels well inside the mask (ellipse shrunk by 1.5 px), if there are any.
  const bool with_core = e.semi.minCoeff() > 2.5;
  auto& spans = scratch->spans;
  spans.resize(wy1 - wy0 + 1);
  for (int y = wy0; y <= wy1; ++y) {
    CentroidScratch::RowSpans& sp = spans[y - wy0];
    own_outer.RowRange(y, &sp.oa, &sp.ob);
    sp.oa = std::max(sp.oa, wx0);
    sp.ob = std::min(sp.ob, wx1);
    own_inner.RowRange(y, &sp.ia, &sp.ib);
    // The window clipped to the image; its pixels in the image's first / last column or row where
    // it is cut are the border-line pixels.
    if (sp.ia <= sp.ib) {
      const bool cut_left = sp.ia < 0, cut_right = sp.ib > img.width - 1;
      sp.ia = std::max(sp.ia, 0);
      sp.ib = std::min(sp.ib, img.width - 1);
      if (sp.ia <= sp.ib) {
        if ((y == 0 && cut_top) || (y == img.height - 1 && cut_bottom)) {
          for (int x = sp.ia; x <= sp.ib; ++x) border_px.emplace_back(x, y);
        } else {
          if (cut_left) border_px.emplace_back(0, y);
          if (cut_right) border_px.emplace_back(img.width - 1, y);
        }
      }
    }
    sp.ca = 1;
    sp.cb = 0;
    if (with_core) core.RowRange(y, &sp.ca, &sp.cb);
    const size_t first = cuts.size();
    if (sp.oa <= sp.ob) {
      for (const GrownEllipse& g : near) {
        int a, b;
        g.RowRange(y, &a, &b);
        if (a <= b && b >= wx0 && a <= wx1) cuts.emplace_back(a, b);
      }
    }
    if (cuts.size() - first > 1) std::sort(cuts.begin() + first, cuts.end());
    cut_begin[y - wy0 + 1] = cuts.size();
  }
  auto row_cuts = [&](int y) {
    return std::span<const std::pair<int, int>>(cuts.data() + cut_begin[y - wy0], cuts.data() + cut_begin[y - wy0 + 1]);
  };
  // Ring pixels, relative to the blob centre.
  auto& ring = scratch->ring;
  ring.clear();
  for (int y = wy0; y <= wy1; ++y) {
    const CentroidScratch::RowSpans& sp = spans[y - wy0];
    const int oa = sp.oa, ob = sp.ob, ia = sp.ia, ib = sp.ib;
    if (oa > ob) continue;
    const auto cut = row_cuts(y);
    const uint16_t* row = img.Row(y);
    const float dy = static_cast<float>(y - yc);
    auto add = [&](int x0, int x1) {
      ForEachSegment(x0, x1, cut, [&](int s0, int s1) {
        for (int x = s0; x <= s1; ++x) ring.push_back({static_cast<float>(x - xc), dy, static_cast<float>(row[x])});
      });
    };
    if (ia > ib) {
      add(oa, ob);
    } else {
      if (oa < ia) add(oa, std::min(ob, ia - 1));
      if (ob > ib) add(std::max(oa, ib + 1), ob);
    }
  }
  const size_t nr = ring.size();
  if (nr < 8) {
    *why = "no background around the blob";
    return false;
  }
  // Plane B = p0 + p1 dx + p2 dy by least squares on the ring pixels kept.
  auto& res = scratch->residual;
  res.resize(nr);
  Eigen::Vector3d plane = Eigen::Vector3d::Zero();
  double noise_sd = 0.0;  // robust sd of the background around its plane
  double limit = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sv = 0, svx = 0, svy = 0;
    for (size_t i = 0; i < nr; ++i) {
      if (pass == 1 && !(res[i] <= limit)) continue;
      const double x = ring[i].dx, y = ring[i].dy, v = ring[i].v;
      n += 1.0;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      syy += y * y;
      sv += v;
      svx += v * x;
      svy += v * y;
    }
    Eigen::Matrix3d N;
    N << n, sx, sy, sx, sxx, sxy, sy, sxy, syy;
    const Eigen::Vector3d rhs(sv, svx, svy);
    // A ring cut to a narrow arc leaves the gradient across it undetermined: a constant then
    // (condition of the normal matrix scaled to a unit diagonal).
    const Eigen::Vector3d d = N.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(d.asDiagonal() * N * d.asDiagonal());
    if (ldlt.info() == Eigen::Success && ldlt.rcond() > 1e-3) {
      plane = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
    } else {
      plane = Eigen::Vector3d(sv / n, 0.0, 0.0);
    }
    const float p0 = static_cast<float>(plane[0]), p1 = static_cast<float>(plane[1]), p2 = static_cast<float>(plane[2]);
    for (size_t i = 0; i < nr; ++i) res[i] = std::abs(ring[i].v - p0 - p1 * ring[i].dx - p2 * ring[i].dy);
    noise_sd = 1.4826 * MedianOf(res, &scratch->select);
    if (pass == 1) break;
    limit = 3.0 * noise_sd + 0.5;
    size_t kept = 0;
    for (size_t i = 0; i < nr; ++i) kept += res[i] <= limit;
    if (kept < 8) limit = std::numeric_limits<double>::infinity();
  }
  // Disk level: mean of the pixels well inside the mask (ellipse shrunk by 1.5 px), from the sums
  // of the grey levels and the plane's sums over the same pixels.
  const double sgn = dark ? 1.0 : -1.0;
  double contrast = 0.0;
  if (with_core) {
    long long core_n = 0, core_v = 0;
    double core_dx = 0.0, core_dy = 0.0;
    for (int y = wy0; y <= wy1; ++y) {
      const int ca = spans[y - wy0].ca, cb = spans[y - wy0].cb;
      if (ca > cb) continue;
      const auto cut = row_cuts(y);
      const uint16_t* row = img.Row(y);
      ForEachSegment(ca, cb, cut, [&](int s0, int s1) {
        uint32_t sum = 0;
        for (int x = s0; x <= s1; ++x) sum += row[x];
        const int n = s1 - s0 + 1;
        core_v += sum;
        core_n += n;
        core_dx += n * (0.5 * (s0 + s1) - xc);
        core_dy += n * (y - yc);
      });
    }
    if (core_n >= 5)
      contrast = sgn * (plane[0] + (plane[1] * core_dx + plane[2] * core_dy - static_cast<double>(core_v)) / core_n);
  }
  // Dead band of 3 noise sd at both ends: pixels that differ from the background (or from the disk
  // level) by noise only get weight exactly 0 (or the full contrast), so the noise of the many
  // background and interior pixels of the window does not enter the centroid; the partially covered
  // boundary pixels keep their linear weight.
  const double band = 3.0 * noise_sd + 0.5;
  const bool clip = contrast > 4.0 * band;
  const float lo = clip ? static_cast<float>(band) : -std::numeric_limits<float>::infinity();
  const float hi = clip ? static_cast<float>(contrast - band) : std::numeric_limits<float>::infinity();
  const float full = static_cast<float>(contrast);
  const float fsgn = static_cast<float>(sgn);
  // A window cut by the image border: the pixels cut off must carry no weight, i.e. the disk's image
  // (with its blur) must have faded into the background before the border. Checked on the window's
  // pixels along the border: they must be background within the dead band (weight 0 in the sum
  // below; the pixels beyond them, farther from the convex disk, would be too). One pixel above the
  // band but below twice the band is taken for noise (probability ~6e-4 per pixel for Gaussian
  // noise above 3 sd + 0.5); the disk's image reaching the border covers a run of border pixels, or
  // one with a larger weight. (An isolated pixel under 2 bands, a few % of the contrast, means a
  // sliver of that order beyond the border: negligible against the disk's contrast x area.)
  // Pixels near another blob are not used and not tested.
  int above_band = 0;
  for (const auto& [x, y] : border_px) {
    const auto cut = row_cuts(y);
    if (std::any_of(cut.begin(), cut.end(), [x = x](const std::pair<int, int>& c) { return x >= c.first && x <= c.second; }))
      continue;
    const double w = sgn * (plane[0] + plane[1] * (x - xc) + plane[2] * (y - yc) - img(x, y));
    if (w >= band) ++above_band;
    if (above_band >= 2 || w >= 2.0 * band) {
      *why = "cut by the image border (its image reaches the border)";
      return false;
    }
  }
  double sw = 0.0, swx = 0.0, swy = 0.0;
  for (int y = wy0; y <= wy1; ++y) {
    const int ia = spans[y - wy0].ia, ib = spans[y - wy0].ib;
    if (ia > ib) continue;
    const auto cut = row_cuts(y);
    const uint16_t* row = img.Row(y);
    const double dy = y - yc;
    ForEachSegment(ia, ib, cut, [&](int s0, int s1) {
      // w = sgn (B - I), B linear along the row: B(s0 + i) = b0 + p1 i.
      const float b0 = static_cast<float>(plane[0] + plane[1] * (s0 - xc) + plane[2] * dy);
      const float p1 = static_cast<float>(plane[1]);
      const uint16_t* px = row + s0;
      auto weight = [&](int i) {
        const float w = fsgn * (b0 + p1 * static_cast<float>(i) - static_cast<float>(px[i]));
        return w < lo ? 0.0f : (w > hi ? full : w);
      };
      const int n = s1 - s0 + 1;
      int i = 0;
      float rw = 0.0f, rwi = 0.0f;
#if defined(__SSE2__)
      // 8 pixels a step, 4 partial sums per lane.
      {
        const __m128i zero = _mm_setzero_si128();
        const __m128 vb0 = _mm_set1_ps(fsgn * b0), vp1 = _mm_set1_ps(fsgn * p1), vsgn = _mm_set1_ps(fsgn);
        const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi), vfull = _mm_set1_ps(full);
        const __m128 four = _mm_set1_ps(4.0f);
        __m128 fi = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f);
        __m128 aw = _mm_setzero_ps(), awi = _mm_setzero_ps();
        auto lane = [&](__m128 v) {
          __m128 w = _mm_sub_ps(_mm_add_ps(vb0, _mm_mul_ps(vp1, fi)), _mm_mul_ps(vsgn, v));
          w = _mm_andnot_ps(_mm_cmplt_ps(w, vlo), w);
          const __m128 above = _mm_cmpgt_ps(w, vhi);
          w = _mm_or_ps(_mm_andnot_ps(above, w), _mm_and_ps(above, vfull));
          aw = _mm_add_ps(aw, w);
          awi = _mm_add_ps(awi, _mm_mul_ps(w, fi));
          fi = _mm_add_ps(fi, four);
        };
        for (; i + 8 <= n; i += 8) {
          const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(px + i));
          lane(_mm_cvtepi32_ps(_mm_unpacklo_epi16(v, zero)));
          lane(_mm_cvtepi32_ps(_mm_unpackhi_epi16(v, zero)));
        }
        alignas(16) float sw4[4], swi4[4];
        _mm_store_ps(sw4, aw);
        _mm_store_ps(swi4, awi);
        rw = (sw4[0] + sw4[1]) + (sw4[2] + sw4[3]);
        rwi = (swi4[0] + swi4[1]) + (swi4[2] + swi4[3]);
      }
#endif
      for (; i < n; ++i) {
        const float w = weight(i);
        rw += w;
        rwi += w * static_cast<float>(i);
      }
      sw += rw;
      swx += rwi + (s0 - xc) * rw;
      swy += dy * rw;
    });
  }
  if (!(sw > 0.0)) {
    *why = "no contrast against the local background";
    return false;
  }
  *centroid = Eigen::Vector2d(xc + swx / sw, yc + swy / sw);
  return true;
}

// Normalised DLT homography lattice (i, j) -> pixel (geometry/homography_dlt.h).
bool FitHomography(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                   Eigen::Matrix3d* H) {
  return EstimateHomographyDlt(from, to, H);
}

Eigen::Vector2d Apply(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  return (H * p.homogeneous()).hnormalized();
}

struct Lattice {
  std::map<std::pair<int, int>, int> at;  // (i, j) -> blob
};

Lattice GrowLattice(const std::vector<Eigen::Vector2d>& pts, int seed, const Eigen::Vector2d& e1,
                    const Eigen::Vector2d& e2, double tol) {
  Lattice lat;
  struct Node {
    int i, j;
    Eigen::Vector2d e[2];
  };
  std::vector<int> taken(pts.size(), 0);
  std::vector<Node> queue;
  queue.push_back({0, 0, {e1, e2}});
  lat.at[{0, 0}] = seed;
  taken[seed] = 1;
  for (size_t q = 0; q < queue.size(); ++q) {
    const Node a = queue[q];
    const Eigen::Vector2d pa = pts[lat.at[{a.i, a.j}]];
    static const int kDirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : kDirs) {
      const std::pair<int, int> key{a.i + d[0], a.j + d[1]};
      if (lat.at.count(key)) continue;
      const int axis = d[0] != 0 ? 0 : 1;
      const int sign = d[0] + d[1];
      Eigen::Vector2d step = sign * a.e[axis];
      const auto back = lat.at.find({a.i - d[0], a.j - d[1]});
      if (back != lat.at.end()) step = pa - pts[back->second];
      const Eigen::Vector2d pred = pa + step;
      int best = -1;
      double best_d = tol * step.norm();
      for (size_t k = 0; k < pts.size(); ++k) {
        const double dist = (pts[k] - pred).norm();
        if (dist < best_d) {
          best_d = dist;
          best = static_cast<int>(k);
        }
      }
      if (best < 0 || taken[best]) continue;
      taken[best] = 1;
      lat.at[key] = best;
      Node n{key.first, key.second, {a.e[0], a.e[1]}};
      n.e[axis] = sign * (pts[best] - pa);
      queue.push_back(n);
    }
  }
  return lat;
}

// Any basis of the lattice generates the same points: a basis found from nearest neighbours may be
// sheared (e.g. (a, a + b)) on a strongly tilted target. The target's rows and columns are the basis
// in which the points' bounding box is smallest (a full grid fills it exactly). Searches unimodular
// U with entries in [-3, 3] (q = U p) and returns it.
Eigen::Matrix2i BestBasis(const Lattice& lat) {
  Eigen::Matrix2i best = Eigen::Matrix2i::Identity();
  long long best_area = std::numeric_limits<long long>::max();
  int best_cost = std::numeric_limits<int>::max();
  for (int a = -3; a <= 3; ++a)
    for (int b = -3; b <= 3; ++b)
      for (int c = -3; c <= 3; ++c)
        for (int d = -3; d <= 3; ++d) {
          if (std::abs(a * d - b * c) != 1) continue;
          int amin = 1 << 20, amax = -(1 << 20), bmin = 1 << 20, bmax = -(1 << 20);
          for (const auto& [key, k] : lat.at) {
            const int qa = a * key.first + b * key.second, qb = c * key.first + d * key.second;
            amin = std::min(amin, qa);
            amax = std::max(amax, qa);
            bmin = std::min(bmin, qb);
            bmax = std::max(bmax, qb);
          }
          const long long area = static_cast<long long>(amax - amin + 1) * (bmax - bmin + 1);
          const int cost = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d);  // prefer small U
          if (area < best_area || (area == best_area && cost < best_cost)) {
            best_area = area;
            best_cost = cost;
            best << a, b, c, d;
          }
        }
  return best;
}

}  // namespace

bool DiskDetectorOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (min_area_px < 1) return fail("min_area_px must be >= 1");
  if (!(max_area_fraction > 0.0 && max_area_fraction <= 1.0)) return fail("max_area_fraction must be in (0, 1]");
  if (!(max_ellipse_misfit > 0.0)) return fail("max_ellipse_misfit must be > 0");
  if (!(max_axis_ratio >= 1.0)) return fail("max_axis_ratio must be >= 1");
  if (window_margin_px < 2 || window_margin_px > 100) return fail("window_margin_px must be in [2, 100]");
  if (!(match_tolerance > 0.0 && match_tolerance < 0.5)) return fail("match_tolerance must be in (0, 0.5)");
  if (!x_axis_hint.allFinite() || x_axis_hint.norm() == 0.0) return fail("x_axis_hint must be a nonzero vector");
  for (const auto& p : predicted_px)
    if (!p.allFinite()) return fail("predicted_px must be finite");
  return true;
}

std::vector<std::pair<int, int>> DiskGridDetection::Missing() const {
  std::vector<std::pair<int, int>> out;
  for (const GridDisk& g : grid)
    if (!g.found) out.emplace_back(g.row, g.col);
  return out;
}

int OtsuThreshold(const GrayImage& image) {
  // 256 bins; large images are subsampled (every 4th pixel of every 4th row above 512k pixels: still
  // > 80k samples).
  // Four interleaved histograms: consecutive samples of a uniform background hit the same bin, and
  // one histogram would serialise on that counter.
  std::array<std::array<uint32_t, 256>, 4> sub{};
  const int step = static_cast<size_t>(image.width) * image.height > (1u << 19) ? 4 : 1;
  const double scale = 256.0 / (image.max_value + 1.0);
  int shift = 0;
  while ((image.max_value >> shift) > 255) ++shift;  // bin = v >> shift for max_value = 2^k - 1
  const bool pow2 = image.max_value >= 255 && ((image.max_value + 1) & image.max_value) == 0;
  for (int y = 0; y < image.height; y += step) {
    const uint16_t* row = image.Row(y);
    int x = 0, k = 0;
    if (pow2) {
      for (; x + 3 * step < image.width; x += 4 * step) {
        ++sub[0][row[x] >> shift];
        ++sub[1][row[x + step] >> shift];
        ++sub[2][row[x + 2 * step] >> shift];
        ++sub[3][row[x + 3 * step] >> shift];
      }
      for (; x < image.width; x += step) ++sub[k++ & 3][row[x] >> shift];
    } else {
      for (; x < image.width; x += step) ++sub[k++ & 3][std::min(255, static_cast<int>(row[x] * scale))];
    }
  }
  std::array<double, 256> hist{};
  for (int b = 0; b < 256; ++b) hist[b] = static_cast<double>(sub[0][b]) + sub[1][b] + sub[2][b] + sub[3][b];
  double total = 0.0, sum = 0.0;
  for (int b = 0; b < 256; ++b) {
    total += hist[b];
    sum += b * hist[b];
  }
  double w0 = 0.0, s0 = 0.0, best = -1.0;
  int best_t = 127;
  for (int t = 0; t < 255; ++t) {
    w0 += hist[t];
    s0 += t * hist[t];
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  // Dark class = bins <= best_t, i.e. grey levels below (best_t + 1) / scale.
  return static_cast<int>(std::ceil((best_t + 1) / scale));
}

DiskGridDetection DetectDiskGrid(const GrayImage& image, int rows, int cols,
                                 const DiskDetectorOptions& options) {
  DiskGridDetection det;
  det.rows = rows;
  det.cols = cols;
  std::string why;
  if (!options.IsValid(&why)) {
    det.message = "detector options: " + why;
    return det;
  }
  if (rows < 1 || cols < 1) {
    det.message = "grid must have at least one row and one column";
    return det;
  }
  if (!options.predicted_px.empty() && options.predicted_px.size() != static_cast<size_t>(rows * cols)) {
    det.message = "predicted_px must have rows * cols entries";
    return det;
  }
  if (image.width < 8 || image.height < 8 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
    det.message = "image is empty, smaller than 8x8 or inconsistent";
    return det;
  }
  const bool dark = options.dark_disks;
  det.threshold = options.threshold >= 0 ? options.threshold : OtsuThreshold(image);
  const int T = det.threshold;

  // 1-2. Runs of foreground pixels and 8-connected union-find. Each row is first turned into a
  // bit mask (64 pixels a word, SSE2 where available), runs are read off the words with bit scans.
  const int w = image.width;
  const int nwords = (w + 63) / 64;
  std::vector<uint64_t> bits(nwords);
  std::vector<Run> runs;
  std::vector<int> parent;
  runs.reserve(4096);
  parent.reserve(4096);
  size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < image.height; ++y) {
    ForegroundBits(image.Row(y), w, T, dark, bits.data());
    const size_t cur_begin = runs.size();
    bool in_run = false;
    int run_start = 0;
    for (int wi = 0; wi < nwords; ++wi) {
      uint64_t m = bits[wi];
      const int base = wi * 64;
      while (true) {
        if (in_run) {
          const uint64_t z = ~m;  // background bits
          if (z == 0) break;      // the run goes on into the next word
          const int e = std::countr_zero(z);
          runs.push_back({y, run_start, base + e - 1});
          in_run = false;
          m &= ~0ull << e;  // drop the run's bits (and the filler below its start)
        } else {
          if (m == 0) break;
          const int s = std::countr_zero(m);
          run_start = base + s;
          in_run = true;
          m |= (1ull << s) - 1;  // fill below the start so that the end scan starts there
        }
      }
    }
    if (in_run) runs.push_back({y, run_start, w - 1});
    for (size_t c = cur_begin; c < runs.size(); ++c) parent.push_back(static_cast<int>(c));
    // Merge with overlapping runs of the previous row (8-connectivity).
    size_t p = prev_begin;
    for (size_t c = cur_begin; c < runs.size(); ++c) {
      while (p < prev_end && runs[p].x1 < runs[c].x0 - 1) ++p;
      for (size_t q = p; q < prev_end && runs[q].x0 <= runs[c].x1 + 1; ++q) {
        const int a = Find(parent, static_cast<int>(c)), b = Find(parent, static_cast<int>(q));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    prev_begin = cur_begin;
    prev_end = runs.size();
  }
  std::vector<Component> comps;
  std::vector<int> root_to_comp(runs.size(), -1);
  for (size_t i = 0; i < runs.size(); ++i) {
    const int r = Find(parent, static_cast<int>(i));
    if (root_to_comp[r] < 0) {
      root_to_comp[r] = static_cast<int>(comps.size());
      comps.emplace_back();
    }
    Component& c = comps[root_to_comp[r]];
    const Run& run = runs[i];
    const long long n = run.x1 - run.x0 + 1;
    const double sx = n * (run.x0 + run.x1) / 2.0;
    c.area += n;
    c.sx += sx;
    c.sy += static_cast<double>(n) * run.y;
    c.sxx += SumSquares(run.x1) - SumSquares(run.x0 - 1);
    c.syy += static_cast<double>(n) * run.y * run.y;
    c.sxy += sx * run.y;
    c.x_min = std::min(c.x_min, run.x0);
    c.x_max = std::max(c.x_max, run.x1);
    c.y_min = std::min(c.y_min, run.y);
    c.y_max = std::max(c.y_max, run.y);
  }

  // 3. Disk tests on the mask.
  const double max_area = options.max_area_fraction * image.width * image.height;
  std::vector<BlobEllipse> ellipses;
  for (const Component& c : comps) {
    if (c.area < options.min_area_px) continue;
    DetectedBlob b;
    b.area_px = static_cast<int>(c.area);
    b.x_min = c.x_min;
    b.x_max = c.x_max;
    b.y_min = c.y_min;
    b.y_max = c.y_max;
    const double n = static_cast<double>(c.area);
    const Eigen::Vector2d m(c.sx / n, c.sy / n);
    b.centroid = m;
    Eigen::Matrix2d S;
    S << c.sxx / n - m.x() * m.x() + 1.0 / 12.0, c.sxy / n - m.x() * m.y(),  //
        c.sxy / n - m.x() * m.y(), c.syy / n - m.y() * m.y() + 1.0 / 12.0;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
    const double l0 = std::max(es.eigenvalues()(0), 1e-12), l1 = std::max(es.eigenvalues()(1), 1e-12);
    BlobEllipse e;
    e.centre = m;
    e.axes = es.eigenvectors();
    e.semi = Eigen::Vector2d(2.0 * std::sqrt(l0), 2.0 * std::sqrt(l1));
    e.x_min = c.x_min;
    e.x_max = c.x_max;
    e.y_min = c.y_min;
    e.y_max = c.y_max;
    if (c.area > max_area) {  // a large region (e.g. the dark surround): the ellipse means nothing
      e.semi = Eigen::Vector2d(1e9, 1e9);
    }
    ellipses.push_back(e);
    b.axis_ratio = std::sqrt(l1 / l0);
    b.ellipse_misfit = n / (4.0 * std::numbers::pi * std::sqrt(l0 * l1)) - 1.0;
    if (c.area > max_area) {
      b.reject_reason = "too large";
    } else if (c.x_min == 0 || c.y_min == 0 || c.x_max == image.width - 1 || c.y_max == image.height - 1) {
      b.reject_reason = "cut by the image border";
    } else if (std::abs(b.ellipse_misfit) > options.max_ellipse_misfit) {
      b.reject_reason = "not an ellipse (area / ellipse area = " + std::to_string(1.0 + b.ellipse_misfit) + ")";
    } else if (b.axis_ratio > options.max_axis_ratio) {
      b.reject_reason = "too elongated";
    } else {
      b.accepted = true;
    }
    det.blobs.push_back(b);
  }
  // 4. Centroids.
  CentroidScratch scratch;
  for (size_t k = 0; k < det.blobs.size(); ++k) {
    DetectedBlob& b = det.blobs[k];
    if (!b.accepted) continue;
    std::string reason;
    Eigen::Vector2d centroid;
    if (WeightedCentroid(image, ellipses, static_cast<int>(k), options.window_margin_px, dark, &scratch, &centroid,
                         &reason)) {
      b.centroid = centroid;
    } else {
      b.accepted = false;
      b.reject_reason = reason;
    }
  }
  // Blobs far from the typical disk size.
  std::vector<int> areas;
  for (const auto& b : det.blobs)
    if (b.accepted) areas.push_back(b.area_px);
  if (!areas.empty()) {
    std::nth_element(areas.begin(), areas.begin() + areas.size() / 2, areas.end());
    const double median = areas[areas.size() / 2];
    for (auto& b : det.blobs)
      if (b.accepted && (b.area_px > 6.0 * median || b.area_px < median / 6.0)) {
        b.accepted = false;
        b.reject_reason = "size unlike the other disks";
      }
  }
  if (!options.identify_grid) {
    det.status = Status::kOk;
    return det;
  }

  // 5. Grid identification.
  std::vector<int> idx;
  std::vector<Eigen::Vector2d> pts;
  for (size_t k = 0; k < det.blobs.size(); ++k)
    if (det.blobs[k].accepted) {
      idx.push_back(static_cast<int>(k));
      pts.push_back(det.blobs[k].centroid);
    }
  const int K = static_cast<int>(pts.size());
  det.grid.resize(rows * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      det.grid[r * cols + c].row = r;
      det.grid[r * cols + c].col = c;
    }
  if (K < 4) {
    det.status = Status::kDegenerate;
    det.message = "found " + std::to_string(K) + " disk-like blobs, need at least 4 to identify the grid";
    return det;
  }
  // Seeds: local lattice vectors from the nearest neighbours; prefer blobs with all 4 neighbours.
  struct Seed {
    int k;
    Eigen::Vector2d e1, e2;
    int score;
    double centrality;
  };
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= K;
  std::vector<Seed> seeds;
  std::vector<std::pair<double, int>> neighbours;
  for (int k = 0; k < K; ++k) {
    neighbours.clear();
    for (int l = 0; l < K; ++l)
      if (l != k) neighbours.emplace_back((pts[l] - pts[k]).norm(), l);
    // Only the 8 nearest are looked at.
    std::partial_sort(neighbours.begin(), neighbours.begin() + std::min<size_t>(8, neighbours.size()), neighbours.end());
    if (neighbours.empty()) continue;
    const Eigen::Vector2d e1 = pts[neighbours[0].second] - pts[k];
    Eigen::Vector2d e2 = Eigen::Vector2d::Zero();
    for (size_t t = 1; t < neighbours.size() && t < 8; ++t) {
      const Eigen::Vector2d v = pts[neighbours[t].second] - pts[k];
      if (v.norm() > 2.5 * e1.norm()) break;
      if (std::abs(e1.x() * v.y() - e1.y() * v.x()) > 0.5 * e1.norm() * v.norm()) {
        e2 = v;
        break;
      }
    }
    if (e2.norm() == 0.0) continue;
    int score = 0;
    for (const Eigen::Vector2d& v : {e1, Eigen::Vector2d(-e1), e2, Eigen::Vector2d(-e2)})
      for (int l = 0; l < K; ++l)
        if ((pts[l] - pts[k] - v).norm() < options.match_tolerance * v.norm()) {
          ++score;
          break;
        }
    seeds.push_back({k, e1, e2, score, (pts[k] - mean).norm()});
  }
  if (seeds.empty()) {
    det.status = Status::kDegenerate;
    det.message = "the disks do not form a 2-D lattice";
    return det;
  }
  std::sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) {
    return a.score != b.score ? a.score > b.score : a.centrality < b.centrality;
  });
  Lattice lat;
  for (size_t s = 0; s < seeds.size() && s < 5; ++s) {
    Lattice l = GrowLattice(pts, seeds[s].k, seeds[s].e1, seeds[s].e2, options.match_tolerance);
    // Re-grow along the rows and columns if the neighbour basis was sheared.
    const Eigen::Matrix2i U = BestBasis(l);
    if (U != Eigen::Matrix2i::Identity() && l.at.size() >= 4) {
      std::vector<Eigen::Vector2d> from, to;
      for (const auto& [key, k] : l.at) {
        from.push_back((U * Eigen::Vector2i(key.first, key.second)).cast<double>());
        to.push_back(pts[k]);
      }
      Eigen::Matrix3d Hq;
      if (FitHomography(from, to, &Hq)) {
        const Eigen::Vector2d q0 = (U * Eigen::Vector2i(0, 0)).cast<double>();  // the seed
        const Eigen::Vector2d p0 = Apply(Hq, q0);
        const Eigen::Vector2d f1 = Apply(Hq, q0 + Eigen::Vector2d(1, 0)) - p0;
        const Eigen::Vector2d f2 = Apply(Hq, q0 + Eigen::Vector2d(0, 1)) - p0;
        Lattice l2 = GrowLattice(pts, seeds[s].k, f1, f2, options.match_tolerance);
        if (l2.at.size() >= l.at.size()) {
          l = std::move(l2);
        } else {
          Lattice t;
          for (const auto& [key, k] : l.at) {
            const Eigen::Vector2i q = U * Eigen::Vector2i(key.first, key.second);
            t.at[{q.x(), q.y()}] = k;
          }
          l = std::move(t);
        }
      }
    }
    if (l.at.size() > lat.at.size()) lat = std::move(l);
    if (static_cast<int>(lat.at.size()) == K) break;
  }
  int imin = 1 << 20, imax = -(1 << 20), jmin = 1 << 20, jmax = -(1 << 20);
  for (const auto& [key, k] : lat.at) {
    imin = std::min(imin, key.first);
    imax = std::max(imax, key.first);
    jmin = std::min(jmin, key.second);
    jmax = std::max(jmax, key.second);
  }
  std::vector<Eigen::Vector2d> lat_pts, img_pts;
  for (const auto& [key, k] : lat.at) {
    lat_pts.emplace_back(key.first - imin, key.second - jmin);
    img_pts.push_back(pts[k]);
  }
  Eigen::Matrix3d H;
  if (lat.at.size() < 4 || imax == imin || jmax == jmin || !FitHomography(lat_pts, img_pts, &H)) {
    det.status = Status::kDegenerate;
    det.message = "the disks found (" + std::to_string(lat.at.size()) +
                  " on a lattice) do not span two grid directions";
    return det;
  }
  int ni = imax - imin + 1, nj = jmax - jmin + 1;
  const Eigen::Vector2d lc(0.5 * (ni - 1), 0.5 * (nj - 1));
  const Eigen::Vector2d di = Apply(H, lc + Eigen::Vector2d(0.5, 0)) - Apply(H, lc - Eigen::Vector2d(0.5, 0));
  const Eigen::Vector2d dj = Apply(H, lc + Eigen::Vector2d(0, 0.5)) - Apply(H, lc - Eigen::Vector2d(0, 0.5));
  // Lattice coordinates with positive handedness (image x right, y down: col x row > 0 when the
  // target's front faces the camera).
  const bool swap = di.x() * dj.y() - di.y() * dj.x() < 0.0;
  auto to_latt = [&](int i, int j) -> Eigen::Vector2i {  // (i, j) in [0, ni) x [0, nj), swapped
    return swap ? Eigen::Vector2i(j, i) : Eigen::Vector2i(i, j);
  };
  const int na = swap ? nj : ni, nb = swap ? ni : nj;
  // Lattice point (a, b) in the swapped frame -> pixel.
  auto lattice_pixel = [&](double a, double b) {
    return swap ? Apply(H, Eigen::Vector2d(b, a)) : Apply(H, Eigen::Vector2d(a, b));
  };
  double r_est = 0.0;
  for (const auto& [key, k] : lat.at) r_est += std::sqrt(det.blobs[idx[k]].area_px / std::numbers::pi);
  r_est /= lat.at.size();
  // A disk whose centre is predicted farther than this from the border would have been measured:
  // its image (semi-axes up to 1.5 r for the axis ratios of tilted views) and its blur (the window
  // margin) stay inside the image; one that close to the border may have been rejected as cut.
  const double border_margin = 1.5 * r_est + options.window_margin_px;

  struct Placement {
    int rot, t_col, t_row;
    int inconsistent = 0;
    double cost = 0.0;
    double hint_score = 0.0;
  };
  std::vector<Placement> cands;
  static const int kRot[4][4] = {{1, 0, 0, 1}, {0, -1, 1, 0}, {-1, 0, 0, -1}, {0, 1, -1, 0}};
  for (int rot = 0; rot < 4; ++rot) {
    const int* M = kRot[rot];
    // (col, row) = M (a, b) + o; o chosen so that the minimum is 0.
    int cmin = 1 << 20, cmax = -(1 << 20), rmin = 1 << 20, rmax = -(1 << 20);
    for (int a : {0, na - 1})
      for (int b : {0, nb - 1}) {
        const int c = M[0] * a + M[1] * b, r = M[2] * a + M[3] * b;
        cmin = std::min(cmin, c);
        cmax = std::max(cmax, c);
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
      }
    const int ext_c = cmax - cmin + 1, ext_r = rmax - rmin + 1;
    if (ext_c > cols || ext_r > rows) continue;
    // Inverse of M (a rotation): M^T.
    Eigen::Vector2d col_dir = lattice_pixel(lc.x() + 0.5 * M[0], lc.y() + 0.5 * M[1]) -
                              lattice_pixel(lc.x() - 0.5 * M[0], lc.y() - 0.5 * M[1]);
    if (swap) {
      // lc is in (i, j); the swapped frame centre is (lc.y, lc.x).
      col_dir = lattice_pixel(lc.y() + 0.5 * M[0], lc.x() + 0.5 * M[1]) -
                lattice_pixel(lc.y() - 0.5 * M[0], lc.x() - 0.5 * M[1]);
    }
    const double hint = col_dir.normalized().dot(options.x_axis_hint.normalized());
    for (int tc = 0; tc <= cols - ext_c; ++tc)
      for (int tr = 0; tr <= rows - ext_r; ++tr) {
        Placement p{rot, tc - cmin, tr - rmin};
        p.hint_score = hint;
        // Grid (row, col) -> swapped lattice (a, b) = M^T ((col, row) - o).
        std::vector<char> covered(rows * cols, 0);
        for (const auto& [key, k] : lat.at) {
          const Eigen::Vector2i ab = to_latt(key.first - imin, key.second - jmin);
          const int c = M[0] * ab.x() + M[1] * ab.y() + p.t_col, r = M[2] * ab.x() + M[3] * ab.y() + p.t_row;
          covered[r * cols + c] = 1;
          if (!options.predicted_px.empty()) p.cost += (pts[k] - options.predicted_px[r * cols + c]).squaredNorm();
        }
        for (int r = 0; r < rows; ++r)
          for (int c = 0; c < cols; ++c) {
            if (covered[r * cols + c]) continue;
            const int dc = c - p.t_col, dr = r - p.t_row;
            const double a = M[0] * dc + M[2] * dr, b = M[1] * dc + M[3] * dr;
            const Eigen::Vector2d q = lattice_pixel(a, b);
            if (q.allFinite() && q.x() > border_margin && q.y() > border_margin &&
                q.x() < image.width - 1 - border_margin && q.y() < image.height - 1 - border_margin)
              ++p.inconsistent;
          }
        cands.push_back(p);
      }
  }
  if (cands.empty()) {
    det.status = Status::kDegenerate;
    det.message = "the lattice found (" + std::to_string(ni) + " x " + std::to_string(nj) +
                  ") does not fit in the " + std::to_string(rows) + " x " + std::to_string(cols) +
                  " grid (stray blobs on the lattice?)";
    return det;
  }
  const Placement* chosen = nullptr;
  if (!options.predicted_px.empty()) {
    chosen = &*std::min_element(cands.begin(), cands.end(),
                                [](const Placement& a, const Placement& b) { return a.cost < b.cost; });
  } else {
    int best_inc = std::numeric_limits<int>::max();
    for (const auto& p : cands) best_inc = std::min(best_inc, p.inconsistent);
    double best_hint = -2.0;
    for (const auto& p : cands)
      if (p.inconsistent == best_inc) best_hint = std::max(best_hint, p.hint_score);
    int count = 0;
    for (const auto& p : cands)
      if (p.inconsistent == best_inc && p.hint_score == best_hint) {
        ++count;
        if (!chosen) chosen = &p;
      }
    if (count > 1) {
      det.status = Status::kDegenerate;
      det.message = "partial view: the " + std::to_string(ni) + " x " + std::to_string(nj) +
                    " disks found fit " + std::to_string(count) +
                    " positions in the grid; give predicted positions (an approximate pose)";
      return det;
    }
  }
  const int* M = kRot[chosen->rot];
  for (const auto& [key, k] : lat.at) {
    const Eigen::Vector2i ab = to_latt(key.first - imin, key.second - jmin);
    const int c = M[0] * ab.x() + M[1] * ab.y() + chosen->t_col, r = M[2] * ab.x() + M[3] * ab.y() + chosen->t_row;
    GridDisk& g = det.grid[r * cols + c];
    g.found = true;
    g.blob = idx[k];
    g.image = pts[k];
    det.blobs[idx[k]].row = r;
    det.blobs[idx[k]].col = c;
    ++det.num_found;
  }
  det.status = Status::kOk;
  return det;
}

}  // namespace eyeinhand
