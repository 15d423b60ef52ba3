#include "eyeinhand/robot/identification.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"
#include "eyeinhand/util/least_squares.h"

namespace eyeinhand {

namespace {
constexpr double kMinSigma = 1e-9, kMaxSigma = 1e6;
}  // namespace

bool IdentificationOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  // The residuals are divided by the sigmas and squared: outside these ranges they overflow.
  if (!(pixel_sigma >= kMinSigma && pixel_sigma <= kMaxSigma)) return fail("pixel_sigma must be in [1e-9, 1e6]");
  if (!(pose_sigma >= kMinSigma && pose_sigma <= kMaxSigma)) return fail("pose_sigma must be in [1e-9, 1e6]");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return fail("rank_tolerance must be in (0, 1)");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

namespace {

enum class Kind { kBaseRot, kBaseTrans, kCamRot, kCamTrans, kZero, kLength };

struct Candidate {
  Kind kind;
  int index = 0;  // component (0..2) for frames; joint for zeros/lengths (n = last_from_wrist)
  int axis = 0;   // translation component for lengths
  std::string name;
};

struct State {
  JointValues zeros;
  std::vector<Eigen::Vector3d> translations;  // joints' fixed translations, then last_from_wrist's
  Rigid3 wrist_from_cam, base_from_object;
};

const Eigen::Vector3d kVirtual[4] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};

RobotModel ModelOf(const RobotModel& nominal, const State& s) {
  RobotModel m = nominal;
  m.SetZeros(s.zeros);
  const int n = m.num_joints();
  for (int j = 0; j < n; ++j) {
    Rigid3 t = m.joint(j).prev_from_joint_rest;
    t.translation = s.translations[j];
    m.SetPrevFromJointRest(j, t);
  }
  Rigid3 last = m.last_from_wrist();
  last.translation = s.translations[n];
  m.SetLastFromWrist(last);
  return m;
}

// Residuals and the Jacobian w.r.t. every candidate (left perturbations for rotations).
struct Evaluator {
  const IdentificationProblem& p;
  const IdentificationOptions& o;
  const std::vector<Candidate>& cands;
  std::vector<int> row_begin;  // per configuration
  int num_rows = 0;
  int num_image_rows = 0;

  Evaluator(const IdentificationProblem& problem, const IdentificationOptions& options,
            const std::vector<Candidate>& candidates)
      : p(problem), o(options), cands(candidates) {
    for (const auto& c : p.configurations) {
      row_begin.push_back(num_rows);
      for (const auto& u : c.image_points) {
        if (u) {
          num_rows += 2;
          num_image_rows += 2;
        }
      }
      if (c.cam_from_object) num_rows += 12;
    }
    row_begin.push_back(num_rows);
  }

