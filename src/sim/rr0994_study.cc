#include "eyeinhand/sim/rr0994_study.h"

#include <algorithm>
#include <cmath>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/target/rr0994_setups.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

std::string NoiseConventionName(NoiseConvention noise) {
  return noise == NoiseConvention::kPlusMinusEps ? "full" : "half";
}

double NoiseSigma(NoiseConvention noise, double eps) {
  const double a = noise == NoiseConvention::kPlusMinusEps ? eps : 0.5 * eps;
  return a / std::sqrt(3.0);
}

std::string StudyTableTitle(StudyTableId id) {
  switch (id) {
    case StudyTableId::kTable31Lagrange: return "Table 3.1: Lagrange method (3.6)-(3.14)";
    case StudyTableId::kTable32Nonlinear: return "Table 3.2: nonlinear method (3.15)";
    case StudyTableId::kTable33Lagrange: return "Table 3.3: pose only, Lagrange method (3.16)";
    case StudyTableId::kTable33Nonlinear: return "Table 3.3: pose only, nonlinear method";
  }
  return "";
}

std::vector<PointObservation> Rr0994Scene::ExactObservations() const {
  std::vector<PointObservation> out;
  for (const Eigen::Vector3d& p : target.Centres()) {
    PointObservation obs;
    obs.object = p;
    const bool ok = camera.Project(cam_from_object * p, &obs.image);
    EYEINHAND_CHECK(ok, "a target point is behind the camera");
    out.push_back(obs);
  }
  return out;
}

Rr0994Scene DefaultRr0994Scene() {
  Rr0994Scene scene;
  scene.camera = Rr0994SimulationCamera();
  scene.cam_from_object = CalibrationStudyCamFromObject();
  scene.target = CalibrationStudyTarget();
  return scene;
}

bool StudyOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (trials < 2) return fail("trials must be >= 2");
  if (eps.empty()) return fail("at least one noise level is needed");
  for (double e : eps)
    if (!(e >= 0.0) || !std::isfinite(e)) return fail("noise levels must be finite and >= 0");
  return true;
}

namespace {

// SplitMix64: a small, portable, well-mixed generator, so that a seed gives the same noise on every
// platform and standard library.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t Next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform(double a) {  // uniform in [-a, a)
    const double u = static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0);
    return a * (2.0 * u - 1.0);
  }
};

bool HasIntrinsics(StudyTableId id) {
  return id == StudyTableId::kTable31Lagrange || id == StudyTableId::kTable32Nonlinear;
}

// Parameter names and values in the report's order.
std::vector<std::string> ParamNames(StudyTableId id) {
  switch (id) {
    case StudyTableId::kTable31Lagrange:
      return {"Xc", "Yc", "Fx", "Fy", "Xo", "Yo", "Zo", "Tx", "Ty", "Tz"};
    case StudyTableId::kTable32Nonlinear:
      return {"Xc", "Yc", "Fx", "Fy", "Kd*1e6", "Xo", "Yo", "Zo", "Tx", "Ty", "Tz"};
    default: return {"Xo", "Yo", "Zo", "Tx", "Ty", "Tz"};
  }
}

std::vector<double> ParamValues(StudyTableId id, const Camera& cam, const Rigid3& pose) {
  std::vector<double> v;
  if (HasIntrinsics(id)) {
    v = {cam.cx(), cam.cy(), cam.fx(), cam.fy()};
    if (id == StudyTableId::kTable32Nonlinear) v.push_back(cam.params()[Rr0994Model::kKd] * 1e6);
  }
  const Eigen::Vector3d rot_deg = pose.RotationVector() * (180.0 / kPi);
  for (int i = 0; i < 3; ++i) v.push_back(pose.translation(i));
  for (int i = 0; i < 3; ++i) v.push_back(rot_deg(i));
  return v;
}

// Standard deviations in the table's units from a camera covariance and a pose sd (rad, mm).
// The rotation-vector sd is converted to degrees.
std::vector<double> TableStddev(StudyTableId id, const std::vector<double>& camera_sd,
                                const Vector6d& pose_sd) {
  std::vector<double> v;
  if (HasIntrinsics(id)) {
    v = {camera_sd[2], camera_sd[3], camera_sd[0], camera_sd[1]};
    if (id == StudyTableId::kTable32Nonlinear) v.push_back(camera_sd[4] * 1e6);
  }
  for (int i = 3; i < 6; ++i) v.push_back(pose_sd(i));
  for (int i = 0; i < 3; ++i) v.push_back(pose_sd(i) * (180.0 / kPi));
  return v;
}

CalibrationOptions OptionsFor(StudyTableId id) {
  CalibrationOptions o;
  o.model = CameraModelId::kRr0994;
  if (id == StudyTableId::kTable31Lagrange) o.fixed["kd"] = 0.0;
  if (!HasIntrinsics(id))
    for (auto name : Rr0994Model::kParamNames) o.fixed[std::string(name)] = std::nullopt;
  return o;
}

}  // namespace

