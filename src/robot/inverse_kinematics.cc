#include "eyeinhand/robot/inverse_kinematics.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

std::string IkConfiguration::Label() const {
  return std::string(shoulder_front ? "front" : "back") + "/" + (elbow_up ? "up" : "down") + "/" +
         (wrist_flip ? "flip" : "noflip");
}

bool IkOptions::IsValid(std::string* why) const {
  if (!(singular_tolerance > 0.0) || !std::isfinite(singular_tolerance)) {
    if (why) *why = "singular_tolerance must be positive";
    return false;
  }
  if (!std::isfinite(hint_q1) || !std::isfinite(hint_q4)) {
    if (why) *why = "hints must be finite";
    return false;
  }
  return true;
}

namespace {

// Distance between two lines (p + s a), (q + t b), a and b unit.
double LineDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& q,
                    const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = a.cross(b);
  const double nn = n.norm();
  if (nn < 1e-12) return (q - p - a * a.dot(q - p)).norm();
  return std::abs((q - p).dot(n)) / nn;
}

// Closest point of line 1 to line 2 (lines not parallel).
Eigen::Vector3d ClosestPoint(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& q,
                             const Eigen::Vector3d& b) {
  const Eigen::Vector3d r = p - q;
  const double ab = a.dot(b), ar = a.dot(r), br = b.dot(r);
  const double den = 1.0 - ab * ab;
  const double s = (ab * br - ar) / den;
  return p + s * a;
}

// An angle as its unit (cos, sin); the solver carries these instead of calling sin/cos.
struct CosSin {
  double c = 1.0, s = 0.0;
};

// x rotated about the unit axis w by the angle (c, s): Rodrigues' formula, RR-0994 (1.5).
inline Eigen::Vector3d Rotate(const Eigen::Vector3d& w, const CosSin& a, const Eigen::Vector3d& x) {
  return a.c * x + a.s * w.cross(x) + ((1.0 - a.c) * w.dot(x)) * w;
}
inline CosSin Inverse(const CosSin& a) { return {a.c, -a.s}; }

// atan2(y, x) and its unit (cos, sin). Paden-Kahan subproblem 1 (the angle turning one vector into
// another about an axis) reduces to this once the vectors are projected on the axis' normal plane.
// (0, 0) (the angle is free: the vectors lie on the axis) gives 0.
inline double Angle(double x, double y, CosSin* a) {
  const double r = std::sqrt(x * x + y * y);
  if (!(r > 0.0)) {
    *a = CosSin{};
    return 0.0;
  }
  *a = CosSin{x / r, y / r};
  return std::atan2(y, x);
}

// Solutions of A cos t + B sin t = C with R = |(A, B)| > 0 and (cos phi, sin phi) = (A, B) / R:
// t = phi +- acos(C / R), returned as unit (cos t, sin t) without evaluating acos. Returns the
// count (0, 1 or 2); *tangent true when the two solutions coincide (|C| = R within tol; then one).
// *delta = acos(C / R) in [0, pi], so that the angles are phi + delta and phi - delta.
inline int SolveTrig(double R, const CosSin& phi, double C, double tol, CosSin* t, bool* tangent,
                     double* delta) {
  *tangent = false;
  double c = C / R;
  if (c > 1.0 + tol / R || c < -1.0 - tol / R) return 0;
  c = std::clamp(c, -1.0, 1.0);
  const double sd = std::sqrt((1.0 - c) * (1.0 + c));  // sin(acos c) >= 0
  // Tangent: delta or pi - delta below sqrt(tol / R), i.e. sin(delta) R < sqrt(tol R). The one
  // solution is then the tangent point itself (delta = 0 or pi): delta is only known to
  // ~sqrt(rounding) there, and the equation's residual is second order in it.
  if (sd * R < std::sqrt(tol * R)) {
    *tangent = true;
    const double sign = c >= 0.0 ? 1.0 : -1.0;
    t[0] = {sign * phi.c, sign * phi.s};
    *delta = c >= 0.0 ? 0.0 : kPi;
    return 1;
  }
  *delta = std::atan2(sd, c);
  t[0] = {phi.c * c - phi.s * sd, phi.s * c + phi.c * sd};  // phi + delta
  t[1] = {phi.c * c + phi.s * sd, phi.s * c - phi.c * sd};  // phi - delta
  return 2;
}

