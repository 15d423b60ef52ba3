// Outcome of a library operation on user data.
//
// Expected failures (degenerate data, no convergence, an unreachable pose) are reported in a result
// struct that carries a Status and a human-readable message; they never throw, print or abort.
// Caller bugs (a violated precondition of the API itself) throw eyeinhand::InvalidArgument, see
// error.h.
#pragma once

#include <string_view>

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

}  // namespace eyeinhand
