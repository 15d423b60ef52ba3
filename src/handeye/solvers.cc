// Linear hand-eye solvers: Tsai-Lenz as in RR-0994 §4.2, the pure-translation remark of §4.2,
// Park-Martin, Daniilidis, Shah. See handeye.h for the equations.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/util/error.h"
#include "handeye_internal.h"

namespace eyeinhand {

using handeye_internal::Pair;
using handeye_internal::PairSet;

std::string_view HandEyeMethodName(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kTsai: return "tsai";
    case HandEyeMethod::kTranslations: return "translations";
    case HandEyeMethod::kParkMartin: return "park";
    case HandEyeMethod::kDaniilidis: return "daniilidis";
    case HandEyeMethod::kShah: return "shah";
    case HandEyeMethod::kRefine: return "refine";
  }
  return "refine";
}

std::optional<HandEyeMethod> HandEyeMethodFromName(std::string_view name) {
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kTranslations, HandEyeMethod::kParkMartin,
                          HandEyeMethod::kDaniilidis, HandEyeMethod::kShah, HandEyeMethod::kRefine})
    if (HandEyeMethodName(m) == name) return m;
  return std::nullopt;
}

std::string_view HandEyeMountName(HandEyeMount mount) {
  return mount == HandEyeMount::kEyeToHand ? "eye-to-hand" : "eye-in-hand";
}

std::optional<HandEyeMount> HandEyeMountFromName(std::string_view name) {
  if (name == "eye-in-hand") return HandEyeMount::kEyeInHand;
  if (name == "eye-to-hand") return HandEyeMount::kEyeToHand;
  return std::nullopt;
}

std::string_view HandEyeRobotRotationModelName(HandEyeRobotRotationModel model) {
  switch (model) {
    case HandEyeRobotRotationModel::kSelect: return "select";
    case HandEyeRobotRotationModel::kIsotropic: return "isotropic";
    case HandEyeRobotRotationModel::kVerticalSeparate: return "vertical";
    case HandEyeRobotRotationModel::kPerBaseAxis: return "per-axis";
  }
  return "select";
}

std::optional<HandEyeRobotRotationModel> HandEyeRobotRotationModelFromName(std::string_view name) {
  for (HandEyeRobotRotationModel m : {HandEyeRobotRotationModel::kSelect, HandEyeRobotRotationModel::kIsotropic,
                                      HandEyeRobotRotationModel::kVerticalSeparate,
                                      HandEyeRobotRotationModel::kPerBaseAxis})
    if (HandEyeRobotRotationModelName(m) == name) return m;
  return std::nullopt;
}

std::vector<HandEyePose> ChainFormPoses(std::span<const HandEyePose> poses, HandEyeMount mount) {
  std::vector<HandEyePose> out(poses.begin(), poses.end());
  if (mount == HandEyeMount::kEyeToHand)
    for (HandEyePose& p : out) p.base_from_wrist = p.base_from_wrist.Inverse();
  return out;
}

bool HandEyeOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(min_pair_rotation >= 0.0 && min_pair_rotation < kPi / 2.0))
    return fail("min_pair_rotation must be in [0, pi/2) radians");
  if (!(min_condition >= 0.0 && min_condition < 1.0)) return fail("min_condition must be in [0, 1)");
  for (const std::optional<double>& s : {noise.robot_rotation, noise.robot_translation, noise.camera_rotation,
                                         noise.target_rotation, noise.camera_translation})
    if (s && (!(*s >= 0.0) || !std::isfinite(*s))) return fail("noise standard deviations must be finite and >= 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(outlier_threshold > 0.0)) return fail("outlier_threshold must be > 0");
  return true;
}

// ---- representations -------------------------------------------------------------------------------

Eigen::Vector3d HalfSineVectorFromRotation(const Eigen::Matrix3d& rotation) {
  const AxisAngle aa = AxisAngleFromRotation(rotation);
  return 2.0 * std::sin(aa.angle / 2.0) * aa.axis;
}

Eigen::Matrix3d RotationFromHalfSineVector(const Eigen::Vector3d& p) {
  // Tsai-Lenz: R = (1 - |P|^2/2) I + (P P^T + sqrt(4 - |P|^2) As(P)) / 2.
  const double n2 = std::min(p.squaredNorm(), 4.0);
  return (1.0 - n2 / 2.0) * Eigen::Matrix3d::Identity() +
         0.5 * (p * p.transpose() + std::sqrt(4.0 - n2) * Skew(p));
}