  bool Eval(const State& s, Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
    const RobotModel model = ModelOf(p.robot, s);
    r->resize(num_rows);
    if (J) J->setZero(num_rows, static_cast<int>(cands.size()));
    const Rigid3& W = s.wrist_from_cam;
    const Rigid3& B = s.base_from_object;
    int row = 0;
    JointFrames frames;
    for (const auto& cfg : p.configurations) {
      model.Frames(cfg.q, &frames);
      const Rigid3 F = frames.back() * model.last_from_wrist();
      const Rigid3 C = F * W;
      const Eigen::Matrix3d RcT = C.rotation.transpose();
      // d x_cam / d candidate for a point with base coordinates x_b and object coordinates X.
      auto point_jacobian = [&](const Eigen::Vector3d& X, const Eigen::Vector3d& x_b,
                                Eigen::Matrix<double, 3, Eigen::Dynamic>* D) {
        D->setZero(3, static_cast<int>(cands.size()));
        const Eigen::Vector3d y = F.rotation.transpose() * (x_b - C.translation);
        for (size_t c = 0; c < cands.size(); ++c) {
          const Candidate& k = cands[c];
          const int a = k.index;
          switch (k.kind) {
            case Kind::kBaseRot: D->col(c) = RcT * (-Skew(B.rotation * X)).col(a); break;
            case Kind::kBaseTrans: D->col(c) = RcT.col(a); break;
            case Kind::kCamRot: D->col(c) = (W.rotation.transpose() * Skew(y)).col(a); break;
            case Kind::kCamTrans: D->col(c) = -W.rotation.transpose().col(a); break;
            case Kind::kZero: {
              // A larger zero moves the distal chain by -dx: the point turns (revolute) or
              // shifts (prismatic) by +dx about / along the joint's axis w in the camera.
              const Eigen::Vector3d w = frames[a + 1].rotation * model.joint(a).axis;
              D->col(c) = model.joint(a).type == JointType::kPrismatic
                              ? Eigen::Vector3d(RcT * w)
                              : Eigen::Vector3d(RcT * w.cross(x_b - frames[a + 1].translation));
              break;
            }
            case Kind::kLength: D->col(c) = -(RcT * frames[a].rotation.col(k.axis)); break;
          }
        }
      };
      Eigen::Matrix<double, 3, Eigen::Dynamic> D;
      for (size_t k = 0; k < cfg.image_points.size(); ++k) {
        if (!cfg.image_points[k]) continue;
        const Eigen::Vector3d& X = p.object_points[k];
        const Eigen::Vector3d x_b = B * X;
        const Eigen::Vector3d x_c = RcT * (x_b - C.translation);
        Eigen::Vector2d px;
        Eigen::Matrix<double, 2, 3> Jp;
        if (!p.camera.Project(x_c, &px, J ? &Jp : nullptr)) return false;
        r->segment<2>(row) = (px - *cfg.image_points[k]) / o.pixel_sigma;
        if (J) {
          point_jacobian(X, x_b, &D);
          J->middleRows(row, 2) = Jp * D / o.pixel_sigma;
        }
        row += 2;
      }
      if (cfg.cam_from_object) {
        for (const Eigen::Vector3d& V : kVirtual) {
          const Eigen::Vector3d x_b = B * V;
          const Eigen::Vector3d x_c = RcT * (x_b - C.translation);
          r->segment<3>(row) = (x_c - *cfg.cam_from_object * V) / o.pose_sigma;
          if (J) {
            point_jacobian(V, x_b, &D);
            J->middleRows(row, 3) = D / o.pose_sigma;
          }
          row += 3;
        }
      }
    }
    return r->allFinite();
  }
};

void Apply(const std::vector<Candidate>& cands, const std::vector<int>& free, const Eigen::VectorXd& dx,
           State* s) {
  Eigen::Vector3d db = Eigen::Vector3d::Zero(), dc = Eigen::Vector3d::Zero();
  for (size_t f = 0; f < free.size(); ++f) {
    const Candidate& k = cands[free[f]];
    const double v = dx[f];
    switch (k.kind) {
      case Kind::kBaseRot: db[k.index] = v; break;
      case Kind::kBaseTrans: s->base_from_object.translation[k.index] += v; break;
      case Kind::kCamRot: dc[k.index] = v; break;
      case Kind::kCamTrans: s->wrist_from_cam.translation[k.index] += v; break;
      case Kind::kZero: s->zeros[k.index] += v; break;
      case Kind::kLength: s->translations[k.index][k.axis] += v; break;
    }
  }
  s->base_from_object.rotation = RotationFromVector(db) * s->base_from_object.rotation;
  s->wrist_from_cam.rotation = RotationFromVector(dc) * s->wrist_from_cam.rotation;
}

double LogDet(const Eigen::MatrixXd& a) {
  Eigen::LLT<Eigen::MatrixXd> llt(a);
  if (llt.info() != Eigen::Success) return -1e300;
  return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
}

}  // namespace

