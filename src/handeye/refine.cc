// Maximum-likelihood refinement of X and Z with a noise model estimated from the data (handeye.h,
// kRefine). Poses are in the eye-in-hand chain form: Z = A'_i X B_i, A'_i = base_from_wrist (eye-in-
// hand) or its inverse (eye-to-hand); B_i = cam_from_object.
//
// Updates: rotations by left perturbation R <- Exp(dw) R, translations additively, for X, Z and the
// robot pose A = base_from_wrist (R_A <- Exp(phi) R_A, T_A <- T_A + rho: rotation about the flange
// origin).
//
// --- On the poses -------------------------------------------------------------------------------
// Residual e_i = [Log(R_W R_Z^T); T_W - T_Z], W = A' X B, Jacobian in (dw_X, dT_X, dw_Z, dT_Z):
//   de/dw_X = [Jl^-1 R_A'; -R_A' As(R_X T_B)], de/dT_X = [0; R_A'], de/dw_Z = [-Jl^-1 E; 0],
//   de/dT_Z = [0; -I].
// Its covariance C_i = sum_k theta_k G_k G_k^T over the noise sources (first order):
//   robot rotation   G = [I; -As(v)],  v = T_W - T_A (eye-in-hand), v = R_A^T (T_{XB} - T_A)
//                                        (eye-to-hand, T_{XB} the translation of X B),
//   camera rotation about the camera centre (B <- Exp(n) B)       G = [R_A'X; -As(u)R_A'X], u = R_A'X T_B,
//   target rotation about its origin (R_B <- Exp(n) R_B)          G = [R_A'X; 0],
//   translation (robot and camera: the same G = [0; R], not separable)  G = [0; I].
// theta_k not given are estimated by REML (restricted maximum likelihood): at the weighted
// least-squares solution, with W_i = C_i^-1, N = sum J^T W J and P = W - W J N^-1 J^T W, the
// estimating equations are e^T W Q_k W e = tr(P Q_k) (Q_k = G_k G_k^T, e the residual after the
// step). Each iteration linearises once and takes one Gauss-Newton step of (X, Z) and one
// projected Newton step of theta, theta + I^-1 (e^T W Q W e - tr(P Q)), with I the observed
// information 2 g - f (g_kl = y^T P Q_k P Q_l P y) where it is positive definite, else f_kl =
// tr(P Q_k P Q_l) (twice the Fisher information: Fisher scoring), halved until the REML likelihood
// of the linearised model rises (Foerstner's fixed point theta_k e^T W Q_k W e / tr(P Q_k) as the
// fallback): nearly collinear components (robot and target rotation with a short lever) converge in
// a few steps where the fixed point creeps. Everything is accumulated pose by pose, O(n) time and
// memory.
// Robot rotation models (as on the points, below): the robot's rotation variance per group of base
// axes, one component per group with G_g = G_robot P_g (P_g the projector onto the group's axes in
// the frame of the residual's rotation). The default fits the isotropic model, screens it by the
// efficient score statistic U^T F^-1 U of the vertical model's components at its solution
// (U = (s - d) / 2, F = f / 2 below; about chi-square(1) under isotropy), fits the vertical model
// when it exceeds 1 and keeps it when its REML log-likelihood gains more than 1 (Akaike).
// N^-1 at the solution is the covariance, inflated for the error of the estimated variances by the
// second-order mean of e^T C_hat^-1 e over 6:
//   1 + (1/12) sum_kl Cov(theta_k, theta_l) tr(C_X d^2(C_X^-1) / dtheta_k dtheta_l),  Cov = 2 F^-1.
//
// --- On the points ------------------------------------------------------------------------------
// Errors in variables: parameters X, Z (and the camera with refine_intrinsics) and per station the
// robot correction delta_i = (phi_i, rho_i) with prior N(0, diag(theta_r I, theta_t I)). Residuals:
// pixels Project(C_i p) - measured, C_i = cam_from_object = (A'_i X)^-1 Z, weight 1 / sigma_px^2,
// and the prior delta_i. The Jacobian goes through the camera-frame twist xi of C_i (C <- Exp(xi) C,
// x_c <- x_c + w x x_c + t): d x_c / d xi = [-As(x_c), I], and d xi / d(X, Z, delta_i) = D_i:
//   X:  w = -R_X^T dw_X,  t = -R_X^T dT_X
//   Z:  w = R_M dw_Z,     t = As(c_0) R_M dw_Z + R_M dT_Z      (M = cam_from_base, c_0 = T_C)
//   A (eye-in-hand): w = -R_{AX}^T phi, t = As(c) R_{AX}^T phi - R_{AX}^T rho,  c = R_X^T T_X
//   A (eye-to-hand): w = R_X^T phi,     t = -As(c') R_X^T phi + R_X^T rho,      c' = R_X^T (T_X - T_A)
// so each point costs a 2 x 6 Jacobian; each station's 6 x 6 sums are mapped by D_i. The normal
// equations are an arrow (global block + one 6 x 6 block per station): the station blocks are
// eliminated by a Schur complement, O(n). Pixel and robot variances by the same iteration, in the
// group form sigma_k^2 <- |e_k|^2_W / r_k with r_k = n_k - tr(N^-1 N_k) (redundancy of group k).
// That fixed point converges linearly (each step shrinks the error by a nearly constant factor q,
// often 0.5): after three plain steps with the same q in (0, 0.9) for a component, Aitken's delta^2
// extrapolation s + q d / (1 - q) (d the last change) jumps to its limit, which the following plain
// steps then confirm. The pixel sums of each station (its 6 x 6 normal matrix in the twist of C)
// are kept, so re-weighting the system (the covariance's variance derivatives) projects no point.
// The robot rotation prior has variances per base axis (phi is about the base axes on both mounts:
// R_A <- Exp(phi) R_A), pooled over groups of axes: one group
// (isotropic), {x, y} and {z} (an upright arm deflecting about the horizontal axes), or one per
// axis; each group's variance is |e_g|^2 / r_g. The default fits the isotropic model, screens it by
// a score test of the vertical group's excess, and fits the vertical model when the screen fires,
// keeping it when its REML log-likelihood -1/2 (log det Sigma + log det N + r^T Sigma^-1 r) (N the
// full normal matrix, log det N = sum_i log det N_ll,i + log det S) gains more than its one extra
// component (Akaike).
// Covariance on the points: the model-based one (above) and a cluster-robust (sandwich) one, each
// station a cluster. With u_i the station's contribution to the reduced gradient (its nuisance
// eliminated) and S_i to the reduced normal matrix S, the model says Cov(u_i) = S_i - S_i S^-1 S_i
// at the solution (the residuals are projected); the bias-reduced sandwich (Bell and McCaffrey's
// CR2) rescales each u_i by the inverse square root of that projection: with S_i = B_i B_i^T and
// u_i = B_i y_i, K_i = B_i^T S^-1 B_i (the station's leverage),
//   V = S^-1 (sum_i B_i (I - K_i)^-1/2 y_i y_i^T (I - K_i)^-1/2 B_i^T) S^-1,
// unbiased for S^-1 when the model holds, and for the true covariance of the estimate when the
// per-station errors have another covariance than the model's (stations independent). With a few
// stations V is noisy (a sum of n terms): it is no replacement for the model, and the reported
// covariance is the larger of the two in every direction.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/util/error.h"
#include "handeye_internal.h"

