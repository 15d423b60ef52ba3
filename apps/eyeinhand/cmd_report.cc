// eyeinhand report RESULT.json [--out report.html]: one self-contained HTML page with the plots and
// tables of a result file of the tool (docs/report.md).
#include <iostream>
#include <string>
#include <vector>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/io/json_util.h"
#include "output_guard.h"
#include "report/html_report.h"

namespace eyeinhand::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> inputs;
  std::string out;
  std::string title;
};

int RunReport(const ReportArgs& a) {
  std::vector<JsonDocument> docs;
  for (const std::string& in : a.inputs) {
    JsonDocument doc = ReadJsonFile(in);
    const report::ResultKind kind = report::DetectResultKind(doc);
    docs.push_back(std::move(doc));
    // A demo.json brings the stage files written beside it.
    if (kind == report::ResultKind::kDemo)
      for (JsonDocument& stage : report::ReadDemoStageFiles(in)) {
        Outputs().AddInput(stage.file);  // --out may not name a stage file either
        docs.push_back(std::move(stage));
      }
  }
  std::string title = a.title;
  if (title.empty()) {
    title = "eyeinhand report:";
    for (const std::string& in : a.inputs) title += " " + in;
  }
  const std::string html = report::ReportPage(title, docs);
  // Both go through the output guard: the page (or stdout) appears only when the run succeeded.
  if (a.out.empty()) {
    std::cout << html;
  } else {
    WriteFileAtomically(a.out, html);
    std::cerr << "wrote " << a.out << "\n";
  }
  return kExitOk;
}

EYEINHAND_REGISTER_COMMAND(kReportRegistered,
                           Command{"report",
                                   "An HTML page with the plots of result files (calibrate, handeye, validate, "
                                   "zeros, simulate, demo)",
                                   [](CLI::App& sub) -> std::function<int()> {
                                     auto a = std::make_shared<ReportArgs>();
                                     sub.add_option("RESULT.json", a->inputs,
                                                    "result files of eyeinhand, one section each")
                                         ->required();
                                     MarkOutput(sub.add_option("--out", a->out, "write the page here (default: stdout)"));
                                     sub.add_option("--title", a->title, "title of the page");
                                     return [a] { return RunReport(*a); };
                                   }});

}  // namespace
}  // namespace eyeinhand::cli
