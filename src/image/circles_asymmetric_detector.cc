#include "eyeinhand/image/circles_asymmetric_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <deque>
#include <map>
#include <set>

namespace eyeinhand {
namespace {

CirclesAsymmetricDetection Fail(Status s, std::string m) {
  return FailedResult<CirclesAsymmetricDetection>(s, std::move(m));
}

}  // namespace

CirclesAsymmetricDetection DetectCirclesAsymmetric(const GrayImage& image, const AsymmetricCircleGridTarget& target,
                                                   const DiskDetectorOptions& options) {
  std::string why;
  if (!target.IsValid(&why)) return Fail(Status::kInvalidInput, "asymmetric circle grid: " + why);
  DiskDetectorOptions o = options;
  o.identify_grid = false;
  const DiskGridDetection blobs = DetectDiskGrid(image, 1, 1, o);
  if (blobs.status == Status::kInvalidInput) return Fail(Status::kInvalidInput, blobs.message);
  std::vector<Eigen::Vector2d> pts;
  for (const DetectedBlob& b : blobs.blobs)
    if (b.accepted) pts.push_back(b.centroid);
  const int n = static_cast<int>(pts.size()), want = target.NumDisks();
  CirclesAsymmetricDetection r;
  r.blobs_accepted = n;
  if (n != want)
    return Fail(Status::kDegenerate, "found " + std::to_string(n) + " disk-like blobs, the grid has " +
                                         std::to_string(want) + " (the whole grid must be seen)");
  // Seed: the blob nearest the mean; lattice vectors from its nearest neighbours.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p / n;
  int seed = 0;
  for (int k = 1; k < n; ++k)
    if ((pts[k] - mean).norm() < (pts[seed] - mean).norm()) seed = k;
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return (pts[a] - pts[seed]).norm() < (pts[b] - pts[seed]).norm(); });
  const Eigen::Vector2d a0 = pts[order[1]] - pts[seed];
  Eigen::Vector2d b0 = Eigen::Vector2d::Zero();
  for (int k = 2; k < std::min(n, 9) && b0.isZero(); ++k) {
    const Eigen::Vector2d v = pts[order[k]] - pts[seed];
    if (std::abs(v.normalized().dot(a0.normalized())) < 0.5 && v.norm() < 1.5 * a0.norm()) b0 = v;
  }
  if (b0.isZero()) return Fail(Status::kDegenerate, "no lattice around the central disk");
  // Grow: lattice coordinate and local vectors per blob.
  std::vector<Eigen::Vector2i> lat(n, Eigen::Vector2i(INT32_MIN, INT32_MIN));
  std::vector<Eigen::Vector2d> va(n), vb(n);
  std::map<std::pair<int, int>, int> at;
  lat[seed] = {0, 0};
  va[seed] = a0;
  vb[seed] = b0;
  at[{0, 0}] = seed;
  std::deque<int> queue{seed};
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    const Eigen::Vector2d dirs[4] = {va[c], -va[c], vb[c], -vb[c]};
    const Eigen::Vector2i steps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int d = 0; d < 4; ++d) {
      const Eigen::Vector2i q = lat[c] + steps[d];
      if (at.count({q.x(), q.y()})) continue;
      const Eigen::Vector2d pred = pts[c] + dirs[d];
      int best = -1;
      for (int k = 0; k < n; ++k)
        if (lat[k].x() == INT32_MIN && (best < 0 || (pts[k] - pred).norm() < (pts[best] - pred).norm())) best = k;
      if (best < 0 || (pts[best] - pred).norm() > o.match_tolerance * dirs[d].norm()) continue;
      lat[best] = q;
      at[{q.x(), q.y()}] = best;
      const Eigen::Vector2d step = pts[best] - pts[c];
      va[best] = d < 2 ? (d == 0 ? step : Eigen::Vector2d(-step)) : va[c];
      vb[best] = d >= 2 ? (d == 2 ? step : Eigen::Vector2d(-step)) : vb[c];
      queue.push_back(best);
    }
  }
  if (static_cast<int>(at.size()) != n)
    return Fail(Status::kDegenerate, "only " + std::to_string(at.size()) + " of " + std::to_string(n) +
                                         " disks join one lattice");
  // The grid's disk set in (x, y) = (2 j + i mod 2, i).
  std::set<std::pair<int, int>> grid;
  for (int i = 0; i < target.rows; ++i)
    for (int j = 0; j < target.cols; ++j) grid.insert({2 * j + i % 2, i});
  struct Placement {
    std::vector<int> index;  // blob -> disk index
    Eigen::Vector2d x_dir;   // image direction of +x_o
  };
  std::vector<Placement> valid;
  for (int g = 0; g < 8; ++g) {
    std::vector<Eigen::Vector2i> xy(n);
    int min_y = INT32_MAX;
    for (int k = 0; k < n; ++k) {
      int p = lat[k].x(), q = lat[k].y();
      for (int t = 0; t < g % 4; ++t) std::tie(p, q) = std::make_pair(-q, p);  // rotate by 90 degrees
      if (g >= 4) q = -q;                                                    // mirror
      xy[k] = {p + q, p - q};
      min_y = std::min(min_y, xy[k].y());
    }
    int min_x0 = INT32_MAX;
    for (const auto& v : xy)
      if (v.y() == min_y) min_x0 = std::min(min_x0, v.x());
    Placement pl;
    pl.index.assign(n, -1);
    bool ok = true;
    for (int k = 0; k < n && ok; ++k) {
      const int x = xy[k].x() - min_x0, y = xy[k].y() - min_y;
      ok = grid.count({x, y}) > 0;
      if (ok) pl.index[k] = y * target.cols + (x - y % 2) / 2;
    }
    if (!ok) continue;
    // Non-mirrored: +x_o and +y_o have a positive cross product in the image (x right, y down).
    std::vector<Eigen::Vector2d> c(n);
    for (int k = 0; k < n; ++k) c[pl.index[k]] = pts[k];
    const Eigen::Vector2d ex = c[1] - c[0], ey = c[target.cols] - c[0];  // (2, 0) and (1, 1)
    if (ex.x() * ey.y() - ex.y() * ey.x() <= 0) continue;
    pl.x_dir = ex;
    valid.push_back(pl);
  }
  if (valid.empty()) return Fail(Status::kDegenerate, "the disks do not form the grid's layout");
  r.symmetric_ambiguity = valid.size() > 1;
  const Placement* best = &valid[0];
  for (const Placement& p : valid)
    if (p.x_dir.dot(o.x_axis_hint) > best->x_dir.dot(o.x_axis_hint)) best = &p;
  r.centres.assign(n, Eigen::Vector2d::Zero());
  for (int k = 0; k < n; ++k) r.centres[best->index[k]] = pts[k];
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand
