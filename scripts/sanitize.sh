#!/usr/bin/env bash
# The sanitizer build: clang, AddressSanitizer + UndefinedBehaviorSanitizer (any report fatal),
# libFuzzer coverage, into ./build-asan (the library, the CLI, the tests and the fuzz/ harnesses; no
# benchmarks, no Python module: an instrumented extension cannot load into an uninstrumented
# interpreter).
#   scripts/sanitize.sh            build everything, run the unit and end-to-end tests (not `slow`)
#   scripts/sanitize.sh --readers  build the fuzz harnesses and the tests of the readers (image and
#                                  io modules) first, and run those tests: the part of the job that
#                                  sees user files, for a CI budget too short for everything
#   scripts/sanitize.sh --build    build everything only
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DEYEINHAND_BUILD_FUZZERS=ON -DEYEINHAND_BUILD_BENCHMARKS=OFF -DEYEINHAND_BUILD_PYTHON=OFF "${launcher[@]}" ${CMAKE_ARGS:-} >/dev/null
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [[ "${1:-}" == "--readers" ]]; then
  fuzzers=(fuzz_image)
  for kind in observations camera target pose robot identify handeye_data handeye_result moveit_samples; do
    fuzzers+=("fuzz_json_$kind")
  done
  for kind in camera_file urdf pose_stream visp_pose; do fuzzers+=("fuzz_text_$kind"); done
  cmake --build build-asan -j2 --target eyeinhand_image_test eyeinhand_io_test "${fuzzers[@]}"
  build-asan/src/image/eyeinhand_image_test --gtest_brief=1
  build-asan/src/io/eyeinhand_io_test --gtest_brief=1
  exit 0
fi
cmake --build build-asan -j2
[[ "${1:-}" == "--build" ]] && exit 0
ctest --test-dir build-asan --output-on-failure -j2 -LE slow --timeout 900
