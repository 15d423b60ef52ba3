// Stage 1 of the demo (demo.h): joint zeros, RR-0994 ch. 2, on the simulated A.I.D. V5 cell.
#include <cmath>

#include "demo/demo_internal.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/sim/robot_cell.h"

namespace eyeinhand::demo_internal {
namespace {

// Numerical floor of a noise-free check: the searches of ch. 2 stop at 1e-9 rad windows.
constexpr double kZeroFloorDeg = 1e-6;

}  // namespace

Status RunZerosStage(const StageContext& ctx, DemoResult* result) {
  const auto t0 = Clock::now();
  ctx.progress("[1/4] joint zeros (ch. 2): simulated A.I.D. V5 cell, wrist camera, procedures (2.2), (2.3), (2.4)-(2.6)");
  DemoZerosStage& s = result->zeros;
  RobotCellOptions co;
  co.noise_sigma_px = ctx.options.zeros_noise_px;
  co.seed = static_cast<unsigned>(ctx.options.seed);
  SimulatedRobotCell cell(co);
  s.nominal = cell.nominal().Zeros();
  s.truth = cell.TrueZeros();
  s.report = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  if (s.report.status != Status::kOk)
    return Fail(result, s.report.status, "FindJointZeros: " + s.report.message);
  s.true_model = cell.true_robot();
  s.identified_model = cell.nominal();
  s.identified_model.SetZeros(s.report.zeros);
  ctx.progress(Format("      q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px left; %d moves, %d images",
                  s.report.q5.discrepancy_max_px, s.report.q23.discrepancy_max_px,
                  s.report.q4.discrepancy_max_px, s.report.moves, s.report.images));
  if (ctx.options.defect_run) {
    RobotCellOptions cd = co;
    cd.defects = RobotDefects::ReportLike();
    SimulatedRobotCell defect_cell(cd);
    s.defect_truth = defect_cell.TrueZeros();
    s.defect_report = FindJointZeros(defect_cell, defect_cell.nominal(), DefaultCheckPose(defect_cell.nominal()));
    s.has_defect_run = true;
    if (s.defect_report.status != Status::kOk)
      return Fail(result, s.defect_report.status, "FindJointZeros (defect cell): " + s.defect_report.message);
    ctx.progress(Format("      with non-concurrent axes (report-like defects): q0_5 %.3g px, q0_2/q0_3 %.3g px, q0_4 %.3g px left",
                    s.defect_report.q5.discrepancy_max_px, s.defect_report.q23.discrepancy_max_px,
                    s.defect_report.q4.discrepancy_max_px));
  }
  const ZeroSearchResult* searches[] = {&s.report.q23, &s.report.q4, &s.report.q5};
  const char* report_figures[kNumJoints] = {"", "~1 px left (axes not concurrent)", "~1 px left (axes not concurrent)",
                                            "", "exact (0 px)", ""};
  for (int i = 1; i <= 4; ++i) {
    double sd = 0.0;
    for (const ZeroSearchResult* r : searches)
      for (size_t k = 0; k < r->joints.size(); ++k)
        if (r->joints[k] == i) sd = r->predicted_sd[k];
    // Noise-free cell: the parabola's sd is rounding noise (1e-16 deg); the tolerance is the
    // search's numerical floor alone.
    if (ctx.options.zeros_noise_px == 0.0) sd = 0.0;
    result->estimates.push_back(Estimate("zeros", "q0_" + std::to_string(i + 1), "deg", DegFromRad(s.report.zeros[i]),
                                        DegFromRad(s.truth[i]), DegFromRad(sd), kZeroFloorDeg, report_figures[i]));
  }
  s.seconds = SecondsSince(t0);
  return Status::kOk;
}

}  // namespace eyeinhand::demo_internal
