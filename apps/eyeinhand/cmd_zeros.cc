// eyeinhand zeros --simulate: the joint-zero procedures of RR-0994 ch. 2 ((2.2), (2.3), (2.4)-(2.6),
// the check of sec. 2.5) on a simulated cell, compared with the general identification on the same
// cell and noise; docs/cli.md and docs/robot.md.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/robot/identification.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/sim/robot_cell.h"
#include "robot_cli_util.h"
#include "zeros_json.h"

namespace eyeinhand::cli {
namespace {

struct ZerosArgs {
  bool simulate = false;
  std::string robot = "aid-v5";
  std::string true_offsets;
  std::string defects = "none";
  double noise = 0.0;
  unsigned seed = 1;
  int configurations = 50;
  std::string write_identify_data;
  std::string format = "text";
};

RobotDefects ParseDefects(const std::string& text) {
  if (text == "none" || text.empty()) return {};
  if (text == "report") return RobotDefects::ReportLike();
  RobotDefects d;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw CommandError{kExitBadInput, "--defects: '" + item + "' is not KEY=MM (keys: axis4, axis5, dl1, dl2, dl3)"};
    const std::string key = item.substr(0, eq);
    const double v = ParseNumberList(item.substr(eq + 1), 1, "--defects " + key)[0];
    if (std::abs(v) > 50.0) throw CommandError{kExitBadInput, "--defects " + key + ": |value| must be <= 50 mm"};
    if (key == "axis4") d.axis4_offset = v;
    else if (key == "axis5") d.axis5_offset = v;
    else if (key == "dl1") d.d_l1 = v;
    else if (key == "dl2") d.d_l2 = v;
    else if (key == "dl3") d.d_l3 = v;
    else throw CommandError{kExitBadInput, "--defects: unknown key '" + key + "' (keys: axis4, axis5, dl1, dl2, dl3; or none, report)"};
  }
  return d;
}

int RunZeros(const ZerosArgs& a) {
  if (!a.simulate) throw CommandError{kExitBadInput, "only --simulate is implemented (a real cell plugs into robot/joint_zeros.h CameraRobot)"};
  if (!(a.noise == 0.0 || (a.noise >= 1e-6 && a.noise <= 100.0)))
    throw CommandError{kExitBadInput, "--noise must be 0 or in [1e-6, 100] (pixels)"};
  if (a.configurations < 10 || a.configurations > 10000)
    throw CommandError{kExitBadInput, "--configurations must be in [10, 10000]"};
  RobotCellOptions o;
  o.nominal = LoadRobotOption(a.robot);
  {
    const InverseKinematicsResult ik = InverseKinematics::Create(o.nominal);
    if (!ik.IsUsable())
      throw CommandError{kExitBadInput, a.robot + ": the procedures need a concurrent wrist: " + ik.message};
  }
  if (!a.true_offsets.empty()) {
    const auto v = ParseNumberList(a.true_offsets, kNumJoints, "--true-offsets-deg");
    for (int i = 0; i < kNumJoints; ++i) {
      if (std::abs(v[i]) > 4.0) throw CommandError{kExitBadInput, "--true-offsets-deg: |offset| must be <= 4 deg (the search bracket is +-5 deg)"};
      o.true_offsets[i] = RadFromDeg(v[i]);
    }
  }
  o.defects = ParseDefects(a.defects);
  o.noise_sigma_px = a.noise;
  o.seed = a.seed;
  SimulatedRobotCell cell(o);
  const JointVector truth = cell.TrueZeros();
  const JointZeroReport rep = FindJointZeros(cell, cell.nominal(), DefaultCheckPose(cell.nominal()));
  if (rep.status != Status::kOk)
    throw CommandError{kExitFailed, std::string(StatusName(rep.status)) + ": " + rep.message};
  // The general identification on the same robot and noise (a fresh cell with the same seed).
  SimulatedRobotCell cell2(o);
  const IdentificationProblem problem = SimulateIdentificationProblem(cell2, a.configurations, a.seed + 1);
  IdentificationOptions io;
  io.pixel_sigma = a.noise > 0 ? a.noise : 1.0;
  io.noise_known = a.noise > 0;
  io.estimate_link_lengths = o.defects.Any();
  const IdentificationResult id = IdentifyKinematics(problem, io);
  if (id.zeros.size() != static_cast<size_t>(kNumJoints))
    throw CommandError{kExitFailed, "general identification: " + std::string(StatusName(id.status)) + ": " + id.message};

  nlohmann::json j;
  j["robot"] = cell.nominal().name();
  j["noise_px"] = a.noise;
  j["seed"] = a.seed;
  j["defects"] = {{"axis4_offset_mm", o.defects.axis4_offset}, {"axis5_offset_mm", o.defects.axis5_offset},
                  {"dl1_mm", o.defects.d_l1}, {"dl2_mm", o.defects.d_l2}, {"dl3_mm", o.defects.d_l3}};
  j["nominal_zeros_deg"] = JsonArray(cell.nominal().Zeros() * (180.0 / kPi));
  j["true_zeros_deg"] = JsonArray(truth * (180.0 / kPi));
  j["identified_zeros_deg"] = JsonArray(rep.zeros * (180.0 / kPi));
  j["errors_deg"] = JsonArray((rep.zeros - truth) * (180.0 / kPi));
  {
    JointVector sd;
    for (int i = 0; i < kNumJoints; ++i) sd[i] = std::sqrt(std::max(0.0, rep.covariance(i, i)));
    j["predicted_sd_deg"] = JsonArray(sd * (180.0 / kPi));
  }
  j["procedures"] = {{"q0_5 (2.2)", SearchJson(rep.q5, truth)},
                     {"q0_2,q0_3 (2.3)", SearchJson(rep.q23, truth)},
                     {"q0_4 (2.4)-(2.6)", SearchJson(rep.q4, truth)}};
  j["check_2_5"] = {{"status", std::string(StatusName(rep.check.status))},
                    {"num_solutions", rep.check.num_solutions},
                    {"configurations", rep.check.labels},
                    {"max_discrepancy_px", JsonNumber(rep.check.max_discrepancy_px)}};
  j["moves"] = rep.moves;
  j["images"] = rep.images;
  nlohmann::json g = IdentificationResultToJson(id);
  g["configurations"] = static_cast<int>(problem.configurations.size());
  nlohmann::json errs = nlohmann::json::array();
  for (int i = 0; i < kNumJoints; ++i)
    errs.push_back(id.zeros[i].identified ? JsonNumber(DegFromRad(id.zeros[i].value - truth[i])) : nlohmann::json(nullptr));
  g["errors_deg"] = errs;
  g["moves"] = static_cast<int>(problem.configurations.size());
  g["images"] = static_cast<int>(problem.configurations.size());
  j["general_identification"] = g;
  if (!a.write_identify_data.empty()) {
    const nlohmann::json truth_json = {{"true_zeros_deg", JsonArray(truth * (180.0 / kPi))},
                                       {"wrist_from_cam", TransformToJson(cell.options().wrist_from_cam)},
                                       {"base_from_object", TransformToJson(cell.base_from_object())}};
    WriteFileAtomically(a.write_identify_data, IdentifyDataToJson(problem, io.pixel_sigma, truth_json).dump(1) + "\n");
  }
  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::printf("robot %s, noise %.3g px, seed %u, defects %s\n", j["robot"].get<std::string>().c_str(), a.noise,
                a.seed, a.defects.c_str());
    std::printf("%-6s %12s %12s %12s %12s %14s %12s\n", "zero", "true deg", "found deg", "error deg", "pred. sd",
                "general err", "general sd");
    for (int i = 0; i < kNumJoints; ++i) {
      const bool id_ok = id.zeros[i].identified;
      const bool found = i >= 1 && i <= 4;
      char gen_err[32] = "not ident.", gen_sd[32] = "";
      if (id_ok) {
        std::snprintf(gen_err, sizeof gen_err, "%.2e", DegFromRad(id.zeros[i].value - truth[i]));
        std::snprintf(gen_sd, sizeof gen_sd, "%.2e", DegFromRad(id.zeros[i].sd));
      }
      char sd[32] = "nominal";
      if (found) std::snprintf(sd, sizeof sd, "%.2e", DegFromRad(std::sqrt(std::max(0.0, rep.covariance(i, i)))));
      std::printf("q0_%d   %12.6f %12.6f %12.2e %12s %14s %12s\n", i + 1, DegFromRad(truth[i]), DegFromRad(rep.zeros[i]),
                  DegFromRad(rep.zeros[i] - truth[i]), sd, gen_err, gen_sd);
    }
    std::printf("discrepancy max px: q0_5 %.3g, q0_2/q0_3 %.3g, q0_4 %.3g; sec. 2.5 check %.3g px over %d solutions\n",
                rep.q5.discrepancy_max_px, rep.q23.discrepancy_max_px, rep.q4.discrepancy_max_px,
                rep.check.max_discrepancy_px, rep.check.num_solutions);
    std::printf("measured noise %.3g px; images per configuration q0_5 %d, q0_2/q0_3 %d, q0_4 %d\n", rep.q5.noise_px,
                rep.q5.images_per_configuration, rep.q23.images_per_configuration, rep.q4.images_per_configuration);
    std::printf("cost: %d moves, %d images (q0_5 %d/%d, q0_2/q0_3 %d/%d, q0_4 %d/%d; general: %zu)\n", rep.moves,
                rep.images, rep.q5.moves, rep.q5.images, rep.q23.moves, rep.q23.images, rep.q4.moves, rep.q4.images,
                problem.configurations.size());
    if (!a.write_identify_data.empty()) std::printf("wrote %s\n", a.write_identify_data.c_str());
  }
  return kExitOk;
}

