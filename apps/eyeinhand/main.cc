// eyeinhand: calibrate a camera carried by a robot arm, end to end (INRIA RR-0994 and beyond).
// One binary, one subcommand per cmd_<verb>.cc; see docs/cli.md.
#include <iostream>
#include <new>

#include "cli_util.h"
#include "command.h"
#include "output_guard.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand::cli {

std::vector<Command>& CommandRegistry() {
  static std::vector<Command> registry;
  return registry;
}

bool RegisterCommand(Command command) {
  CommandRegistry().push_back(std::move(command));
  return true;
}

}  // namespace eyeinhand::cli

int main(int argc, char** argv) {
  using namespace eyeinhand::cli;
  using eyeinhand::OneLine;
  CLI::App app{"eyeinhand: calibrate a camera carried by a robot arm (joint zeros, intrinsics, "
               "hand-eye, validation), after INRIA report RR-0994",
               "eyeinhand"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "eyeinhand 0.1.0");
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  std::string current = "eyeinhand";
  try {
    for (const Command& cmd : CommandRegistry()) {
      CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
      runners.emplace_back(sub, cmd.setup(*sub));
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version exit 0; usage errors are bad input (exit 2) with one line on stderr.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "eyeinhand: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    current = "eyeinhand " + sub->get_name();
    // stdout is held back until the command succeeded; output files are committed after it.
    StdoutCapture capture;
    int code = kExitBadInput;
    try {
      Outputs().Begin(*sub);
      code = run();
    } catch (const CommandError& e) {
      std::cerr << current << ": " << OneLine(e.message) << "\n";
      code = e.exit_code;
    } catch (const eyeinhand::InputError& e) {
      std::cerr << current << ": " << OneLine(e.what()) << "\n";
      code = kExitBadInput;
    } catch (const eyeinhand::InvalidArgument& e) {
      std::cerr << current << ": invalid argument: " << OneLine(e.what()) << "\n";
      code = kExitBadInput;
    } catch (const std::bad_alloc&) {
      std::cerr << current << ": out of memory\n";
      code = 1;
    } catch (const std::exception& e) {
      std::cerr << current << ": internal error: " << OneLine(e.what()) << "\n";
      code = 1;
    }
    std::string why;
    if (code != kExitOk) {
      capture.Finish(false, &why);
      Outputs().Abort();
      return code;
    }
    if (!capture.Finish(true, &why)) {
      Outputs().Abort();
      std::cerr << current << ": stdout: write failed (" << why << ")\n";
      return kExitBadInput;
    }
    try {
      Outputs().Commit();
    } catch (const CommandError& e) {
      std::cerr << current << ": " << OneLine(e.message) << "\n";
      return e.exit_code;
    }
    return kExitOk;
  }
  return kExitBadInput;
}
