// RR-0994 end to end on a simulated cell (demo.h, docs/demo.md): the options, the summary rows and
// the order of the stages.
#include "demo/demo.h"

#include <cmath>
#include <sstream>

#include "demo/demo_internal.h"

namespace eyeinhand {
namespace demo_internal {

DemoEstimate Estimate(const std::string& stage, const std::string& name, const std::string& unit, double estimate,
                      double truth, double sd, double floor, const std::string& report, bool checked, double error) {
  DemoEstimate e;
  e.stage = stage;
  e.name = name;
  e.unit = unit;
  e.estimate = estimate;
  e.truth = truth;
  e.sd = sd;
  e.report = report;
  e.checked = checked;
  e.tolerance = kSigmas * sd + floor;
  if (std::isnan(error)) error = estimate - truth;
  e.within = !checked || (std::isfinite(error) && std::abs(error) <= e.tolerance);
  return e;
}

StageContext MakeStageContext(const DemoOptions& options) {
  StageContext ctx{options,
                   [sink = options.progress](const std::string& line) {
                     if (sink) sink(line);
                   },
                   DefaultRr0994Scene(), {}, {}, {}};
  ctx.bias_options.radius = ctx.scene.target.radius;
  // A 640 x 480 camera with the barrel distortion of a short lens (OpenCV model, k3 = 0).
  ctx.board_camera = Camera::OpenCv({.fx = 800.0, .fy = 790.0, .cx = 322.0, .cy = 236.0,
                                     .k1 = -0.25, .k2 = 0.09, .width = 640, .height = 480});
  ctx.board.rows = 6;
  ctx.board.cols = 9;
  ctx.board.square = 25.0;  // mm, the robot's unit
  return ctx;
}

}  // namespace demo_internal

const GrayImage& DemoCameraStage::Image(int k) const {
  if (k < static_cast<int>(images.size())) return images[k].image;
  return board_images.at(k - images.size()).image;
}

bool DemoOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (target != DemoTarget::kDisks && target != DemoTarget::kChessboard) return fail("unknown target");
  if (!(image_noise >= 0.0) || image_noise > 50.0) return fail("image_noise must be in [0, 50] grey levels");
  if (!(zeros_noise_px >= 0.0) || zeros_noise_px > 5.0) return fail("zeros_noise_px must be in [0, 5] px");
  if (handeye_poses < 6 || handeye_poses > 8)
    return fail("handeye_poses must be in [6, 8] (the demo's wrist-rotation set; >= 6 for the cross-validation)");
  if (!(wrist_rotation_deg >= 1.0) || wrist_rotation_deg > 8.0)
    return fail("wrist_rotation_deg must be in [1, 8] (the target must stay in the image)");
  if (!(target_distance_mm >= 400.0) || target_distance_mm > 2000.0)
    return fail("target_distance_mm must be in [400, 2000]");
  return true;
}

DemoResult RunDemo(const DemoOptions& options) {
  using namespace demo_internal;
  const auto t_all = Clock::now();
  DemoResult result;
  std::string why;
  if (!options.IsValid(&why)) {
    result.status = Status::kInvalidInput;
    result.failed_stage = "options";
    result.message = why;
    return result;
  }
  const StageContext ctx = MakeStageContext(options);
  const std::pair<const char*, Status (*)(const StageContext&, DemoResult*)> stages[] = {
      {"zeros", RunZerosStage}, {"camera", RunCameraStage}, {"handeye", RunHandEyeStage},
      {"validation", RunValidationStage}};
  for (const auto& [name, run] : stages) {
    const Status s = run(ctx, &result);
    if (s != Status::kOk) {
      result.status = s;
      result.failed_stage = name;
      result.seconds = SecondsSince(t_all);
      return result;
    }
  }
  result.all_within = true;
  for (const DemoEstimate& e : result.estimates) result.all_within = result.all_within && e.within;
  result.status = Status::kOk;
  result.seconds = SecondsSince(t_all);
  if (!result.all_within) {
    std::ostringstream os;
    os << "outside 3 sd:";
    for (const DemoEstimate& e : result.estimates)
      if (!e.within) os << " " << e.stage << "/" << e.name;
    result.message = os.str();
  }
  return result;
}

}  // namespace eyeinhand
