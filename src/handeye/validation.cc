// RR-0994 ch. 5: validation of the chain (5.1) and cross-validation.
#include "eyeinhand/handeye/validation.h"

#include <cmath>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "handeye_internal.h"

namespace eyeinhand {

namespace {

// Pixel errors of a pose's points predicted through the chain; accumulates squared sums.
bool PredictPoints(const HandEyePose& p, const Rigid3& cam_from_object, const Camera& camera, double* sum2,
                   double* max_px, int* n) {
  for (const PointObservation& o : p.points) {
    Eigen::Vector2d px;
    if (!camera.Project(cam_from_object * o.object, &px)) return false;
    const double e = (px - o.image).norm();
    *sum2 += e * e;
    *max_px = std::max(*max_px, e);
    ++*n;
  }
  return true;
}

// The RMS figures of a validation from its sums of squares: rotation (deg^2) and translation
// errors over n poses, pixel distances over np points (rms_px left unset without points).
template <typename Validation>
void SetRms(double sum_rotation2, double sum_translation2, double n, double sum_px2, int np,
            Validation* v) {
  v->rms_rotation_deg = std::sqrt(sum_rotation2 / n);
  v->rms_translation = std::sqrt(sum_translation2 / n);
  if (np > 0) v->rms_px = std::sqrt(sum_px2 / np);
}

}  // namespace

ChainValidation ValidateChain(std::span<const HandEyePose> user_poses, const Rigid3& wrist_from_cam,
                              const Camera* camera, HandEyeMount mount) {
  ChainValidation v;
  std::vector<HandEyePose> chain_storage;
  std::span<const HandEyePose> poses = user_poses;
  if (mount != HandEyeMount::kEyeInHand) {
    chain_storage = ChainFormPoses(user_poses, mount);
    poses = chain_storage;
  }
  if (poses.empty()) {
    v.message = "no poses to validate";
    return v;
  }
  if (std::string why = handeye_internal::TranslationProblem(user_poses); !why.empty()) {
    v.message = std::move(why);
    return v;
  }
  if (!handeye_internal::TranslationWithinLimit(wrist_from_cam.translation)) {
    v.message = handeye_internal::TranslationLimitMessage("the hand-eye", wrist_from_cam.translation);
    return v;
  }
  std::vector<Rigid3> chain;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i].cam_from_object) {
      v.message = "pose '" + poses[i].name + "' has no cam_from_object";
      return v;
    }
    // RR-0994 eq. (5.1): M_r^o = M_r^c(i) M_c^o(i), M_r^c = M_r^p M_p^c.
    chain.push_back(poses[i].base_from_wrist * wrist_from_cam * *poses[i].cam_from_object);
  }
  v.mean_base_from_object = MeanRigid(chain);
  double sr = 0.0, st = 0.0, sp = 0.0, maxp = 0.0;
  int np = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    ChainPoseValidation pv;
    pv.name = poses[i].name;
    pv.base_from_object = chain[i];
    pv.rotation_deg = DegFromRad(RotationDistance(chain[i], v.mean_base_from_object));
    pv.translation = TranslationDistance(chain[i], v.mean_base_from_object);
    if (camera && !poses[i].points.empty()) {
      const Rigid3 predicted =
          (poses[i].base_from_wrist * wrist_from_cam).Inverse() * v.mean_base_from_object;
      double s = 0.0, mx = 0.0;
      int n = 0;
      if (PredictPoints(poses[i], predicted, *camera, &s, &mx, &n) && n > 0) {
        pv.rms_px = std::sqrt(s / n);
        sp += s;
        np += n;
        maxp = std::max(maxp, mx);
      }
    }
    v.max_rotation_deg = std::max(v.max_rotation_deg, pv.rotation_deg);
    v.max_translation = std::max(v.max_translation, pv.translation);
    sr += pv.rotation_deg * pv.rotation_deg;
    st += pv.translation * pv.translation;
    v.poses.push_back(pv);
  }
  SetRms(sr, st, static_cast<double>(poses.size()), sp, np, &v);
  v.status = Status::kOk;
  std::ostringstream msg;
  msg.precision(4);
  msg << poses.size() << " poses: base_from_object spread RMS " << v.rms_rotation_deg << " deg, "
      << v.rms_translation << " (max " << v.max_rotation_deg << " deg, " << v.max_translation << ")";
  v.message = msg.str();
  return v;
}

CrossValidation CrossValidateHandEye(std::span<const HandEyePose> user_poses, const HandEyeOptions& user_options,
                                     const Camera* camera) {
  CrossValidation cv;
  // Trained on the poses as given (the solver maps the mount), predicted in the chain form.
  const std::vector<HandEyePose> poses = ChainFormPoses(user_poses, user_options.mount);
  const HandEyeOptions& options = user_options;
  if (poses.size() < 6) {
    cv.status = Status::kDegenerate;
    cv.message = "cross-validation needs at least 6 poses (3 per half), got " + std::to_string(poses.size());
    return cv;
  }
  HandEyeOptions opt = options;
  opt.detect_outliers = false;
  double sp = 0.0, sr = 0.0, st = 0.0;
  int np = 0, nposes = 0;
  for (int fold = 0; fold < 2; ++fold) {
    CrossValidationFold f;
    std::vector<HandEyePose> train, test;
    for (size_t i = 0; i < poses.size(); ++i) {
      if (static_cast<int>(i % 2) == fold) {
        train.push_back(user_poses[i]);
        f.train.push_back(poses[i].name);
      } else {
        test.push_back(poses[i]);
        f.test.push_back(poses[i].name);
      }
    }
    const HandEyeResult r = CalibrateHandEye(train, opt, camera);
    f.status = r.status;
    f.message = r.message;
    if (!r.IsUsable()) {
      cv.folds.push_back(f);
      cv.status = r.status;
      cv.message = "fold " + std::to_string(fold) + ": " + r.message;
      return cv;
    }
    f.wrist_from_cam = r.wrist_from_cam;
    const Camera* cam = r.camera ? &*r.camera : camera;
    double fs = 0.0, fmax = 0.0, fr = 0.0, ft = 0.0;
    int fn = 0;
    for (const HandEyePose& p : test) {
      const Rigid3 predicted = (p.base_from_wrist * r.wrist_from_cam).Inverse() * r.base_from_object;
      if (p.cam_from_object) {
        fr += std::pow(DegFromRad(RotationDistance(predicted, *p.cam_from_object)), 2);
        ft += std::pow(TranslationDistance(predicted, *p.cam_from_object), 2);
      }
      if (cam && !p.points.empty()) PredictPoints(p, predicted, *cam, &fs, &fmax, &fn);
    }
    SetRms(fr, ft, static_cast<double>(test.size()), fs, fn, &f);
    if (fn > 0) f.max_px = fmax;
    sp += fs;
    np += fn;
    sr += fr;
    st += ft;
    nposes += static_cast<int>(test.size());
    cv.folds.push_back(f);
  }
  SetRms(sr, st, static_cast<double>(nposes), sp, np, &cv);
  cv.status = Status::kOk;
  std::ostringstream msg;
  msg.precision(4);
  msg << "2-fold cross-validation (even / odd poses): predicted poses RMS " << cv.rms_rotation_deg
      << " deg, " << cv.rms_translation;
  if (np > 0) msg << ", predicted images RMS " << *cv.rms_px << " px";
  cv.message = msg.str();
  return cv;
}

}  // namespace eyeinhand