Eigen::Vector3d HalfTangentVectorFromRotation(const Eigen::Matrix3d& rotation) {
  const AxisAngle aa = AxisAngleFromRotation(rotation);
  return 2.0 * std::tan(aa.angle / 2.0) * aa.axis;
}

Eigen::Matrix3d RotationFromHalfTangentVector(const Eigen::Vector3d& p_prime) {
  // q = (1, P'/2) normalised.
  const Eigen::Vector3d y = p_prime / 2.0;
  Eigen::Quaterniond q(1.0, y.x(), y.y(), y.z());
  q.normalize();
  return q.toRotationMatrix();
}

std::vector<RelativeMotion> RelativeMotions(std::span<const HandEyePose> poses) {
  std::vector<RelativeMotion> out;
  const int n = static_cast<int>(poses.size());
  for (int i = 0; i < n; ++i) {
    if (!poses[i].cam_from_object) continue;
    const Rigid3 cam_i_inv = poses[i].cam_from_object->Inverse();
    for (int j = i + 1; j < n; ++j) {
      if (!poses[j].cam_from_object) continue;
      RelativeMotion m;
      m.i = i;
      m.j = j;
      // RR-0994 eq. (4.4).
      m.wrist_j_from_wrist_i = poses[j].base_from_wrist.Inverse() * poses[i].base_from_wrist;
      m.cam_j_from_cam_i = *poses[j].cam_from_object * cam_i_inv;
      out.push_back(m);
    }
  }
  return out;
}

Rigid3 MeanRigid(std::span<const Rigid3> transforms) {
  EYEINHAND_CHECK(!transforms.empty(), "MeanRigid needs at least one transform");
  Eigen::Matrix3d sum_r = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  for (const Rigid3& t : transforms) {
    sum_r += t.rotation;
    sum_t += t.translation;
  }
  return {ProjectToSO3(sum_r), sum_t / static_cast<double>(transforms.size())};
}

