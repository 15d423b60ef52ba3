#!/usr/bin/env bash
# The sanitizer build: clang, AddressSanitizer + UndefinedBehaviorSanitizer (any report fatal),
# libFuzzer coverage, into ./build-asan (the library, the CLI, the tests and the fuzz/ harnesses; no
# benchmarks). Then runs the unit and end-to-end tests (not the `slow` label) under the sanitizers.
#   scripts/sanitize.sh            build + tests
#   scripts/sanitize.sh --build    build only
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEYEINHAND_BUILD_FUZZERS=ON -DEYEINHAND_BUILD_BENCHMARKS=OFF ${CMAKE_ARGS:-} >/dev/null
cmake --build build-asan -j2
[[ "${1:-}" == "--build" ]] && exit 0
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j2 -LE slow --timeout 900
