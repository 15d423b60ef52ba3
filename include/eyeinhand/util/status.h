// Outcome of a library operation on user data.
//
// Expected failures (degenerate data, no convergence, an unreachable pose) are reported in a result
// struct that carries a Status and a human-readable message; they never throw, print or abort.
// Caller bugs (a violated precondition of the API itself) throw eyeinhand::InvalidArgument, see
// error.h.
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace eyeinhand {

enum class Status {
  kOk,             // the result is usable
  kInvalidInput,   // the input violates a documented requirement (too few points, NaN, ...)
  kDegenerate,     // the data cannot determine the unknowns (coplanar, collinear, parallel axes, ...)
  kNoConvergence,  // an iterative method stopped before meeting its tolerance
  kUnreachable,    // a requested pose is outside the robot's workspace
};

// Lower-case name: "ok", "invalid_input", "degenerate", "no_convergence", "unreachable".
std::string_view StatusName(Status status);

// The part every result struct shares (after Ceres' Solver::Summary): the status and a one-line
// human-readable message saying why when it is not kOk. Results derive from it,
//
//   struct PoseResult : ResultStatus { Rigid3 cam_from_object; ... };
//
// so `result.status`, `result.message` and `result.IsUsable()` read the same on every result. A
// default-constructed result is kInvalidInput (nothing computed); the function that fills it sets
// the status on every path.
struct ResultStatus {
  Status status = Status::kInvalidInput;
  std::string message;

  bool IsUsable() const { return status == Status::kOk; }
};

// A result of type R (with a status and a message, as ResultStatus) that failed with `status` and
// `message`, every other field at its default: the early return of a function that stops before it
// computes anything.
template <typename R>
R FailedResult(Status status, std::string message) {
  R result;
  result.status = status;
  result.message = std::move(message);
  return result;
}

}  // namespace eyeinhand
