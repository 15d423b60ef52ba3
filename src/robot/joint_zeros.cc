#include "eyeinhand/robot/joint_zeros.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>

#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

bool SearchOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(half_range > 0.0) || !std::isfinite(half_range)) return fail("half_range must be positive");
  if (coarse_samples < 5) return fail("coarse_samples must be >= 5");
  if (samples_per_window < 3) return fail("samples_per_window must be >= 3");
  if (!(shrink > 0.0 && shrink < 1.0)) return fail("shrink must be in (0, 1)");
  if (!(tolerance > 0.0)) return fail("tolerance must be positive");
  if (max_refinements < 1 || max_shifts < 0) return fail("iteration bounds must be positive");
  return true;
}

bool JointZeroOptions::IsValid(std::string* why) const {
  if (!search.IsValid(why)) return false;
  for (double d : {d_q5, d_q23, d_q4}) {
    if (!std::isfinite(d) || std::abs(std::sin(d / 2)) < 1e-3) {
      if (why) *why = "each d must be finite and not a multiple of 2 pi";
      return false;
    }
  }
  if (!(vertical_wrist_height_fraction > 0.1 && vertical_wrist_height_fraction < 1.0)) {
    if (why) *why = "vertical_wrist_height_fraction must be in (0.1, 1)";
    return false;
  }
  if (max_alternations < 1 || !(alternation_tolerance > 0.0)) {
    if (why) *why = "max_alternations and alternation_tolerance must be positive";
    return false;
  }
  return true;
}

PairDiscrepancy MeasurePair(CameraRobot& robot, const JointVector& qa, const JointVector& qb) {
  PairDiscrepancy d;
  const CameraObservation a = robot.MoveAndObserve(qa);
  const CameraObservation b = robot.MoveAndObserve(qb);
  if (!a.ok || !b.ok) {
    d.message = !a.ok ? a.message : b.message;
    return d;
  }
  if (a.points.size() != b.points.size() || a.points.size() < 4) {
    d.message = "fewer than 4 points observed";
    return d;
  }
  for (size_t k = 0; k < a.points.size(); ++k) {
    const double e2 = (a.points[k] - b.points[k]).squaredNorm();
    d.sum_sq += e2;
    d.max_px = std::max(d.max_px, std::sqrt(e2));
  }
  d.rms_px = std::sqrt(d.sum_sq / a.points.size());
  d.ok = true;
  return d;
}

namespace {

struct Counter {
  int moves = 0, images = 0;
};

using PairFunction = std::function<PairDiscrepancy(double)>;

struct Search1DResult {
  Status status = Status::kNoConvergence;
  std::string message;
  double x = 0.0;
  double sd = 0.0;
  double final_window = 0.0;
  int refinements = 0;
};

struct ParabolaFit {
  bool ok = false;
  double a = 0, b = 0, vertex = 0, vertex_sd = 0, rise = 0, residual_rms = 0;
};

// y = a t^2 + b t + c, t = x - m, by least squares.
ParabolaFit FitParabola(const std::vector<double>& t, const std::vector<double>& y, double m, double w) {
  ParabolaFit f;
  const int n = static_cast<int>(t.size());
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d aty = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const double s = t[i] / w;  // scaled for conditioning
    const Eigen::Vector3d row(s * s, s, 1.0);
    ata += row * row.transpose();
    aty += row * y[i];
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return f;
  const Eigen::Vector3d p = ldlt.solve(aty);
  double ss = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s = t[i] / w;
    const double r = y[i] - (p[0] * s * s + p[1] * s + p[2]);
    ss += r * r;
  }
  f.residual_rms = n > 3 ? std::sqrt(ss / (n - 3)) : 0.0;
  f.a = p[0];
  f.b = p[1];
  f.rise = p[0];  // increase of y from the vertex to the window edge (|s| = 1)
  if (!(p[0] > 0.0)) return f;
  const double vs = -p[1] / (2.0 * p[0]);
  f.vertex = m + vs * w;
  const Eigen::Matrix3d cov = f.residual_rms * f.residual_rms * ldlt.solve(Eigen::Matrix3d::Identity());
  const Eigen::Vector2d g(p[1] / (2.0 * p[0] * p[0]), -1.0 / (2.0 * p[0]));
  f.vertex_sd = w * std::sqrt(std::max(0.0, g.dot(cov.topLeftCorner<2, 2>() * g)));
  f.ok = true;
  return f;
}