StudyTable RunStudyTable(StudyTableId id, const Rr0994Scene& scene, const StudyOptions& options) {
  StudyTable table;
  table.id = id;
  table.title = StudyTableTitle(id);
  table.noise = options.noise;
  std::string why;
  if (!options.IsValid(&why)) {
    table.message = "options: " + why;
    return table;  // kInvalidInput
  }
  const std::vector<PointObservation> exact = scene.ExactObservations();
  const std::vector<std::string> names = ParamNames(id);
  const std::vector<double> truth = ParamValues(id, scene.camera, scene.cam_from_object);
  const Camera& cam = scene.camera;
  const int w = cam.width(), h = cam.height();

  // Cramer-Rao bound per unit noise for this geometry.
  const std::vector<View> crlb_views = {View{"scene", exact}};
  const PredictedUncertainty crlb = PredictCalibrationUncertainty(
      crlb_views, cam, {scene.cam_from_object}, OptionsFor(id), 1.0);
  const std::vector<double> crlb_unit =
      crlb.IsUsable() ? TableStddev(id, crlb.camera_stddev, crlb.pose_stddev[0])
                      : std::vector<double>(names.size(), NAN);

  std::vector<View> views(1);
  std::vector<PointObservation>& noisy = views[0].points;
  noisy = exact;
  CalibrationOptions nonlinear_options;  // Table 3.2: all five intrinsics free, Kd from 0
  nonlinear_options.model = CameraModelId::kRr0994;
  for (size_t level = 0; level < options.eps.size(); ++level) {
    const double eps = options.eps[level];
    const double amplitude = options.noise == NoiseConvention::kPlusMinusEps ? eps : 0.5 * eps;
    StudyBlock block;
    block.eps = eps;
    block.noise_sigma = NoiseSigma(options.noise, eps);
    block.trials = options.trials;
    std::vector<double> reported_sum(names.size(), 0.0);
    int reported_count = 0;
    for (int trial = 0; trial < options.trials; ++trial) {
      if (options.progress && trial > 0) {
        options.progress(static_cast<long>(level) * options.trials + trial,
                         static_cast<long>(options.eps.size()) * options.trials);
      }
      SplitMix64 rng{options.seed * 0x9E3779B97F4A7C15ull + level * 1000003ull + trial};
      for (size_t i = 0; i < exact.size(); ++i) {
        noisy[i].image.x() = exact[i].image.x() + rng.Uniform(amplitude);
        noisy[i].image.y() = exact[i].image.y() + rng.Uniform(amplitude);
      }
      std::vector<double> values;
      switch (id) {
        case StudyTableId::kTable31Lagrange: {
          const LinearCalibrationResult r = CalibrateLinear(noisy, w, h);
          if (r.IsUsable()) values = ParamValues(id, r.camera, r.cam_from_object);
          break;
        }
        case StudyTableId::kTable32Nonlinear: {
          const CalibrationResult r = CalibrateCamera(views, w, h, nonlinear_options);
          if (r.IsUsable()) {
            values = ParamValues(id, r.camera, r.views[0].cam_from_object);
            const auto sd = TableStddev(id, r.stddev, r.views[0].pose_stddev);
            for (size_t p = 0; p < sd.size(); ++p) reported_sum[p] += sd[p];
            ++reported_count;
          }
          break;
        }
        case StudyTableId::kTable33Lagrange: {
          const LinearPoseResult r = EstimatePoseLinear(cam, noisy);
          if (r.IsUsable()) values = ParamValues(id, cam, r.cam_from_object);
          break;
        }
        case StudyTableId::kTable33Nonlinear: {
          const PoseResult r = EstimatePose(cam, noisy);
          if (r.IsUsable()) {
            values = ParamValues(id, cam, r.cam_from_object);
            const auto sd = TableStddev(id, {}, r.stddev);
            for (size_t p = 0; p < sd.size(); ++p) reported_sum[p] += sd[p];
            ++reported_count;
          }
          break;
        }
      }
      if (values.empty())
        ++block.failures;
      else
        block.samples.push_back(std::move(values));
    }
    const double n = static_cast<double>(block.samples.size());
    for (size_t p = 0; p < names.size(); ++p) {
      ParameterSummary s;
      s.name = names[p];
      s.truth = truth[p];
      s.crlb_sd = crlb_unit[p] * block.noise_sigma;
      if (n > 0) {
        double sum = 0.0;
        s.min = INFINITY;
        s.max = -INFINITY;
        for (const auto& sample : block.samples) {
          sum += sample[p];
          s.min = std::min(s.min, sample[p]);
          s.max = std::max(s.max, sample[p]);
        }
        s.mean = sum / n;
        double ss = 0.0;
        for (const auto& sample : block.samples) ss += (sample[p] - s.mean) * (sample[p] - s.mean);
        s.sd = n > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
      }
      if (reported_count > 0) s.mean_reported_sd = reported_sum[p] / reported_count;
      block.params.push_back(s);
    }
    table.blocks.push_back(std::move(block));
    if (options.progress) {
      options.progress(static_cast<long>(level + 1) * options.trials,
                       static_cast<long>(options.eps.size()) * options.trials);
    }
  }
  table.status = Status::kOk;
  return table;
}

}  // namespace eyeinhand