IdentificationResult IdentifyKinematics(const IdentificationProblem& problem, const IdentificationOptions& options) {
  IdentificationResult result;  // kInvalidInput until the inputs are checked
  result.robot = problem.robot;
  auto invalid = [&](std::string why) {
    result.message = std::move(why);
    return result;
  };
  std::string why;
  if (!options.IsValid(&why)) return invalid("options: " + why);
  if (!problem.camera.IsValid(&why)) return invalid("camera: " + why);
  const int num_joints = problem.robot.num_joints();
  for (size_t k = 0; k < problem.configurations.size(); ++k) {
    const auto& c = problem.configurations[k];
    if (!c.image_points.empty() && c.image_points.size() != problem.object_points.size())
      return invalid("configuration " + std::to_string(k) + ": " +
                     std::to_string(c.image_points.size()) + " image points for " +
                     std::to_string(problem.object_points.size()) + " object points");
    if (c.q.size() != num_joints)
      return invalid("configuration " + std::to_string(k) + ": " + std::to_string(c.q.size()) +
                     " joint values for a robot of " + std::to_string(num_joints));
  }
  if (!options.estimate_zero.empty() && static_cast<int>(options.estimate_zero.size()) != num_joints)
    return invalid("options: estimate_zero has " + std::to_string(options.estimate_zero.size()) +
                   " entries for " + std::to_string(num_joints) + " joints");
  result.status = Status::kNoConvergence;
  auto estimate_zero = [&](int i) { return options.estimate_zero.empty() || options.estimate_zero[i]; };

  // Candidates in priority order (header comment).
  std::vector<Candidate> cands;
  const char* xyz = "xyz";
  if (options.estimate_base_from_object) {
    for (int a = 0; a < 3; ++a) cands.push_back({Kind::kBaseRot, a, 0, std::string("base_from_object.rot.") + xyz[a]});
    for (int a = 0; a < 3; ++a) cands.push_back({Kind::kBaseTrans, a, 0, std::string("base_from_object.t.") + xyz[a]});
  }
  if (options.estimate_wrist_from_cam) {
    for (int a = 0; a < 3; ++a) cands.push_back({Kind::kCamRot, a, 0, std::string("wrist_from_cam.rot.") + xyz[a]});
    for (int a = 0; a < 3; ++a) cands.push_back({Kind::kCamTrans, a, 0, std::string("wrist_from_cam.t.") + xyz[a]});
  }
  const int frame_columns = static_cast<int>(cands.size());
  // Inner joints first, then the lengths, then the first and last joints (their zeros are the ones
  // a base or flange frame can absorb).
  for (int i = 1; i + 1 < num_joints; ++i)
    if (estimate_zero(i)) cands.push_back({Kind::kZero, i, 0, "q0_" + std::to_string(i + 1)});
  State s0;
  s0.zeros = problem.robot.Zeros();
  for (int j = 0; j < num_joints; ++j) s0.translations.push_back(problem.robot.joint(j).prev_from_joint_rest.translation);
  s0.translations.push_back(problem.robot.last_from_wrist().translation);
  s0.wrist_from_cam = problem.wrist_from_cam;
  s0.base_from_object = problem.base_from_object;
  std::vector<IdentifiedParameter> lengths;
  if (options.estimate_link_lengths) {
    for (int j = 0; j <= num_joints; ++j)
      for (int a = 0; a < 3; ++a)
        if (std::abs(s0.translations[j][a]) > 1e-9) {
          const std::string name = std::string("L.") + (j < num_joints ? problem.robot.joint(j).name : "flange") + "." + xyz[a];
          cands.push_back({Kind::kLength, j, a, name});
        }
  }
  for (int i : {0, num_joints - 1})
    if ((i == 0 || num_joints > 1) && estimate_zero(i)) cands.push_back({Kind::kZero, i, 0, "q0_" + std::to_string(i + 1)});
  result.num_candidates = static_cast<int>(cands.size());

  Evaluator ev(problem, options, cands);
  if (ev.num_rows < 1 || cands.empty()) {
    result.status = Status::kInvalidInput;
    result.message = "no observations or no parameters to estimate";
    return result;
  }
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!ev.Eval(s0, &r, &J)) {
    result.status = Status::kInvalidInput;
    result.message = "a target point is behind the camera at the initial values";
    return result;
  }
  // Observability: greedy admission of unit-scaled columns (modified Gram-Schmidt, twice).
  Eigen::MatrixXd Js = J;
  for (int c = 0; c < Js.cols(); ++c) {
    const double n = Js.col(c).norm();
    if (n > 0) Js.col(c) /= n;
  }
  {
    Eigen::BDCSVD<Eigen::MatrixXd> svd(Js);
    result.singular_values = svd.singularValues();
    result.rank = 0;
    for (int i = 0; i < result.singular_values.size(); ++i)
      result.rank += result.singular_values[i] > options.rank_tolerance * result.singular_values[0];
  }
  std::vector<int> free;
  std::vector<Eigen::VectorXd> basis;
  std::vector<std::string> excluded;
  std::vector<bool> admitted(cands.size(), false);
  for (size_t c = 0; c < cands.size(); ++c) {
    Eigen::VectorXd v = Js.col(c);
    if (v.norm() == 0.0) {
      excluded.push_back(cands[c].name);
      continue;
    }
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& q : basis) v -= q.dot(v) * q;
    if (v.norm() > options.rank_tolerance) {
      basis.push_back(v / v.norm());
      free.push_back(static_cast<int>(c));
      admitted[c] = true;
    } else {
      excluded.push_back(cands[c].name);
    }
  }
  auto reason_for = [&](const Candidate& k) -> std::string {
    if (k.kind == Kind::kZero && k.index == 0 && options.estimate_base_from_object)
      return "merges with base_from_object (rotation about axis 1)";
    if (k.kind == Kind::kZero && k.index == 5 && options.estimate_wrist_from_cam)
      return "merges with wrist_from_cam (rotation about axis 6)";
    return "linearly dependent on the other parameters at these configurations";
  };
  for (int c = 0; c < frame_columns; ++c) {
    if (!admitted[c]) {
      result.status = Status::kDegenerate;
      result.message = "the configurations do not determine " + cands[c].name + " (Jacobian rank " +
                       std::to_string(result.rank) + " of " + std::to_string(cands.size()) + ")";
      return result;
    }
  }
  std::vector<std::string> missing;
  for (const std::string& req : options.required) {
    bool found = false, ok = false;
    for (size_t c = 0; c < cands.size(); ++c)
      if (cands[c].name == req) {
        found = true;
        ok = admitted[c];
      }
    if (!found || !ok) missing.push_back(req);
  }
  if (!missing.empty()) {
    std::string names;
    for (const auto& m : missing) names += (names.empty() ? "" : ", ") + m;
    result.status = Status::kDegenerate;
    result.message = "not identifiable from these configurations: " + names + " (Jacobian rank " +
                     std::to_string(result.rank) + " of " + std::to_string(cands.size()) + " parameters)";
    return result;
  }

  // Least squares over the free parameters. x holds additive corrections, and for each frame the
  // rotation vector rho of its correction: R = Exp(rho) R_initial (left perturbations compose as
  // rho <- Log(Exp(d) Exp(rho)), which is the plus operation).
  std::vector<int> base_rot, cam_rot;  // positions in x
  for (size_t f = 0; f < free.size(); ++f) {
    if (cands[free[f]].kind == Kind::kBaseRot) base_rot.push_back(static_cast<int>(f));
    if (cands[free[f]].kind == Kind::kCamRot) cam_rot.push_back(static_cast<int>(f));
  }
  auto state_of = [&](const Eigen::VectorXd& x) {
    State s = s0;
    Eigen::VectorXd additive = x;
    for (int i : base_rot) additive[i] = 0.0;
    for (int i : cam_rot) additive[i] = 0.0;
    Apply(cands, free, additive, &s);
    if (base_rot.size() == 3)
      s.base_from_object.rotation = RotationFromVector(Eigen::Vector3d(x[base_rot[0]], x[base_rot[1]], x[base_rot[2]])) *
                                    s0.base_from_object.rotation;
    if (cam_rot.size() == 3)
      s.wrist_from_cam.rotation = RotationFromVector(Eigen::Vector3d(x[cam_rot[0]], x[cam_rot[1]], x[cam_rot[2]])) *
                                  s0.wrist_from_cam.rotation;
    return s;
  };
  auto residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd* res, Eigen::MatrixXd* jac) {
    Eigen::MatrixXd Jall;
    if (!ev.Eval(state_of(x), res, jac ? &Jall : nullptr)) return false;
    if (jac) {
      jac->resize(res->size(), static_cast<int>(free.size()));
      for (size_t f = 0; f < free.size(); ++f) jac->col(f) = Jall.col(free[f]);
    }
    return true;
  };
  auto plus = [&](const Eigen::VectorXd& dx, Eigen::VectorXd* x) {
    for (int i = 0; i < x->size(); ++i) (*x)[i] += dx[i];
    for (const std::vector<int>* block : {&base_rot, &cam_rot}) {
      if (block->size() != 3) continue;
      const auto& b = *block;
      const Eigen::Vector3d rho((*x)[b[0]] - dx[b[0]], (*x)[b[1]] - dx[b[1]], (*x)[b[2]] - dx[b[2]]);
      const Eigen::Vector3d d(dx[b[0]], dx[b[1]], dx[b[2]]);
      const Eigen::Vector3d out = VectorFromRotation(RotationFromVector(d) * RotationFromVector(rho));
      for (int k = 0; k < 3; ++k) (*x)[b[k]] = out[k];
    }
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<int>(free.size()));
  LeastSquaresOptions lso;
  lso.max_iterations = options.max_iterations;
  const long progress_total = options.max_iterations + static_cast<long>(problem.configurations.size());
  if (options.progress)
    lso.progress = [&](long done, long) { options.progress(std::min<long>(done, options.max_iterations), progress_total); };
  const LeastSquaresSummary sum = SolveLeastSquares(residuals, &x, lso, plus);
  const State s = state_of(x);
  result.iterations = sum.iterations;
  result.num_residuals = sum.num_residuals;
  const int m = sum.num_residuals, n = static_cast<int>(free.size());
  result.sigma = m > n ? std::sqrt(sum.final_c2 / (m - n)) : 0.0;
  {
    Eigen::VectorXd rr;
    ev.Eval(s, &rr, nullptr);
    double ss = 0.0;
    int k = 0;
    int row = 0;
    for (const auto& cfg : problem.configurations) {
      for (const auto& u : cfg.image_points)
        if (u) {
          ss += rr.segment<2>(row).squaredNorm() * options.pixel_sigma * options.pixel_sigma;
          k += 1;
          row += 2;
        }
      if (cfg.cam_from_object) row += 12;
    }
    result.rms_px = k > 0 ? std::sqrt(ss / k) : 0.0;
  }
  result.status = sum.status;
  result.message = sum.message;
  // Covariance of the free parameters.
  const double scale2 = options.noise_known ? 1.0 : result.sigma * result.sigma;
  Eigen::VectorXd sd = Eigen::VectorXd::Zero(n);
  if (sum.inverse_normal_matrix.rows() == n) {
    const Eigen::MatrixXd cov = scale2 * sum.inverse_normal_matrix;
    sd = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    result.correlation = cov;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        result.correlation(i, j) = sd[i] > 0 && sd[j] > 0 ? cov(i, j) / (sd[i] * sd[j]) : 0.0;
  }
  for (int f : free) result.free_names.push_back(cands[f].name);
  // Outputs.
  for (int i = 0; i < num_joints; ++i) {
    IdentifiedParameter q;
    q.name = "q0_" + std::to_string(i + 1);
    q.nominal = problem.robot.joint(i).zero;
    q.value = s.zeros[i];
    q.reason = estimate_zero(i) ? "" : "fixed by request";
    result.zeros.push_back(q);
  }
  for (size_t c = 0; c < cands.size(); ++c) {
    const Candidate& k = cands[c];
    const int f = static_cast<int>(std::find(free.begin(), free.end(), static_cast<int>(c)) - free.begin());
    const bool is_free = f < n;
    if (k.kind == Kind::kZero) {
      IdentifiedParameter& q = result.zeros[k.index];
      q.identified = is_free;
      q.reason = is_free ? "" : reason_for(k);
      q.sd = is_free ? sd[f] : 0.0;
    } else if (k.kind == Kind::kLength) {
      IdentifiedParameter l;
      l.name = k.name;
      l.nominal = s0.translations[k.index][k.axis];
      l.value = s.translations[k.index][k.axis];
      l.identified = is_free;
      l.reason = is_free ? "" : reason_for(k);
      l.sd = is_free ? sd[f] : 0.0;
      result.lengths.push_back(l);
    } else if (is_free) {
      const int comp = (k.kind == Kind::kBaseTrans || k.kind == Kind::kCamTrans ? 3 : 0) + k.index;
      if (k.kind == Kind::kBaseRot || k.kind == Kind::kBaseTrans) result.base_from_object_sd[comp] = sd[f];
      else result.wrist_from_cam_sd[comp] = sd[f];
    }
  }
  result.wrist_from_cam = s.wrist_from_cam;
  result.base_from_object = s.base_from_object;
  result.robot = ModelOf(problem.robot, s);
  // Information per configuration (unit-scaled free columns at the solution).
  {
    Eigen::VectorXd rr;
    Eigen::MatrixXd Jall;
    ev.Eval(s, &rr, &Jall);
    Eigen::MatrixXd Jf(Jall.rows(), n);
    for (int f = 0; f < n; ++f) Jf.col(f) = Jall.col(free[f]);
    for (int f = 0; f < n; ++f) {
      const double nn = Jf.col(f).norm();
      if (nn > 0) Jf.col(f) /= nn;
    }
    const Eigen::MatrixXd A = Jf.transpose() * Jf;
    const double ld = LogDet(A);
    for (size_t j = 0; j < problem.configurations.size(); ++j) {
      if (options.progress) options.progress(options.max_iterations + static_cast<long>(j), progress_total);
      const int b = ev.row_begin[j], e = ev.row_begin[j + 1];
      const Eigen::MatrixXd Jj = Jf.middleRows(b, e - b);
      const Eigen::MatrixXd Aj = A - Jj.transpose() * Jj;
      ConfigurationInformation ci;
      ci.index = static_cast<int>(j);
      ci.logdet_drop = ld - LogDet(Aj);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Aj, Eigen::EigenvaluesOnly);
      ci.min_singular_value_without = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
      result.information.push_back(ci);
    }
    std::sort(result.information.begin(), result.information.end(),
              [](const auto& a, const auto& b) { return a.logdet_drop > b.logdet_drop; });
  }
  return result;
}

}  // namespace eyeinhand