// Bracketed minimisation of the pair discrepancy (header comment of joint_zeros.h).
Search1DResult Search1D(const PairFunction& f, double center, double half_range, const SearchOptions& o,
                        Counter* counter) {
  Search1DResult r;
  auto eval = [&](double x, double* y) {
    const PairDiscrepancy d = f(x);
    counter->moves += 2;
    counter->images += 2;
    if (!d.ok) {
      r.status = Status::kDegenerate;
      r.message = "observation failed at " + std::to_string(x) + " rad: " + d.message;
      return false;
    }
    *y = d.sum_sq;
    return true;
  };
  double c = center, h = half_range;
  double m = c, w = 0.0;
  bool bracketed = false;
  for (int shift = 0; shift <= o.max_shifts && !bracketed; ++shift) {
    const int n = o.coarse_samples;
    std::vector<double> xs(n), ys(n);
    for (int i = 0; i < n; ++i) {
      xs[i] = c - h + 2.0 * h * i / (n - 1);
      if (!eval(xs[i], &ys[i])) return r;
    }
    const int k = static_cast<int>(std::min_element(ys.begin(), ys.end()) - ys.begin());
    w = 2.0 * h / (n - 1);
    m = xs[k];
    if (k == 0 || k == n - 1) {
      c = xs[k];  // the minimum is beyond this edge: move the bracket there
      continue;
    }
    bracketed = true;
  }
  if (!bracketed) {
    r.message = "minimum not bracketed within " + std::to_string(o.max_shifts) +
                " moves of the bracket (half range " + std::to_string(half_range) + " rad)";
    return r;
  }
  ParabolaFit best;
  int widen = 0;
  for (int it = 0; it < o.max_refinements; ++it) {
    r.refinements = it + 1;
    const int n = o.samples_per_window;
    std::vector<double> t(n), y(n);
    for (int i = 0; i < n; ++i) {
      t[i] = -w + 2.0 * w * i / (n - 1);
      if (!eval(m + t[i], &y[i])) return r;
    }
    const ParabolaFit fit = FitParabola(t, y, m, w);
    const bool noise_floor = !fit.ok || fit.rise < 10.0 * fit.residual_rms;
    if (noise_floor) {
      if (best.ok) break;  // the previous window was the last above the noise
      if (widen++ < 4) {   // no usable parabola yet: the window is too small for the noise
        w *= 4.0;
        continue;
      }
      r.message = "no minimum found: the discrepancy does not rise above the noise";
      return r;
    }
    if (std::abs(fit.vertex - m) > w) {  // vertex outside the window: recentre without shrinking
      m = std::clamp(fit.vertex, m - 2.0 * w, m + 2.0 * w);
      continue;
    }
    best = fit;
    m = fit.vertex;
    r.final_window = w;
    if (w < o.tolerance) break;
    w *= o.shrink;
  }
  if (!best.ok) {
    r.message = "no converging parabola within " + std::to_string(o.max_refinements) + " refinements";
    return r;
  }
  r.x = best.vertex;
  r.sd = best.vertex_sd;
  r.status = Status::kOk;
  return r;
}

JointVector Pair(const JointVector& q, int a, double da, int b, double db) {
  JointVector p = q;
  p[a] += da;
  p[b] += db;
  return p;
}

void FinishResult(CameraRobot& robot, const JointVector& qa, const JointVector& qb, Counter* counter,
                  ZeroSearchResult* out) {
  const PairDiscrepancy d = MeasurePair(robot, qa, qb);
  counter->moves += 2;
  counter->images += 2;
  out->discrepancy_rms_px = d.rms_px;
  out->discrepancy_max_px = d.max_px;
  out->moves = counter->moves;
  out->images = counter->images;
}

