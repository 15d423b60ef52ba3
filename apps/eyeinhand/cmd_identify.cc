// eyeinhand identify IDENTIFY.json: general kinematic identification from camera observations
// (robot/identification.h); docs/cli.md, docs/formats.md.
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "command.h"
#include "progress_line.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/robot/identification.h"
#include "robot_cli_util.h"

namespace eyeinhand::cli {
namespace {

struct IdentifyArgs {
  std::string data;
  bool link_lengths = false;
  std::string require = "q0_2,q0_3,q0_4,q0_5";
  double pixel_sigma = 0.0;
  std::string out;
  std::string format = "text";
  bool quiet = false;
};

int RunIdentify(const IdentifyArgs& a) {
  const IdentifyData d = ReadIdentifyData(a.data);
  IdentificationOptions o;
  o.estimate_link_lengths = a.link_lengths;
  o.pixel_sigma = a.pixel_sigma > 0 ? a.pixel_sigma : d.pixel_sigma;
  o.pose_sigma = d.pose_sigma;
  o.noise_known = a.pixel_sigma > 0 || d.has_pixel_sigma;
  if (!a.require.empty() && a.require != "none") {
    std::stringstream ss(a.require);
    std::string item;
    while (std::getline(ss, item, ',')) o.required.push_back(item);
  }
  ProgressLine progress("identify", a.quiet);
  o.progress = progress.Callback();
  const IdentificationResult r = IdentifyKinematics(d.problem, o);
  progress.Finish();
  if (r.status == Status::kInvalidInput) throw CommandError{kExitBadInput, a.data + ": " + r.message};
  if (r.status != Status::kOk) throw CommandError{kExitFailed, a.data + ": " + std::string(StatusName(r.status)) + ": " + r.message};
  nlohmann::json j = IdentificationResultToJson(r);
  j["data"] = a.data;
  j["configurations"] = static_cast<int>(d.problem.configurations.size());
  if (!a.out.empty()) WriteFileAtomically(a.out, j.dump(2) + "\n");
  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::printf("%zu configurations, %d residuals, rms %.3g px, sigma %.3g, rank %d of %d\n",
                d.problem.configurations.size(), r.num_residuals, r.rms_px, r.sigma, r.rank, r.num_candidates);
    for (const auto& z : r.zeros) {
      if (z.identified) std::printf("%s = %.6f deg (sd %.2e deg)\n", z.name.c_str(), DegFromRad(z.value), DegFromRad(z.sd));
      else std::printf("%s not identifiable: %s (kept at %.6f deg)\n", z.name.c_str(), z.reason.c_str(), DegFromRad(z.value));
    }
    for (const auto& l : r.lengths)
      std::printf("%s = %.4f (sd %.2e)%s\n", l.name.c_str(), l.value, l.sd, l.identified ? "" : (" not identifiable: " + l.reason).c_str());
    if (!a.out.empty()) std::printf("wrote %s\n", a.out.c_str());
  }
  return kExitOk;
}

Command MakeIdentifyCommand() {
  return {"identify", "General kinematic identification (joint zeros, optionally lengths) from camera observations",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<IdentifyArgs>();
            sub.add_option("IDENTIFY.json", a->data, "Joint vectors + image points or camera poses (docs/formats.md)")
                ->required();
            sub.add_flag("--estimate-link-lengths", a->link_lengths, "Also estimate the non-zero translations of the joints");
            sub.add_option("--require", a->require,
                           "Parameters that must be identifiable (comma-separated, or none); exit 3 otherwise")
                ->capture_default_str();
            sub.add_option("--pixel-sigma", a->pixel_sigma, "Known pixel noise sigma (px); default: the file's, else a posteriori");
            MarkOutput(sub.add_option("--out", a->out, "Write the result JSON here (atomically)"));
            sub.add_flag("--quiet", a->quiet, "No progress line on stderr (shown only on a terminal)");
            AddFormatOption(sub, &a->format);
            return [a] { return RunIdentify(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kIdentifyRegistered, MakeIdentifyCommand());

}  // namespace
}  // namespace eyeinhand::cli