namespace eyeinhand {

namespace {

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix63d = Eigen::Matrix<double, 6, 3>;
using Vector5d = Eigen::Matrix<double, 5, 1>;

void LeftUpdate(const Eigen::Vector3d& dw, const Eigen::Vector3d& dt, Rigid3* t) {
  t->rotation = RotationFromVector(dw) * t->rotation;
  t->translation += dt;
}

// Raw pose residual and its Jacobian in (dw_X, dT_X, dw_Z, dT_Z).
Vector6d PoseResidual(const Rigid3& a, const Rigid3& b, const Rigid3& x, const Rigid3& z,
                      Eigen::Matrix<double, 6, 12>* jac) {
  const Rigid3 w = a * x * b;
  const Eigen::Matrix3d e = w.rotation * z.rotation.transpose();
  Vector6d r;
  r.head<3>() = VectorFromRotation(e);
  r.tail<3>() = w.translation - z.translation;
  if (jac) {
    const Eigen::Matrix3d jinv = InverseLeftJacobianSO3(r.head<3>());
    jac->setZero();
    jac->block<3, 3>(0, 0) = jinv * a.rotation;
    jac->block<3, 3>(0, 6) = -jinv * e;
    jac->block<3, 3>(3, 0) = -a.rotation * Skew(x.rotation * b.translation);
    jac->block<3, 3>(3, 3) = a.rotation;
    jac->block<3, 3>(3, 9) = -Eigen::Matrix3d::Identity();
  }
  return r;
}

// Variance components of the pose refinement. The robot rotation has one component per group of
// base axes of its model (RotationAxisGroups): kRobotRot (all axes, or the first group) and, for the
// anisotropic models, kRobotRot2 and kRobotRot3.
enum PoseComponent { kRobotRot, kCamRot, kTargetRot, kTrans, kRobotRot2, kRobotRot3, kNumPoseComponents };
// The component of robot rotation group a.
constexpr int RobotComponent(int a) { return a == 0 ? kRobotRot : kRobotRot2 + (a - 1); }
using ComponentSquare = Eigen::Matrix<double, kNumPoseComponents, kNumPoseComponents>;
using ComponentColumn = Eigen::Matrix<double, kNumPoseComponents, 1>;

// Robot rotation models: the groups of base axes sharing one variance.
enum class RotationModel { kIsotropic, kVertical, kPerAxis };

// Static tables: the refinement asks for them on every iteration.
const std::vector<std::vector<int>>& RotationAxisGroups(RotationModel m) {
  static const std::vector<std::vector<int>> isotropic = {{0, 1, 2}}, vertical = {{0, 1}, {2}},
                                             per_axis = {{0}, {1}, {2}};
  switch (m) {
    case RotationModel::kIsotropic:
      return isotropic;
    case RotationModel::kVertical:
      return vertical;
    case RotationModel::kPerAxis:
      break;
  }
  return per_axis;
}

const char* ModelName(RotationModel m) {
  switch (m) {
    case RotationModel::kIsotropic:
      return "isotropic";
    case RotationModel::kVertical:
      return "base z separate";
    case RotationModel::kPerAxis:
      break;
  }
  return "per base axis";
}

// Whether a fit of the robot rotation model m (REML log-likelihood ll_m) replaces the current model
// (ll): a model the options name is kept when its fit converged; under kSelect it must also gain more
// than its extra variance components (Akaike), and the gain is appended to `selection`, the list of
// models tried for the result's message.
bool KeepRotationModel(HandEyeRobotRotationModel wanted, RotationModel current, RotationModel m, bool converged,
                       double ll, double ll_m, std::ostringstream* selection) {
  const int extra = static_cast<int>(RotationAxisGroups(m).size() - RotationAxisGroups(current).size());
  const bool keep = converged && (wanted != HandEyeRobotRotationModel::kSelect || ll_m - ll > extra);
  if (wanted == HandEyeRobotRotationModel::kSelect)
    *selection << (selection->tellp() > 0 ? ", " : "") << ModelName(m) << " " << std::showpos << ll_m - ll
               << std::noshowpos << (keep ? " (kept)" : "");
  return keep;
}

// Matrices and vectors over a subset of the components (no heap).
using ComponentMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNumPoseComponents, kNumPoseComponents>;
using ComponentVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNumPoseComponents, 1>;

// Lever vectors of the noise directions of a pose in chain form: G_robot = [I; -As(v)],
// G_camera = [I; -As(u)] R_A'X, G_target = [I; 0] R_A'X, G_translation = [0; I]. Every quantity of
// the refinement is invariant to a rotation of one component's three columns (C_i = sum theta G G^T,
// traces and norms of G^T (.) G blocks), so the factor R_A'X is dropped below.
// With an anisotropic robot rotation model, robot group a has G_a = G_robot P_a, P_a the projector
// onto the group's base axes in the frame of phi (P_a = M^T E_a M, M the rotation from the frame of
// phi to the base: I eye-in-hand, the measured base_from_wrist rotation eye-to-hand; E_a the
// diagonal 0/1 mask of the group's axes): C_i's robot part is G_robot (sum_a theta_a P_a) G_robot^T,
// rotation errors with variance theta_a about the group's base axes. Projectors keep three columns
// per component (G_a G_a^T = G_robot P_a G_robot^T since P_a P_a^T = P_a).
struct PoseLevers {
  Eigen::Vector3d v, u;
  int groups = 1;           // robot rotation groups; 1: isotropic (no projectors)
  Eigen::Matrix3d proj[3];  // groups > 1: P_a
};

PoseLevers NoiseLevers(const Rigid3& a_chain, const Rigid3& b, const Rigid3& x, bool eye_to_hand,
                       const std::vector<std::vector<int>>& groups) {
  PoseLevers n;
  if (!eye_to_hand) {
    n.v = a_chain.rotation * (x.rotation * b.translation + x.translation);  // T_W - T_A
  } else {
    const Rigid3 a = a_chain.Inverse();  // base_from_wrist
    n.v = a.rotation.transpose() * ((x * b).translation - a.translation);
  }
  n.u = a_chain.rotation * (x.rotation * b.translation);
  n.groups = static_cast<int>(groups.size());
  if (n.groups > 1) {
    for (int a = 0; a < n.groups; ++a) {
      n.proj[a].setZero();
      for (int k : groups[a]) {
        // M^T e_k: e_k eye-in-hand; eye-to-hand row k of base_from_wrist's rotation = column k of
        // the chain pose's (wrist_from_base).
        const Eigen::Vector3d axis = eye_to_hand ? Eigen::Vector3d(a_chain.rotation.col(k)) : Eigen::Vector3d::Unit(k);
        n.proj[a].noalias() += axis * axis.transpose();
      }
    }
  }
  return n;
}

// G^T M for the stacked G = [G_robot G_camera G_target G_translation G_robot2 G_robot3] (rotation
// factors dropped; the blocks of robot groups past the model's left unset): rows [M1 + As(v) M2;
// M1 + As(u) M2; M1; M2] for M = [M1; M2], each robot group's rows P_a (M1 + As(v) M2).
template <int C>
Eigen::Matrix<double, 3 * kNumPoseComponents, C> GtM(const PoseLevers& l, const Eigen::Matrix<double, 6, C>& m) {
  Eigen::Matrix<double, 3 * kNumPoseComponents, C> out;
  const auto m1 = m.template topRows<3>();
  const auto m2 = m.template bottomRows<3>();
  const Eigen::Matrix<double, 3, C> robot = m1 + Skew(l.v).lazyProduct(m2);
  if (l.groups == 1) {
    out.template middleRows<3>(0) = robot;
  } else {
    for (int a = 0; a < l.groups; ++a) out.template middleRows<3>(3 * RobotComponent(a)) = l.proj[a].lazyProduct(robot);
  }
  out.template middleRows<3>(3) = m1 + Skew(l.u).lazyProduct(m2);
  out.template middleRows<3>(6) = m1;
  out.template middleRows<3>(9) = m2;
  return out;
}

// S^-1 and det S of a symmetric 3 x 3 S by the adjugate, with the leading minors as the
// positive-definiteness test; false when S is not positive definite.
bool InverseSpd3(const Eigen::Matrix3d& sm, Eigen::Matrix3d* si, double* det) {
  const double c00 = sm(1, 1) * sm(2, 2) - sm(1, 2) * sm(1, 2);
  const double c01 = sm(0, 2) * sm(1, 2) - sm(0, 1) * sm(2, 2);
  const double c02 = sm(0, 1) * sm(1, 2) - sm(0, 2) * sm(1, 1);
  *det = sm(0, 0) * c00 + sm(0, 1) * c01 + sm(0, 2) * c02;
  if (!(sm(0, 0) > 0.0) || !(sm(0, 0) * sm(1, 1) - sm(0, 1) * sm(0, 1) > 0.0) || !(*det > 0.0)) return false;
  (*si)(0, 0) = c00;
  (*si)(0, 1) = (*si)(1, 0) = c01;
  (*si)(0, 2) = (*si)(2, 0) = c02;
  (*si)(1, 1) = sm(0, 0) * sm(2, 2) - sm(0, 2) * sm(0, 2);
  (*si)(1, 2) = (*si)(2, 1) = sm(0, 1) * sm(0, 2) - sm(0, 0) * sm(1, 2);
  (*si)(2, 2) = sm(0, 0) * sm(1, 1) - sm(0, 1) * sm(0, 1);
  *si /= *det;
  return true;
}

// W = C^-1 and log det C of the pose covariance C = sum_k theta_k G_k G_k^T + diag(floor) (floor:
// one value for the rotation rows, one for the translation rows); false when C is not positive
// definite. With [I; -As(v)] [I, As(v)] = [[I, As(v)], [-As(v), |v|^2 I - v v^T]],
//   C = [[a I, As(w)], [-As(w), D]],  a = theta_r + theta_c + theta_t + floor_r,  w = theta_r v + theta_c u,
//   D = theta_r (|v|^2 I - v v^T) + theta_c (|u|^2 I - u u^T) + (theta_T + floor_T) I,
// inverted by blocks: S = D + As(w) As(w) / a (the Schur complement of a I), W22 = S^-1,
// W12 = -As(w) S^-1 / a, W11 = I / a + W12 As(w) / a; log det C = 3 log a + log det S.
// Anisotropic robot rotation (Sigma_r = sum_g theta_g P_g, the projectors a partition of I):
//   C = [[A, B], [B^T, D]],  A = Sigma_r + c I = sum_g (theta_g + c) P_g (c = theta_c + theta_t +
//   floor_r),  B = Sigma_r As(v) + theta_c As(u),  D = -As(v) Sigma_r As(v) + theta_c (|u|^2 I -
//   u u^T) + (theta_T + floor_T) I,
// with A^-1 = sum_g P_g / (theta_g + c), S = D - B^T A^-1 B, W22 = S^-1, W12 = -A^-1 B S^-1,
// W11 = A^-1 - W12 B^T A^-1; log det C = sum_g rank(P_g) log(theta_g + c) + log det S.
bool PoseWeight(const PoseLevers& l, const double* theta, const Vector6d& floor, Matrix6d* wm, double* log_det) {
  if (l.groups > 1) {
    const double c = theta[kCamRot] + theta[kTargetRot] + floor(0);
    Eigen::Matrix3d sr = Eigen::Matrix3d::Zero(), ainv = Eigen::Matrix3d::Zero();
    double log_det_a = 0.0;
    for (int g = 0; g < l.groups; ++g) {
      const double th = theta[RobotComponent(g)], ag = th + c;
      if (!(ag > 0.0)) return false;
      sr.noalias() += th * l.proj[g];
      ainv.noalias() += l.proj[g] / ag;
      log_det_a += std::round(l.proj[g].trace()) * std::log(ag);
    }
    const Eigen::Matrix3d sv = Skew(l.v), su = Skew(l.u);
    const Eigen::Matrix3d b = sr * sv + theta[kCamRot] * su;
    Eigen::Matrix3d d = -(sv * sr * sv) - theta[kCamRot] * (su * su);
    d.diagonal().array() += theta[kTrans] + floor(3);
    const Eigen::Matrix3d aib = ainv * b;
    const Eigen::Matrix3d sm = d - b.transpose() * aib;
    Eigen::Matrix3d si;
    double det = 0.0;
    if (!InverseSpd3(0.5 * (sm + sm.transpose()), &si, &det)) return false;
    const Eigen::Matrix3d w12 = -aib * si;
    wm->bottomRightCorner<3, 3>() = si;
    wm->topRightCorner<3, 3>() = w12;
    wm->bottomLeftCorner<3, 3>() = w12.transpose();
    const Eigen::Matrix3d w11 = ainv - w12 * aib.transpose();
    wm->topLeftCorner<3, 3>() = 0.5 * (w11 + w11.transpose());
    *log_det = log_det_a + std::log(det);
    return std::isfinite(*log_det);
  }
  const double a = theta[kRobotRot] + theta[kCamRot] + theta[kTargetRot] + floor(0);
  if (!(a > 0.0)) return false;
  const Eigen::Vector3d w = theta[kRobotRot] * l.v + theta[kCamRot] * l.u;
  const double tr = theta[kTrans] + floor(3) + theta[kRobotRot] * l.v.squaredNorm() +
                    theta[kCamRot] * l.u.squaredNorm() - w.squaredNorm() / a;
  Eigen::Matrix3d sm = (w * w.transpose()) / a - theta[kRobotRot] * (l.v * l.v.transpose()) -
                       theta[kCamRot] * (l.u * l.u.transpose());
  sm.diagonal().array() += tr;
  Eigen::Matrix3d si;
  double det = 0.0;
  if (!InverseSpd3(sm, &si, &det)) return false;
  const Eigen::Matrix3d sw = Skew(w);
  const Eigen::Matrix3d w12 = -(sw * si) / a;
  wm->bottomRightCorner<3, 3>() = si;
  wm->topRightCorner<3, 3>() = w12;
  wm->bottomLeftCorner<3, 3>() = w12.transpose();
  Eigen::Matrix3d w11 = (w12 * sw) / a;
  w11.diagonal().array() += 1.0 / a;
  wm->topLeftCorner<3, 3>() = 0.5 * (w11 + w11.transpose());
  *log_det = 3.0 * std::log(a) + std::log(det);
  return std::isfinite(*log_det);
}

void FillSd(HandEyeResult* result) {
  result->has_covariance = true;
  for (int k = 0; k < 3; ++k) {
    result->rotation_sd_deg(k) = DegFromRad(std::sqrt(std::max(result->covariance(k, k), 0.0)));
    result->translation_sd(k) = std::sqrt(std::max(result->covariance(k + 3, k + 3), 0.0));
  }
}

// Scale of the translations (for floors): mean |T_W|.
double LengthScale(std::span<const HandEyePose> poses) {
  double s = 0.0;
  for (const HandEyePose& p : poses) s += p.base_from_wrist.translation.norm() + p.cam_from_object->translation.norm();
  return std::max(s / (2.0 * poses.size()), 1e-12);
}

// One pose at one linearisation: residual, Jacobian in (X, Z) and the noise directions G_k
// (columns 3k..3k+2).
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;
struct PoseLinear {
  Vector6d e;
  Matrix6x12 j;
  PoseLevers g;
};

void Linearise(std::span<const HandEyePose> poses, const Rigid3& x, const Rigid3& z, bool eye_to_hand,
               const std::vector<std::vector<int>>& groups, std::vector<PoseLinear>* lin) {
  lin->resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    const HandEyePose& p = poses[i];
    PoseLinear& l = (*lin)[i];
    l.e = PoseResidual(p.base_from_wrist, *p.cam_from_object, x, z, &l.j);
    l.g = NoiseLevers(p.base_from_wrist, *p.cam_from_object, x, eye_to_hand, groups);
  }
}

// Lower Cholesky factor L of a symmetric positive definite K x K matrix (A = L L^T, only the lower
// triangle of A read; the strict upper triangle of L left as it was); false when A is not positive
// definite. Fixed-size loops: at these sizes Eigen's blocked kernels cost more than the arithmetic.
template <int K>
bool CholeskyLower(const Eigen::Matrix<double, K, K>& a, Eigen::Matrix<double, K, K>* l) {
  for (int j = 0; j < K; ++j) {
    double s = a(j, j);
    for (int k = 0; k < j; ++k) s -= (*l)(j, k) * (*l)(j, k);
    if (!(s > 0.0)) return false;
    const double d = std::sqrt(s);
    (*l)(j, j) = d;
    for (int i = j + 1; i < K; ++i) {
      double t = a(i, j);
      for (int k = 0; k < j; ++k) t -= (*l)(i, k) * (*l)(j, k);
      (*l)(i, j) = t / d;
    }
  }
  return true;
}

// M = L^-1 of a lower triangular L (lower; the strict upper triangle of M set to zero).
template <int K>
void LowerInverse(const Eigen::Matrix<double, K, K>& l, Eigen::Matrix<double, K, K>* m) {
  m->setZero();
  for (int j = 0; j < K; ++j) {
    (*m)(j, j) = 1.0 / l(j, j);
    for (int i = j + 1; i < K; ++i) {
      double t = 0.0;
      for (int k = j; k < i; ++k) t -= l(i, k) * (*m)(k, j);
      (*m)(i, j) = t / l(i, i);
    }
  }
}

// W = M^T M for a lower triangular M (W = A^-1 when M = L^-1).
template <int K>
void GramOfLower(const Eigen::Matrix<double, K, K>& m, Eigen::Matrix<double, K, K>* w) {
  for (int i = 0; i < K; ++i)
    for (int j = i; j < K; ++j) {
      double t = 0.0;
      for (int k = j; k < K; ++k) t += m(k, i) * m(k, j);
      (*w)(i, j) = (*w)(j, i) = t;
    }
}

// W = C^-1 and log det C of a symmetric positive definite 6 x 6 C (Cholesky); false when C is not.
bool InverseSpd6(const Matrix6d& c, Matrix6d* w, double* log_det) {
  Matrix6d l, m;
  if (!CholeskyLower<6>(c, &l)) return false;
  double prod = 1.0;
  for (int j = 0; j < 6; ++j) prod *= l(j, j) * l(j, j);
  LowerInverse<6>(l, &m);
  GramOfLower<6>(m, w);
  *log_det = std::log(prod);
  return std::isfinite(*log_det);
}

// The weighted least-squares system of the linearised poses at variance components theta, and the
// REML quantities of the components (all O(n)). With N = L L^T (Cholesky) and, per pose,
// B_i = G^T W_i J_i, H_i = G^T W_i G and T_i = W_i J_i L^-T (so that B_i N^-1 B_i^T = G^T T_i T_i^T G):
//   ll       REML log-likelihood -1/2 (sum log det C_i + log det N + r^T W r), r the residual after
//            the Gauss-Newton step dx = -N^-1 grad;
//   d_k      tr(P Q_k) = sum_i tr(G_k^T W_i G_k) - tr(N^-1 A_k);
//   s_k      r^T W Q_k W r = sum_i |G_k^T W_i r_i|^2;
//   f_kl     tr(P Q_k P Q_l) (twice the Fisher information of theta), with V_i = B_i N^-1 B_i^T (its
//            3 x 3 blocks kl):  sum_i (|H_kl - V_kl|^2 - |V_kl|^2) + <At_k, At_l>,
//            A_k = sum_i B_k^T B_k and At_k = L^-1 A_k L^-T = sum_i (G_k^T T_i)^T (G_k^T T_i), so
//            that tr(N^-1 A_k N^-1 A_l) = tr(At_k At_l) and tr(N^-1 A_k) = tr(At_k).
struct PosePass {
  bool ok = false;
  Matrix12d n, l, linv, ninv;  // N = L L^T; L^-1 and N^-1 on full passes
  Vector12d grad, dx;
  double c2 = 0.0, ll = 0.0;
  int groups = 1;  // robot rotation groups of the linearisation; components 0 .. kTrans + groups - 1
  ComponentSquare f = ComponentSquare::Zero();
  ComponentSquare g = ComponentSquare::Zero();  // y^T P Q_k P Q_l P y
  ComponentColumn d = ComponentColumn::Zero(), s = ComponentColumn::Zero(), share = ComponentColumn::Zero();
  Matrix12d at[kNumPoseComponents];
  std::vector<Matrix6d> w;      // per pose (full passes)
  std::vector<Matrix6x12> t;    // W J (during the pass), then W J L^-T
  std::vector<Vector6d> we;
  void Invert() {  // linv and ninv from l
    LowerInverse<12>(l, &linv);
    GramOfLower<12>(linv, &ninv);
  }
};

// The 3 x 3 blocks G_k^T M G_l (k <= l) of a symmetric 6 x 6 M = [[A, B], [B^T, D]]. The rows
// G_k^T M = [X_k, Y_k] are [A + As(v) B^T, B + As(v) D] (robot), the same with u (camera), [A, B]
// (target) and [B^T, D] (translation); [X, Y] G_l is X - Y As(v), X - Y As(u), X and Y. Robot
// groups (G_a = G_robot P_a): P_a (robot block) P_b and P_a (robot block with l).
struct ComponentBlocks {
  Eigen::Matrix3d b[kNumPoseComponents][kNumPoseComponents];  // k <= l
  // <block kl, other's block kl>, either order (the block lk is the transpose of kl).
  double Dot(const ComponentBlocks& o, int k, int l) const {
    if (k > l) std::swap(k, l);
    return (b[k][l].array() * o.b[k][l].array()).sum();
  }
};

ComponentBlocks Blocks(const PoseLevers& g, const Matrix6d& m) {
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>(), c = m.topRightCorner<3, 3>(), d = m.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d sv = Skew(g.v), su = Skew(g.u);
  const Eigen::Matrix3d xr = a + sv * c.transpose(), yr = c + sv * d;
  const Eigen::Matrix3d xc = a + su * c.transpose(), yc = c + su * d;
  ComponentBlocks out;
  out.b[kRobotRot][kRobotRot] = xr - yr * sv;
  out.b[kRobotRot][kCamRot] = xr - yr * su;
  out.b[kRobotRot][kTargetRot] = xr;
  out.b[kRobotRot][kTrans] = yr;
  out.b[kCamRot][kCamRot] = xc - yc * su;
  out.b[kCamRot][kTargetRot] = xc;
  out.b[kCamRot][kTrans] = yc;
  out.b[kTargetRot][kTargetRot] = a;
  out.b[kTargetRot][kTrans] = c;
  out.b[kTrans][kTrans] = d;
  if (g.groups > 1) {
    const Eigen::Matrix3d rr = out.b[kRobotRot][kRobotRot];
    const Eigen::Matrix3d rl[3] = {out.b[kRobotRot][kCamRot], out.b[kRobotRot][kTargetRot], out.b[kRobotRot][kTrans]};
    for (int ga = 0; ga < g.groups; ++ga) {
      const int ka = RobotComponent(ga);
      const Eigen::Matrix3d prr = g.proj[ga] * rr;
      for (int gb = ga; gb < g.groups; ++gb) out.b[ka][RobotComponent(gb)] = prr * g.proj[gb];
      for (int l = kCamRot; l <= kTrans; ++l) {
        const Eigen::Matrix3d pl = g.proj[ga] * rl[l - kCamRot];
        if (ka < l) {
          out.b[ka][l] = pl;
        } else {
          out.b[l][ka] = pl.transpose();
        }
      }
    }
  }
  return out;
}

// W J, and J^T W J added to the upper block triangle of *n, for the pose Jacobian's zero blocks
// J = [[P, 0, Q, 0], [S, R, 0, -I]] (PoseResidual).
void AddNormal(const Matrix6x12& j, const Matrix6d& w, Matrix6x12* wj, Matrix12d* n) {
  const Eigen::Matrix3d p = j.block<3, 3>(0, 0), q = j.block<3, 3>(0, 6), s = j.block<3, 3>(3, 0),
                        r = j.block<3, 3>(3, 3);
  const auto wl = w.leftCols<3>();
  const auto wr = w.rightCols<3>();
  wj->leftCols<3>() = wl.lazyProduct(p) + wr.lazyProduct(s);
  wj->middleCols<3>(3) = wr.lazyProduct(r);
  wj->middleCols<3>(6) = wl.lazyProduct(q);
  wj->rightCols<3>() = -wr;
  const auto top = wj->topRows<3>();
  const auto bottom = wj->bottomRows<3>();
  n->topRows<3>() += p.transpose().lazyProduct(top) + s.transpose().lazyProduct(bottom);
  n->block<3, 9>(3, 3) += r.transpose().lazyProduct(bottom.rightCols<9>());
  n->block<3, 6>(6, 6) += q.transpose().lazyProduct(top.rightCols<6>());
  n->block<3, 3>(9, 9) -= bottom.rightCols<3>();
}

void RunPosePass(const std::vector<PoseLinear>& lin, const double theta_eff[kNumPoseComponents],
                 const Vector6d& floor, bool full, PosePass* p) {
  const size_t n = lin.size();
  p->ok = false;
  p->groups = n > 0 ? lin.front().g.groups : 1;
  const int nk = kTrans + p->groups;  // components in use
  p->n.setZero();
  p->grad.setZero();
  p->c2 = 0.0;
  double log_det_c = 0.0;
  if (full) {
    p->w.resize(n);
    p->t.resize(n);
    p->we.resize(n);
  }
  Matrix12d& nn = p->n;
  Matrix6d w;
  for (size_t i = 0; i < n; ++i) {
    const PoseLinear& l = lin[i];
    double ld = 0.0;
    if (!PoseWeight(l.g, theta_eff, floor, &w, &ld)) return;
    log_det_c += ld;
    Matrix6x12 wj;
    AddNormal(l.j, w, &wj, &nn);
    const Vector6d we = w * l.e;
    p->grad.noalias() += l.j.transpose() * we;
    p->c2 += l.e.dot(we);
    if (full) {
      p->w[i] = w;
      p->t[i] = wj;
      p->we[i] = we;
    }
  }
  nn.triangularView<Eigen::StrictlyLower>() = nn.transpose();
  if (!CholeskyLower<12>(nn, &p->l)) return;
  const Matrix12d& lf = p->l;
  double log_det_n = 0.0;
  for (int k = 0; k < 12; ++k) log_det_n += 2.0 * std::log(lf(k, k));
  // dx = -L^-T L^-1 grad; grad^T dx = -|L^-1 grad|^2.
  Vector12d y;
  for (int i = 0; i < 12; ++i) {
    double t = p->grad(i);
    for (int k = 0; k < i; ++k) t -= lf(i, k) * y(k);
    y(i) = t / lf(i, i);
  }
  for (int i = 11; i >= 0; --i) {
    double t = y(i);
    for (int k = i + 1; k < 12; ++k) t -= lf(k, i) * p->dx(k);
    p->dx(i) = t / lf(i, i);
  }
  p->dx = -p->dx;
  p->ll = -0.5 * (log_det_c + log_det_n + p->c2 - y.squaredNorm());
  p->ok = std::isfinite(p->ll);
  if (!full || !p->ok) return;
  p->Invert();
  p->f.setZero();
  p->g.setZero();
  Eigen::Matrix<double, 12, kNumPoseComponents> c = Eigen::Matrix<double, 12, kNumPoseComponents>::Zero();
  p->d.setZero();
  p->s.setZero();
  p->share.setZero();
  for (Matrix12d& a : p->at) a.setZero();
  for (size_t i = 0; i < n; ++i) {
    const PoseLinear& g = lin[i];
    const Matrix6x12 wj = p->t[i];
    // T = W J L^-T: T L^T = W J, column by column.
    Matrix6x12& t = p->t[i];
    for (int a = 0; a < 12; ++a) {
      Vector6d c = wj.col(a);
      for (int b = 0; b < a; ++b) c -= lf(a, b) * t.col(b);
      t.col(a) = c / lf(a, a);
    }
    const ComponentBlocks h = Blocks(g.g, p->w[i]);
    const ComponentBlocks v = Blocks(g.g, Matrix6d(t.lazyProduct(t.transpose())));
    const Eigen::Matrix<double, 3 * kNumPoseComponents, 1> r = GtM<1>(g.g, Vector6d(p->we[i] + wj * p->dx));
    const Eigen::Matrix<double, 12, 3 * kNumPoseComponents> tgt = GtM<12>(g.g, t).transpose();  // T^T G
    // Q_k P y = G_k b_k (b_k = G_k^T W r): its W-products with the other components and J^T W G_k b_k.
    const PoseLevers& lv = g.g;
    const Eigen::Vector3d b0 = r.segment<3>(0), b1 = r.segment<3>(3), b2 = r.segment<3>(6), b3 = r.segment<3>(9);
    Vector6d gb[kNumPoseComponents];
    gb[kRobotRot] << b0, -lv.v.cross(b0);
    gb[kCamRot] << b1, -lv.u.cross(b1);
    gb[kTargetRot] << b2, Eigen::Vector3d::Zero();
    gb[kTrans] << Eigen::Vector3d::Zero(), b3;
    for (int ga = 1; ga < p->groups; ++ga) {
      const Eigen::Vector3d ba = r.segment<3>(3 * RobotComponent(ga));
      gb[RobotComponent(ga)] << ba, -lv.v.cross(ba);
    }
    for (int k = 0; k < nk; ++k) {
      c.col(k).noalias() += wj.transpose() * gb[k];
      for (int l = k; l < nk; ++l)
        p->g(k, l) += r.segment<3>(3 * k).dot(h.b[k][l] * r.segment<3>(3 * l));
    }
    for (int k = 0; k < nk; ++k) {
      const auto tk = tgt.middleCols<3>(3 * k);
      p->share(k) += h.b[k][k].trace();
      p->d(k) += h.b[k][k].trace() - v.b[k][k].trace();
      p->s(k) += r.segment<3>(3 * k).squaredNorm();
      p->at[k].noalias() += tk.lazyProduct(tk.transpose());
      for (int l = k; l < nk; ++l) {
        const Eigen::Matrix3d& vkl = v.b[k][l];
        p->f(k, l) += (h.b[k][l] - vkl).squaredNorm() - vkl.squaredNorm();
      }
    }
  }
  const Eigen::Matrix<double, 12, kNumPoseComponents> lc = p->linv.triangularView<Eigen::Lower>() * c;
  for (int k = 0; k < nk; ++k)
    for (int l = k; l < nk; ++l) {
      p->f(k, l) += (p->at[k].array() * p->at[l].array()).sum();
      p->f(l, k) = p->f(k, l);
      p->g(k, l) -= lc.col(k).dot(lc.col(l));
      p->g(l, k) = p->g(k, l);
    }
}

// T_kl = tr(C_X d^2 M_X / dtheta_k dtheta_l) over `comps` at a full pass, M_X = C_X^-1 the
// information of X after eliminating Z. With S = E N^-1 E^T (= C_X, E the X rows), dN_k = -A_k and
// d^2 N / dtheta_k dtheta_l = sum_i (B_k^T H_kl B_l + its transpose):
//   tr(S d^2M) = 2 tr(dS_k M dS_l M) - tr(d^2S M),  dS_k = E N^-1 A_k N^-1 E^T,
//   d^2S = E (N^-1 A_k N^-1 A_l N^-1 + (k <-> l) - N^-1 d^2N N^-1) E^T,
// and tr(E N^-1 d^2N N^-1 E^T M) = <d^2N, Omega>, Omega = N^-1 E^T M E N^-1, = 2 sum_i <H_kl, Y_kl>
// with Y_i = B_i Omega B_i^T = G^T (W J Omega J^T W) G. In the factors of the pass (F = E L^-T,
// N^-1 = L^-T L^-1, P = F^T M F): dS_k = F At_k F^T, tr(d^2S_a M) = 2 tr(At_k At_l P) for the first
// two terms, and W J Omega J^T W = T P T^T.
ComponentMatrix PoseSecondDerivatives(const std::vector<PoseLinear>& lin, const PosePass& p,
                                      const std::vector<int>& comps) {
  const int kc = static_cast<int>(comps.size());
  const Matrix6x12 fm = p.linv.leftCols<6>().transpose();  // F = E L^-T
  Matrix6d m;
  double unused = 0.0;
  if (!InverseSpd6(Matrix6d(p.ninv.topLeftCorner<6, 6>()), &m, &unused)) m = p.ninv.topLeftCorner<6, 6>().inverse();
  const Matrix12d pm = fm.transpose().lazyProduct(m).lazyProduct(fm);
  ComponentMatrix d2 = ComponentMatrix::Zero(kc, kc);  // <d^2 N_kl, Omega>
  for (size_t i = 0; i < lin.size(); ++i) {
    const ComponentBlocks h = Blocks(lin[i].g, p.w[i]);
    const Matrix6x12 tp = p.t[i].lazyProduct(pm);
    const ComponentBlocks y = Blocks(lin[i].g, Matrix6d(tp.lazyProduct(p.t[i].transpose())));
    for (int k = 0; k < kc; ++k)
      for (int l = 0; l < kc; ++l) d2(k, l) += 2.0 * h.Dot(y, comps[k], comps[l]);
  }
  Matrix6d ds[kNumPoseComponents];
  Matrix12d q[kNumPoseComponents];  // At_k P
  for (int k = 0; k < kc; ++k) {
    const Matrix12d& a = p.at[comps[k]];
    ds[k] = fm.lazyProduct(a).lazyProduct(fm.transpose());
    q[k] = a.lazyProduct(pm);
  }
  ComponentMatrix t(kc, kc);
  for (int k = 0; k < kc; ++k)
    for (int l = 0; l < kc; ++l) {
      const double d2s_a = 2.0 * (p.at[comps[k]].array() * q[l].transpose().array()).sum();  // tr(At_k At_l P)
      t(k, l) = 2.0 * (ds[k] * m * ds[l] * m).trace() - (d2s_a - d2(k, l));
    }
  return t;
}

// Pseudo-inverse of a symmetric positive semi-definite matrix, equilibrated first (D^-1/2 A D^-1/2,
// D = diag(A): the components' scales differ by many orders); eigenvalues below 1e-10 of the
// largest dropped. When 1 / tr(E^-1) (<= the smallest eigenvalue of the equilibrated E) exceeds
// 1e-10 tr(E) (>= 1e-10 the largest), nothing is dropped and the Cholesky inverse is the answer.
ComponentMatrix SymmetricPseudoInverse(const ComponentMatrix& a) {
  const int m = static_cast<int>(a.rows());
  ComponentVector sc(m);
  for (int k = 0; k < m; ++k) sc(k) = a(k, k) > 0.0 ? 1.0 / std::sqrt(a(k, k)) : 0.0;
  const ComponentMatrix e = sc.asDiagonal() * a * sc.asDiagonal();
  const Eigen::LLT<ComponentMatrix> llt(e);
  if (llt.info() == Eigen::Success) {
    const ComponentMatrix inv = llt.solve(ComponentMatrix::Identity(m, m));
    if (inv.allFinite() && 1.0 / inv.trace() > 1e-10 * e.trace())
      return sc.asDiagonal() * inv * sc.asDiagonal();
  }
  const Eigen::SelfAdjointEigenSolver<ComponentMatrix> es(e);
  const ComponentVector ev = es.eigenvalues();
  const double cut = 1e-10 * std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
  ComponentVector inv = ComponentVector::Zero(m);
  for (int k = 0; k < m; ++k)
    if (ev(k) > cut) inv(k) = 1.0 / ev(k);
  return sc.asDiagonal() * (es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose()) * sc.asDiagonal();
}

// The information matrix of the scoring step on the free components, in the scaling of f (step =
// info^-1 (s - d)): the observed information of the REML likelihood, 2 g - f (-d^2 l / dtheta^2 =
// g - f / 2 with g_kl = y^T P Q_k P Q_l P y), when it is positive definite there (Newton: quadratic
// convergence where Fisher scoring converges linearly, with a rate set by how far the data's g is
// from its expectation f, slow with few poses); else the expected information f (Fisher scoring).
ComponentSquare NewtonOrFisher(const PosePass& p, const std::vector<int>& free_list) {
  const ComponentSquare observed = 2.0 * p.g - p.f;
  const int m = static_cast<int>(free_list.size());
  ComponentMatrix e(m, m);
  ComponentVector sc(m);
  for (int a = 0; a < m; ++a) {
    const double daa = observed(free_list[a], free_list[a]);
    if (!(daa > 0.0)) return p.f;
    sc(a) = 1.0 / std::sqrt(daa);
  }
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) e(a, b) = sc(a) * observed(free_list[a], free_list[b]) * sc(b);
  const Eigen::LLT<ComponentMatrix> llt(e);
  if (llt.info() != Eigen::Success) return p.f;
  // Positive definite with some margin (smallest eigenvalue of the equilibrated matrix >= 1e-6 of the largest).
  const ComponentMatrix inv = llt.solve(ComponentMatrix::Identity(m, m));
  if (!inv.allFinite() || !(1.0 / inv.trace() > 1e-6 * e.trace())) return p.f;
  return observed;
}

