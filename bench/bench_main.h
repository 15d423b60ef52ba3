// The main() of the benchmarks that print a side-by-side summary after Google Benchmark's timings.
#pragma once

#include <benchmark/benchmark.h>

namespace eyeinhand::bench {

// Runs the registered benchmarks (exit 1 on an argument Google Benchmark does not know), then
// prints `summary`.
inline int RunBenchmarksThenSummary(int argc, char** argv, void (*summary)()) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  summary();
  return 0;
}

}  // namespace eyeinhand::bench
