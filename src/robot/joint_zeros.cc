#include "eyeinhand/robot/joint_zeros.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/robot/response_surface.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {


bool JointZeroOptions::IsValid(std::string* why) const {
  if (!search.IsValid(why)) return false;
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  for (double d : {d_q5, d_q23, d_q4})
    if (!std::isfinite(d) || std::abs(std::sin(d / 2)) < 1e-3) return fail("each d must be finite and not a multiple of 2 pi");
  if (!(vertical_wrist_height_fraction > 0.1 && vertical_wrist_height_fraction < 1.0))
    return fail("vertical_wrist_height_fraction must be in (0.1, 1)");
  if (max_alternations < 1 || !(alternation_tolerance > 0.0))
    return fail("max_alternations and alternation_tolerance must be positive");
  if (images_per_configuration < 0 || images_per_configuration > 10000)
    return fail("images_per_configuration must be in [0, 10000] (0: automatic)");
  if (max_images_per_configuration < 1 || max_images_per_configuration > 10000)
    return fail("max_images_per_configuration must be in [1, 10000]");
  if (!(target_sd > 0.0) || !std::isfinite(target_sd)) return fail("target_sd must be positive");
  if (!(design_displacement_px > 0.0) || !std::isfinite(design_displacement_px))
    return fail("design_displacement_px must be positive");
  if (!(upstream_step > 0.0) || !(upstream_step < 0.1)) return fail("upstream_step must be in (0, 0.1) rad");
  return true;
}

PairDiscrepancy MeasurePair(CameraRobot& robot, const JointVector& qa, const JointVector& qb) {
  PairDiscrepancy d;
  const PairVector v = MeasurePairVector(robot, qa, qb, 1);
  if (!v.ok) {
    d.message = v.message;
    return d;
  }
  const int n = static_cast<int>(v.r.size() / 2);
  for (int k = 0; k < n; ++k) {
    const double e2 = v.r.segment<2>(2 * k).squaredNorm();
    d.sum_sq += e2;
    d.max_px = std::max(d.max_px, std::sqrt(e2));
  }
  d.rms_px = std::sqrt(d.sum_sq / n);
  d.ok = true;
  return d;
}

PairVector MeasurePairVector(CameraRobot& robot, const JointVector& qa, const JointVector& qb, int images) {
  EYEINHAND_CHECK(images >= 1, "images per configuration must be >= 1");
  PairVector out;
  std::vector<Eigen::Vector2d> mean[2];
  const JointVector* qs[2] = {&qa, &qb};
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < images; ++k) {
      const CameraObservation o = k == 0 ? robot.MoveAndObserve(*qs[side]) : robot.ObserveAgain(*qs[side]);
      if (!o.ok) {
        out.message = o.message;
        return out;
      }
      if (k == 0) {
        mean[side] = o.points;
      } else {
        if (o.points.size() != mean[side].size()) {
          out.message = "the number of observed points changed between images";
          return out;
        }
        for (size_t i = 0; i < o.points.size(); ++i) mean[side][i] += o.points[i];
      }
    }
    for (Eigen::Vector2d& p : mean[side]) p /= images;
  }
  if (mean[0].size() != mean[1].size() || mean[0].size() < 4) {
    out.message = "fewer than 4 points observed";
    return out;
  }
  out.r.resize(2 * static_cast<Eigen::Index>(mean[0].size()));
  for (size_t k = 0; k < mean[0].size(); ++k) out.r.segment<2>(2 * k) = mean[0][k] - mean[1][k];
  out.ok = true;
  return out;
}

