// Stage 4 of the demo (demo.h): validation, RR-0994 ch. 5: the chain (5.1) for every pose and the
// two-fold cross-validation, against the spread the pose covariances predict.
#include <cmath>

#include "demo/demo_internal.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand::demo_internal {

Status RunValidationStage(const StageContext& ctx, DemoResult* result) {
  const Camera& camera = result->camera.calibration.corrected.camera;
  const auto t0 = Clock::now();
  DemoValidationStage& s = result->validation;
  const DemoHandEyeStage& h = result->handeye;
  ctx.progress("[4/4] validation (ch. 5): M_r^o = M_r^p(i) M_p^c M_c^o(i) for every pose (5.1), two-fold cross-validation");
  s.chain = ValidateChain(h.handeye_poses, h.refined.wrist_from_cam, &camera);
  if (!s.chain.IsUsable()) return Fail(result, s.chain.status, "ValidateChain: " + s.chain.message);
  s.cross = CrossValidateHandEye(h.handeye_poses, HandEyeOptions{}, &camera);
  if (!s.cross.IsUsable()) return Fail(result, s.cross.status, "CrossValidateHandEye: " + s.cross.message);
  // Predicted spread of base_from_object over the poses: the translation of base_from_object is
  // B X t_c (the object origin), its rotation B X R_c, so each pose scatters by its EstimatePose
  // covariance (robot and hand-eye errors are common to all poses or much smaller); the distance
  // to the mean of n poses has (n - 1) / n of that variance.
  double var_t = 0.0, var_r = 0.0;
  for (const BiasCorrectedPose& p : h.poses) {
    var_t += p.corrected.stddev.tail<3>().squaredNorm();
    var_r += p.corrected.stddev.head<3>().squaredNorm();
  }
  const double n = static_cast<double>(h.poses.size());
  s.predicted_rms_translation_mm = std::sqrt(var_t / n * (n - 1) / n);
  s.predicted_rms_rotation_deg = DegFromRad(std::sqrt(var_r / n * (n - 1) / n));
  ctx.progress(Format("      chain: RMS %.3g mm / %.3g deg (max %.3g mm / %.3g deg); cross-validation: %.3g px RMS",
                  s.chain.rms_translation, s.chain.rms_rotation_deg, s.chain.max_translation,
                  s.chain.max_rotation_deg, s.cross.rms_px.value_or(0.0)));
  // RMS distances against the predicted RMS (the row's "sd"): within 3x.
  result->estimates.push_back(Estimate("validation", "chain.rms_translation", "mm", s.chain.rms_translation, 0.0,
                                      s.predicted_rms_translation_mm, 0.0, "1-3 mm (real cell)"));
  result->estimates.push_back(Estimate("validation", "chain.rms_rotation", "deg", s.chain.rms_rotation_deg, 0.0,
                                      s.predicted_rms_rotation_deg, 0.0, "0.2 deg (real cell)"));
  result->estimates.push_back(Estimate("validation", "cross.rms_px", "px", s.cross.rms_px.value_or(0.0),
                                      result->camera.calibration.corrected.sigma_px, 0.0, 0.0,
                                      "truth column: calibration sigma", false));
  s.seconds = SecondsSince(t0);
  return Status::kOk;
}

}  // namespace eyeinhand::demo_internal
