// Validation of the whole chain, RR-0994 ch. 5.
//
// Eye-to-hand (mount kEyeToHand): the same with the chain form of handeye.h (X = base_from_cam).
// With M_p^c known, M_r^c(i) = M_r^p(i) M_p^c and (5.1)
//     M_r^o = M_r^c(i) M_c^o(i) = M_r^c(j) M_c^o(j) = ...
// must be the same for every pose. ValidateChain computes base_from_object for each pose, their mean
// and each pose's distance to the mean (degrees, length units). CrossValidateHandEye calibrates on
// one half of the poses (even / odd indices, both folds), predicts the other half (its
// cam_from_object = (base_from_wrist * wrist_from_cam)^-1 * base_from_object) and reports the
// prediction error in pixels (when points and a camera are given) and in degrees / length units.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eyeinhand/handeye/handeye.h"

namespace eyeinhand {

struct ChainPoseValidation {
  std::string name;
  Rigid3 base_from_object;  // M_r^o of this pose, (5.1)
  double rotation_deg = 0.0;  // distance to the mean
  double translation = 0.0;
  std::optional<double> rms_px;  // reprojection of its points through the mean chain (with points)
};

struct ChainValidation : ResultStatus {
  std::vector<ChainPoseValidation> poses;
  Rigid3 mean_base_from_object;
  double max_rotation_deg = 0.0, rms_rotation_deg = 0.0;
  double max_translation = 0.0, rms_translation = 0.0;
  std::optional<double> rms_px;
};

ChainValidation ValidateChain(std::span<const HandEyePose> poses, const Rigid3& wrist_from_cam,
                              const Camera* camera = nullptr,
                              HandEyeMount mount = HandEyeMount::kEyeInHand);

struct CrossValidationFold : ResultStatus {
  std::vector<std::string> train, test;
  Rigid3 wrist_from_cam;
  std::optional<double> rms_px, max_px;  // prediction of the test images (with points)
  double rms_rotation_deg = 0.0, rms_translation = 0.0;  // predicted vs measured cam_from_object
};

struct CrossValidation : ResultStatus {
  std::vector<CrossValidationFold> folds;  // train on even / test on odd, and the converse
  std::optional<double> rms_px;            // over both folds
  double rms_rotation_deg = 0.0, rms_translation = 0.0;
};

// Needs >= 6 poses (3 per half). `options` chooses the solver used on each half.
CrossValidation CrossValidateHandEye(std::span<const HandEyePose> poses,
                                     const HandEyeOptions& options = {},
                                     const Camera* camera = nullptr);

}  // namespace eyeinhand
