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

// Paden-Kahan subproblem 1: angle theta with Rot(w, theta) x = y (components along w ignored).
inline double Sp1(const Eigen::Vector3d& w, const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  const Eigen::Vector3d xp = x - w * w.dot(x), yp = y - w * w.dot(y);
  return std::atan2(w.dot(xp.cross(yp)), xp.dot(yp));
}

// Solutions of A cos t + B sin t = C. Returns the count (0, 1 or 2); *tangent true when the two
// solutions coincide (|C| = R within tol).
inline int SolveTrig(double A, double B, double C, double tol, double* t, bool* tangent) {
  const double R = std::hypot(A, B);
  *tangent = false;
  if (R < tol) return -1;  // degenerate: any t if C ~ 0
  double c = C / R;
  if (c > 1.0 + tol / R || c < -1.0 - tol / R) return 0;
  c = std::clamp(c, -1.0, 1.0);
  const double phi = std::atan2(B, A);
  const double delta = std::acos(c);
  t[0] = phi + delta;
  t[1] = phi - delta;
  if (std::abs(delta) * R < std::sqrt(tol * R) || std::abs(delta - kPi) * R < std::sqrt(tol * R)) {
    *tangent = true;
    return 1;
  }
  return 2;
}

}  // namespace

InverseKinematics::InverseKinematics(const RobotModel& model, double tolerance) : model_(model) {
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
  ok_ = true;
}

