// Subcommands of the `eyeinhand` tool register themselves here: each cmd_<verb>.cc defines one
// Command and registers it with a static EYEINHAND_REGISTER_COMMAND. A command's Setup adds its
// options to a CLI11 subcommand and returns the function that runs it after parsing.
//
// Exit codes (docs/cli.md): 0 success; 2 bad input (one line on stderr naming the file and the field
// or condition); 3 degenerate data or no convergence (one line saying which).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace eyeinhand::cli {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;

// Thrown by commands for a failure with a given exit code; main prints "eyeinhand <verb>: message".
struct CommandError {
  int exit_code;
  std::string message;
};

struct Command {
  std::string name;
  std::string description;
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& CommandRegistry();
bool RegisterCommand(Command command);

}  // namespace eyeinhand::cli

#define EYEINHAND_REGISTER_COMMAND(var, ...) \
  static const bool var = ::eyeinhand::cli::RegisterCommand(__VA_ARGS__)
