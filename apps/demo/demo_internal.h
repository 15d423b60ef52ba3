// Shared by the stages of the demo (demo.h): the summary rows, the formatting of progress lines and
// one function per stage. Each stage fills its part of DemoResult and returns kOk, or the failure's
// status with DemoResult::message set (RunDemo names the stage).
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

#include "demo/demo.h"
#include "eyeinhand/detect/centroid_bias.h"
#include "eyeinhand/sim/rr0994_study.h"

namespace eyeinhand::demo_internal {

using Clock = std::chrono::steady_clock;

inline double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <typename... Args>
std::string Format(const char* fmt, Args... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// The check of every summary row: |estimate - truth| <= kSigmas sd + floor.
constexpr double kSigmas = 3.0;

DemoEstimate Estimate(const std::string& stage, const std::string& name, const std::string& unit, double estimate,
                      double truth, double sd, double floor, const std::string& report, bool checked = true,
                      double error = std::nan(""));

// A stage's failure: the message into the result, the status returned.
inline Status Fail(DemoResult* result, Status status, std::string message) {
  result->message = std::move(message);
  return status;
}

// What the stages share: the options, the progress sink, the report's scene (disks) and the
// chessboard setup.
struct StageContext {
  const DemoOptions& options;
  std::function<void(const std::string&)> progress;
  Rr0994Scene scene;                 // the report's camera, grid and stage pose
  CentroidBiasOptions bias_options;  // disks: the centroid-bias correction
  Camera board_camera;               // chessboard: the true camera
  ChessboardTarget board;
};
StageContext MakeStageContext(const DemoOptions& options);

// The stages, in order; each returns kOk or sets result->message.
Status RunZerosStage(const StageContext& ctx, DemoResult* result);
Status RunCameraStage(const StageContext& ctx, DemoResult* result);
Status RunHandEyeStage(const StageContext& ctx, DemoResult* result);
Status RunValidationStage(const StageContext& ctx, DemoResult* result);

}  // namespace eyeinhand::demo_internal