// Projected scoring step of the free components: theta + info^-1 (s - d) on the free set;
// components that would fall to their floor or below are set to the floor and the step of the others
// re-solved with that change. False when the step is not finite.
template <typename Floor>
bool ScoringStep(const PosePass& p, const ComponentSquare& info, const double* theta, const std::vector<int>& free_list,
                 Floor&& floor_of, double* out) {
  for (int k = 0; k < kNumPoseComponents; ++k) out[k] = theta[k];
  std::vector<int> set = free_list, clamped;
  for (int round = 0; round <= kNumPoseComponents && !set.empty(); ++round) {
    const int m = static_cast<int>(set.size());
    ComponentMatrix ff(m, m);
    ComponentVector rhs(m);
    for (int a = 0; a < m; ++a) {
      rhs(a) = p.s(set[a]) - p.d(set[a]);
      for (int c : clamped) rhs(a) -= info(set[a], c) * (floor_of(c) - theta[c]);
      for (int b = 0; b < m; ++b) ff(a, b) = info(set[a], set[b]);
    }
    const ComponentVector step = SymmetricPseudoInverse(ff) * rhs;
    if (!step.allFinite()) return false;
    std::vector<int> keep;
    for (int a = 0; a < m; ++a) {
      const int k = set[a];
      if (theta[k] + step(a) <= floor_of(k)) {
        clamped.push_back(k);
        out[k] = floor_of(k);
      } else {
        keep.push_back(k);
        out[k] = theta[k] + step(a);
      }
    }
    if (keep.size() == set.size()) return true;
    set = keep;
  }
  return true;
}