namespace handeye_internal {

const Rigid3& CamFromObject(const HandEyePose& pose) { return *pose.cam_from_object; }

bool TranslationWithinLimit(const Eigen::Vector3d& t) {
  return t.allFinite() && t.cwiseAbs().maxCoeff() <= kMaxHandEyeTranslation;
}

std::string TranslationLimitMessage(const std::string& what, const Eigen::Vector3d& t) {
  char text[96];
  std::snprintf(text, sizeof text, " translation of %g is beyond the limit of %g length units", t.cwiseAbs().maxCoeff(),
                kMaxHandEyeTranslation);
  return what + text + " (kMaxHandEyeTranslation)";
}

std::string TranslationProblem(std::span<const HandEyePose> poses) {
  for (size_t i = 0; i < poses.size(); ++i) {
    const HandEyePose& p = poses[i];
    const std::string label = "pose " + (p.name.empty() ? "#" + std::to_string(i) : "'" + p.name + "'");
    if (!TranslationWithinLimit(p.base_from_wrist.translation))
      return TranslationLimitMessage(label + ": a base_from_wrist", p.base_from_wrist.translation);
    if (p.cam_from_object && !TranslationWithinLimit(p.cam_from_object->translation))
      return TranslationLimitMessage(label + ": a cam_from_object", p.cam_from_object->translation);
  }
  return "";
}

bool CheckPoses(std::span<const HandEyePose> poses, HandEyeResult* result) {
  result->num_poses = static_cast<int>(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    const HandEyePose& p = poses[i];
    const std::string label = p.name.empty() ? "#" + std::to_string(i) : "'" + p.name + "'";
    if (!p.cam_from_object) {
      result->status = Status::kInvalidInput;
      result->message = "pose " + label + " has no cam_from_object (estimate it from its points first)";
      return false;
    }
    if (!IsRigid(p.base_from_wrist.rotation, 1e-6) || !p.base_from_wrist.translation.allFinite() ||
        !IsRigid(p.cam_from_object->rotation, 1e-6) || !p.cam_from_object->translation.allFinite()) {
      result->status = Status::kInvalidInput;
      result->message = "pose " + label + " is not a rigid transform (rotation not orthonormal or not finite)";
      return false;
    }
  }
  if (const std::string why = TranslationProblem(poses); !why.empty()) {
    result->status = Status::kInvalidInput;
    result->message = why;
    return false;
  }
  if (poses.size() < 3) {
    result->status = Status::kDegenerate;
    result->message = "hand-eye calibration needs at least 3 poses, got " + std::to_string(poses.size()) +
                      ": add poses with wrist rotations of 10-90 degrees about at least two "
                      "non-parallel axes";
    return false;
  }
  return true;
}

namespace {

void AddPair(std::span<const HandEyePose> poses, int i, int j, double min_angle, PairSet* set,
             std::vector<Pair>* candidates) {
  Pair p;
  p.motion.i = i;
  p.motion.j = j;
  // RR-0994 eq. (4.4).
  p.motion.wrist_j_from_wrist_i = poses[j].base_from_wrist.Inverse() * poses[i].base_from_wrist;
  p.motion.cam_j_from_cam_i = *poses[j].cam_from_object * poses[i].cam_from_object->Inverse();
  p.angle_a = AngleBetween(Eigen::Matrix3d::Identity(), p.motion.wrist_j_from_wrist_i.rotation);
  p.angle_b = AngleBetween(Eigen::Matrix3d::Identity(), p.motion.cam_j_from_cam_i.rotation);
  set->max_angle_deg = std::max(set->max_angle_deg, DegFromRad(p.angle_a));
  ++set->num_considered;
  if (p.angle_a >= min_angle && p.angle_b >= min_angle)
    (candidates ? candidates : &set->rotating)->push_back(p);
  else if (p.angle_a < min_angle && p.angle_b < min_angle)
    set->translating.push_back(p);
}

}  // namespace

PairSet MakePairs(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  PairSet set;
  const double min_angle = options.min_pair_rotation;
  const int n = static_cast<int>(poses.size());
  if (n <= kAllPairsUpTo) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) AddPair(poses, i, j, min_angle, &set, nullptr);
    return set;
  }
  // Each pose against a fixed set of partner offsets (near and far in the sequence); of the rotating
  // candidates the kKeep with the largest robot rotation (capped at 150 degrees, where the axis of
  // a half turn is still sharp) are kept: O(n) pairs, each pose in at least kKeep of them.
  constexpr int kKeep = 3;
  const int offsets[] = {1, 2, 3, n / 7, n / 5, n / 3, n / 2 - 1, n / 2};
  std::vector<Pair> candidates;
  set.rotating.reserve(static_cast<size_t>(kKeep) * n);
  for (int i = 0; i < n; ++i) {
    candidates.clear();
    int last = 0;
    for (int o : offsets) {
      if (o <= last) continue;  // offsets are increasing; duplicates for small n skipped
      last = o;
      AddPair(poses, i, (i + o) % n, min_angle, &set, &candidates);
    }
    auto score = [](const Pair& p) { return std::min(p.angle_a, RadFromDeg(150.0)); };
    const size_t keep = std::min<size_t>(kKeep, candidates.size());
    std::partial_sort(candidates.begin(), candidates.begin() + keep, candidates.end(),
                      [&](const Pair& a, const Pair& b) { return score(a) > score(b); });
    set.rotating.insert(set.rotating.end(), candidates.begin(), candidates.begin() + keep);
  }
  return set;
}