namespace {

// The engine's options from the procedures' (a pair is two configurations).
ResponseSurfaceOptions SurfaceOptions(const JointZeroOptions& o) {
  ResponseSurfaceOptions s;
  s.search = o.search;
  s.images_per_sample = o.images_per_configuration;
  s.max_images_per_sample = o.max_images_per_configuration;
  s.target_sd = o.target_sd;
  s.design_displacement = o.design_displacement_px;
  s.upstream_step = o.upstream_step;
  s.configurations_per_evaluation = 2;
  return s;
}

// Pixel noise sd per coordinate from `images` images at one configuration (one move): the scatter
// about the mean, pooled over the points. Tells the fits' model misfit from the noise.
bool ProbeNoise(CameraRobot& robot, const JointVector& q, int images, SearchCost* counter, double* sigma,
                std::string* why) {
  std::vector<std::vector<Eigen::Vector2d>> obs;
  for (int k = 0; k < images; ++k) {
    const CameraObservation o = k == 0 ? robot.MoveAndObserve(q) : robot.ObserveAgain(q);
    if (k == 0) ++counter->moves;
    ++counter->images;
    if (!o.ok || (k > 0 && o.points.size() != obs[0].size())) {
      *why = "noise probe: " + (o.ok ? std::string("the number of observed points changed") : o.message);
      return false;
    }
    obs.push_back(o.points);
  }
  double ss = 0.0;
  const size_t n = obs[0].size();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& o : obs) mean += o[i];
    mean /= images;
    for (const auto& o : obs) ss += (o[i] - mean).squaredNorm();
  }
  *sigma = std::sqrt(ss / (2.0 * n * (images - 1)));
  return true;
}

constexpr int kProbeImages = 4;

JointVector Pair(const JointVector& q, int a, double da, int b, double db) {
  JointVector p = q;
  p[a] += da;
  p[b] += db;
  return p;
}

// Fills a procedure's result from its final fit: zeros, sd, slopes, noise, the discrepancy left
// (one more pair with the final images per configuration), the cost.
void TakeFit(const SurfaceSearchResult& s, ZeroSearchResult* out) {
  const ModelFit& f = s.fit;
  const int m = static_cast<int>(f.x.size());
  out->zeros.assign(f.x.data(), f.x.data() + m);
  out->covariance = f.cov;
  out->search_sd.resize(m);
  for (int i = 0; i < m; ++i) out->search_sd[i] = std::sqrt(std::max(0.0, f.cov(i, i)));
  out->predicted_sd = out->search_sd;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(f.J);
  out->slopes_px_per_rad.assign(svd.singularValues().data(), svd.singularValues().data() + m);
  out->images_per_configuration = s.images_per_configuration;
  out->fitted_discrepancy_max_px = 0.0;
  for (int k = 0; 2 * k + 1 < f.r.size(); ++k)
    out->fitted_discrepancy_max_px = std::max(out->fitted_discrepancy_max_px, f.r.segment<2>(2 * k).norm());
}

// Adds the upstream covariance through the measured gains.
void Propagate(const Eigen::MatrixXd& gain, const Eigen::MatrixXd& upstream_cov, const std::vector<int>& joints,
               ZeroSearchResult* out) {
  out->upstream_joints = joints;
  out->upstream_gain = gain;
  out->covariance += gain * upstream_cov * gain.transpose();
  for (size_t i = 0; i < out->zeros.size(); ++i) out->predicted_sd[i] = std::sqrt(std::max(0.0, out->covariance(i, i)));
}

void Finish(const ResponseFunction& f, const Eigen::VectorXd& x, int images, SearchCost* counter, ZeroSearchResult* out) {
  const PairVector v = f(x, Eigen::VectorXd(), images);
  counter->moves += 2;
  counter->images += 2 * images;
  if (v.ok) {
    const int n = static_cast<int>(v.r.size() / 2);
    double ss = 0.0;
    out->discrepancy_max_px = 0.0;
    for (int k = 0; k < n; ++k) {
      ss += v.r.segment<2>(2 * k).squaredNorm();
      out->discrepancy_max_px = std::max(out->discrepancy_max_px, v.r.segment<2>(2 * k).norm());
    }
    out->discrepancy_rms_px = std::sqrt(ss / n);
  }
  out->moves = counter->moves;
  out->images = counter->images;
}

void Fail(const SurfaceSearchResult& s, const SearchCost& counter, ZeroSearchResult* out, const std::string& prefix = "") {
  out->status = s.status;
  out->message = prefix + s.message;
  out->iterations = s.designs;
  out->moves = counter.moves;
  out->images = counter.images;
}


// Options or inputs that violate their documented requirements: kInvalidInput, nothing measured.
const ZeroSearchResult& Invalid(const std::string& why, ZeroSearchResult* out) {
  out->status = Status::kInvalidInput;
  out->message = why;
  return *out;
}

// The search's failure into `out` (cost so far included).
void Failed(Status status, const std::string& message, const SearchCost& counter, ZeroSearchResult* out) {
  out->status = status;
  out->message = message;
  out->moves = counter.moves;
  out->images = counter.images;
}