// ---- pose-only ---------------------------------------------------------------------------------

HandEyeResult RefineOnPoses(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                            const HandEyeOptions& options) {
  HandEyeResult result = initial;
  const bool eth = options.mount == HandEyeMount::kEyeToHand;
  const int n = static_cast<int>(poses.size());
  Rigid3 x = initial.wrist_from_cam, z = initial.base_from_object;
  const HandEyeNoise& given = options.noise;

  // Fixed and free components. Translation: fixed part from the given sds, free when either is not
  // given.
  double theta[kNumPoseComponents] = {};
  bool free[kNumPoseComponents] = {};
  auto sq = [](double v) { return v * v; };
  const std::optional<double> rot_given[3] = {given.robot_rotation, given.camera_rotation, given.target_rotation};
  for (int k = 0; k < 3; ++k) {
    free[k] = !rot_given[k].has_value();
    theta[k] = free[k] ? 0.0 : sq(*rot_given[k]);
  }
  const bool trans_free = !given.robot_translation || !given.camera_translation;
  const double trans_fixed = sq(given.robot_translation.value_or(0.0)) + sq(given.camera_translation.value_or(0.0));
  free[kTrans] = trans_free;
  theta[kTrans] = trans_free ? 0.0 : trans_fixed;
  bool any_free = false;
  for (bool f : free) any_free |= f;

  // Start of the free components from the raw residuals.
  const double length = LengthScale(poses);
  if (any_free) {
    double sr = 0.0, st = 0.0;
    for (const HandEyePose& p : poses) {
      const Vector6d e = PoseResidual(p.base_from_wrist, *p.cam_from_object, x, z, nullptr);
      sr += e.head<3>().squaredNorm();
      st += e.tail<3>().squaredNorm();
    }
    sr = std::max(sr / (3.0 * n), 1e-20);
    st = std::max(st / (3.0 * n), 1e-20 * length * length);
    int nfree_rot = 0;
    for (int k = 0; k < 3; ++k) nfree_rot += free[k];
    for (int k = 0; k < 3; ++k)
      if (free[k]) theta[k] = sr / nfree_rot;
    if (free[kTrans]) theta[kTrans] = st;
  }
  // Floors keep C_i positive definite when a source is absent.
  const double floor_rot = 1e-24, floor_trans = 1e-24 * length * length;
  const Vector6d floor_diag(floor_rot, floor_rot, floor_rot, floor_trans, floor_trans, floor_trans);
  auto floor_of = [&](int k) { return k == kTrans ? floor_trans : floor_rot; };
  auto effective = [&](const double* th, double* out) {
    for (int k = 0; k < kNumPoseComponents; ++k) out[k] = th[k];
    if (trans_free) out[kTrans] += trans_fixed;
  };

  // The free components of a robot rotation model: the robot's groups past the first join kRobotRot.
  auto free_components = [&](RotationModel model) {
    std::vector<int> list;
    for (int k = 0; k <= kTrans; ++k)
      if (free[k]) list.push_back(k);
    if (free[kRobotRot])
      for (int a = 1; a < static_cast<int>(RotationAxisGroups(model).size()); ++a) list.push_back(RobotComponent(a));
    return list;
  };

  // lin and pass: the current fit's last linearisation and full pass; lin_aux, trial: scratch;
  // lin_saved, pass_saved: the isotropic fit's while another model is fitted (swapped, not copied:
  // at thousands of poses fresh buffers cost more in page faults than the passes themselves).
  std::vector<PoseLinear> lin, lin_aux, lin_saved;
  PosePass pass, trial, pass_saved;
  int iterations = 0;
  const int max_iter = std::max(options.max_iterations, 1);
  struct Fit {
    bool converged = false;
    double last_step_sd2 = 1e300;
  };
  // Gauss-Newton steps of (X, Z) and scoring steps of the free variance components of `model`
  // from the current state (x, z, theta) until both settle; lin and pass hold the last
  // linearisation.
  auto iterate = [&](RotationModel model) {
    const std::vector<std::vector<int>>& groups = RotationAxisGroups(model);
    const std::vector<int> free_list = free_components(model);
    Fit fit;
    for (int it = 0; it < max_iter; ++it) {
      ++iterations;
      if (options.progress) options.progress(iterations - 1, max_iter);
      Linearise(poses, x, z, eth, groups, &lin);
      double th_eff[kNumPoseComponents];
      effective(theta, th_eff);
      RunPosePass(lin, th_eff, floor_diag, any_free, &pass);
      if (!pass.ok) break;
      const Vector12d dx = pass.dx;
      // Variance components at this linearisation: a projected Newton (observed information) or
      // Fisher-scoring step on the REML likelihood (NewtonOrFisher; a component that would drop below
      // its floor is set there and the others re-solved), halved until it raises the likelihood; failing that, Foerstner's
      // fixed-point step theta_k s_k / d_k if it raises the likelihood, else no change. A step that
      // changes no component's share of the covariance by more than 1e-4 is taken unchecked.
      double max_change = 0.0;
      if (any_free) {
        auto fraction = [&](const double* cand) {
          double f = 0.0;
          for (int k : free_list) f = std::max(f, std::abs(cand[k] - theta[k]) * pass.share(k) / (6.0 * n));
          return f;
        };
        auto raises = [&](const double* cand) {
          if (fraction(cand) < 1e-4) return true;
          double cand_eff[kNumPoseComponents];
          effective(cand, cand_eff);
          RunPosePass(lin, cand_eff, floor_diag, false, &trial);
          return trial.ok && trial.ll > pass.ll;
        };
        double scored[kNumPoseComponents], next[kNumPoseComponents];
        for (int k = 0; k < kNumPoseComponents; ++k) next[k] = theta[k];
        bool accept = false;
        const ComponentSquare info = NewtonOrFisher(pass, free_list);
        if (ScoringStep(pass, info, theta, free_list, floor_of, scored)) {
          for (double alpha = 1.0; alpha > 0.05 && !accept; alpha *= 0.5) {
            double cand[kNumPoseComponents];
            for (int k = 0; k < kNumPoseComponents; ++k)
              cand[k] = std::max(theta[k] + alpha * (scored[k] - theta[k]), floor_of(k));
            if (raises(cand)) {
              accept = true;
              for (int k = 0; k < kNumPoseComponents; ++k) next[k] = cand[k];
            }
          }
        }
        if (!accept) {
          double cand[kNumPoseComponents];
          for (int k = 0; k < kNumPoseComponents; ++k) cand[k] = theta[k];
          for (int k : free_list)
            if (pass.d(k) > 0.0) cand[k] = std::max(theta[k] * pass.s(k) / pass.d(k), floor_of(k));
          if (raises(cand))
            for (int k = 0; k < kNumPoseComponents; ++k) next[k] = cand[k];
        }
        max_change = fraction(next);
        for (int k = 0; k < kNumPoseComponents; ++k) theta[k] = next[k];
      }
      LeftUpdate(dx.segment<3>(0), dx.segment<3>(3), &x);
      LeftUpdate(dx.segment<3>(6), dx.segment<3>(9), &z);
      // Stop when the estimate is far below its sd from its limit and the variances are stable (a
      // component that has collapsed to its floor counts as stable): the step is below 0.001 sd, or the
      // steps shrink fast (ratio q = |dx_k| / |dx_k-1| below 0.5, in sd) and what is left after this
      // one, about |dx_k| q / (1 - q), is below 0.003 sd.
      const double step_sd2 = -dx.dot(pass.grad);  // dx^T N dx
      const double q = fit.last_step_sd2 > 0.0 ? std::sqrt(step_sd2 / fit.last_step_sd2) : 1.0;
      const bool settled = step_sd2 < 1e-6 || (q < 0.5 && step_sd2 * std::pow(q / (1.0 - q), 2) < 1e-5);
      // Exact data: the step is at rounding level of the parameters.
      const double tiny = 1e-13;
      const bool rounding = dx.segment<3>(0).norm() + dx.segment<3>(6).norm() < tiny &&
                            dx.segment<3>(3).norm() + dx.segment<3>(9).norm() < tiny * length;
      fit.last_step_sd2 = rounding ? 0.0 : step_sd2;
      if ((settled && max_change < 1e-3) || rounding || (it >= 10 && settled)) {
        fit.converged = true;
        break;
      }
    }
    return fit;
  };
  // REML log-likelihood of `model` at the current state.
  auto reml_at = [&](RotationModel model) {
    Linearise(poses, x, z, eth, RotationAxisGroups(model), &lin_aux);
    double th_eff[kNumPoseComponents];
    effective(theta, th_eff);
    RunPosePass(lin_aux, th_eff, floor_diag, false, &trial);
    return trial.ok ? trial.ll : -std::numeric_limits<double>::infinity();
  };

  // The robot rotation model, as on the points: the isotropic fit first; then, when the robot
  // rotation variance is estimated (and not at its floor), the vertical model (base z separate) when
  // a score test at the isotropic solution fires, kept when its REML log-likelihood gains more than
  // its one extra component (Akaike). The score test: at the isotropic solution theta_xy = theta_z =
  // theta_r, with U the REML score of the vertical model's active components ((s - d) / 2) and F its
  // Fisher information (f / 2), T = U^T F^-1 U is about chi-square(1) when the errors are
  // isotropic (U is zero along the isotropic model's directions); the vertical model is fitted when
  // T > 1. A model named in the options is fitted after the isotropic start and kept.
  Fit fit = iterate(RotationModel::kIsotropic);
  RotationModel model = RotationModel::kIsotropic;
  const HandEyeRobotRotationModel wanted = options.robot_rotation_model;
  std::ostringstream selection;  // REML gain of the model tried, for the message
  selection.precision(3);
  if (free[kRobotRot] && fit.converged && wanted != HandEyeRobotRotationModel::kIsotropic &&
      theta[kRobotRot] > 1e3 * floor_rot) {
    std::vector<RotationModel> tries;
    if (wanted == HandEyeRobotRotationModel::kVerticalSeparate) tries = {RotationModel::kVertical};
    if (wanted == HandEyeRobotRotationModel::kPerBaseAxis) tries = {RotationModel::kPerAxis};
    if (wanted == HandEyeRobotRotationModel::kSelect) {
      Linearise(poses, x, z, eth, RotationAxisGroups(RotationModel::kVertical), &lin_aux);
      theta[kRobotRot2] = theta[kRobotRot];
      double th_eff[kNumPoseComponents];
      effective(theta, th_eff);
      RunPosePass(lin_aux, th_eff, floor_diag, true, &trial);
      theta[kRobotRot2] = 0.0;
      std::vector<int> active;
      for (int k : free_components(RotationModel::kVertical))
        if (k == kRobotRot2 || theta[k] > 1e3 * floor_of(k)) active.push_back(k);
      const int ka = static_cast<int>(active.size());
      ComponentMatrix fa(ka, ka);
      ComponentVector u(ka);
      for (int a = 0; a < ka; ++a) {
        u(a) = trial.s(active[a]) - trial.d(active[a]);
        for (int b = 0; b < ka; ++b) fa(a, b) = trial.f(active[a], active[b]);
      }
      const double score = trial.ok ? 0.5 * u.dot(SymmetricPseudoInverse(fa) * u) : 0.0;
      if (score > 1.0) tries = {RotationModel::kVertical};
    }
    for (RotationModel m : tries) {
      const double ll = reml_at(model);
      const Rigid3 x0 = x, z0 = z;
      double theta0[kNumPoseComponents];
      std::copy(theta, theta + kNumPoseComponents, theta0);
      std::swap(lin, lin_saved);
      std::swap(pass, pass_saved);
      const Fit fit0 = fit;
      for (int a = 1; a < static_cast<int>(RotationAxisGroups(m).size()); ++a) theta[RobotComponent(a)] = theta[kRobotRot];
      const Fit fm = iterate(m);
      const double ll_m = fm.converged ? reml_at(m) : -std::numeric_limits<double>::infinity();
      if (KeepRotationModel(wanted, model, m, fm.converged, ll, ll_m, &selection)) {
        model = m;
        fit = fm;
      } else {
        x = x0;
        z = z0;
        std::copy(theta0, theta0 + kNumPoseComponents, theta);
        std::swap(lin, lin_saved);
        std::swap(pass, pass_saved);
        fit = fit0;
      }
    }
  }
  const std::vector<std::vector<int>>& groups = RotationAxisGroups(model);
  const std::vector<int> free_list = free_components(model);
  const bool converged = fit.converged;
  // The estimate has converged when its last step is far below its sd (0.01 sd) even if the
  // variance iteration has not settled.
  const bool estimate_converged = converged || fit.last_step_sd2 < 1e-4;
  result.wrist_from_cam = x;
  result.base_from_object = z;
  result.iterations = iterations;
  result.refined_on_points = false;
  if (options.compute_covariance && pass.ok) {
    // N at the last linearisation (the last step is negligible at convergence).
    if (!any_free) pass.Invert();  // light passes only
    result.covariance = pass.ninv.topLeftCorner<6, 6>();
    if (any_free) {
      // Estimated variances carry their own error: with C_hat = C_X(theta_hat), to second order
      // E[e^T C_hat^-1 e] = 6 + 1/2 sum_kl Cov(theta_k, theta_l) tr(C_X d^2 M_X / dtheta_k dtheta_l),
      // Cov(theta) = 2 F^-1 (REML). The covariance is inflated by that mean over 6. Components at
      // their floor (an absent source) are held there and left out.
      std::vector<int> active;
      for (int k : free_list)
        if (theta[k] > 1e3 * floor_of(k)) active.push_back(k);
      if (!active.empty()) {
        const int ka = static_cast<int>(active.size());
        ComponentMatrix fa(ka, ka);
        for (int a = 0; a < ka; ++a)
          for (int b = 0; b < ka; ++b) fa(a, b) = pass.f(active[a], active[b]);
        const ComponentMatrix cov = 2.0 * SymmetricPseudoInverse(fa);
        const ComponentMatrix t = PoseSecondDerivatives(lin, pass, active);
        const double extra = 0.5 * (cov.array() * t.array()).sum();
        result.covariance *= 1.0 + std::max(extra, 0.0) / 6.0;
      }
    }
    FillSd(&result);
  }
  const double c2 = pass.c2;
  const int dof = 6 * n - 12;
  result.variance_factor = dof > 0 ? c2 / dof : 0.0;
  HandEyeNoiseEstimate& ne = result.noise;
  ne.estimated = any_free;
  ne.robot_rotation = std::sqrt(theta[kRobotRot]);
  if (model != RotationModel::kIsotropic) {
    Eigen::Vector3d var;
    for (size_t a = 0; a < groups.size(); ++a)
      for (int k : groups[a]) var(k) = theta[RobotComponent(static_cast<int>(a))];
    ne.robot_rotation_base_axes = var.cwiseSqrt();
    ne.robot_rotation = std::sqrt(var.mean());
  }
  ne.camera_rotation = std::sqrt(theta[kCamRot]);
  ne.target_rotation = std::sqrt(theta[kTargetRot]);
  ne.translation = std::sqrt(theta[kTrans] + (trans_free ? trans_fixed : 0.0));
  ne.robot_translation = given.robot_translation.value_or(0.0);
  ne.camera_translation = given.camera_translation.value_or(0.0);
  if (trans_free) {
    if (!given.robot_translation && given.camera_translation)
      ne.robot_translation = std::sqrt(theta[kTrans]);
    else if (given.robot_translation && !given.camera_translation)
      ne.camera_translation = std::sqrt(theta[kTrans]);
  }
  result.status = estimate_converged ? Status::kOk : Status::kNoConvergence;
  std::ostringstream msg;
  msg.precision(3);
  msg << "refine on " << n << " poses (" << (any_free ? "noise estimated" : "noise given") << ": robot ";
  if (ne.robot_rotation_base_axes) {
    const Eigen::Vector3d d = ne.robot_rotation_base_axes->unaryExpr([](double v) { return DegFromRad(v); });
    msg << d.x() << " / " << d.y() << " / " << d.z() << " deg about the base x / y / z";
  } else {
    msg << DegFromRad(ne.robot_rotation) << " deg";
  }
  msg << ", camera about its centre " << DegFromRad(ne.camera_rotation)
      << " deg, target about its origin " << DegFromRad(ne.target_rotation) << " deg, translation "
      << ne.translation << "): "
      << (converged ? "converged" : estimate_converged ? "converged (variances to > 1e-4)" : "no convergence")
      << " in " << iterations << " iterations";
  if (selection.tellp() > 0)
    msg << "; robot rotation model " << ModelName(model) << " (REML gain over isotropic: " << selection.str() << ")";
  result.message = msg.str();
  return result;
}