// Copies a 1-D search's outcome and cost into a procedure result; true when it succeeded.
bool TakeSearchResult(const Search1DResult& s, const Counter& counter, ZeroSearchResult* out) {
  out->status = s.status;
  out->message = s.message;
  out->iterations = s.refinements;
  out->moves = counter.moves;
  out->images = counter.images;
  if (s.status != Status::kOk) return false;
  out->zeros = {s.x};
  out->predicted_sd = {s.sd};
  return true;
}

}  // namespace

ZeroSearchResult FindZeroQ5(CameraRobot& robot, const RobotModel& model, const JointVector& base_q,
                            const JointZeroOptions& options) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  ZeroSearchResult out;
  out.joints = {4};
  Counter counter;
  const double d = options.d_q5;
  // RR-0994 eq. (2.2): (q1..q6) vs (q1, q2, q3, q4 + d, q5, q6 - d).
  auto f = [&](double q5) {
    JointVector q = base_q;
    q[4] = q5;
    return MeasurePair(robot, q, Pair(q, 3, d, 5, -d));
  };
  const Search1DResult s = Search1D(f, model.joint(4).zero, options.search.half_range, options.search, &counter);
  if (!TakeSearchResult(s, counter, &out)) return out;
  JointVector q = base_q;
  q[4] = s.x;
  FinishResult(robot, q, Pair(q, 3, d, 5, -d), &counter, &out);
  return out;
}