bool CheckRotationMotion(const PairSet& pairs, const HandEyeOptions& options, HandEyeResult* result) {
  result->num_pairs_used = static_cast<int>(pairs.rotating.size());
  result->num_pairs_dropped = pairs.num_considered - result->num_pairs_used;
  std::ostringstream msg;
  if (pairs.rotating.empty()) {
    result->status = Status::kDegenerate;
    result->rotation_condition = 0.0;
    msg.precision(3);
    msg << "no pair of poses rotates by more than " << DegFromRad(options.min_pair_rotation)
        << " degrees (largest relative wrist rotation " << pairs.max_angle_deg
        << " degrees; rotation condition 0): add poses with wrist rotations of 10-90 degrees about at "
           "least two non-parallel axes";
    result->message = msg.str();
    return false;
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Pair& p : pairs.rotating) {
    const Eigen::Vector3d pa = HalfSineVectorFromRotation(p.motion.wrist_j_from_wrist_i.rotation);
    m += pa * pa.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  const double cond = l(2) > 0.0 ? std::sqrt(std::max(l(1), 0.0) / l(2)) : 0.0;
  result->rotation_condition = cond;
  if (cond < options.min_condition) {
    const Eigen::Vector3d axis = es.eigenvectors().col(2);
    result->status = Status::kDegenerate;
    msg.precision(3);
    msg << "the relative wrist rotations are all about (nearly) the same axis (" << axis.x() << ", "
        << axis.y() << ", " << axis.z() << ") in the wrist frame (rotation condition " << cond << " < "
        << options.min_condition
        << "): add poses rotated by 10-90 degrees about an axis perpendicular to it";
    result->message = msg.str();
    return false;
  }
  return true;
}

namespace {

// Records the translation condition; false (kDegenerate, "`what` (translation condition c): add
// poses ...") unless the translation is `determined`.
bool TranslationDetermined(bool determined, double cond, const char* what, HandEyeResult* result) {
  result->translation_condition = cond;
  if (determined) return true;
  std::ostringstream msg;
  msg.precision(3);
  msg << what << " (translation condition " << cond
      << "): add poses with wrist rotations about at least two non-parallel axes";
  result->status = Status::kDegenerate;
  result->message = msg.str();
  return false;
}

}  // namespace

bool SolveTranslation(std::span<const Pair> pairs, const Eigen::Matrix3d& rotation_x,
                      const HandEyeOptions& options, HandEyeResult* result) {
  // RR-0994 eq. (4.8): (R_A - I) T_X = R_X T_B - T_A, least squares over the pairs.
  Eigen::Matrix3d n = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Pair& p : pairs) {
    const Eigen::Matrix3d c = p.motion.wrist_j_from_wrist_i.rotation - Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d =
        rotation_x * p.motion.cam_j_from_cam_i.translation - p.motion.wrist_j_from_wrist_i.translation;
    n += c.transpose() * c;
    b += c.transpose() * d;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(n);
  const Eigen::Vector3d l = es.eigenvalues();
  const double cond = l(2) > 0.0 ? std::sqrt(std::max(l(0), 0.0) / l(2)) : 0.0;
  if (!TranslationDetermined(!(cond < options.min_condition * options.min_condition) && l(2) > 0.0,
                             cond, "the translation (4.8) is not determined", result))
    return false;
  result->wrist_from_cam.translation = n.ldlt().solve(b);
  return true;
}

void ShahSums::Add(const HandEyePose& p, double sign) {
  // R_A R_X = R_Z R_B' with B' = cam_from_object^-1:  vec(R_X) = (R_B (x) R_A^T) vec(R_Z), vec by
  // columns. K = sum R_B (x) R_A^T has vec(R_X)/|.| and vec(R_Z)/|.| as its top singular pair.
  const Eigen::Matrix3d& rb = p.cam_from_object->rotation;
  const Eigen::Matrix3d rat = p.base_from_wrist.rotation.transpose();
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) k.block<3, 3>(3 * a, 3 * c) += (sign * rb(a, c)) * rat;
  // Translation sums of R_A T_X + T_A = R_Z T_B' + T_Z (T_B' = -R_B^T T_B), see SolveShahSums.
  const Eigen::Vector3d t = -(rb.transpose() * p.cam_from_object->translation);
  const Eigen::Vector3d& ta = p.base_from_wrist.translation;
  num_poses += sign > 0.0 ? 1 : -1;
  sum_ra += sign * p.base_from_wrist.rotation;
  for (int b = 0; b < 3; ++b)
    for (int c = 0; c < 3; ++c) g.col(b + 3 * c) += (sign * t(c)) * rat.col(b);
  sum_rat_ta += sign * (rat * ta);
  sum_t += sign * t;
  sum_ta += sign * ta;
}

void ShahRotations(const ShahSums& sums, Eigen::Matrix3d* rotation_x, Eigen::Matrix3d* rotation_z) {
  // Top singular pair from the symmetric eigenproblem of K K^T (u), then v = K^T u / |K^T u|.
  const Eigen::Matrix<double, 9, 9> kkt = sums.k * sums.k.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(kkt);
  const Eigen::Matrix<double, 9, 1> u = es.eigenvectors().col(8);
  Eigen::Matrix<double, 9, 1> v = sums.k.transpose() * u;
  v /= std::max(v.norm(), 1e-300);
  Eigen::Matrix3d mx = Eigen::Map<const Eigen::Matrix3d>(u.data());
  Eigen::Matrix3d mz = Eigen::Map<const Eigen::Matrix3d>(v.data());
  if (mx.determinant() < 0.0) {
    mx = -mx;
    mz = -mz;
  }
  *rotation_x = ProjectToSO3(mx);
  *rotation_z = ProjectToSO3(mz);
}

void ShahRotations(std::span<const HandEyePose> poses, Eigen::Matrix3d* rotation_x,
                   Eigen::Matrix3d* rotation_z) {
  ShahSums sums;
  for (const HandEyePose& p : poses) sums.Add(p, 1.0);
  ShahRotations(sums, rotation_x, rotation_z);
}

