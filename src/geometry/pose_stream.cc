#include "eyeinhand/geometry/pose_stream.h"

#include <algorithm>
#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

bool TimeOffsetOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(grid_step > 0.0) || !std::isfinite(grid_step)) return fail("grid_step must be positive");
  if (!(max_offset >= 0.0) || !std::isfinite(max_offset)) return fail("max_offset must be >= 0");
  if (max_offset / grid_step > 1e6) return fail("max_offset / grid_step must be <= 1e6");
  if (!(velocity_window >= grid_step) || !std::isfinite(velocity_window))
    return fail("velocity_window must be >= grid_step");
  if (!(max_gap > 0.0) || !std::isfinite(max_gap)) return fail("max_gap must be positive");
  return true;
}

bool IsTimeSorted(const std::vector<StampedPose>& stream) {
  for (size_t i = 1; i < stream.size(); ++i)
    if (!(stream[i].time > stream[i - 1].time)) return false;
  return true;
}

std::optional<Rigid3> InterpolatePose(const std::vector<StampedPose>& stream, double t, double max_gap) {
  if (stream.empty() || !(t >= stream.front().time) || !(t <= stream.back().time)) return std::nullopt;
  const auto it = std::lower_bound(stream.begin(), stream.end(), t,
                                   [](const StampedPose& p, double x) { return p.time < x; });
  if (it->time == t) return it->pose;
  const StampedPose& p1 = *it;
  const StampedPose& p0 = *(it - 1);
  if (p1.time - p0.time > max_gap) return std::nullopt;
  const double s = (t - p0.time) / (p1.time - p0.time);
  const Eigen::Vector3d w = VectorFromRotation(p0.pose.rotation.transpose() * p1.pose.rotation);
  return Rigid3(p0.pose.rotation * RotationFromVector(s * w),
                (1.0 - s) * p0.pose.translation + s * p1.pose.translation);
}

namespace {

// Angular speed on the grid t_k = t0 + k * step (NaN where the stream has no value).
std::vector<double> AngularSpeed(const std::vector<StampedPose>& s, double t0, int n, const TimeOffsetOptions& o) {
  std::vector<double> out(n, std::nan(""));
  const double h = o.velocity_window;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k * o.grid_step;
    const auto a = InterpolatePose(s, t - 0.5 * h, o.max_gap), b = InterpolatePose(s, t + 0.5 * h, o.max_gap);
    if (a && b) out[k] = AngleBetween(a->rotation, b->rotation) / h;
  }
  return out;
}

}  // namespace

TimeOffsetResult EstimateTimeOffset(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b,
                                    const TimeOffsetOptions& options) {
  TimeOffsetResult r;
  std::string why;
  if (!options.IsValid(&why)) {
    r.message = "options: " + why;
    return r;  // kInvalidInput
  }
  if (!IsTimeSorted(a) || !IsTimeSorted(b)) {
    r.message = "pose streams must have strictly increasing times";
    return r;  // kInvalidInput
  }
  r.status = Status::kNoConvergence;
  if (a.size() < 2 || b.size() < 2) {
    r.status = Status::kDegenerate;
    r.message = "a stream has fewer than 2 poses";
    return r;
  }
  const double step = options.grid_step;
  // b on its own grid; a on the same grid widened by max_offset each side (lag l: a index k + l).
  const double tb0 = b.front().time;
  // The grid's size is checked in double before any conversion to int (a span of 1e12 s would not fit).
  const double steps_b = std::floor((b.back().time - tb0) / step) + 1.0;
  const double lags = std::ceil(options.max_offset / step);
  const double steps_a = (a.back().time - a.front().time) / step;
  if (!(steps_b + 2.0 * lags <= 5e7) || !(steps_a <= 5e7)) {
    r.status = Status::kInvalidInput;
    r.message = "the streams span more than 5e7 grid steps";
    return r;
  }
  const int nb = static_cast<int>(steps_b);
  const int max_lag = static_cast<int>(lags);
  const std::vector<double> wb = AngularSpeed(b, tb0, nb, options);
  const std::vector<double> wa = AngularSpeed(a, tb0 - max_lag * step, nb + 2 * max_lag, options);
  std::vector<double> corr(2 * max_lag + 1, -2.0);
  std::vector<int> count(2 * max_lag + 1, 0);
  for (int l = -max_lag; l <= max_lag; ++l) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    for (int k = 0; k < nb; ++k) {
      const double x = wa[k + l + max_lag], y = wb[k];
      if (std::isnan(x) || std::isnan(y)) continue;
      sa += x;
      sb += y;
      saa += x * x;
      sbb += y * y;
      sab += x * y;
      ++n;
    }
    count[l + max_lag] = n;
    if (n < 20) continue;
    const double va = saa - sa * sa / n, vb = sbb - sb * sb / n;
    if (!(va > 0.0) || !(vb > 0.0)) continue;
    corr[l + max_lag] = (sab - sa * sb / n) / std::sqrt(va * vb);
  }
  const int best = static_cast<int>(std::max_element(corr.begin(), corr.end()) - corr.begin());
  if (corr[best] <= -1.5) {
    r.status = Status::kDegenerate;
    r.message = "the streams do not overlap over enough motion to compare their angular speeds";
    return r;
  }
  double frac = 0.0;  // parabola through the best lag and its neighbours
  if (best > 0 && best < 2 * max_lag && corr[best - 1] > -1.5 && corr[best + 1] > -1.5) {
    const double c0 = corr[best - 1], c1 = corr[best], c2 = corr[best + 1];
    const double den = c0 - 2.0 * c1 + c2;
    if (den < 0.0) frac = std::clamp(0.5 * (c0 - c2) / den, -0.5, 0.5);
  }
  r.offset = (best - max_lag + frac) * step;
  r.correlation = corr[best];
  r.overlap_samples = count[best];
  if (best == 0 || best == 2 * max_lag) {
    r.status = Status::kNoConvergence;
    r.message = "the best offset is at the edge of the searched range (+-" + std::to_string(options.max_offset) +
                " s): widen max_offset";
    return r;
  }
  r.status = Status::kOk;
  return r;
}

std::vector<std::pair<Rigid3, Rigid3>> AlignPoseStreams(const std::vector<StampedPose>& a,
                                                        const std::vector<StampedPose>& b, double offset,
                                                        double max_gap) {
  std::vector<std::pair<Rigid3, Rigid3>> out;
  for (const StampedPose& p : b)
    if (const auto pa = InterpolatePose(a, p.time + offset, max_gap)) out.emplace_back(*pa, p.pose);
  return out;
}

}  // namespace eyeinhand