ZeroSearchResult FindZerosQ2Q3(CameraRobot& robot, const RobotModel& model, double q05,
                               const JointVector& base_q, const JointZeroOptions& options) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  ZeroSearchResult out;
  out.joints = {1, 2};
  Counter counter;
  const double d = options.d_q23;
  double q2 = model.joint(1).zero, q3 = model.joint(2).zero;
  // RR-0994 eq. (2.3): (q1, q2, q3, q4, q0_5, q6) vs (q1 + d, q2, q3, q4, q0_5, q6 - d).
  auto pair_at = [&](double a2, double a3) {
    JointVector q = base_q;
    q[1] = a2;
    q[2] = a3;
    q[4] = q05;
    return q;
  };
  std::vector<Eigen::Vector2d> history;
  double step2 = options.search.half_range, step3 = options.search.half_range;
  double sd2 = 0, sd3 = 0;
  bool converged = false;
  const double tol = options.alternation_tolerance;
  for (int it = 0; it < options.max_alternations && !converged; ++it) {
    out.iterations = it + 1;
    // Adjust q3 (q2 fixed), then q2 (q3 fixed), as the report does. Returns false to stop the
    // sweeps (a noise-limited search after the first sweep: the 2-D refinement takes over).
    bool stop = false, failed = false;
    auto adjust = [&](bool is_q3, double* value, double* step, double* sd) {
      if (stop || failed) return;
      SearchOptions so = options.search;
      so.half_range = it == 0 ? options.search.half_range : std::max({3.0 * std::abs(*step), 10.0 * *sd, 1e-6});
      const Search1DResult r = Search1D(
          [&](double c) {
            const JointVector q = is_q3 ? pair_at(q2, c) : pair_at(c, q3);
            return MeasurePair(robot, q, Pair(q, 0, d, 5, -d));
          },
          *value, so.half_range, so, &counter);
      if (r.status == Status::kNoConvergence && it > 0) {
        stop = true;
        return;
      }
      if (r.status != Status::kOk) {
        out.status = r.status;
        out.message = std::string(is_q3 ? "q3" : "q2") + " adjustment: " + r.message;
        failed = true;
        return;
      }
      *step = r.x - *value;
      *value = r.x;
      *sd = r.sd;
    };
    adjust(true, &q3, &step3, &sd3);
    adjust(false, &q2, &step2, &sd2);
    if (failed) {
      out.moves = counter.moves;
      out.images = counter.images;
      return out;
    }
    if (stop) break;
    history.emplace_back(q2, q3);
    const bool small = std::abs(step2) < tol && std::abs(step3) < tol;
    const bool noise_limited = it >= 2 && std::abs(step2) < 2.0 * sd2 && std::abs(step3) < 2.0 * sd3;
    if (small || noise_limited) {
      converged = true;
      break;
    }
    // Aitken's delta-squared on the last three sweeps (exact for a quadratic discrepancy).
    if (history.size() >= 3 && it % 3 == 2) {
      const Eigen::Vector2d x0 = history[history.size() - 3], x1 = history[history.size() - 2],
                            x2 = history.back();
      Eigen::Vector2d x = x2;
      bool good = true;
      for (int k = 0; k < 2; ++k) {
        const double den = x2[k] - 2.0 * x1[k] + x0[k];
        const double jump = den != 0.0 ? -(x2[k] - x1[k]) * (x2[k] - x1[k]) / den : 0.0;
        // Bounded by the initial bracket: noise can make the denominator small.
        if (!std::isfinite(jump) || std::abs(jump) > options.search.half_range) good = false;
        x[k] = x2[k] + jump;
      }
      if (good) {
        step2 = x[0] - q2;
        step3 = x[1] - q3;
        q2 = x[0];
        q3 = x[1];
        history.clear();
      }
    }
  }
  // 2-D refinement: least-squares quadratic surfaces D^2(q2, q3) on shrinking 5x5 grids, Newton
  // step to the vertex. The report's alternation alone converges very slowly when the discrepancy
  // has a long valley (a narrow-field camera barely tells a small tilt from a small shift), see
  // docs/robot.md.
  if (!converged) {
    double h = options.q23_grid_start;
    bool have = false;
    int widen = 0;
    for (int it = 0; it < options.search.max_refinements; ++it) {
      Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> aty = Eigen::Matrix<double, 6, 1>::Zero();
      std::vector<std::pair<Eigen::Matrix<double, 6, 1>, double>> rows;
      bool failed = false;
      for (int i = -2; i <= 2 && !failed; ++i) {
        for (int j = -2; j <= 2; ++j) {
          const double s2 = 0.5 * i, s3 = 0.5 * j;
          const JointVector q = pair_at(q2 + h * s2, q3 + h * s3);
          const PairDiscrepancy pd = MeasurePair(robot, q, Pair(q, 0, d, 5, -d));
          counter.moves += 2;
          counter.images += 2;
          if (!pd.ok) {
            failed = true;
            out.status = Status::kDegenerate;
            out.message = "q2/q3 refinement: " + pd.message;
            break;
          }
          Eigen::Matrix<double, 6, 1> row;
          row << 1.0, s2, s3, 0.5 * s2 * s2, s2 * s3, 0.5 * s3 * s3;
          ata += row * row.transpose();
          aty += row * pd.sum_sq;
          rows.emplace_back(row, pd.sum_sq);
        }
      }
      if (failed) {
        out.moves = counter.moves;
        out.images = counter.images;
        return out;
      }
      const Eigen::Matrix<double, 6, 6> inv = ata.inverse();
      const Eigen::Matrix<double, 6, 1> c = inv * aty;
      double ss = 0.0;
      for (const auto& [row, y] : rows) ss += (y - row.dot(c)) * (y - row.dot(c));
      const double res = std::sqrt(ss / (rows.size() - 6));
      Eigen::Matrix2d H;
      H << c[3], c[4], c[4], c[5];
      const Eigen::Vector2d g(c[1], c[2]);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(H);
      const bool convex = es.eigenvalues()[0] > 0.0;
      if (!convex) {
        if (have) break;
        if (widen++ < 4) {
          h *= 4.0;
          continue;
        }
        out.status = Status::kNoConvergence;
        out.message = "q2/q3 refinement: the discrepancy does not rise above the noise";
        out.moves = counter.moves;
        out.images = counter.images;
        return out;
      }
      const Eigen::Matrix2d Hinv = H.inverse();
      const Eigen::Vector2d step = -(Hinv * g);  // in grid units
      const Eigen::Matrix2d cov_g = res * res * inv.block<2, 2>(1, 1);
      const Eigen::Matrix2d cov_x = h * h * Hinv * cov_g * Hinv.transpose();
      if (step.lpNorm<Eigen::Infinity>() > 1.0) {  // vertex outside the grid: move, do not shrink
        const Eigen::Vector2d s = step * std::min(1.0, 2.0 / step.lpNorm<Eigen::Infinity>());
        q2 += h * s[0];
        q3 += h * s[1];
        continue;
      }
      const double new_sd2 = std::sqrt(cov_x(0, 0)), new_sd3 = std::sqrt(cov_x(1, 1));
      // Noise floor: the vertex is less certain than the grid is fine; keep the previous estimate
      // unless this is the first one.
      if (have && std::max(new_sd2, new_sd3) > 0.5 * h) break;
      q2 += h * step[0];
      q3 += h * step[1];
      sd2 = new_sd2;
      sd3 = new_sd3;
      have = true;
      out.iterations += 1;
      if (h < options.alternation_tolerance) break;
      h *= options.search.shrink;
    }
    converged = have;
  }
  out.moves = counter.moves;
  out.images = counter.images;
  if (!converged) {
    out.status = Status::kNoConvergence;
    out.message = "q2/q3 did not converge (last steps " + std::to_string(step2) + ", " +
                  std::to_string(step3) + " rad)";
    return out;
  }
  out.status = Status::kOk;
  out.zeros = {q2, q3};
  out.predicted_sd = {sd2, sd3};
  const JointVector q = pair_at(q2, q3);
  FinishResult(robot, q, Pair(q, 0, d, 5, -d), &counter, &out);
  return out;
}

