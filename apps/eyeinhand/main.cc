// eyeinhand: calibrate a camera carried by a robot arm, end to end (INRIA RR-0994 and beyond).
// One binary, one subcommand per cmd_<verb>.cc; see docs/cli.md.
#include <iostream>

#include "command.h"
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
    try {
      return run();
    } catch (const CommandError& e) {
      std::cerr << current << ": " << e.message << "\n";
      return e.exit_code;
    } catch (const eyeinhand::InputError& e) {
      std::cerr << current << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const eyeinhand::InvalidArgument& e) {
      std::cerr << current << ": invalid argument: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << current << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  return kExitBadInput;
}