// A 1-D procedure: the noise probe at q_probe, the search from `centre`, the fit into `out`. Returns
// the searcher (for the upstream gains), or null with `out` holding the failure.
std::unique_ptr<ResponseSurfaceSearch> ProbeAndSearch1D(CameraRobot& robot, const ResponseFunction& f, const JointVector& q_probe,
                                           double centre, const JointZeroOptions& options, SearchCost* counter,
                                           SurfaceSearchResult* s, ZeroSearchResult* out) {
  double noise = 0.0;
  std::string why;
  if (!ProbeNoise(robot, q_probe, kProbeImages, counter, &noise, &why)) {
    Failed(Status::kDegenerate, why, *counter, out);
    return nullptr;
  }
  auto searcher = std::make_unique<ResponseSurfaceSearch>(f, SurfaceOptions(options), counter, noise);
  *s = searcher->Search1D(centre, options.search.half_range, options.search.max_refinements, true);
  if (s->status != Status::kOk) {
    Fail(*s, *counter, out);
    return nullptr;
  }
  TakeFit(*s, out);
  out->noise_px = noise;
  out->iterations = s->designs;
  return searcher;
}

// Measures the gains on the upstream zeros and propagates their covariance; false on failure.
bool AddUpstream(ResponseSurfaceSearch& searcher, const SurfaceSearchResult& s, const Eigen::MatrixXd& upstream_cov,
                 const std::vector<int>& joints, const SearchCost& counter, ZeroSearchResult* out) {
  bool ok = false;
  const Eigen::MatrixXd gain =
      searcher.UpstreamGain(s.fit, static_cast<int>(joints.size()), s.images_per_configuration, &ok);
  if (!ok) {
    Failed(Status::kDegenerate, searcher.failure(), counter, out);
    return false;
  }
  Propagate(gain, upstream_cov, joints, out);
  return true;
}

}  // namespace

