// A progress line on stderr for long runs: printed only when stderr is a terminal, not with
// --quiet, and only once the run has lasted about a second; redrawn at most 10 times a second and
// erased when done, so that the command's output is unchanged.
#pragma once

#include <chrono>
#include <string>

#include "eyeinhand/util/progress.h"

namespace eyeinhand::cli {

class ProgressLine {
 public:
  ProgressLine(std::string label, bool quiet);
  ~ProgressLine() { Finish(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void Update(long done, long total);
  // Erases the line (if drawn) and stops drawing; before printing the command's output.
  void Finish();
  void SetLabel(std::string label) { label_ = std::move(label); }
  // A ProgressCallback that updates this line.
  ProgressCallback Callback() {
    return [this](long done, long total) { Update(done, total); };
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_draw_{};
};

}  // namespace eyeinhand::cli