IkResult InverseKinematics::Solve(const Rigid3& base_from_wrist, const IkOptions& options) const {
  EYEINHAND_CHECK(ok_, "inverse kinematics not available: " << why_);
  IkResult result;
  const double tol = options.singular_tolerance;
  // g1 = e1 e2 ... e6 (product of exponentials), RR-0994 (2.1) rewritten about the zero pose.
  const Rigid3 g1 = base_from_wrist * base_from_wrist_zero_.Inverse();
  const Eigen::Vector3d p = g1 * wrist_centre_;
  const Eigen::Vector3d& w1 = w_[0];
  const Eigen::Vector3d& u = w_[1];
  const Eigen::Vector3d v = p - p_[0];
  const double uw = u.dot(w1), wv = w1.dot(v);
  // Joint 1: u . Rot(w1, -t) v = u . (c - p1)  (the plane of motion of joints 2 and 3).
  const double A = u.dot(v) - wv * uw, B = -u.dot(w1.cross(v)),
               C = u.dot(wrist_centre_ - p_[0]) - wv * uw;
  double t1[2];
  bool tangent1 = false, shoulder_singular = false;
  int n1 = SolveTrig(A, B, C, tol, t1, &tangent1);
  if (n1 < 0) {
    if (std::abs(C) > std::sqrt(tol)) {
      result.message = "wrist centre out of reach of joint 1";
      return result;
    }
    shoulder_singular = true;
    t1[0] = options.hint_q1 - model_.joint(0).zero;
    t1[1] = t1[0] + kPi;
    n1 = 2;
  } else if (n1 == 0) {
    result.message = "the wrist centre is out of reach (shoulder offset)";
    return result;
  }
  const Eigen::Vector3d forward0 = w1.cross(u).normalized();
  // Plane of joints 2-3 through the wrist centre.
  const Eigen::Vector3d o2 = p_[1] + u * u.dot(wrist_centre_ - p_[1]);
  const Eigen::Vector3d o3 = p_[2] + u * u.dot(wrist_centre_ - p_[2]);
  const Eigen::Vector3d a = o3 - o2, b = wrist_centre_ - o3;
  const double K1 = a.dot(b), K2 = a.dot(u.cross(b));
  const double L2sq = a.squaredNorm(), r3sq = b.squaredNorm();
  const Eigen::Vector3d x6 = w_[5];
  const double s3 = w_[2].dot(u) > 0.0 ? 1.0 : -1.0;  // axis 3 parallel or antiparallel to axis 2
  Eigen::Vector3d perp6 = x6.unitOrthogonal();
  bool any_elbow_reach = false;
  for (int i1 = 0; i1 < n1; ++i1) {
    const double th1 = t1[i1];
    const Eigen::Matrix3d R1 = AxisRotation(w1, th1);
    const Eigen::Vector3d pp = R1.transpose() * v + p_[0];  // e1^-1 p
    Eigen::Vector3d t = pp - o2;
    t -= u * u.dot(t);
    const double delta_sq = t.squaredNorm();
    double t3[2];
    bool tangent3 = false;
    int n3 = SolveTrig(K1, K2, 0.5 * (delta_sq - L2sq - r3sq), tol, t3, &tangent3);
    if (n3 < 0) {  // wrist centre on axis 3 (r3 = 0) or a zero-length link 2: theta_3 free
      n3 = 1;
      t3[0] = 0.0;
      tangent3 = true;
    }
    if (n3 == 0) continue;
    any_elbow_reach = true;
    const bool front = shoulder_singular ? (i1 == 0) : (p - p_[0]).dot(R1 * forward0) >= 0.0;
    for (int i3 = 0; i3 < n3; ++i3) {
      const double th3 = t3[i3];
      const Eigen::Matrix3d R3 = AxisRotation(u, th3);  // = Rot(w3, s3 th3)
      const Eigen::Vector3d q = a + R3 * b;  // e3 c - o2
      const double th2 = Sp1(u, q, t);
      const Eigen::Matrix3d R2 = AxisRotation(u, th2);
      // Elbow flag: the elbow point relative to the line shoulder -> wrist centre.
      const Eigen::Vector3d elbow = R2 * a;
      Eigen::Vector3d n = elbow;
      if (t.norm() > tol) {
        const Eigen::Vector3d d = t.normalized();
        n -= d * d.dot(elbow);
      }
      double up = n.dot(w1);
      if (std::abs(up) < 1e-9 * (1.0 + n.norm())) up = n.dot(forward0);
      // Wrist: Rw = Rot(w4,t4) Rot(w5,t5) Rot(w6,t6) (rotations of joints 2, 3 are about u = w2 = w3).
      const Eigen::Matrix3d R123 = R1 * R2 * R3;
      const Eigen::Matrix3d Rw = R123.transpose() * g1.rotation;
      const Eigen::Vector3d y = Rw * x6;
      const Eigen::Vector3d& w4 = w_[3];
      const Eigen::Vector3d& w5 = w_[4];
      const double c45 = w4.dot(w5);
      const double den = c45 * c45 - 1.0;
      const double alpha = (c45 * w5.dot(x6) - w4.dot(y)) / den;
      const double beta = (c45 * w4.dot(y) - w5.dot(x6)) / den;
      const Eigen::Vector3d w45 = w4.cross(w5);
      double gsq = (1.0 - alpha * alpha - beta * beta - 2.0 * alpha * beta * c45) / w45.squaredNorm();
      if (gsq < -1e-9) continue;  // orientation not reachable by this wrist
      gsq = std::max(gsq, 0.0);
      const double gamma = std::sqrt(gsq);
      const bool wrist_singular = y.cross(w4).norm() < tol;
      const int n5 = wrist_singular || gamma < 1e-12 ? 1 : 2;
      for (int i5 = 0; i5 < n5; ++i5) {
        const Eigen::Vector3d z = alpha * w4 + beta * w5 + (i5 == 0 ? gamma : -gamma) * w45;
        const double th5 = Sp1(w5, x6, z);
        const double th4 = wrist_singular ? options.hint_q4 - model_.joint(3).zero : Sp1(w4, z, y);
        const Eigen::Matrix3d R6 =
            (AxisRotation(w4, th4) * AxisRotation(w5, th5)).transpose() * Rw;
        const double th6 = Sp1(x6, perp6, R6 * perp6);
        IkSolution& s = result.solutions[result.num_solutions++];
        const double th[kNumJoints] = {th1, th2, s3 * th3, th4, th5, th6};
        for (int k = 0; k < kNumJoints; ++k) s.q[k] = model_.joint(k).zero + WrapAngle(th[k]);
        s.configuration.shoulder_front = front;
        s.configuration.elbow_up = up >= 0.0;
        s.configuration.wrist_flip = std::sin(WrapAngle(th5)) < 0.0;
        s.shoulder_singular = shoulder_singular;
        s.elbow_singular = tangent3;
        s.wrist_singular = wrist_singular;
      }
    }
  }
  if (result.num_solutions == 0) {
    result.message = any_elbow_reach ? "orientation out of reach of the wrist"
                                     : "the wrist centre is out of reach (too far or too close)";
    return result;
  }
  result.status = Status::kOk;
  return result;
}

}  // namespace eyeinhand