bool SolveShahSums(const ShahSums& sums, const HandEyeOptions& options, HandEyeResult* result) {
  Eigen::Matrix3d rx, rz;
  ShahRotations(sums, &rx, &rz);
  // R_A T_X + T_A = R_Z T_B' + T_Z: least squares in (T_X, T_Z) with rows c = [R_A, -I],
  // d = R_Z T_B' - T_A: N = sum c^T c, b = sum c^T d, both from the sums.
  const double n_poses = static_cast<double>(sums.num_poses);
  Matrix6d n;
  n << n_poses * Eigen::Matrix3d::Identity(), -sums.sum_ra.transpose(), -sums.sum_ra,
      n_poses * Eigen::Matrix3d::Identity();
  Eigen::Vector3d rat_rz_t = -sums.sum_rat_ta;
  for (int b = 0; b < 3; ++b)
    for (int c = 0; c < 3; ++c) rat_rz_t += rz(b, c) * sums.g.col(b + 3 * c);
  Vector6d rhs;
  rhs << rat_rz_t, sums.sum_ta - rz * sums.sum_t;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(n);
  const double cond = es.eigenvalues()(5) > 0.0
                          ? std::sqrt(std::max(es.eigenvalues()(0), 0.0) / es.eigenvalues()(5))
                          : 0.0;
  if (!TranslationDetermined(!(cond < options.min_condition * options.min_condition), cond,
                             "shah: the translations are not determined", result))
    return false;
  const Vector6d t = n.ldlt().solve(rhs);
  result->wrist_from_cam = Rigid3(rx, t.head<3>());
  result->base_from_object = Rigid3(rz, t.tail<3>());
  return true;
}

bool NearHalfTurn(double angle) { return angle > RadFromDeg(145.0); }

bool AnyNearHalfTurn(std::span<const Pair> pairs) {
  for (const Pair& p : pairs)
    if (NearHalfTurn(p.angle_a) || NearHalfTurn(p.angle_b)) return true;
  return false;
}

