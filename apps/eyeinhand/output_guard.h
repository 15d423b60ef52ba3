// The output guard of the CLI: every file a command writes goes through it, and so does stdout.
//
// - Inputs: every value of every option of the parsed subcommand that names an existing file is an
//   input (plus any a command adds with AddInput). An output path naming an input (the same path, a
//   hard link, a symbolic link, "dir/../x") or another output of the same run is refused with exit
//   2 before anything is written, and again at the moment a file is staged.
// - Writes: Stage() writes a temporary file beside the target (".NAME.PID.RANDOM.eyeinhand-tmp"),
//   fsyncs it and keeps it; Commit() renames every staged file onto its target and fsyncs the
//   folders. main() commits only when the command returns 0 and its stdout was written; otherwise
//   the temporaries are removed, so a failed or killed run leaves every previous output file
//   byte-identical. A temporary left by a killed run (its process no longer exists) is removed the
//   next time a run writes the same target.
// - stdout: captured while the command runs and copied to the real stdout only when it succeeded;
//   a write error on stdout (a full disk, a closed pipe) is exit 2 and no output file is committed.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace eyeinhand::cli {

// Marks a CLI option as an output file path (or, with `folder`, an output folder). Returns it.
CLI::Option* MarkOutput(CLI::Option* option, bool folder = false);

class OutputGuard {
 public:
  // Collects the inputs of the parsed subcommand `sub` (and its parsed subcommands) and checks
  // every marked output option: not empty, not a folder (files), its folder exists, not an input,
  // not another output. Throws CommandError(kExitBadInput).
  void Begin(const CLI::App& sub);
  // An input file the command read whose path was not an option value (e.g. named inside a file).
  void AddInput(const std::string& path);
  // Checks an output path that is not an option value (e.g. a default derived from --out), so that
  // a conflict is reported before the command computes; `what` names it in messages.
  void Declare(const std::string& path, const std::string& what);
  // Writes `content` to a fsynced temporary beside `path` (checked as Declare does).
  void Stage(const std::string& path, std::string_view content);
  // Renames the staged files onto their targets (in staging order) and fsyncs their folders.
  void Commit();
  // Removes the staged temporaries (every failure path).
  void Abort() noexcept;
  ~OutputGuard() { Abort(); }

  const std::vector<std::string>& inputs() const { return inputs_; }

 private:
  struct Staged {
    std::string target, temp;
  };
  void Check(const std::string& path, const std::string& what) const;
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, std::string>> declared_;  // path, what
  std::vector<Staged> staged_;
};

// The guard of the current run (one command per process).
OutputGuard& Outputs();

// Removes temporaries of `target` left by runs that no longer exist; returns how many.
int RemoveStaleTemporaries(const std::string& target);

// Redirects stdout (file descriptor 1, so printf and std::cout alike) into memory until Finish.
class StdoutCapture {
 public:
  StdoutCapture();
  ~StdoutCapture();
  // Restores stdout; with `emit`, copies what was captured to it. Returns false with `error` set
  // when that write failed.
  bool Finish(bool emit, std::string* error);

 private:
  int saved_fd_ = -1;
  int capture_fd_ = -1;
};

}  // namespace eyeinhand::cli