// ---- points: errors in variables ---------------------------------------------------------------

// One station's factors for the sandwich: S_i = b b^T, u_i = b y (b: parameters x rank).
struct ClusterFactor {
  Eigen::MatrixXd b;
  Eigen::VectorXd y;
};

// S_i = b b^T and u_i = b y from S_i and u_i (eigenvalues below 1e-12 of the largest dropped: u_i lies
// in the range of S_i).
ClusterFactor FactorFromScore(const Eigen::MatrixXd& si, const Eigen::VectorXd& ui) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(si);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = ev.maxCoeff();
  ClusterFactor f;
  int r = 0;
  for (int k = 0; k < ev.size(); ++k) r += ev(k) > 1e-12 * top;
  f.b.resize(si.rows(), r);
  f.y.resize(r);
  for (int k = 0, c = 0; k < ev.size(); ++k)
    if (ev(k) > 1e-12 * top) {
      const double root = std::sqrt(ev(k));
      f.b.col(c) = es.eigenvectors().col(k) * root;
      f.y(c++) = es.eigenvectors().col(k).dot(ui) / root;
    }
  return f;
}

// The CR2 sandwich V of the note at the top from S^-1 and the stations' factors. A leverage at 1
// (a station alone determines a direction: no residual to see its error in) is capped at 0.999.
Eigen::MatrixXd ClusterRobustCovariance(const Eigen::MatrixXd& sinv, const std::vector<ClusterFactor>& clusters) {
  const int p = static_cast<int>(sinv.rows());
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p, p);
  for (const ClusterFactor& c : clusters) {
    if (c.y.size() == 0) continue;
    const Eigen::MatrixXd k = c.b.transpose() * sinv * c.b;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (k + k.transpose()));
    Eigen::VectorXd scale = es.eigenvalues();
    for (int j = 0; j < scale.size(); ++j) scale(j) = 1.0 / std::sqrt(std::max(1.0 - scale(j), 1e-3));
    const Eigen::VectorXd yt = es.eigenvectors() * scale.asDiagonal() * (es.eigenvectors().transpose() * c.y);
    const Eigen::VectorXd u = c.b * yt;
    meat.noalias() += u * u.transpose();
  }
  return sinv * meat * sinv;
}

