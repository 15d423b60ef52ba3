// Internal helpers shared by the hand-eye solvers (not installed).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <span>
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
};

// cam_from_object of every pose (checked by the caller).
const Rigid3& CamFromObject(const HandEyePose& pose);

// Checks the pose list: >= 3 poses, every cam_from_object present and rigid. Fills status/message.
bool CheckPoses(std::span<const HandEyePose> poses, HandEyeResult* result);

PairSet MakePairs(std::span<const HandEyePose> poses, const HandEyeOptions& options);

// Rotation conditioning (sqrt(l2 / l1) of sum P_A P_A^T over the rotating pairs) and the
// degenerate-motion message. False (and kDegenerate) when the rotation is not determined.
bool CheckRotationMotion(const PairSet& pairs, const HandEyeOptions& options, HandEyeResult* result);

// T_X from (4.8) by least squares over the rotating pairs; fills translation_condition and, when it
// is below options.min_condition, kDegenerate.
bool SolveTranslation(std::span<const Pair> pairs, const Eigen::Matrix3d& rotation_x,
                      const HandEyeOptions& options, HandEyeResult* result);

// Rotation part of Shah's Kronecker solution (sign free): R_X, R_Z.
void ShahRotations(std::span<const HandEyePose> poses, Eigen::Matrix3d* rotation_x,
                   Eigen::Matrix3d* rotation_z);

// True when a relative rotation is within 35 degrees of a half turn (its sign is ambiguous).
bool NearHalfTurn(double angle);
bool AnyNearHalfTurn(std::span<const Pair> pairs);

// Unit quaternion with w >= 0.
Eigen::Quaterniond CanonicalQuaternion(const Eigen::Matrix3d& r);

// Sets base_from_object to the mean chain and fills num_poses.
void FinishLinear(std::span<const HandEyePose> poses, HandEyeResult* result);

}  // namespace eyeinhand::handeye_internal