ZeroSearchResult FindZeroQ5(CameraRobot& robot, const RobotModel& model, const JointVector& base_q,
                            const JointZeroOptions& options) {
  ZeroSearchResult out;
  out.status = Status::kNoConvergence;
  out.joints = {4};
  std::string why;
  if (!options.IsValid(&why)) return Invalid(why, &out);
  SearchCost counter;
  const double d = options.d_q5;
  // RR-0994 eq. (2.2): (q1..q6) vs (q1, q2, q3, q4 + d, q5, q6 - d).
  const ResponseFunction f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd&, int images) {
    JointVector q = base_q;
    q[4] = x[0];
    return MeasurePairVector(robot, q, Pair(q, 3, d, 5, -d), images);
  };
  JointVector q_start = base_q;
  q_start[4] = model.joint(4).zero;
  SurfaceSearchResult s;
  if (!ProbeAndSearch1D(robot, f, q_start, model.joint(4).zero, options, &counter, &s, &out)) return out;
  out.status = Status::kOk;
  Finish(f, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

ZeroSearchResult FindZerosQ2Q3(CameraRobot& robot, const RobotModel& model, double q05,
                               const JointVector& base_q, const JointZeroOptions& options, double q05_variance) {
  ZeroSearchResult out;
  out.status = Status::kNoConvergence;
  out.joints = {1, 2};
  std::string why;
  if (!options.IsValid(&why)) return Invalid(why, &out);
  if (!(q05_variance >= 0.0 && std::isfinite(q05_variance)))
    return Invalid("q05_variance must be finite and >= 0", &out);
  SearchCost counter;
  const double d = options.d_q23;
  // RR-0994 eq. (2.3): (q1, q2, q3, q4, q0_5, q6) vs (q1 + d, q2, q3, q4, q0_5, q6 - d).
  auto pair_at = [&](double a2, double a3, double q5) {
    JointVector q = base_q;
    q[1] = a2;
    q[2] = a3;
    q[4] = q5;
    return q;
  };
  const ResponseFunction f2 = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& up, int images) {
    const JointVector q = pair_at(x[0], x[1], q05 + (up.size() ? up[0] : 0.0));
    return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
  };
  double q2 = model.joint(1).zero, q3 = model.joint(2).zero;
  double step2 = options.search.half_range, step3 = options.search.half_range;
  double noise = 0.0;
  std::string failure;
  if (!ProbeNoise(robot, pair_at(q2, q3, q05), kProbeImages, &counter, &noise, &failure)) {
    Failed(Status::kDegenerate, failure, counter, &out);
    return out;
  }
  Eigen::MatrixXd J(0, 2);
  Eigen::VectorXd J2, J3;
  // The report's alternation: adjust q3 (q2 fixed), then q2 (q3 fixed), `max_alternations` sweeps;
  // each adjustment is a 1-D search (two designs: the line minimum and the two slope columns).
  for (int it = 0; it < options.max_alternations; ++it) {
    out.iterations = it + 1;
    for (int pass = 0; pass < 2; ++pass) {
      const bool is_q3 = pass == 0;
      const ResponseFunction f1 = [&](const Eigen::VectorXd& x, const Eigen::VectorXd&, int images) {
        const JointVector q = is_q3 ? pair_at(q2, x[0], q05) : pair_at(x[0], q3, q05);
        return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
      };
      ResponseSurfaceSearch searcher(f1, SurfaceOptions(options), &counter, noise);
      double& value = is_q3 ? q3 : q2;
      double& step = is_q3 ? step3 : step2;
      const double range = it == 0 ? options.search.half_range : std::max(3.0 * std::abs(step), 0.01);
      const SurfaceSearchResult r = searcher.Search1D(value, std::min(range, options.search.half_range), 2, false);
      if (r.status != Status::kOk) {
        Fail(r, counter, &out, std::string(is_q3 ? "q3" : "q2") + " adjustment: ");
        return out;
      }
      step = r.fit.x[0] - value;
      value = r.fit.x[0];
      (is_q3 ? J3 : J2) = r.fit.J.col(0);
    }
    if (std::abs(step2) < options.alternation_tolerance && std::abs(step3) < options.alternation_tolerance) break;
  }
  // 2-D finish on the signed model (joint_zeros.h): the alternation's last slopes start the design.
  J.resize(J2.size(), 2);
  J.col(0) = J2;
  J.col(1) = J3;
  ResponseSurfaceSearch searcher(f2, SurfaceOptions(options), &counter, noise);
  const int images = options.images_per_configuration > 0 ? options.images_per_configuration : 1;
  const SurfaceSearchResult s = searcher.Search2D(Eigen::Vector2d(q2, q3), J, images, options.alternation_tolerance);
  if (s.status != Status::kOk) {
    Fail(s, counter, &out, "q2/q3 refinement: ");
    return out;
  }
  TakeFit(s, &out);
  out.noise_px = noise;
  out.iterations += s.designs;
  if (q05_variance > 0.0 &&
      !AddUpstream(searcher, s, Eigen::MatrixXd::Constant(1, 1, q05_variance), {4}, counter, &out))
    return out;
  out.status = Status::kOk;
  Finish(f2, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

namespace {

// RR-0994 (2.4)-(2.5): readings placing O_6 on the base axis at height h with z_6 = z_0, from the
// inverse kinematics of `model` (whose zeros carry the candidate q0_4).
bool VerticalWristJoints(const RobotModel& model, double fraction, JointVector* q, std::string* why) {
  const InverseKinematicsResult ik_setup = InverseKinematics::Create(model);
  if (!ik_setup.IsUsable()) {
    *why = ik_setup.message;
    return false;
  }
  const InverseKinematics& ik = *ik_setup.solver;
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
  return FindZeroQ4(robot, model, options, Eigen::Matrix3d::Zero());
}

ZeroSearchResult FindZeroQ4(CameraRobot& robot, const RobotModel& model, const JointZeroOptions& options,
                            const Eigen::Matrix3d& upstream_covariance) {
  ZeroSearchResult out;
  out.status = Status::kNoConvergence;
  out.joints = {3};
  std::string why;
  if (!options.IsValid(&why)) return Invalid(why, &out);
  if (!(upstream_covariance.allFinite() && upstream_covariance.diagonal().minCoeff() >= 0.0))
    return Invalid("upstream_covariance must be finite with a non-negative diagonal", &out);
  SearchCost counter;
  const double d = options.d_q4;
  // RR-0994 eq. (2.6): vertical wrist vs (q1 + d, ..., q6 - d), the configuration recomputed for each
  // candidate q0_4 (and for the upstream zeros q0_2, q0_3, q0_5 moved by `up`, for their gains).
  const ResponseFunction f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& up, int images) {
    RobotModel m = model;
    JointVector zeros = m.Zeros();
    zeros[3] = x[0];
    if (up.size() == 3) {
      zeros[1] += up[0];
      zeros[2] += up[1];
      zeros[4] += up[2];
    }
    m.SetZeros(zeros);
    JointVector q;
    std::string failure;
    if (!VerticalWristJoints(m, options.vertical_wrist_height_fraction, &q, &failure)) {
      PairVector bad;
      bad.message = failure;
      return bad;
    }
    return MeasurePairVector(robot, q, Pair(q, 0, d, 5, -d), images);
  };
  JointVector q_start;
  std::string failure;
  if (!VerticalWristJoints(model, options.vertical_wrist_height_fraction, &q_start, &failure)) {
    Failed(Status::kDegenerate, failure, counter, &out);
    return out;
  }
  SurfaceSearchResult s;
  const std::unique_ptr<ResponseSurfaceSearch> searcher =
      ProbeAndSearch1D(robot, f, q_start, model.joint(3).zero, options, &counter, &s, &out);
  if (!searcher) return out;
  if (upstream_covariance.diagonal().maxCoeff() > 0.0 &&
      !AddUpstream(*searcher, s, upstream_covariance, {1, 2, 4}, counter, &out))
    return out;
  out.status = Status::kOk;
  Finish(f, s.fit.x, s.images_per_configuration, &counter, &out);
  return out;
}

IkCheckResult CheckIkSolutions(CameraRobot& robot, const RobotModel& model, const Rigid3& base_from_wrist) {
  IkCheckResult out;
  out.status = Status::kNoConvergence;
  const InverseKinematicsResult ik_setup = InverseKinematics::Create(model);
  if (!ik_setup.IsUsable()) {
    out.status = Status::kDegenerate;
    out.message = ik_setup.message;
    return out;
  }
  const InverseKinematics& ik = *ik_setup.solver;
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
  // A stage that is not reached keeps no_convergence.
  rep.status = rep.q5.status = rep.q23.status = rep.q4.status = rep.check.status = Status::kNoConvergence;
  JointVector zeros = model.Zeros();
  rep.zeros = zeros;
  // Adds a stage's cost; false (the report failed with the stage's reason) unless it is kOk.
  auto stage_ok = [&](const ZeroSearchResult& r, const char* label) {
    rep.moves += r.moves;
    rep.images += r.images;
    if (r.status == Status::kOk) return true;
    rep.status = r.status;
    rep.message = std::string(label) + ": " + r.message;
    return false;
  };
  Matrix6d& cov = rep.covariance;
  // Joints 1-4, 6 at their nominal zeros: the arm straight up (RR-0994 fig. 2.1).
  rep.q5 = FindZeroQ5(robot, model, zeros, options);
  if (!stage_ok(rep.q5, "q0_5 (2.2)")) return rep;
  zeros[4] = rep.q5.zeros[0];
  cov(4, 4) = rep.q5.covariance(0, 0);
  rep.q23 = FindZerosQ2Q3(robot, model, zeros[4], zeros, options, cov(4, 4));
  if (!stage_ok(rep.q23, "q0_2/q0_3 (2.3)")) return rep;
  zeros[1] = rep.q23.zeros[0];
  zeros[2] = rep.q23.zeros[1];
  // x23 = own + G5 e5: Cov(x23) is the result's covariance, Cov(x23, q0_5) = G5 var5.
  cov.block<2, 2>(1, 1) = rep.q23.covariance;
  if (rep.q23.upstream_gain.size() == 2) {
    cov.block<2, 1>(1, 4) = rep.q23.upstream_gain * cov(4, 4);
    cov.block<1, 2>(4, 1) = cov.block<2, 1>(1, 4).transpose();
  }
  RobotModel m = model;
  m.SetZeros(zeros);
  const int up[3] = {1, 2, 4};
  Eigen::Matrix3d cov_up;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) cov_up(a, b) = cov(up[a], up[b]);
  rep.q4 = FindZeroQ4(robot, m, options, cov_up);
  if (!stage_ok(rep.q4, "q0_4 (2.6)")) return rep;
  zeros[3] = rep.q4.zeros[0];
  cov(3, 3) = rep.q4.covariance(0, 0);
  if (rep.q4.upstream_gain.size() == 3) {
    const Eigen::RowVector3d c = rep.q4.upstream_gain * cov_up;
    for (int a = 0; a < 3; ++a) cov(3, up[a]) = cov(up[a], 3) = c[a];
  }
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
