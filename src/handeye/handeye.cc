// CalibrateHandEye: solver dispatch, per-pose residuals, leave-one-out outlier detection.
#include "eyeinhand/handeye/handeye.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"
#include "handeye_internal.h"

namespace eyeinhand {

namespace {

using namespace handeye_internal;

// `poses` in the chain form.
HandEyeResult RunSolver(std::span<const HandEyePose> poses, const HandEyeOptions& options,
                        const Camera* camera) {
  switch (options.method) {
    case HandEyeMethod::kTsai: return SolveTsaiLenzChain(poses, options);
    case HandEyeMethod::kTranslations: return SolveFromTranslationsChain(poses, options);
    case HandEyeMethod::kParkMartin: return SolveParkMartinChain(poses, options);
    case HandEyeMethod::kDaniilidis: return SolveDaniilidisChain(poses, options);
    case HandEyeMethod::kShah: return SolveShahChain(poses, options);
    case HandEyeMethod::kRefine: break;
  }
  HandEyeResult start = SolveShahChain(poses, options);
  if (!start.IsUsable()) return start;
  HandEyeResult refined = RefineHandEyeChain(poses, start, options, camera);
  refined.rotation_condition = start.rotation_condition;
  refined.num_pairs_used = start.num_pairs_used;
  refined.num_pairs_dropped = start.num_pairs_dropped;
  return refined;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::optional<double> ReprojectionRms(const HandEyePose& p, const Rigid3& wrist_from_cam, const Rigid3& base_from_object,
                       const Camera& camera) {
  const Rigid3 cam_from_object = (p.base_from_wrist * wrist_from_cam).Inverse() * base_from_object;
  double s = 0.0;
  int n = 0;
  for (const PointObservation& o : p.points) {
    Eigen::Vector2d px;
    if (!camera.Project(cam_from_object * o.object, &px)) return std::nullopt;
    s += (px - o.image).squaredNorm();
    ++n;
  }
  if (n == 0) return std::nullopt;
  return std::sqrt(s / n);
}

void FillResiduals(std::span<const HandEyePose> poses, const std::vector<bool>& used, const Camera* camera,
                   HandEyeResult* r) {
  r->residuals.resize(poses.size());
  double sr = 0.0, st = 0.0;
  int n = 0;
  const Camera* cam = r->camera ? &*r->camera : camera;
  for (size_t i = 0; i < poses.size(); ++i) {
    HandEyePoseResidual& res = r->residuals[i];
    res.name = poses[i].name;
    const Rigid3 chain = poses[i].base_from_wrist * r->wrist_from_cam * *poses[i].cam_from_object;
    res.rotation_deg = DegFromRad(RotationDistance(chain, r->base_from_object));
    res.translation = TranslationDistance(chain, r->base_from_object);
    res.used = used[i];
    if (cam && !poses[i].points.empty())
      res.rms_px = ReprojectionRms(poses[i], r->wrist_from_cam, r->base_from_object, *cam);
    if (used[i]) {
      sr += res.rotation_deg * res.rotation_deg;
      st += res.translation * res.translation;
      ++n;
    }
  }
  r->rms_rotation_deg = n ? std::sqrt(sr / n) : 0.0;
  r->rms_translation = n ? std::sqrt(st / n) : 0.0;
}

// Leave-one-out with the sign-free linear solver (Shah): each pose predicted from the others, the
// others' solution from the full sums minus that pose's terms (O(n) in all).
std::vector<std::string> DetectOutliers(std::span<const HandEyePose> poses, const HandEyeOptions& options,
                                        HandEyeResult* r) {
  std::vector<std::string> flagged;
  const size_t n = poses.size();
  if (n < 5) return flagged;
  std::vector<double> lr(n, -1.0), lt(n, -1.0);
  ShahSums all;
  for (const HandEyePose& p : poses) all.Add(p, 1.0);
  for (size_t i = 0; i < n; ++i) {
    ShahSums rest = all;
    rest.Add(poses[i], -1.0);
    HandEyeResult s;
    if (!SolveShahSums(rest, options, &s)) continue;
    const Rigid3 chain = poses[i].base_from_wrist * s.wrist_from_cam * *poses[i].cam_from_object;
    lr[i] = DegFromRad(RotationDistance(chain, s.base_from_object));
    lt[i] = TranslationDistance(chain, s.base_from_object);
    r->residuals[i].loo_rotation_deg = lr[i];
    r->residuals[i].loo_translation = lt[i];
  }
  auto flag = [&](const std::vector<double>& d, double floor, std::vector<bool>* out) {
    std::vector<double> ok;
    for (double v : d)
      if (v >= 0.0) ok.push_back(v);
    if (ok.size() < 4) return;
    const double med = Median(ok);
    std::vector<double> dev;
    for (double v : ok) dev.push_back(std::abs(v - med));
    const double scale = std::max(1.4826 * Median(dev), floor);
    for (size_t i = 0; i < n; ++i)
      if (d[i] >= 0.0 && (d[i] - med) > options.outlier_threshold * scale && d[i] > floor) (*out)[i] = true;
  };
  std::vector<bool> is_out(n, false);
  // Floors: below these the data are exact to rounding.
  flag(lr, 1e-7, &is_out);
  flag(lt, 1e-7 * (1.0 + r->wrist_from_cam.translation.norm()), &is_out);
  for (size_t i = 0; i < n; ++i)
    if (is_out[i]) {
      r->residuals[i].outlier = true;
      flagged.push_back(poses[i].name.empty() ? "#" + std::to_string(i) : poses[i].name);
    }
  return flagged;
}

HandEyeResult CalibrateChain(std::span<const HandEyePose> poses, const HandEyeOptions& options,
                             const Camera* camera);

}  // namespace

// Options that fail IsValid: kInvalidInput with the reason, nothing estimated.
HandEyeResult InvalidOptions(const std::string& why, const HandEyeOptions& options) {
  HandEyeResult result;
  result.status = Status::kInvalidInput;
  result.message = "options: " + why;
  result.mount = options.mount;
  return result;
}

HandEyeResult CalibrateHandEye(std::span<const HandEyePose> user_poses, const HandEyeOptions& options,
                               const Camera* camera) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidOptions(why, options);
  std::vector<HandEyePose> chain_storage;
  std::span<const HandEyePose> poses = user_poses;
  if (options.mount != HandEyeMount::kEyeInHand) {
    chain_storage = ChainFormPoses(user_poses, options.mount);
    poses = chain_storage;
  }
  HandEyeResult result = CalibrateChain(poses, options, camera);
  result.mount = options.mount;
  return result;
}

HandEyeResult RefineHandEye(std::span<const HandEyePose> user_poses, const HandEyeResult& initial,
                            const HandEyeOptions& options, const Camera* camera) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidOptions(why, options);
  HandEyeResult result;
  if (options.mount == HandEyeMount::kEyeInHand) {
    result = RefineHandEyeChain(user_poses, initial, options, camera);
  } else {
    const std::vector<HandEyePose> chain = ChainFormPoses(user_poses, options.mount);
    result = RefineHandEyeChain(chain, initial, options, camera);
  }
  result.mount = options.mount;
  return result;
}

