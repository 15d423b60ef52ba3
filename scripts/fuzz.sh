#!/usr/bin/env bash
# Runs every libFuzzer harness of fuzz/ for a bounded time (built by scripts/sanitize.sh --build into
# ./build-asan). Each starts from the seed corpus fuzz/corpus/<kind> (files the demo writes, or small
# files of each text format) plus what earlier runs found (build-asan/fuzz-corpus/<kind>), with the
# dictionary of its kind.
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     default 60 s, every harness
#   FUZZ_JOBS=N (default 2) harnesses run side by side; FUZZ_NICE=19 runs them at idle priority;
#   FUZZ_TIMEOUT=S (default 10) the wall-clock time one input may take (raise it at idle priority
#   on a busy machine: a starved process is not a hang).
# A crash, a sanitizer report, a leak, a timeout (> FUZZ_TIMEOUT s for one input) or an out-of-memory (> 2 GB)
# stops that harness, leaves the input in build-asan/fuzz-artifacts/ and makes the script exit 1.
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
bin=build-asan/fuzz
harnesses=("$@")
if ((${#harnesses[@]} == 0)); then
  for f in "$bin"/fuzz_*; do [[ -x "$f" ]] && harnesses+=("$(basename "$f")"); done
fi
if ((${#harnesses[@]} == 0)); then
  echo "no harnesses in $bin: run scripts/sanitize.sh --build first" >&2
  exit 2
fi
mkdir -p build-asan/fuzz-artifacts
# The harnesses write each input to a file for the reader: on a tmpfs (/dev/shm) writing and
# reading it cost far less system time than on a disk file system, so more inputs run per CPU second
# (compare the runs of EYEINHAND_FUZZ_TMP=build-asan/fuzz-tmp with the default). One directory per
# invocation, removed at exit.
if [[ -z "${EYEINHAND_FUZZ_TMP:-}" ]]; then
  if [[ -d /dev/shm && -w /dev/shm ]] && tmp=$(mktemp -d /dev/shm/eyeinhand-fuzz.XXXXXX 2>/dev/null); then
    trap 'rm -rf "$tmp"' EXIT
  else
    tmp=$PWD/build-asan/fuzz-tmp
    mkdir -p "$tmp"
  fi
  export EYEINHAND_FUZZ_TMP=$tmp
fi

run_one() {
  local h=$1 seconds=$2 kind corpus seeds dict log rc runs
  kind=${h#fuzz_}
  kind=${kind#json_}
  kind=${kind#text_}
  corpus=build-asan/fuzz-corpus/$kind
  mkdir -p "$corpus"
  seeds=fuzz/corpus/$kind
  [[ -d "$seeds" ]] || seeds=
  dict=fuzz/json.dict
  [[ "$h" == fuzz_image ]] && dict=fuzz/image.dict
  [[ "$h" == fuzz_text_* ]] && dict=fuzz/text.dict
  log=build-asan/fuzz-artifacts/$h${WORKER:+.w$WORKER}.log  # two campaign workers may fuzz one harness
  nice -n "${FUZZ_NICE:-0}" build-asan/fuzz/"$h" "$corpus" $seeds -dict="$dict" -max_total_time="$seconds" \
    -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix=build-asan/fuzz-artifacts/"$h"- >"$log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if ((rc == 0)); then
    echo "$h: ok, ${runs:-?} runs in ${seconds} s"
  else
    echo "$h: FAILED (exit $rc), see $log:"
    grep -m3 -E 'ERROR|SUMMARY|invariant' "$log" | sed 's/^/  /'
    return 1
  fi
}
export -f run_one
printf '%s\n' "${harnesses[@]}" | xargs -P "${FUZZ_JOBS:-2}" -I{} bash -c "run_one {} $seconds"
