// eyeinhand simulate: the simulation study of RR-0994 (Tables 3.1, 3.2, 3.3), printed in the
// report's layout beside the report's numbers and the Cramer-Rao standard deviations.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli_util.h"
#include "progress_line.h"
#include "eyeinhand/sim/rr0994_study.h"

namespace eyeinhand::cli {
namespace {

std::string TableKey(StudyTableId id) {
  switch (id) {
    case StudyTableId::kTable31Lagrange: return "3.1";
    case StudyTableId::kTable32Nonlinear: return "3.2";
    case StudyTableId::kTable33Lagrange: return "3.3-lagrange";
    case StudyTableId::kTable33Nonlinear: return "3.3-nonlinear";
  }
  return "";
}

const ReportRow* FindReportRow(StudyTableId id, double eps, const std::string& name) {
  for (const ReportBlock& b : ReportTable(id)) {
    if (std::abs(b.eps - eps) > 1e-9) continue;
    for (const ReportRow& r : b.rows)
      if (name == r.name) return &r;
  }
  return nullptr;
}

void PrintTable(const StudyTable& t) {
  std::printf("\n%s\n", t.title.c_str());
  for (const StudyBlock& b : t.blocks) {
    const double a = t.noise == NoiseConvention::kPlusMinusEps ? b.eps : 0.5 * b.eps;
    std::printf("\n  eps = %.1f px: noise uniform in [-%.2f, +%.2f] px (sigma %.3f px), %d trials, %d failed\n",
                b.eps, a, a, b.noise_sigma, b.trials, b.failures);
    std::printf("  %-7s %9s | %9s %7s %9s %9s | %9s %7s %9s %9s | %7s %8s\n", "", "true", "mean",
                "sd", "min", "max", "RR mean", "RR sd", "RR min", "RR max", "CRLB", "rep. sd");
    for (const ParameterSummary& p : b.params) {
      std::printf("  %-7s %9.3f | %9.3f %7.3f %9.3f %9.3f |", p.name.c_str(), p.truth, p.mean, p.sd,
                  p.min, p.max);
      if (const ReportRow* r = FindReportRow(t.id, b.eps, p.name))
        std::printf(" %9.3f %7.2f %9.2f %9.2f |", r->mean, r->sd, r->min, r->max);
      else
        std::printf(" %9s %7s %9s %9s |", "-", "-", "-", "-");
      std::printf(" %7.3f", p.crlb_sd);
      if (p.mean_reported_sd >= 0.0)
        std::printf(" %8.3f\n", p.mean_reported_sd);
      else
        std::printf(" %8s\n", "-");
    }
  }
}

nlohmann::json TableToJson(const StudyTable& t) {
  nlohmann::json jt;
  jt["id"] = TableKey(t.id);
  jt["title"] = t.title;
  jt["noise_convention"] = NoiseConventionName(t.noise);
  jt["blocks"] = nlohmann::json::array();
  for (const StudyBlock& b : t.blocks) {
    nlohmann::json jb;
    jb["eps"] = b.eps;
    jb["noise_sigma"] = b.noise_sigma;
    jb["trials"] = b.trials;
    jb["failures"] = b.failures;
    jb["params"] = nlohmann::json::array();
    for (std::size_t k = 0; k < b.params.size(); ++k) {
      const ParameterSummary& p = b.params[k];
      nlohmann::json jp = {{"name", p.name}, {"truth", p.truth}, {"mean", p.mean}, {"sd", p.sd},
                           {"min", p.min},   {"max", p.max},     {"crlb_sd", p.crlb_sd}};
      if (p.mean_reported_sd >= 0.0) jp["reported_sd"] = p.mean_reported_sd;
      if (const ReportRow* r = FindReportRow(t.id, b.eps, p.name))
        jp["report"] = {{"mean", r->mean}, {"sd", r->sd}, {"min", r->min}, {"max", r->max}};
      // The estimate of every successful trial (the report's histograms against the CRLB).
      nlohmann::json samples = nlohmann::json::array();
      for (const std::vector<double>& trial : b.samples) samples.push_back(trial[k]);
      jp["samples"] = std::move(samples);
      jb["params"].push_back(jp);
    }
    jt["blocks"].push_back(jb);
  }
  return jt;
}

struct SimulateArgs {
  std::string table = "all";
  int trials = 100;
  std::uint64_t seed = 1;
  std::string format;
  std::string noise = "half";
  double pitch = 0.0;
  bool quiet = false;
};

int RunSimulate(const SimulateArgs& args) {
  StudyOptions options;
  options.trials = args.trials;
  options.seed = args.seed;
  options.noise = args.noise == "full" ? NoiseConvention::kPlusMinusEps : NoiseConvention::kPlusMinusHalfEps;
  std::string why;
  if (!options.IsValid(&why)) throw CommandError{kExitBadInput, "--trials/--eps: " + why};
  Rr0994Scene scene = DefaultRr0994Scene();
  if (args.pitch > 0.0) scene.target.pitch = args.pitch;
  const Camera& cam = scene.camera;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& obs : scene.ExactObservations()) {
    if (obs.image.x() < -0.5 || obs.image.y() < -0.5 || obs.image.x() > cam.width() - 0.5 ||
        obs.image.y() > cam.height() - 0.5)
      throw CommandError{kExitBadInput, "--pitch: the target does not fit in the image"};
    lo = lo.cwiseMin(obs.image);
    hi = hi.cwiseMax(obs.image);
  }
  // The study needs a target image that determines the parameters: a few pixels of spread is
  // degenerate (the Cramer-Rao bound diverges), refused before running.
  constexpr double kMinSpreadPx = 10.0;
  if ((hi - lo).minCoeff() < kMinSpreadPx) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "--pitch %g: degenerate: the target's image spans %.3g x %.3g px (need >= %g px)",
                  args.pitch, hi.x() - lo.x(), hi.y() - lo.y(), kMinSpreadPx);
    throw CommandError{kExitFailed, buf};
  }
  std::vector<StudyTableId> ids;
  if (args.table == "3.1" || args.table == "all") ids.push_back(StudyTableId::kTable31Lagrange);
  if (args.table == "3.2" || args.table == "all") ids.push_back(StudyTableId::kTable32Nonlinear);
  if (args.table == "3.3" || args.table == "all") {
    ids.push_back(StudyTableId::kTable33Lagrange);
    ids.push_back(StudyTableId::kTable33Nonlinear);
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<StudyTable> tables;
  {
    ProgressLine progress("simulate", args.quiet);
    options.progress = progress.Callback();
    for (StudyTableId id : ids) {
      progress.SetLabel("simulate: " + StudyTableTitle(id));
      tables.push_back(RunStudyTable(id, scene, options));
      if (!tables.back().IsUsable()) throw CommandError{kExitBadInput, tables.back().message};
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // No NaN/Inf in an output: a non-finite summary means the scene is degenerate for that table.
  for (const StudyTable& table : tables)
    for (const StudyBlock& b : table.blocks) {
      if (b.trials > 0 && b.failures == b.trials)
        throw CommandError{kExitFailed, table.title + ": degenerate: every trial failed at eps = " +
                                            std::to_string(b.eps) + " px"};
      for (const ParameterSummary& p : b.params)
        if (!std::isfinite(p.crlb_sd) || (b.failures < b.trials && !(std::isfinite(p.mean) && std::isfinite(p.sd))))
          throw CommandError{kExitFailed, table.title + ": degenerate: parameter " + p.name +
                                              " has no finite estimate or Cramer-Rao bound in this scene"};
    }

  const auto& t = scene.target;
  if (args.format == "json") {
    nlohmann::json j;
    j["seed"] = args.seed;
    j["trials"] = args.trials;
    j["noise_convention"] = NoiseConventionName(options.noise);
    j["scene"] = {{"rows", t.rows}, {"cols", t.cols}, {"pitch_mm", t.pitch},
                  {"origin_mm", {t.origin.x(), t.origin.y()}}, {"stage_z_mm", t.stage_z},
                  {"points", t.rows * t.cols * static_cast<int>(t.stage_z.size())}};
    j["elapsed_s"] = seconds;
    j["tables"] = nlohmann::json::array();
    for (const auto& table : tables) j["tables"].push_back(TableToJson(table));
    PrintJson(j);
    return kExitOk;
  }
  std::printf("RR-0994 simulation study: %d trials per noise level, seed %llu\n", args.trials,
              static_cast<unsigned long long>(args.seed));
  std::printf("True model: Xc=121 Yc=141 Fx=400 Fy=500 Kd=0, Xo=-100 Yo=-120 Zo=500 mm, "
              "T=(14.912, 16.920, 31.362) deg\n");
  std::printf("Target: %dx%d grid, pitch %.1f mm, at %zu stage positions z = 0..%.0f mm (%d points, "
              "all inside 256x256)\n",
              t.rows, t.cols, t.pitch, t.stage_z.size(), t.stage_z.back(),
              t.rows * t.cols * static_cast<int>(t.stage_z.size()));
  std::printf("Noise convention: %s (--noise full: uniform in [-eps, +eps]; half: in [-eps/2, +eps/2])\n",
              args.noise.c_str());
  std::printf("Columns: this run (mean, sd, min, max) | the report's printed numbers | Cramer-Rao sd for "
              "this geometry and noise | mean sd reported by the covariance\n");
  for (const auto& table : tables) PrintTable(table);
  std::printf("\n%zu tables, %.3f s\n", tables.size(), seconds);
  return kExitOk;
}

EYEINHAND_REGISTER_COMMAND(kSimulate, Command{
    "simulate",
    "Run the simulation study of RR-0994 (Tables 3.1, 3.2, 3.3) beside the report's numbers",
    [](CLI::App& sub) -> std::function<int()> {
      auto args = std::make_shared<SimulateArgs>();
      sub.add_option("--table", args->table, "Which table")
          ->check(CLI::IsMember({"3.1", "3.2", "3.3", "all"}))
          ->capture_default_str();
      sub.add_option("--trials", args->trials, "Trials per noise level")
          ->check(CLI::Range(2, 1000000))
          ->capture_default_str();
      sub.add_option("--seed", args->seed, "Random seed")->capture_default_str();
      sub.add_option("--noise", args->noise,
                     "Meaning of 'uniform noise of maximum amplitude eps': half = [-eps/2, eps/2], "
                     "full = [-eps, eps]")
          ->check(CLI::IsMember({"half", "full"}))
          ->capture_default_str();
      sub.add_option("--pitch", args->pitch, "Grid pitch in mm (default 32)")
          ->check(CLI::PositiveNumber);
      AddFormatOption(sub, &args->format);
      sub.add_flag("--quiet", args->quiet, "No progress line on stderr (shown only on a terminal)");
      return [args] { return RunSimulate(*args); };
    }});

}  // namespace
}  // namespace eyeinhand::cli