namespace {

// RR-0994 (2.4)-(2.5): readings placing O_6 on the base axis at height h with z_6 = z_0, from the
// inverse kinematics of `model` (whose zeros carry the candidate q0_4).
bool VerticalWristJoints(const RobotModel& model, double fraction, JointVector* q, std::string* why) {
  const InverseKinematics ik(model);
  if (!ik.ok()) {
    *why = ik.why();
    return false;
  }
  JointFrames frames;
  model.Frames(model.Zeros(), &frames);
  const Rigid3 zero_pose = frames[kNumJoints] * model.last_from_wrist();
  const Eigen::Vector3d w1 = frames[1].rotation * model.joint(0).axis;
  const Eigen::Vector3d p1 = frames[1].translation;
  const double full = w1.dot(zero_pose.translation - p1);
  const Rigid3 target(zero_pose.rotation, p1 + fraction * full * w1);
  IkOptions opt;
  opt.hint_q1 = model.joint(0).zero;
  opt.hint_q4 = model.joint(3).zero;
  const IkResult r = ik.Solve(target, opt);
  if (r.status != Status::kOk) {
    *why = "vertical-wrist configuration: " + r.message;
    return false;
  }
  // The solution with q1 at its hint, elbow up, wrist joint 4 nearest its zero.
  int best = -1;
  double best_score = 1e9;
  for (int k = 0; k < r.num_solutions; ++k) {
    const IkSolution& s = r.solutions[k];
    const double score = std::abs(WrapAngle(s.q[0] - opt.hint_q1)) + std::abs(WrapAngle(s.q[3] - opt.hint_q4)) +
                         (s.configuration.elbow_up ? 0.0 : 0.5);
    if (score < best_score) {
      best_score = score;
      best = k;
    }
  }
  *q = r.solutions[best].q;
  return true;
}

}  // namespace

ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  ZeroSearchResult out;
  out.joints = {3};
  Counter counter;
  const double d = options.d_q4;
  std::string failure;
  // RR-0994 eq. (2.6): vertical wrist vs (q1 + d, ..., q6 - d), the configuration recomputed for each
  // candidate q0_4.
  auto f = [&](double c) {
    RobotModel m = model;
    JointVector zeros = m.Zeros();
    zeros[3] = c;
    m.SetZeros(zeros);
    JointVector q;
    if (!VerticalWristJoints(m, options.vertical_wrist_height_fraction, &q, &failure)) {
      PairDiscrepancy bad;
      bad.message = failure;
      return bad;
    }
    return MeasurePair(robot, q, Pair(q, 0, d, 5, -d));
  };
  const Search1DResult s = Search1D(f, model.joint(3).zero, options.search.half_range, options.search, &counter);
  if (!TakeSearchResult(s, counter, &out)) return out;
  RobotModel m = model;
  JointVector zeros = m.Zeros();
  zeros[3] = s.x;
  m.SetZeros(zeros);
  JointVector q;
  VerticalWristJoints(m, options.vertical_wrist_height_fraction, &q, &failure);
  FinishResult(robot, q, Pair(q, 0, d, 5, -d), &counter, &out);
  return out;
}

