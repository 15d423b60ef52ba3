// Timing helpers of the benchmarks' summaries: the median CPU time of the calling thread.
#pragma once

#include <algorithm>
#include <ctime>
#include <functional>
#include <vector>

namespace eyeinhand::bench {

inline double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Median CPU time of this thread for fn, in seconds, over `reps` runs (after one warm-up), at least
// ~0.3 s in total. CPU time, not wall time: on a shared machine the median of CPU time is what one
// free core would take.
inline double MedianSeconds(const std::function<void()>& fn, int reps = 201) {
  fn();
  std::vector<double> t;
  double total = 0;
  for (int i = 0; i < reps || (total < 0.3 && i < 100000); ++i) {
    const double a = ThreadCpuSeconds();
    fn();
    t.push_back(ThreadCpuSeconds() - a);
    total += t.back();
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

}  // namespace eyeinhand::bench