Eigen::Quaterniond CanonicalQuaternion(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

void FinishLinear(std::span<const HandEyePose> poses, HandEyeResult* result) {
  std::vector<Rigid3> chain;
  chain.reserve(poses.size());
  for (const HandEyePose& p : poses)
    chain.push_back(p.base_from_wrist * result->wrist_from_cam * *p.cam_from_object);
  result->base_from_object = MeanRigid(chain);
  result->status = Status::kOk;
  std::ostringstream msg;
  msg << HandEyeMethodName(result->method) << ": " << result->num_pairs_used << " pose pairs used, "
      << result->num_pairs_dropped << " dropped (rotation below the threshold)";
  result->message = msg.str();
}

using namespace handeye_internal;

namespace {

// Quaternions of A and B of a pair with consistent signs: both with w >= 0, or, when `reference`
// is given (an estimate of R_X), B's chosen so that R_ref B R_ref^T is on the same side as A.
void AlignedQuaternions(const Pair& p, const Eigen::Quaterniond* reference, Eigen::Quaterniond* qa,
                        Eigen::Quaterniond* qb) {
  *qa = CanonicalQuaternion(p.motion.wrist_j_from_wrist_i.rotation);
  *qb = CanonicalQuaternion(p.motion.cam_j_from_cam_i.rotation);
  if (reference) {
    const Eigen::Quaterniond qb_in_a = *reference * *qb * reference->conjugate();
    if (qb_in_a.coeffs().dot(qa->coeffs()) < 0.0) qb->coeffs() = -qb->coeffs();
  }
}

bool StartLinear(std::span<const HandEyePose> poses, const HandEyeOptions& options, HandEyeMethod method,
                 HandEyeResult* result, PairSet* pairs) {
  result->method = method;
  std::string why;
  if (!options.IsValid(&why)) {
    result->status = Status::kInvalidInput;
    result->message = "options: " + why;
    return false;
  }
  if (!CheckPoses(poses, result)) return false;
  *pairs = MakePairs(poses, options);
  return method == HandEyeMethod::kTranslations || CheckRotationMotion(*pairs, options, result);
}

// The sign-free Shah rotation when some pair is near a half turn (sign alignment), else nullopt.
std::optional<Eigen::Matrix3d> HalfTurnReference(std::span<const HandEyePose> poses, const PairSet& pairs) {
  if (!AnyNearHalfTurn(pairs.rotating)) return std::nullopt;
  Eigen::Matrix3d rx, rz;
  ShahRotations(poses, &rx, &rz);
  return rx;
}

// RR-0994 (4.9) solved for y = tan(t/2) U of X' = X R_ref^T (R_ref = I without reference).
Eigen::Matrix3d TsaiRotation(std::span<const Pair> pairs, const Eigen::Matrix3d* reference, double* y_norm) {
  Eigen::Quaterniond qref = Eigen::Quaterniond::Identity();
  if (reference) qref = Eigen::Quaterniond(*reference).normalized();
  Eigen::Matrix3d n = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Pair& p : pairs) {
    Eigen::Quaterniond qa, qb;
    AlignedQuaternions(p, reference ? &qref : nullptr, &qa, &qb);
    if (reference) qb = qref * qb * qref.conjugate();  // B' = R_ref B R_ref^T
    const Eigen::Vector3d pa = 2.0 * qa.vec();          // P = 2 sin(t/2) U (sign-aligned)
    const Eigen::Vector3d pb = 2.0 * qb.vec();
    const Eigen::Matrix3d s = Skew(pa + pb);
    n += s.transpose() * s;
    b += s.transpose() * (pb - pa);
  }
  const Eigen::Vector3d y = n.ldlt().solve(b);
  *y_norm = y.norm();
  Eigen::Quaterniond q(1.0, y.x(), y.y(), y.z());
  q.normalize();
  Eigen::Matrix3d r = q.toRotationMatrix();
  if (reference) r = r * *reference;
  return r;
}

// Remark of RR-0994 §4.2: with R_A = R_B = I, (4.8) reads R_X T_B = T_A: R_X from the pairs with a
// constant wrist orientation (false, with the reason in `result`, when they do not determine it or
// no pair rotates for T_X).
bool TranslationsRotation(const PairSet& pairs, const HandEyeOptions& options, HandEyeResult* result) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero(), s = Eigen::Matrix3d::Zero();
  for (const Pair& p : pairs.translating) {
    const Eigen::Vector3d ta = p.motion.wrist_j_from_wrist_i.translation;
    const Eigen::Vector3d tb = p.motion.cam_j_from_cam_i.translation;
    h += ta * tb.transpose();
    s += tb * tb.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
  const double cond = es.eigenvalues()(2) > 0.0
                          ? std::sqrt(std::max(es.eigenvalues()(1), 0.0) / es.eigenvalues()(2))
                          : 0.0;
  result->rotation_condition = cond;
  if (pairs.translating.empty() || cond < options.min_condition) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "translations: " << pairs.translating.size()
        << " pairs of poses with a constant wrist orientation, translation condition " << cond
        << ": add two perpendicular pure translations of the wrist (RR-0994 §4.2 remark)";
    result->status = Status::kDegenerate;
    result->message = msg.str();
    return false;
  }
  // Orthogonal Procrustes: argmax tr(R^T H).
  result->wrist_from_cam.rotation = ProjectToSO3(h);
  result->num_pairs_used = static_cast<int>(pairs.translating.size());
  if (pairs.rotating.empty()) {
    result->status = Status::kDegenerate;
    result->message =
        "translations: the rotation is determined, but T_X needs poses with wrist rotations about two "
        "non-parallel axes (4.8)";
    return false;
  }
  return true;
}

// The frame of the solvers that take R_X first: the pairs (StartLinear), R_X by
// rotation(pairs, &result) (false: `result` holds the failure), T_X from (4.8) (SolveTranslation),
// then the chain's base_from_object (FinishLinear).
template <typename RotationFn>
HandEyeResult SolveRotationThenTranslation(std::span<const HandEyePose> poses,
                                           const HandEyeOptions& options, HandEyeMethod method,
                                           const RotationFn& rotation) {
  HandEyeResult result;
  PairSet pairs;
  if (!StartLinear(poses, options, method, &result, &pairs)) return result;
  if (!rotation(pairs, &result)) return result;
  if (!SolveTranslation(pairs.rotating, result.wrist_from_cam.rotation, options, &result)) return result;
  FinishLinear(poses, &result);
  return result;
}

}  // namespace

HandEyeResult SolveTsaiLenzChain(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return SolveRotationThenTranslation(poses, options, HandEyeMethod::kTsai,
                                      [&](const PairSet& pairs, HandEyeResult* result) {
    double y_norm = 0.0;
    Eigen::Matrix3d r;
    if (const auto ref = HalfTurnReference(poses, pairs)) {
      r = TsaiRotation(pairs.rotating, &*ref, &y_norm);
    } else {
      r = TsaiRotation(pairs.rotating, nullptr, &y_norm);
      // tan(t/2) blows up when X itself is near a half turn: solve again in a frame where X' ~ I.
      if (!(y_norm < 3.7)) {
        const Eigen::Matrix3d ref = r;
        r = TsaiRotation(pairs.rotating, &ref, &y_norm);
      }
    }
    result->wrist_from_cam.rotation = r;
    return true;
  });
}

