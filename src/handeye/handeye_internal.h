// Internal helpers shared by the hand-eye solvers (not installed).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/handeye/handeye.h"

namespace eyeinhand::handeye_internal {

struct Pair {
  RelativeMotion motion;
  double angle_a = 0.0;  // rad, robot relative rotation
  double angle_b = 0.0;  // rad, camera relative rotation
};

struct PairSet {
  std::vector<Pair> rotating;     // both rotations >= min_pair_rotation_deg
  std::vector<Pair> translating;  // both rotations below it
  double max_angle_deg = 0.0;
  int num_considered = 0;  // pairs examined (all i < j up to kAllPairsUpTo poses)
};

// cam_from_object of every pose (checked by the caller).
const Rigid3& CamFromObject(const HandEyePose& pose);

// Checks the pose list: >= 3 poses, every cam_from_object present and rigid, translations within
// kMaxHandEyeTranslation. Fills status/message.
bool CheckPoses(std::span<const HandEyePose> poses, HandEyeResult* result);

// True when t is finite and each component within kMaxHandEyeTranslation.
bool TranslationWithinLimit(const Eigen::Vector3d& t);
// "WHAT translation of T is beyond the limit of 1e+12 length units (kMaxHandEyeTranslation)".
std::string TranslationLimitMessage(const std::string& what, const Eigen::Vector3d& t);
// "" when every translation of `poses` (base_from_wrist, cam_from_object when present) is within the
// limit; else the reason, naming the pose.
std::string TranslationProblem(std::span<const HandEyePose> poses);

// O(n) pairs (every pair up to kAllPairsUpTo poses; see handeye.h, "Scale").
PairSet MakePairs(std::span<const HandEyePose> poses, const HandEyeOptions& options);

// Rotation conditioning (sqrt(l2 / l1) of sum P_A P_A^T over the rotating pairs) and the
// degenerate-motion message. False (and kDegenerate) when the rotation is not determined.
bool CheckRotationMotion(const PairSet& pairs, const HandEyeOptions& options, HandEyeResult* result);

// T_X from (4.8) by least squares over the rotating pairs; fills translation_condition and, when it
// is below options.min_condition, kDegenerate.
bool SolveTranslation(std::span<const Pair> pairs, const Eigen::Matrix3d& rotation_x,
                      const HandEyeOptions& options, HandEyeResult* result);

// Sums of Shah's Kronecker solution (A_i X = Z B_i): added (sign +1) or removed (-1) pose by pose,
// so that leave-one-out solutions cost O(1) each.
struct ShahSums {
  Eigen::Matrix<double, 9, 9> k = Eigen::Matrix<double, 9, 9>::Zero();  // sum R_B (x) R_A^T
  int num_poses = 0;
  Eigen::Matrix3d sum_ra = Eigen::Matrix3d::Zero();                    // sum R_A
  Eigen::Matrix<double, 3, 9> g = Eigen::Matrix<double, 3, 9>::Zero(); // col b+3c: sum R_A^T e_b t_c
  Eigen::Vector3d sum_rat_ta = Eigen::Vector3d::Zero();                // sum R_A^T T_A
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();                     // sum T_B' (object_from_cam)
  Eigen::Vector3d sum_ta = Eigen::Vector3d::Zero();                    // sum T_A
  void Add(const HandEyePose& pose, double sign);
};

// Rotation part of Shah's Kronecker solution (sign free): R_X, R_Z.
void ShahRotations(const ShahSums& sums, Eigen::Matrix3d* rotation_x, Eigen::Matrix3d* rotation_z);
void ShahRotations(std::span<const HandEyePose> poses, Eigen::Matrix3d* rotation_x,
                   Eigen::Matrix3d* rotation_z);
// X and Z from the sums; false (kDegenerate, message) when the translations are not determined.
bool SolveShahSums(const ShahSums& sums, const HandEyeOptions& options, HandEyeResult* result);

// The solvers on poses already in the eye-in-hand chain form (ChainFormPoses).
HandEyeResult SolveTsaiLenzChain(std::span<const HandEyePose> poses, const HandEyeOptions& options);
HandEyeResult SolveFromTranslationsChain(std::span<const HandEyePose> poses, const HandEyeOptions& options);
HandEyeResult SolveParkMartinChain(std::span<const HandEyePose> poses, const HandEyeOptions& options);
HandEyeResult SolveDaniilidisChain(std::span<const HandEyePose> poses, const HandEyeOptions& options);
HandEyeResult SolveShahChain(std::span<const HandEyePose> poses, const HandEyeOptions& options);
// options.mount says how the robot noise enters the chain form.
HandEyeResult RefineHandEyeChain(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                                 const HandEyeOptions& options, const Camera* camera);

// True when a relative rotation is within 35 degrees of a half turn (its sign is ambiguous).
bool NearHalfTurn(double angle);
bool AnyNearHalfTurn(std::span<const Pair> pairs);

// Unit quaternion with w >= 0.
Eigen::Quaterniond CanonicalQuaternion(const Eigen::Matrix3d& r);

// Sets base_from_object to the mean chain and fills num_poses.
void FinishLinear(std::span<const HandEyePose> poses, HandEyeResult* result);

}  // namespace eyeinhand::handeye_internal