// WrapAngle with the common cases inline: a already in (-pi, pi] (from atan2), or within one turn of
// it (a sum of two such angles; a -+ 2 pi is then exact, as remainder's result is).
inline double Wrap(double a) {
  if (a > kPi) {
    if (a < 3.0 * kPi) return a - 2.0 * kPi;
  } else if (a > -kPi) {
    return a;
  } else if (a > -3.0 * kPi) {
    return a + 2.0 * kPi;
  }
  return WrapAngle(a);
}

}  // namespace

InverseKinematicsResult InverseKinematics::Create(const RobotModel& model, double tolerance) {
  InverseKinematicsResult r;
  InverseKinematics ik(model, tolerance);
  if (!ik.why_.empty()) {
    r.message = ik.why_;
    return r;
  }
  r.status = Status::kOk;
  r.solver = std::move(ik);
  return r;
}

InverseKinematics::InverseKinematics(const RobotModel& model, double tolerance) : model_(model) {
  if (!model_.Is6R()) {
    why_ = "closed-form inverse kinematics is for six revolute joints; this arm has " +
           std::to_string(model_.num_joints()) + " joints" +
           (model_.num_joints() == kNumJoints ? " (not all revolute)" : "");
    return;
  }
  JointFrames frames;
  model_.Frames(model_.Zeros(), &frames);
  for (int i = 0; i < kNumJoints; ++i) {
    w_[i] = frames[i + 1].rotation * model_.joint(i).axis;
    p_[i] = frames[i + 1].translation;
  }
  base_from_wrist_zero_ = frames[kNumJoints] * model_.last_from_wrist();
  wrist_from_last_ = model_.last_from_wrist().Inverse();
  if (w_[1].cross(w_[2]).norm() > tolerance) {
    why_ = "axes 2 and 3 are not parallel (closed-form inverse needs them parallel)";
    return;
  }
  if (w_[3].cross(w_[4]).norm() < 1e-6 || w_[4].cross(w_[5]).norm() < 1e-6) {
    why_ = "wrist axis 5 is parallel to axis 4 or 6 at the zero configuration";
    return;
  }
  const double d45 = LineDistance(p_[3], w_[3], p_[4], w_[4]);
  const double d56 = LineDistance(p_[4], w_[4], p_[5], w_[5]);
  const double d46 = LineDistance(p_[3], w_[3], p_[5], w_[5]);
  wrist_centre_ = ClosestPoint(p_[3], w_[3], p_[4], w_[4]);
  const double on6 = (wrist_centre_ - p_[5] - w_[5] * w_[5].dot(wrist_centre_ - p_[5])).norm();
  if (d45 > tolerance || d56 > tolerance || d46 > tolerance || on6 > tolerance) {
    why_ = "wrist axes 4, 5, 6 are not concurrent (distances " + std::to_string(d45) + ", " +
           std::to_string(d56) + ", " + std::to_string(d46) + ")";
    return;
  }
  // Pose-independent parts of Solve.
  const Eigen::Vector3d& w1 = w_[0];
  const Eigen::Vector3d& u = w_[1];
  zero_from_base_ = base_from_wrist_zero_.Inverse();
  forward0_ = w1.cross(u).normalized();
  w1_x_forward0_ = w1.cross(forward0_);
  u_dot_w1_ = u.dot(w1);
  u_dot_c_ = u.dot(wrist_centre_ - p_[0]);
  // Plane of joints 2-3 through the wrist centre.
  o2_ = p_[1] + u * u.dot(wrist_centre_ - p_[1]);
  const Eigen::Vector3d o3 = p_[2] + u * u.dot(wrist_centre_ - p_[2]);
  a_ = o3 - o2_;
  b_ = wrist_centre_ - o3;
  u_x_a_ = u.cross(a_);
  u_x_b_ = u.cross(b_);
  const double k1 = a_.dot(b_), k2 = a_.dot(u_x_b_);
  elbow_rhs_ = -0.5 * (a_.squaredNorm() + b_.squaredNorm());
  k_norm_ = std::hypot(k1, k2);
  if (k_norm_ > 0.0) {
    k_cos_ = k1 / k_norm_;
    k_sin_ = k2 / k_norm_;
  }
  k_phi_ = std::atan2(k2, k1);
  s3_ = w_[2].dot(u) > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector3d& w4 = w_[3];
  const Eigen::Vector3d& w5 = w_[4];
  const Eigen::Vector3d& w6 = w_[5];
  perp6_ = w6.unitOrthogonal();
  w6_x_perp6_ = w6.cross(perp6_);
  w5_dot_w6_ = w5.dot(w6);
  w6_perp5_ = w6 - w5 * w5_dot_w6_;
  w5_x_w6_ = w5.cross(w6);
  w56_sq_ = w5_x_w6_.squaredNorm();
  w4_x_w5_ = w4.cross(w5);
  c45_ = w4.dot(w5);
  w45_sq_ = w4_x_w5_.squaredNorm();
  flip_symmetric_wrist_ = std::abs(c45_) < 1e-12 && std::abs(w5_dot_w6_) < 1e-12 && w4.cross(w6).norm() < 1e-12;
}

