// Progress of a long computation, for callers that show it (the CLI prints a line on a terminal).
// A library function that takes a ProgressCallback calls it from the calling thread with the units
// done so far and the total (1 <= done <= total, non-decreasing); it never prints.
#pragma once

#include <functional>

namespace eyeinhand {

using ProgressCallback = std::function<void(long done, long total)>;

}  // namespace eyeinhand