Command MakeZerosCommand() {
  return {"zeros", "Joint zeros with the wrist camera, RR-0994 ch. 2 (simulated cell)",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<ZerosArgs>();
            sub.add_flag("--simulate", a->simulate, "Run on a simulated cell (required)");
            sub.add_option("--robot", a->robot, "Preset or ROBOT.json (concurrent wrist)")->capture_default_str();
            sub.add_option("--true-offsets-deg", a->true_offsets,
                           "True zero - nominal zero, six values in degrees (default 0.6,-1.2,0.8,1.5,-0.9,0.7)");
            sub.add_option("--defects", a->defects,
                           "none | report | axis4=MM,axis5=MM,dl1=MM,dl2=MM,dl3=MM")->capture_default_str();
            sub.add_option("--noise", a->noise, "Gaussian pixel noise sigma (px)")->capture_default_str();
            sub.add_option("--seed", a->seed, "Random seed")->capture_default_str();
            sub.add_option("--configurations", a->configurations,
                           "Configurations of the general identification")->capture_default_str();
            MarkOutput(sub.add_option("--write-identify-data", a->write_identify_data,
                                      "Write the general identification's data as IDENTIFY.json (for `eyeinhand identify`)"));
            AddFormatOption(sub, &a->format);
            return [a] { return RunZeros(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kZerosRegistered, MakeZerosCommand());

}  // namespace
}  // namespace eyeinhand::cli