HandEyeResult SolveFromTranslationsChain(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  size_t num_translating = 0;
  HandEyeResult result = SolveRotationThenTranslation(
      poses, options, HandEyeMethod::kTranslations, [&](const PairSet& pairs, HandEyeResult* out) {
        num_translating = pairs.translating.size();
        return TranslationsRotation(pairs, options, out);
      });
  if (result.IsUsable())
    result.message += "; rotation from " + std::to_string(num_translating) + " pure translations";
  return result;
}

HandEyeResult SolveParkMartinChain(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return SolveRotationThenTranslation(poses, options, HandEyeMethod::kParkMartin,
                                      [&](const PairSet& pairs, HandEyeResult* result) {
    const std::optional<Eigen::Matrix3d> ref = HalfTurnReference(poses, pairs);
    // alpha = R_X beta for the log vectors: R_X = argmax sum alpha^T R beta (Procrustes, = the
    // (M^T M)^-1/2 M^T of Park-Martin).
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (const Pair& p : pairs.rotating) {
      const Eigen::Vector3d alpha = VectorFromRotation(p.motion.wrist_j_from_wrist_i.rotation);
      Eigen::Vector3d beta = VectorFromRotation(p.motion.cam_j_from_cam_i.rotation);
      if (ref && (NearHalfTurn(p.angle_a) || NearHalfTurn(p.angle_b)) && (*ref * beta).dot(alpha) < 0.0) {
        // The same rotation written with angle 2 pi - t about -U.
        const double t = beta.norm();
        beta *= (1.0 - 2.0 * kPi / t);
      }
      h += alpha * beta.transpose();
    }
    result->wrist_from_cam.rotation = ProjectToSO3(h);
    return true;
  });
}