// The larger of two covariances direction by direction: c^1/2 max(I, c^-1/2 v c^-1/2) c^1/2 (c
// positive definite; c itself when it is not). *widest: the largest sd ratio, sqrt of the largest
// eigenvalue of c^-1/2 v c^-1/2 (at least 1).
Matrix6d DirectionwiseMax(const Matrix6d& c, const Matrix6d& v, double* widest) {
  *widest = 1.0;
  const Eigen::LLT<Matrix6d> llt(c);
  if (llt.info() != Eigen::Success) return c;
  const Matrix6d l = llt.matrixL();
  const Matrix6d m = llt.matrixL().solve(llt.matrixL().solve(v).transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (m + m.transpose()));
  const Vector6d lambda = es.eigenvalues().cwiseMax(1.0);
  *widest = std::sqrt(lambda.maxCoeff());
  const Matrix6d out = l * es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose() * l.transpose();
  return 0.5 * (out + out.transpose());
}

struct Station {
  Rigid3 robot0;  // measured base_from_wrist (the chain pose's inverse eye-to-hand)
  Eigen::Vector3d phi = Eigen::Vector3d::Zero(), rho = Eigen::Vector3d::Zero();  // correction
  Rigid3 Robot() const { return Rigid3(RotationFromVector(phi) * robot0.rotation, robot0.translation + rho); }
};

// One station's pixel normal equations in the camera-frame twist of C at one linearisation.
struct StationPixels {
  Matrix6d h;
  Vector6d g;
  Eigen::Matrix<double, Eigen::Dynamic, 6> hcx;  // camera parameters x twist (refine_intrinsics)
  Eigen::MatrixXd hcc;                           // camera parameters' own sums (refine_intrinsics)
  Eigen::VectorXd gc;
};

struct PointSystem {
  std::vector<StationPixels> px;  // the linearisation (independent of the variances)
  Eigen::MatrixXd hcc;            // camera parameters' own sums
  Eigen::VectorXd gc;
  Eigen::MatrixXd s;  // Schur complement of the global block
  Eigen::VectorXd b;
  std::vector<Eigen::LDLT<Matrix6d>> nll;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 6>> ngl;
  std::vector<Vector6d> gl;
  bool keep_clusters = false;            // fill `clusters` in the assembly (the final system)
  std::vector<ClusterFactor> clusters;  // per station, for the sandwich
  double c2_px = 0.0, c2_trans = 0.0;  // unweighted sums of squares
  Eigen::Vector3d c2_rot = Eigen::Vector3d::Zero();  // per base axis
  int num_px = 0;
  bool ok = true;
};

// The plain fixed-point iterates of the variance components (pixel, robot rotation about the three
// base axes, robot translation) since their last extrapolation. Near
// the limit the errors of all components shrink by the same factor q each step (the dominant
// eigenvalue of the iteration), so they are extrapolated together: when the last three plain
// iterates of every component that still moves (by more than 0.1 %) change by factors q in (0, 0.9),
// with last changes below 20 %, Add replaces each by Aitken's delta^2 limit s + q d / (1 - q) (d its last change).
class VarianceHistory {
 public:
  void Add(Vector5d* v) {
    s_[count_ < 3 ? count_ : 2] = *v;
    if (count_ < 3) ++count_;
    if (count_ < 3) return;
    const Vector5d d1 = s_[1] - s_[0], d2 = s_[2] - s_[1];
    s_[0] = s_[1];
    s_[1] = s_[2];
    Vector5d limit = *v;
    for (int k = 0; k < 5; ++k) {
      if (!(std::abs(d2(k)) > 1e-3 * std::abs((*v)(k)))) continue;  // settled (or fixed)
      const double q = d2(k) / d1(k);
      if (!(q > 0.0 && q < 0.9) || !(std::abs(d2(k)) < 0.2 * std::abs((*v)(k)))) return;
      limit(k) += q * d2(k) / (1.0 - q);
    }
    count_ = 0;  // the next iterates start from the extrapolation
    *v = limit;
  }

 private:
  Vector5d s_[3];
  int count_ = 0;
};