IkCheckResult CheckIkSolutions(CameraRobot& robot, const RobotModel& model, const Rigid3& base_from_wrist) {
  IkCheckResult out;
  const InverseKinematics ik(model);
  if (!ik.ok()) {
    out.status = Status::kDegenerate;
    out.message = ik.why();
    return out;
  }
  IkOptions opt;
  opt.hint_q1 = model.joint(0).zero;
  opt.hint_q4 = model.joint(3).zero;
  const IkResult r = ik.Solve(base_from_wrist, opt);
  if (r.status != Status::kOk) {
    out.status = r.status;
    out.message = r.message;
    return out;
  }
  std::vector<CameraObservation> obs;
  for (int k = 0; k < r.num_solutions; ++k) {
    obs.push_back(robot.MoveAndObserve(r.solutions[k].q));
    ++out.moves;
    ++out.images;
    out.labels.push_back(r.solutions[k].configuration.Label());
    if (!obs.back().ok) {
      out.status = Status::kDegenerate;
      out.message = "solution " + out.labels.back() + ": " + obs.back().message;
      return out;
    }
  }
  out.num_solutions = r.num_solutions;
  for (size_t a = 0; a < obs.size(); ++a)
    for (size_t b = a + 1; b < obs.size(); ++b)
      for (size_t k = 0; k < obs[a].points.size() && k < obs[b].points.size(); ++k)
        out.max_discrepancy_px = std::max(out.max_discrepancy_px, (obs[a].points[k] - obs[b].points[k]).norm());
  out.status = Status::kOk;
  return out;
}

JointZeroReport FindJointZeros(CameraRobot& robot, const RobotModel& model, const Rigid3& check_pose,
                               const JointZeroOptions& options) {
  JointZeroReport rep;
  JointVector zeros = model.Zeros();
  rep.zeros = zeros;
  auto tally = [&](const ZeroSearchResult& r) {
    rep.moves += r.moves;
    rep.images += r.images;
  };
  // Joints 1-4, 6 at their nominal zeros: the arm straight up (RR-0994 fig. 2.1).
  rep.q5 = FindZeroQ5(robot, model, zeros, options);
  tally(rep.q5);
  if (rep.q5.status != Status::kOk) {
    rep.status = rep.q5.status;
    rep.message = "q0_5 (2.2): " + rep.q5.message;
    return rep;
  }
  zeros[4] = rep.q5.zeros[0];
  rep.q23 = FindZerosQ2Q3(robot, model, zeros[4], zeros, options);
  tally(rep.q23);
  if (rep.q23.status != Status::kOk) {
    rep.status = rep.q23.status;
    rep.message = "q0_2/q0_3 (2.3): " + rep.q23.message;
    return rep;
  }
  zeros[1] = rep.q23.zeros[0];
  zeros[2] = rep.q23.zeros[1];
  RobotModel m = model;
  m.SetZeros(zeros);
  rep.q4 = FindZeroQ4(robot, m, options);
  tally(rep.q4);
  if (rep.q4.status != Status::kOk) {
    rep.status = rep.q4.status;
    rep.message = "q0_4 (2.6): " + rep.q4.message;
    return rep;
  }
  zeros[3] = rep.q4.zeros[0];
  rep.zeros = zeros;
  m.SetZeros(zeros);
  rep.check = CheckIkSolutions(robot, m, check_pose);
  rep.moves += rep.check.moves;
  rep.images += rep.check.images;
  rep.status = Status::kOk;
  if (rep.check.status != Status::kOk) rep.message = "sec. 2.5 check: " + rep.check.message;
  return rep;
}

}  // namespace eyeinhand