HandEyeResult SolveDaniilidisChain(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  HandEyeResult result;
  PairSet pairs;
  if (!StartLinear(poses, options, HandEyeMethod::kDaniilidis, &result, &pairs)) return result;
  std::optional<Eigen::Quaterniond> ref;
  if (const auto r = HalfTurnReference(poses, pairs)) ref = Eigen::Quaterniond(*r).normalized();
  // Translations in units where the motions are of size ~1, so that the dual (translation) rows
  // do not outweigh the rotation rows by the length unit (mm vs m changes the solution otherwise).
  double tsum = 0.0;
  for (const Pair& p : pairs.rotating)
    tsum += p.motion.wrist_j_from_wrist_i.translation.norm() + p.motion.cam_j_from_cam_i.translation.norm();
  const double unit = tsum > 0.0 ? tsum / (2.0 * pairs.rotating.size()) : 1.0;
  // Daniilidis 1999 eq. (31): per pair two 3 x 8 rows in (q, q'), accumulated as T^T T.
  Eigen::Matrix<double, 8, 8> tt = Eigen::Matrix<double, 8, 8>::Zero();
  for (const Pair& p : pairs.rotating) {
    Eigen::Quaterniond qa, qb;
    AlignedQuaternions(p, ref ? &*ref : nullptr, &qa, &qb);
    auto dual = [](const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
      Eigen::Quaterniond d = Eigen::Quaterniond(0.0, t.x(), t.y(), t.z()) * q;
      d.coeffs() *= 0.5;
      return d;
    };
    const Eigen::Quaterniond da = dual(qa, p.motion.wrist_j_from_wrist_i.translation / unit);
    const Eigen::Quaterniond db = dual(qb, p.motion.cam_j_from_cam_i.translation / unit);
    Eigen::Matrix<double, 6, 8> s = Eigen::Matrix<double, 6, 8>::Zero();
    s.block<3, 1>(0, 0) = qa.vec() - qb.vec();
    s.block<3, 3>(0, 1) = Skew(qa.vec() + qb.vec());
    s.block<3, 1>(3, 0) = da.vec() - db.vec();
    s.block<3, 3>(3, 1) = Skew(da.vec() + db.vec());
    s.block<3, 1>(3, 4) = qa.vec() - qb.vec();
    s.block<3, 3>(3, 5) = Skew(qa.vec() + qb.vec());
    tt += s.transpose() * s;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> es(tt);
  const Eigen::Matrix<double, 8, 1> v1 = es.eigenvectors().col(0), v2 = es.eigenvectors().col(1);
  const Eigen::Vector4d u1 = v1.head<4>(), w1 = v1.tail<4>(), u2 = v2.head<4>(), w2 = v2.tail<4>();
  // q = l1 v1 + l2 v2 with q . q' = 0, i.e. l^T M l = 0 for the 2 x 2 form M below, and |q| = 1.
  // With M = mu1 e1 e1^T + mu2 e2 e2^T (mu1 <= 0 <= mu2 for exact data), the isotropic directions
  // are l = sqrt(mu2) e1 +- sqrt(-mu1) e2; the one with the larger |q| is the solution (the other
  // is the spurious (0, q) direction of the null space). Noise making M definite is clamped.
  Eigen::Matrix2d form;
  form << u1.dot(w1), 0.5 * (u1.dot(w2) + u2.dot(w1)), 0.5 * (u1.dot(w2) + u2.dot(w1)), u2.dot(w2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> fs(form);
  const double mu1 = std::min(fs.eigenvalues()(0), 0.0), mu2 = std::max(fs.eigenvalues()(1), 0.0);
  Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Zero();
  double best = -1.0;
  for (double sign : {1.0, -1.0}) {
    Eigen::Vector2d l = std::sqrt(mu2) * fs.eigenvectors().col(0) + sign * std::sqrt(-mu1) * fs.eigenvectors().col(1);
    if (l.norm() == 0.0) l = fs.eigenvectors().col(0);
    const Eigen::Matrix<double, 8, 1> cand = l(0) * v1 + l(1) * v2;
    const double qn = cand.head<4>().norm();
    if (qn > best) {
      best = qn;
      x = cand / qn;
    }
  }
  const Eigen::Quaterniond q(x(0), x(1), x(2), x(3));
  const Eigen::Quaterniond qd(x(4), x(5), x(6), x(7));
  const Eigen::Quaterniond t = qd * q.conjugate();
  result.wrist_from_cam.rotation = q.normalized().toRotationMatrix();
  result.wrist_from_cam.translation = 2.0 * unit * t.vec();
  // Conditioning of the translation, reported like the other solvers.
  HandEyeResult scratch = result;
  if (!SolveTranslation(pairs.rotating, result.wrist_from_cam.rotation, options, &scratch)) return scratch;
  result.translation_condition = scratch.translation_condition;
  FinishLinear(poses, &result);
  return result;
}

HandEyeResult SolveShahChain(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  HandEyeResult result;
  PairSet pairs;
  if (!StartLinear(poses, options, HandEyeMethod::kShah, &result, &pairs)) return result;
  ShahSums sums;
  for (const HandEyePose& p : poses) sums.Add(p, 1.0);
  if (!SolveShahSums(sums, options, &result)) return result;
  result.status = Status::kOk;
  std::ostringstream msg;
  msg << "shah: " << poses.size() << " poses (AX = ZB, Kronecker product)";
  result.message = msg.str();
  return result;
}

}  // namespace handeye_internal

using namespace handeye_internal;

namespace {

template <typename Solve>
HandEyeResult InMount(std::span<const HandEyePose> poses, const HandEyeOptions& options, Solve&& solve) {
  HandEyeResult r;
  if (options.mount == HandEyeMount::kEyeInHand) {
    r = solve(poses);
  } else {
    const std::vector<HandEyePose> chain = ChainFormPoses(poses, options.mount);
    r = solve(std::span<const HandEyePose>(chain));
  }
  r.mount = options.mount;
  return r;
}

}  // namespace

HandEyeResult SolveTsaiLenz(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return InMount(poses, options, [&](std::span<const HandEyePose> c) { return SolveTsaiLenzChain(c, options); });
}
HandEyeResult SolveFromTranslations(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return InMount(poses, options,
                 [&](std::span<const HandEyePose> c) { return SolveFromTranslationsChain(c, options); });
}
HandEyeResult SolveParkMartin(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return InMount(poses, options, [&](std::span<const HandEyePose> c) { return SolveParkMartinChain(c, options); });
}
HandEyeResult SolveDaniilidis(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return InMount(poses, options, [&](std::span<const HandEyePose> c) { return SolveDaniilidisChain(c, options); });
}
HandEyeResult SolveShah(std::span<const HandEyePose> poses, const HandEyeOptions& options) {
  return InMount(poses, options, [&](std::span<const HandEyePose> c) { return SolveShahChain(c, options); });
}

}  // namespace eyeinhand