HandEyeResult RefineOnPoints(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                             const HandEyeOptions& options, const Camera& camera_in) {
  HandEyeResult result = initial;
  const bool eth = options.mount == HandEyeMount::kEyeToHand;
  const bool intr = options.refine_intrinsics;
  const int nc = intr ? camera_in.NumParams() : 0;
  const int ng = 12 + nc;
  const int n = static_cast<int>(poses.size());
  Camera cam = camera_in;
  Rigid3 x = initial.wrist_from_cam, z = initial.base_from_object;
  std::vector<Station> st(n);
  for (int i = 0; i < n; ++i) {
    st[i].robot0 = eth ? poses[i].base_from_wrist.Inverse() : poses[i].base_from_wrist;
  }

  // Variances: pixel, robot rotation about the base axes x, y, z (equal within each group of axes of
  // the rotation model), robot translation.
  const double length = LengthScale(poses);
  double s2_px = 1.0;
  Eigen::Vector3d s2_r = Eigen::Vector3d::Constant(
      options.noise.robot_rotation ? std::pow(*options.noise.robot_rotation, 2) : 1e-6);
  double s2_t = options.noise.robot_translation ? std::pow(*options.noise.robot_translation, 2)
                                                : std::pow(1e-3 * length, 2);
  const bool free_r = !options.noise.robot_rotation, free_t = !options.noise.robot_translation;
  const double floor_r = 1e-24, floor_t = 1e-24 * length * length;
  s2_r = s2_r.cwiseMax(floor_r);
  s2_t = std::max(s2_t, floor_t);

  // Camera parameters scaled so that their columns weigh like the pose columns (see the start).
  std::vector<double> pscale(nc, 1.0);

  // The points at the current estimate: the residual sums and, with_jac, each station's pixel
  // normal equations (the only pass over the points).
  auto linearise = [&](bool with_jac, PointSystem* sys) {
    sys->ok = true;
    sys->c2_px = sys->c2_trans = 0.0;
    sys->c2_rot.setZero();
    sys->num_px = 0;
    if (with_jac) {
      sys->px.resize(n);
      sys->hcc.setZero(nc, nc);
      sys->gc.setZero(nc);
    }
    Eigen::Matrix<double, 2, 3> jp;
    Eigen::Matrix<double, 2, Eigen::Dynamic> jc;
    Eigen::Vector2d px;
    for (int i = 0; i < n; ++i) {
      const Rigid3 a = st[i].Robot();  // base_from_wrist
      const Rigid3 a_chain = eth ? a.Inverse() : a;
      const Rigid3 c = (a_chain * x).Inverse() * z;  // cam_from_object
      sys->c2_rot += st[i].phi.cwiseAbs2();
      sys->c2_trans += st[i].rho.squaredNorm();
      StationPixels dummy;
      StationPixels& sp = with_jac ? sys->px[i] : dummy;
      Matrix6d& h = sp.h;
      Vector6d& gx = sp.g;
      Eigen::Matrix<double, Eigen::Dynamic, 6>& hcx = sp.hcx;
      Eigen::MatrixXd& hcc = sys->hcc;
      Eigen::VectorXd& gc = sys->gc;
      if (with_jac) {
        h.setZero();
        gx.setZero();
        hcx.setZero(nc, 6);
        sp.hcc.setZero(nc, nc);
        sp.gc.setZero(nc);
      }
      for (const PointObservation& o : poses[i].points) {
        const Eigen::Vector3d xc = c * o.object;
        if (!cam.Project(xc, &px, with_jac ? &jp : nullptr, (with_jac && intr) ? &jc : nullptr)) {
          sys->ok = false;
          return;
        }
        const Eigen::Vector2d r = px - o.image;
        sys->c2_px += r.squaredNorm();
        sys->num_px += 2;
        if (!with_jac) continue;
        Eigen::Matrix<double, 2, 6> jx;
        jx.leftCols<3>() = -jp * Skew(xc);
        jx.rightCols<3>() = jp;
        h.noalias() += jx.transpose() * jx;
        gx.noalias() += jx.transpose() * r;
        if (intr) {
          for (int k = 0; k < nc; ++k) jc.col(k) /= pscale[k];
          sp.hcc.noalias() += jc.transpose() * jc;
          hcx.noalias() += jc.transpose() * jx;
          sp.gc.noalias() += jc.transpose() * r;
        }
      }
      if (with_jac && intr) {
        hcc += sp.hcc;
        gc += sp.gc;
      }
    }
  };
  // The normal equations of the linearisation in `sys` at the current variances, and their Schur
  // complement.
  auto assemble = [&](PointSystem* sys) {
    sys->s.setZero(ng, ng);
    sys->b.setZero(ng);
    sys->nll.resize(n);
    sys->ngl.assign(n, Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(ng, 6));
    sys->gl.assign(n, Vector6d::Zero());
    if (sys->keep_clusters) sys->clusters.assign(n, ClusterFactor{});
    const double w_px = 1.0 / s2_px;
    for (int i = 0; i < n; ++i) {
      const Rigid3 a = st[i].Robot();  // base_from_wrist
      const Rigid3 a_chain = eth ? a.Inverse() : a;
      const Rigid3 m = (a_chain * x).Inverse();  // cam_from_base (eye-in-hand) / cam_from_wrist
      const Rigid3 c = m * z;                      // cam_from_object
      const Matrix6d& h = sys->px[i].h;
      const Vector6d& gx = sys->px[i].g;
      const Eigen::Matrix<double, Eigen::Dynamic, 6>& hcx = sys->px[i].hcx;
      // D_i: twist of C from (X, Z) and from the robot correction.
      Eigen::Matrix<double, 6, 12> dg = Eigen::Matrix<double, 6, 12>::Zero();
      const Eigen::Matrix3d rxt = x.rotation.transpose();
      dg.block<3, 3>(0, 0) = -rxt;
      dg.block<3, 3>(3, 3) = -rxt;
      dg.block<3, 3>(0, 6) = m.rotation;
      dg.block<3, 3>(3, 6) = Skew(c.translation) * m.rotation;
      dg.block<3, 3>(3, 9) = m.rotation;
      Matrix6d da;
      if (!eth) {
        const Eigen::Matrix3d raxt = (a.rotation * x.rotation).transpose();
        const Eigen::Vector3d cc = rxt * x.translation;
        da << -raxt, Eigen::Matrix3d::Zero(), Skew(cc) * raxt, -raxt;
      } else {
        const Eigen::Vector3d cc = rxt * (x.translation - a.translation);
        da << rxt, Eigen::Matrix3d::Zero(), -Skew(cc) * rxt, rxt;
      }
      const Eigen::Matrix<double, 12, 6> dgh = dg.transpose() * h;
      Matrix6d nll = w_px * (da.transpose() * h * da);
      // Prior information of phi (about the base axes): diag(1 / s2_r).
      const Eigen::Matrix3d prior_r = s2_r.cwiseInverse().asDiagonal();
      nll.topLeftCorner<3, 3>() += prior_r;
      nll.diagonal().tail<3>().array() += 1 / s2_t;
      sys->s.topLeftCorner<12, 12>().noalias() += w_px * dgh * dg;
      sys->b.head<12>().noalias() += w_px * (dg.transpose() * gx);
      sys->ngl[i].topRows<12>() = w_px * dgh * da;
      sys->gl[i] = w_px * (da.transpose() * gx);
      sys->gl[i].head<3>() += prior_r * st[i].phi;
      sys->gl[i].tail<3>() += st[i].rho / s2_t;
      if (intr) {
        sys->s.block(12, 0, nc, 12).noalias() += w_px * hcx.lazyProduct(dg);
        sys->ngl[i].bottomRows(nc) = w_px * hcx.lazyProduct(da);
      }
      sys->nll[i].compute(nll);
      if (sys->keep_clusters) {
        // The station's reduced gradient u_i and normal matrix S_i (its robot correction eliminated).
        if (!intr) {
          // Through the twist of C: S_i = dg^T H dg, u_i = dg^T v with H = w h - (w h da) N_ll^-1
          // (w h da)^T (positive definite: the inverse of the twist's covariance from the pixels and
          // the robot prior) and v = w g - (w h da) N_ll^-1 g_l; so b = dg^T L, y = L^-1 v (H = L L^T).
          const Matrix6d whda = w_px * (h * da);
          const Matrix6d hr = w_px * h - whda * sys->nll[i].solve(whda.transpose());
          const Vector6d v = w_px * gx - whda * sys->nll[i].solve(sys->gl[i]);
          const Eigen::LLT<Matrix6d> lh(0.5 * (hr + hr.transpose()));
          if (lh.info() == Eigen::Success) {
            ClusterFactor& cf = sys->clusters[i];
            const Matrix6d lm = lh.matrixL();
            cf.b = dg.transpose() * lm;
            cf.y = lh.matrixL().solve(v);
            continue;
          }
        }
        Eigen::MatrixXd si = Eigen::MatrixXd::Zero(ng, ng);
        Eigen::VectorXd ui = Eigen::VectorXd::Zero(ng);
        si.topLeftCorner<12, 12>() = w_px * dgh * dg;
        ui.head<12>() = w_px * (dg.transpose() * gx);
        if (intr) {
          si.block(12, 0, nc, 12) = w_px * hcx.lazyProduct(dg);
          si.block(0, 12, 12, nc) = si.block(12, 0, nc, 12).transpose();
          si.bottomRightCorner(nc, nc) = w_px * sys->px[i].hcc;
          ui.tail(nc) = w_px * sys->px[i].gc;
        }
        const Eigen::Matrix<double, 6, Eigen::Dynamic> q = sys->nll[i].solve(sys->ngl[i].transpose());
        si.noalias() -= sys->ngl[i] * q;
        ui.noalias() -= q.transpose() * sys->gl[i];
        sys->clusters[i] = FactorFromScore(0.5 * (si + si.transpose()), ui);
      }
    }
    if (intr) {
      sys->s.bottomRightCorner(nc, nc) += w_px * sys->hcc;
      sys->b.tail(nc) += w_px * sys->gc;
      sys->s.topRightCorner(12, nc) = sys->s.bottomLeftCorner(nc, 12).transpose();
    }
    // Schur complement: S = N_gg - sum N_gl N_ll^-1 N_lg, b = g_g - sum N_gl N_ll^-1 g_l.
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix<double, 6, Eigen::Dynamic> nlinv_lg = sys->nll[i].solve(sys->ngl[i].transpose());
      sys->s.noalias() -= sys->ngl[i].lazyProduct(nlinv_lg);  // small: no blocked product
      sys->b.noalias() -= nlinv_lg.transpose() * sys->gl[i];
    }
  };
  auto build = [&](bool with_jac, PointSystem* sys) {
    linearise(with_jac, sys);
    if (with_jac && sys->ok) assemble(sys);
  };
  auto cost = [&](const PointSystem& sys) {
    return sys.c2_px / s2_px + sys.c2_rot.cwiseQuotient(s2_r).sum() + sys.c2_trans / s2_t;
  };

  if (intr) {
    // Column scale of the camera parameters from a first linearisation (unit weights).
    PointSystem probe;
    Eigen::Matrix<double, 2, 3> jp;
    Eigen::Matrix<double, 2, Eigen::Dynamic> jc;
    Eigen::Vector2d px;
    Eigen::VectorXd cn = Eigen::VectorXd::Zero(nc);
    double pose_norm = 0.0;
    for (int i = 0; i < n; ++i) {
      const Rigid3 c = ((eth ? st[i].robot0.Inverse() : st[i].robot0) * x).Inverse() * z;
      for (const PointObservation& o : poses[i].points) {
        if (!cam.Project(c * o.object, &px, &jp, &jc)) continue;
        for (int k = 0; k < nc; ++k) cn(k) += jc.col(k).squaredNorm();
        pose_norm += jp.squaredNorm();
      }
    }
    for (int k = 0; k < nc; ++k)
      if (cn(k) > 0.0 && pose_norm > 0.0) pscale[k] = std::sqrt(cn(k) / pose_norm);
  }

  // Pixel variance start: the reprojection at the start with the robot as measured.
  PointSystem sys;
  build(false, &sys);
  if (!sys.ok) {
    result.status = Status::kNoConvergence;
    result.message = "refine: a target point falls behind the camera at the initial estimate";
    return result;
  }
  s2_px = std::max(sys.c2_px / std::max(sys.num_px, 1), 1e-12);

  // Redundancies of the robot prior groups, rotation per base axis and translation, from the
  // station blocks of N^-1 at the system `s` (S^-1 given): (N^-1)_ll = N_ll^-1 + N_ll^-1 N_lg S^-1
  // N_gl N_ll^-1; r_k = n_k - tr(N^-1 N_k).
  auto redundancies = [&](const PointSystem& s, const Eigen::MatrixXd& sinv, Eigen::Vector3d* red_r, double* red_t) {
    Eigen::Vector3d tr_r = Eigen::Vector3d::Zero();
    double tr_t = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix<double, 6, Eigen::Dynamic> q = s.nll[i].solve(s.ngl[i].transpose());
      const Matrix6d blk = s.nll[i].solve(Matrix6d::Identity()) + q.lazyProduct(sinv).lazyProduct(q.transpose());
      tr_r += blk.topLeftCorner<3, 3>().diagonal();
      tr_t += blk.bottomRightCorner<3, 3>().trace();
    }
    *red_r = Eigen::Vector3d::Constant(n) - tr_r.cwiseQuotient(s2_r);
    *red_t = 3.0 * n - tr_t / s2_t;
  };
  int iterations = 0;
  const int max_iter = std::max(options.max_iterations, 1);
  Eigen::LDLT<Eigen::MatrixXd> sldlt;
  // Gauss-Newton steps of the estimate and fixed-point steps of the variances from the current
  // state, until both settle, with the robot rotation variance pooled over the groups of base axes
  // of `model` (RotationAxisGroups). True when converged.
  auto iterate = [&](RotationModel model) {
    const std::vector<std::vector<int>>& groups = RotationAxisGroups(model);
    bool converged = false;
    double last_step_sd2 = 1e300;
    VarianceHistory history;
    for (int it = 0; it < max_iter; ++it) {
      ++iterations;
      if (options.progress) options.progress(it, max_iter);
      build(true, &sys);
      if (!sys.ok) break;
      const double c0 = cost(sys);
      sldlt.compute(sys.s);
      if (sldlt.info() != Eigen::Success) break;
      const Eigen::VectorXd dgv = -sldlt.solve(sys.b);
      std::vector<Vector6d> dl(n);
      for (int i = 0; i < n; ++i) dl[i] = -sys.nll[i].solve(sys.gl[i] + sys.ngl[i].transpose() * dgv);

      // Variance components from this linearisation: redundancies of the prior groups from the
      // station blocks of N^-1: (N^-1)_ll = N_ll^-1 + N_ll^-1 N_lg S^-1 N_gl N_ll^-1.
      Eigen::Vector3d red_r;
      double red_t = 0.0;
      redundancies(sys, sldlt.solve(Eigen::MatrixXd::Identity(ng, ng)), &red_r, &red_t);
      const double num_params = ng + 6.0 * n;
      const double red_px = sys.num_px - (num_params - (3.0 * n - red_r.sum()) - (3.0 * n - red_t));

      // Step with halving until the cost at the current variances decreases.
      const Rigid3 x0 = x, z0 = z;
      const std::vector<Station> st0 = st;
      const std::vector<double> p0 = cam.params();
      double step = 1.0;
      bool accepted = false;
      PointSystem trial;
      for (int h = 0; h < 8; ++h) {
        x = x0;
        z = z0;
        st = st0;
        LeftUpdate(step * dgv.segment<3>(0), step * dgv.segment<3>(3), &x);
        LeftUpdate(step * dgv.segment<3>(6), step * dgv.segment<3>(9), &z);
        for (int k = 0; k < nc; ++k) cam.mutable_params()[k] = p0[k] + step * dgv(12 + k) / pscale[k];
        for (int i = 0; i < n; ++i) {
          st[i].phi = VectorFromRotation(RotationFromVector(step * dl[i].head<3>()) * RotationFromVector(st[i].phi));
          st[i].rho += step * dl[i].tail<3>();
        }
        build(false, &trial);
        if (trial.ok && cost(trial) <= c0 * (1.0 + 1e-12)) {
          accepted = true;
          break;
        }
        step *= 0.5;
      }
      if (!accepted) {
        x = x0;
        z = z0;
        st = st0;
        std::copy(p0.begin(), p0.end(), cam.mutable_params().begin());
      }
      const double step_sd2 = -dgv.dot(sys.b);  // reduced quadratic form of the global step
      const PointSystem& now = accepted ? trial : sys;
      // Group estimates |e_k|^2 / r_k: pixels, robot rotation (pooled over each group of axes),
      // robot translation.
      Vector5d cur, next, floors;
      cur << s2_px, s2_r, s2_t;
      floors << 1e-12, floor_r, floor_r, floor_r, floor_t;
      next = cur;
      if (red_px > 1e-9) next(0) = now.c2_px / red_px;
      if (free_r) {
        for (const std::vector<int>& g : groups) {
          double c2 = 0.0, red = 0.0;
          for (int k : g) {
            c2 += now.c2_rot(k);
            red += red_r(k);
          }
          if (red > 1e-9)
            for (int k : g) next(1 + k) = c2 / red;
        }
      }
      if (free_t && red_t > 1e-9) next(4) = now.c2_trans / red_t;
      next = next.cwiseMax(floors);
      history.Add(&next);
      next = next.cwiseMax(floors);
      const double max_change = ((next - cur).cwiseAbs().cwiseQuotient(cur)).maxCoeff();
      s2_px = next(0);
      s2_r = next.segment<3>(1);
      s2_t = next(4);
      const bool rounding = dgv.head<3>().norm() + dgv.segment<3>(6).norm() < 1e-13 &&
                            dgv.segment<3>(3).norm() + dgv.segment<3>(9).norm() < 1e-13 * length;
      last_step_sd2 = rounding ? 0.0 : step_sd2;
      if ((step_sd2 < 1e-6 && max_change < 1e-3) || rounding) {
        converged = true;
        break;
      }
      if (!accepted && max_change < 1e-4) break;
    }
    return converged || last_step_sd2 < 1e-4;  // 0.01 sd: the estimate has settled
  };
  // REML log-likelihood of the model at the state in `sys` (assembled, S factored in sldlt):
  // -1/2 (log det Sigma + log det N + r^T Sigma^-1 r) over the pixels and the robot priors (the
  // pseudo-observations delta_i = 0), N the full normal matrix (log det N = sum_i log det N_ll,i +
  // log det S). The camera columns' scaling shifts it by a constant.
  auto reml = [&](const PointSystem& s) {
    double ld = s.num_px * std::log(s2_px) + n * (s2_r.array().log().sum() + 3.0 * std::log(s2_t));
    for (int i = 0; i < n; ++i) ld += s.nll[i].vectorD().array().log().sum();
    ld += sldlt.vectorD().array().log().sum();
    return -0.5 * (ld + cost(s));
  };
  // The robot rotation model: isotropic; then, when the rotation variance is estimated, the models
  // with more components in turn, each from the previous solution, a model kept when its REML
  // exceeds the previous one's by more than its extra components (Akaike's criterion; robot
  // rotation errors anisotropic in the base frame, e.g. a deflection under gravity about the
  // horizontal axes). A model named in the options is fitted after the isotropic start and kept.
  bool converged = iterate(RotationModel::kIsotropic);
  bool final_built = false;  // sys and sldlt hold the final state's system
  RotationModel model = RotationModel::kIsotropic;
  const HandEyeRobotRotationModel wanted = options.robot_rotation_model;
  std::ostringstream selection;  // REML gains of the models tried, for the message
  selection.precision(3);
  if (free_r && converged && wanted != HandEyeRobotRotationModel::kIsotropic) {
    // Also the final system when the state stays (the covariance's, with the stations' factors).
    auto reml_now = [&]() {
      sys.keep_clusters = options.compute_covariance;
      build(true, &sys);
      sys.keep_clusters = false;
      final_built = sys.ok;
      if (!sys.ok) return -std::numeric_limits<double>::infinity();
      sldlt.compute(sys.s);
      return sldlt.info() == Eigen::Success ? reml(sys) : -std::numeric_limits<double>::infinity();
    };
    double ll = reml_now();
    std::vector<RotationModel> tries;
    if (wanted == HandEyeRobotRotationModel::kVerticalSeparate) tries = {RotationModel::kVertical};
    if (wanted == HandEyeRobotRotationModel::kSelect && std::isfinite(ll)) {
      // Screen (a score test at the isotropic solution, so that isotropic data cost no second fit):
      // with theta the pooled variance, d = |e_z|^2 / theta - r_z (the vertical group's excess; the
      // horizontal one's is -d) and Var(|e_g|^2 / theta) ~ 2 r_g, T = d^2 (1 / r_xy + 1 / r_z) / 2
      // is about chi-square(1) when the errors are isotropic. The vertical model is fitted when
      // T > 1: its likelihood-ratio statistic 2 (l_v - l_i), about T, must exceed 2 to be kept.
      Eigen::Vector3d red_r;
      double red_t = 0.0;
      redundancies(sys, sldlt.solve(Eigen::MatrixXd::Identity(ng, ng)), &red_r, &red_t);
      const double r_xy = red_r(0) + red_r(1), r_z = red_r(2);
      const double d = sys.c2_rot(2) / s2_r(2) - r_z;
      const double score = r_xy > 0.5 && r_z > 0.5 ? 0.5 * d * d * (1.0 / r_xy + 1.0 / r_z) : 0.0;
      if (score > 1.0) tries = {RotationModel::kVertical};
    }
    if (wanted == HandEyeRobotRotationModel::kPerBaseAxis) tries = {RotationModel::kPerAxis};
    for (RotationModel m : tries) {
      const Rigid3 x0 = x, z0 = z;
      const std::vector<Station> st0 = st;
      const std::vector<double> p0 = cam.params();
      const double s2_px0 = s2_px, s2_t0 = s2_t;
      const Eigen::Vector3d s2_r0 = s2_r;
      final_built = false;
      const bool conv = iterate(m);
      const double ll_m = conv ? reml_now() : -std::numeric_limits<double>::infinity();
      if (KeepRotationModel(wanted, model, m, conv, ll, ll_m, &selection)) {
        model = m;
        ll = ll_m;
      } else {
        final_built = false;
        x = x0;
        z = z0;
        st = st0;
        std::copy(p0.begin(), p0.end(), cam.mutable_params().begin());
        s2_px = s2_px0;
        s2_r = s2_r0;
        s2_t = s2_t0;
      }
    }
  }
  // Final system at the solution for the covariance (and the stations' factors of the sandwich).
  if (!final_built) {
    sys.keep_clusters = options.compute_covariance;
    build(true, &sys);
    sys.keep_clusters = false;
    if (sys.ok) sldlt.compute(sys.s);
  }
  result.wrist_from_cam = x;
  result.base_from_object = z;
  result.iterations = iterations;
  result.refined_on_points = true;
  if (intr) result.camera = cam;
  double widened = 1.0;  // largest sd ratio of the reported covariance to the model's
  if (options.compute_covariance && sys.ok && sldlt.info() == Eigen::Success) {
    const Eigen::MatrixXd sinv = sldlt.solve(Eigen::MatrixXd::Identity(ng, ng));
    result.covariance = sinv.topLeftCorner<6, 6>();
    // Error of the estimated variances: to second order E[e^T C_hat^-1 e] = 6 + 1/2 sum_k
    // Var(theta_k) d^2 f / dtheta_k^2 with f(theta) = tr(C_X M_X(theta)), M_X = C_X^-1 from the
    // system re-weighted with theta (the pose path's expression; the groups are disjoint residual
    // sets, so their estimates are taken as independent, Var(theta_k) = 2 theta_k^2 / r_k with r_k
    // the group's redundancy). d^2 f by central differences of the re-weighted system.
    // One component per group of rotation axes of the model (its axes moved together).
    Eigen::Vector3d red_r;
    double red_t = 0.0;
    redundancies(sys, sinv, &red_r, &red_t);
    const double red_px = sys.num_px - (ng + 6.0 * n - (3.0 * n - red_r.sum()) - (3.0 * n - red_t));
    const Matrix6d c_x = result.covariance;
    auto f = [&]() {
      PointSystem w = sys;  // the same linearisation, re-weighted
      assemble(&w);
      const Eigen::LDLT<Eigen::MatrixXd> l(w.s);
      if (!w.ok || l.info() != Eigen::Success) return std::nan("");
      const Matrix6d cw = l.solve(Eigen::MatrixXd::Identity(ng, ng)).topLeftCorner<6, 6>();
      return (c_x * cw.inverse()).trace();
    };
    double extra = 0.0;
    // d^2 f along the variances `dir` (relative steps) at the component of variance s0 and
    // redundancy red.
    auto add = [&](bool is_free, double red, double s0, const Vector5d& dir) {
      if (!is_free || !(red > 1.0)) return;
      Vector5d v0;
      v0 << s2_px, s2_r, s2_t;
      auto set = [&](const Vector5d& v) {
        s2_px = v(0);
        s2_r = v.segment<3>(1);
        s2_t = v(4);
      };
      const double h = 0.05;
      set(v0 + h * v0.cwiseProduct(dir));
      const double fp = f();
      set(v0 - h * v0.cwiseProduct(dir));
      const double fm = f();
      set(v0);
      const double d2 = (fp - 2.0 * 6.0 + fm) / (h * h * s0 * s0);
      if (std::isfinite(d2)) extra += 0.5 * (2.0 * s0 * s0 / red) * d2;
    };
    auto unit = [](int k) {
      Vector5d u = Vector5d::Zero();
      u(k) = 1.0;
      return u;
    };
    add(true, red_px, s2_px, unit(0));
    for (const std::vector<int>& g : RotationAxisGroups(model)) {
      double red = 0.0;
      Vector5d dir = Vector5d::Zero();
      for (int k : g) {
        red += red_r(k);
        dir(1 + k) = 1.0;
      }
      add(free_r, red, s2_r(g.front()), dir);
    }
    add(free_t, red_t, s2_t, unit(4));
    result.covariance *= 1.0 + std::max(extra, 0.0) / 6.0;
    result.model_covariance = result.covariance;
    if (static_cast<int>(sys.clusters.size()) == n) {
      result.robust_covariance = ClusterRobustCovariance(sinv, sys.clusters).topLeftCorner<6, 6>();
      result.has_robust_covariance = result.robust_covariance.allFinite();
      if (result.has_robust_covariance)
        result.covariance = DirectionwiseMax(result.model_covariance, result.robust_covariance, &widened);
    }
    FillSd(&result);
  }
  const int num_points = sys.num_px / 2;
  result.rms_px = std::sqrt(sys.c2_px / std::max(1, num_points));
  // Residuals: pixels and the 6n prior rows; parameters: ng + 6n.
  const double dof = sys.num_px - static_cast<double>(ng);
  result.variance_factor = dof > 0 ? cost(sys) / dof : 0.0;
  HandEyeNoiseEstimate& ne = result.noise;
  ne.estimated = true;
  ne.pixel = std::sqrt(s2_px);
  ne.robot_rotation = std::sqrt(s2_r.mean());
  if (model != RotationModel::kIsotropic) ne.robot_rotation_base_axes = s2_r.cwiseSqrt();
  ne.robot_translation = std::sqrt(s2_t);
  ne.translation = ne.robot_translation;
  result.status = converged ? Status::kOk : Status::kNoConvergence;
  std::ostringstream msg;
  msg.precision(4);
  msg << "refine on " << num_points << " target points of " << n << " poses, robot poses as nuisances"
      << " (estimated: pixel " << *ne.pixel << " px, robot ";
  if (model != RotationModel::kIsotropic) {
    const Eigen::Vector3d d = ne.robot_rotation_base_axes->unaryExpr([](double v) { return DegFromRad(v); });
    msg << d.x() << " / " << d.y() << " / " << d.z() << " deg about the base x / y / z";
  } else {
    msg << DegFromRad(ne.robot_rotation) << " deg";
  }
  msg << ", " << ne.robot_translation << "): " << (converged ? "converged" : "no convergence") << " in " << iterations
      << " iterations; RMS " << *result.rms_px << " px";
  if (selection.tellp() > 0) msg << "; robot rotation model " << ModelName(model) << " (REML gain over the previous: " << selection.str() << ")";
  if (widened > 1.05)
    msg << "; the stations disagree more than the noise model says: sd widened up to " << widened
        << "x (per-station sandwich)";
  result.message = msg.str();
  return result;
}

}  // namespace

namespace handeye_internal {

HandEyeResult RefineHandEyeChain(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                                 const HandEyeOptions& options, const Camera* camera) {
  HandEyeResult result = initial;
  result.method = HandEyeMethod::kRefine;
  result.has_covariance = false;
  if (!CheckPoses(poses, &result)) return result;
  bool all_points = camera != nullptr && options.use_points;
  for (const HandEyePose& p : poses)
    if (p.points.empty()) all_points = false;
  // The points refinement starts from the pose refinement (robust to a poor linear start).
  HandEyeResult on_poses = RefineOnPoses(poses, initial, options);
  if (!all_points) return on_poses;
  HandEyeResult start = initial;
  if (on_poses.status == Status::kOk) {
    start.wrist_from_cam = on_poses.wrist_from_cam;
    start.base_from_object = on_poses.base_from_object;
  }
  return RefineOnPoints(poses, start, options, *camera);
}

}  // namespace handeye_internal

}  // namespace eyeinhand
