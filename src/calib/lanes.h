// Private to the calib module: four doubles per operation through the GCC/Clang vector
// extension (two SSE2 instructions per operation in the default x86-64 build, plain scalar code
// on targets without vectors), and a second build of a hot loop for CPUs with AVX2 + FMA (one
// instruction per operation), chosen at run time. Used by the pose-only normal equations
// (calibrate.cc) and the moments of the linear methods (linear.cc); measured in
// docs/benchmarks.md. Results of the two builds differ only by rounding (FMA contraction).
#pragma once

// (-Wpsabi: GCC's note that Lanes values would be passed differently with AVX enabled concerns
// calls across translation units; the functions using Lanes have internal linkage and are
// inlined.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace eyeinhand::internal {

using Lanes = double __attribute__((vector_size(4 * sizeof(double))));
using LaneMask = long long __attribute__((vector_size(4 * sizeof(long long))));
constexpr int kLanes = 4;

#if defined(__x86_64__) && defined(__GNUC__)
#define EYEINHAND_HAVE_AVX2_BUILD 1
#define EYEINHAND_AVX2_TARGET [[gnu::target("avx2,fma")]]
// True when the CPU runs the AVX2 + FMA build (checked once).
inline bool CpuHasAvx2Fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#else
#define EYEINHAND_HAVE_AVX2_BUILD 0
#endif

inline double SumLanes(const Lanes& x) { return (x[0] + x[1]) + (x[2] + x[3]); }

}  // namespace eyeinhand::internal