namespace {

HandEyeResult CalibrateChain(std::span<const HandEyePose> poses, const HandEyeOptions& options,
                             const Camera* camera) {
  HandEyeResult result = RunSolver(poses, options, camera);
  result.method = options.method;
  if (!result.IsUsable()) return result;
  std::vector<bool> used(poses.size(), true);
  FillResiduals(poses, used, camera, &result);
  if (!options.detect_outliers) return result;
  result.outliers = DetectOutliers(poses, options, &result);
  if (result.outliers.empty() || !options.reject_outliers) return result;

  std::vector<HandEyePose> kept;
  for (size_t i = 0; i < poses.size(); ++i) {
    used[i] = !result.residuals[i].outlier;
    if (used[i]) kept.push_back(poses[i]);
  }
  HandEyeResult again = RunSolver(kept, options, camera);
  again.method = options.method;
  if (!again.IsUsable()) {
    again.message = "after removing " + std::to_string(result.outliers.size()) + " outlier poses: " + again.message;
    return again;
  }
  const std::vector<HandEyePoseResidual> first = result.residuals;
  again.outliers = result.outliers;
  again.num_poses = static_cast<int>(poses.size());
  FillResiduals(poses, used, camera, &again);
  for (size_t i = 0; i < poses.size(); ++i) {
    again.residuals[i].outlier = first[i].outlier;
    again.residuals[i].loo_rotation_deg = first[i].loo_rotation_deg;
    again.residuals[i].loo_translation = first[i].loo_translation;
  }
  again.message += "; " + std::to_string(result.outliers.size()) + " outlier poses removed";
  return again;
}

}  // namespace

}  // namespace eyeinhand