// The rotations are never formed: every angle is carried as (cos, sin) from the equation that gives
// it, the vectors that later steps need are rotated back by Rodrigues' formula, and atan2 is called
// once per output angle. No heap, no libm sin/cos except at a singular shoulder or wrist (hints).
IkResult InverseKinematics::Solve(const Rigid3& base_from_wrist, const IkOptions& options) const {
  IkResult result;
  result.status = Status::kUnreachable;
  if (!base_from_wrist.rotation.allFinite() || !base_from_wrist.translation.allFinite()) {
    result.status = Status::kInvalidInput;
    result.message = "the wanted pose is not finite";
    return result;
  }
  const double tol = options.singular_tolerance;
  // g1 = e1 e2 ... e6 (product of exponentials), RR-0994 (2.1) rewritten about the zero pose.
  const Rigid3 g1 = base_from_wrist * zero_from_base_;
  const Eigen::Vector3d p = g1 * wrist_centre_;
  const Eigen::Vector3d& w1 = w_[0];
  const Eigen::Vector3d& u = w_[1];
  const Eigen::Vector3d v = p - p_[0];
  const double wv = w1.dot(v);
  // Joint 1: u . Rot(w1, -t) v = u . (c - p1)  (the plane of motion of joints 2 and 3).
  const double A = u.dot(v) - wv * u_dot_w1_, B = -u.dot(w1.cross(v)), C = u_dot_c_ - wv * u_dot_w1_;
  CosSin t1[2];
  double th1[2];
  bool tangent1 = false, shoulder_singular = false;
  int n1 = 0;
  const double R = std::hypot(A, B);
  if (R < tol) {  // wrist centre on axis 1: theta_1 free
    if (std::abs(C) > std::sqrt(tol)) {
      result.message = "wrist centre out of reach of joint 1";
      return result;
    }
    shoulder_singular = true;
    th1[0] = options.hint_q1 - model_.joint(0).zero;
    th1[1] = th1[0] + kPi;
    t1[0] = {std::cos(th1[0]), std::sin(th1[0])};
    t1[1] = {-t1[0].c, -t1[0].s};
    n1 = 2;
  } else {
    double delta1 = 0.0;
    n1 = SolveTrig(R, {A / R, B / R}, C, tol, t1, &tangent1, &delta1);
    if (n1 == 0) {
      result.message = "the wrist centre is out of reach (shoulder offset)";
      return result;
    }
    const double phi1 = std::atan2(B, A);
    th1[0] = phi1 + delta1;
    th1[1] = phi1 - delta1;
  }
  // Axis 6 and perp6 carried by the wanted orientation; rotated back joint by joint below.
  const Eigen::Vector3d g_w6 = g1.rotation * w_[5], g_perp6 = g1.rotation * perp6_;
  const double v_f = v.dot(forward0_), v_g = v.dot(w1_x_forward0_);
  const Eigen::Vector3d& w4 = w_[3];
  const Eigen::Vector3d& w5 = w_[4];
  const double den45 = c45_ * c45_ - 1.0;
  bool any_elbow_reach = false;
  CosSin wrist_hint;
  bool wrist_hint_ready = false;
  for (int i1 = 0; i1 < n1; ++i1) {
    const CosSin inv1 = Inverse(t1[i1]);
    // e1^-1 p relative to o2, in the plane of joints 2-3.
    Eigen::Vector3d t = Rotate(w1, inv1, v) + (p_[0] - o2_);
    t -= u * u.dot(t);
    const double delta_sq = t.squaredNorm();
    CosSin t3[2];
    double delta3 = 0.0;
    bool tangent3 = false;
    int n3 = 0;
    if (k_norm_ < tol) {  // wrist centre on axis 3 (r3 = 0) or a zero-length link 2: theta_3 free
      n3 = 1;
      t3[0] = CosSin{};
      tangent3 = true;
    } else {
      n3 = SolveTrig(k_norm_, {k_cos_, k_sin_}, 0.5 * delta_sq + elbow_rhs_, tol, t3, &tangent3, &delta3);
    }
    if (n3 == 0) continue;
    any_elbow_reach = true;
    // Shoulder flag: the wrist centre against the forward direction R1 forward0 (w1 . forward0 = 0).
    const bool front = shoulder_singular ? (i1 == 0) : t1[i1].c * v_f + t1[i1].s * v_g >= 0.0;
    const Eigen::Vector3d w6_1 = Rotate(w1, inv1, g_w6), perp6_1 = Rotate(w1, inv1, g_perp6);
    const double t_norm = std::sqrt(delta_sq);
    for (int i3 = 0; i3 < n3; ++i3) {
      const CosSin& c3 = t3[i3];
      const double th3 = k_norm_ < tol ? 0.0 : (i3 == 0 ? k_phi_ + delta3 : k_phi_ - delta3);
      const Eigen::Vector3d q = a_ + c3.c * b_ + c3.s * u_x_b_;  // e3 c - o2 (b orthogonal to u)
      CosSin c2;
      const double th2 = Angle(q.dot(t), u.dot(q.cross(t)), &c2);  // subproblem 1: Rot(u, th2) q = t
      // Elbow flag: the elbow point relative to the line shoulder -> wrist centre.
      const Eigen::Vector3d elbow = c2.c * a_ + c2.s * u_x_a_;  // Rot(u, th2) a
      Eigen::Vector3d n = elbow;
      if (t_norm > tol) {
        const Eigen::Vector3d d = t / t_norm;
        n -= d * d.dot(elbow);
      }
      double up = n.dot(w1);
      if (std::abs(up) < 1e-9 * (1.0 + n.norm())) up = n.dot(forward0_);
      if (tangent3) up = 1.0;  // elbow on the line (arm extended or folded): "up" by convention
      // Wrist: Rw = Rot(w4,t4) Rot(w5,t5) Rot(w6,t6) = (R1 R2 R3)^T g1.rotation, where R2 R3 =
      // Rot(u, th2 + th3) (joints 2, 3 turn about u = w2 = w3). y = Rw w6, Rw perp6.
      const CosSin inv23{c2.c * c3.c - c2.s * c3.s, -(c2.s * c3.c + c2.c * c3.s)};
      const Eigen::Vector3d y = Rotate(u, inv23, w6_1);
      const Eigen::Vector3d rw_perp6 = Rotate(u, inv23, perp6_1);
      // Subproblem 2: z = Rot(w5, t5) w6 = Rot(w4, -t4) y = alpha w4 + beta w5 + gamma w4 x w5.
      const double w4y = w4.dot(y);
      const double alpha = (c45_ * w5_dot_w6_ - w4y) / den45;
      const double beta = (c45_ * w4y - w5_dot_w6_) / den45;
      // gamma^2 = (1 - alpha^2 - beta^2 - 2 alpha beta c45) / |w4 x w5|^2 (|z| = 1), written with the
      // angle theta between w4 and y as (sin^2 theta sin^2 phi - (c45 - cos theta cos phi)^2) /
      // |w4 x w5|^4, phi the angle between w5 and w6: for the usual orthogonal wrist the second term
      // vanishes and gamma = |w4 x y| keeps its relative precision near the wrist singularity.
      const Eigen::Vector3d w4_x_y = w4.cross(y);
      const double sin_theta_sq = w4_x_y.squaredNorm();
      const double k = c45_ - w4y * w5_dot_w6_;
      double gsq = (sin_theta_sq * w56_sq_ - k * k) / (w45_sq_ * w45_sq_);
      if (gsq < -1e-9) continue;  // orientation not reachable by this wrist
      gsq = std::max(gsq, 0.0);
      const double gamma = std::sqrt(gsq);
      const bool wrist_singular = std::sqrt(sin_theta_sq) < tol;
      const int n5 = wrist_singular || gamma < 1e-12 ? 1 : 2;
      double th456[2][3];
      for (int i5 = 0; i5 < n5; ++i5) {
        double& th4 = th456[i5][0];
        double& th5 = th456[i5][1];
        double& th6 = th456[i5][2];
        if (i5 == 1 && flip_symmetric_wrist_) {
          // The other wrist solution of an orthogonal wrist with w6 = +-w4 at zero:
          // Rot(w4, t4 + pi) Rot(w5, -t5) Rot(w6, t6 + pi) = Rot(w4, t4) Rot(w5, t5) Rot(w6, t6).
          th4 = th456[0][0] + kPi;
          th5 = -th456[0][1];
          th6 = th456[0][2] + kPi;
        } else {
          const Eigen::Vector3d z = alpha * w4 + beta * w5 + (i5 == 0 ? gamma : -gamma) * w4_x_w5_;
          CosSin c5, c4;
          th5 = Angle(w6_perp5_.dot(z), w5_x_w6_.dot(z), &c5);  // Rot(w5, th5) w6 = z
          if (wrist_singular) {
            th4 = options.hint_q4 - model_.joint(3).zero;
            if (!wrist_hint_ready) {
              wrist_hint = {std::cos(th4), std::sin(th4)};
              wrist_hint_ready = true;
            }
            c4 = wrist_hint;
          } else {
            // Subproblem 1 on the parts normal to w4 (small near the wrist singularity: projected
            // first, so that their angle keeps its relative precision).
            const Eigen::Vector3d zp = z - w4 * w4.dot(z), yp = y - w4 * w4y;
            th4 = Angle(zp.dot(yp), w4.dot(zp.cross(yp)), &c4);  // Rot(w4, th4) z = y
          }
          // Subproblem 1 for joint 6: Rot(w6, th6) perp6 = (R4 R5)^T Rw perp6.
          const Eigen::Vector3d r6_perp6 = Rotate(w5, Inverse(c5), Rotate(w4, Inverse(c4), rw_perp6));
          th6 = std::atan2(w6_x_perp6_.dot(r6_perp6), perp6_.dot(r6_perp6));
        }
        IkSolution& s = result.solutions[result.num_solutions++];
        const double th[kNumJoints] = {th1[i1], th2, s3_ * th3, th4, th5, th6};
        for (int k = 0; k < kNumJoints; ++k) s.q[k] = model_.joint(k).zero + Wrap(th[k]);
        s.configuration.shoulder_front = front;
        s.configuration.elbow_up = up >= 0.0;
        // sin(theta_5) < 0; at the wrist singularity (sin theta_5 ~ 0) "noflip" by convention.
        s.configuration.wrist_flip = !wrist_singular && Wrap(th5) < 0.0;
        s.shoulder_singular = shoulder_singular;
        s.elbow_singular = tangent3;
        s.wrist_singular = wrist_singular;
      }
    }
  }
  // A chain that is singular in a way the closed form does not single out (a hand-written model
  // with, e.g., axes 4 and 5 parallel) yields non-finite angles: such solutions are dropped, never
  // returned.
  int kept = 0;
  for (int k = 0; k < result.num_solutions; ++k)
    if (result.solutions[k].q.allFinite()) result.solutions[kept++] = result.solutions[k];
  const int dropped = result.num_solutions - kept;
  result.num_solutions = kept;
  if (result.num_solutions == 0) {
    if (dropped > 0) {
      result.status = Status::kDegenerate;
      result.message = "no finite solution: the chain is singular for this pose (" + std::to_string(dropped) +
                       " candidate solutions had non-finite joint angles)";
      return result;
    }
    result.message = any_elbow_reach ? "orientation out of reach of the wrist"
                                     : "the wrist centre is out of reach (too far or too close)";
    return result;
  }
  result.status = Status::kOk;
  return result;
}

}  // namespace eyeinhand
