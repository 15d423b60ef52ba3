#!/usr/bin/env bash
# A long fuzzing campaign that counts CPU time, not wall time: runs the given fuzz/ harnesses (default
# every one in build-asan/fuzz) one after the other through scripts/fuzz.sh, each in chunks of CHUNK s
# (default 1200) wall clock at idle priority (FUZZ_NICE, default 19) until it has TARGET s (default
# 3600) of CPU time (user + system, the harness and its children) that counts at the current commit;
# stops early when the file build-asan/STOP exists, and moves to the next harness after a
# finding. A chunk run at an earlier commit counts when the harness runs the same code now: the
# fingerprint of the code it can reach (scripts/fuzz_closure.py --fingerprint: the bytes of every
# reachable function and datum in build-asan, relocations by what they point at), recorded in
# LEDGER.fingerprints for each harness and commit it ran at, equals build-asan's; for a commit
# without one, when none of the files of the harness's closure changed since. A change to code the
# harness cannot reach (a solver, a function beside a reader, a line number) keeps its hours; build
# build-asan at HEAD before a campaign or a summary.
# Each chunk is one line of the ledger (LEDGER, default fuzz/ledger/chunks.tsv, kept in git so that
# hours survive a new machine or a fresh clone: commit it after a campaign):
#   harness  commit  start(UTC)  cpu_s  wall_s  runs  ok|FAILED  worker
# A failed chunk (a finding: see scripts/fuzz.sh) is not counted and its output is appended to
# LEDGER.failures. Run two workers with disjoint harness lists to use two cores:
#   WORKER=1 scripts/fuzz_campaign.sh fuzz_image fuzz_json_camera &  WORKER=2 scripts/fuzz_campaign.sh ...
#   scripts/fuzz_campaign.sh --summary      per harness and commit: CPU hours, runs, findings, and
#                                           whether those hours count at the current commit
set -uo pipefail
cd "$(dirname "$0")/.."
ledger=${LEDGER:-$PWD/fuzz/ledger/chunks.tsv}
commit=$(git rev-parse --short HEAD)
fingerprints=$ledger.fingerprints
# fingerprint_of HARNESS: the digest of the code the harness can reach in build-asan (computed once).
declare -A closure_of fingerprint_now
fingerprint_of() {
  local h=$1
  if [[ -z "${fingerprint_now[$h]:-}" ]]; then
    fingerprint_now[$h]=$(python3 scripts/fuzz_closure.py --fingerprint build-asan "$h") || exit 2
  fi
  echo "${fingerprint_now[$h]}"
}
# unchanged_since HARNESS COMMIT: true when the harness runs the same code at COMMIT and HEAD: the
# fingerprint recorded when COMMIT's chunks ran equals build-asan's (the same instructions and data);
# for a commit without a recorded fingerprint, when the files of its closure are the same.
# unchanged_since HARNESS none: computes the closure and the fingerprint.
unchanged_since() {
  local h=$1 c=$2 recorded
  [[ "$c" == "$commit" ]] && return 0
  if [[ -z "${closure_of[$h]:-}" ]]; then
    closure_of[$h]=$(python3 scripts/fuzz_closure.py build-asan "$h") || exit 2
  fi
  recorded=$(awk -F'\t' -v h="$h" -v c="$c" '$1 == h && $2 == c {f = $3} END {print f}' "$fingerprints" 2>/dev/null)
  if [[ -n "$recorded" ]]; then
    [[ "$recorded" == "$(fingerprint_of "$h")" ]]
    return
  fi
  # shellcheck disable=SC2086
  git cat-file -e "$c^{commit}" 2>/dev/null && git diff --quiet "$c" HEAD -- ${closure_of[$h]}
}
if [[ "${1:-}" == "--summary" ]]; then
  [[ -f "$ledger" ]] || { echo "no ledger at $ledger" >&2; exit 2; }
  printf "%-28s %-9s %8s %12s %7s %9s %s\n" harness commit cpu_h runs chunks findings "counts at $commit"
  awk -F'\t' '{k=$1"\t"$2; if ($7=="ok") {cpu[k]+=$4; runs[k]+=$6; n[k]++} else bad[k]++; seen[k]=1}
    END {for (k in seen) {split(k, a, "\t"); printf "%s\t%s\t%.2f\t%d\t%d\t%d\n", a[1], a[2], cpu[k]/3600, runs[k], n[k], bad[k]}}' \
    "$ledger" | sort | while IFS=$'\t' read -r h c cpu runs n bad; do
    counts=no
    unchanged_since "$h" "$c" && counts=yes
    printf "%-28s %-9s %8.2f %12d %7d %9d %s\n" "$h" "$c" "$cpu" "$runs" "$n" "$bad" "$counts"
  done
  exit 0
fi
chunk=${CHUNK:-1200}
target=${TARGET:-3600}
harnesses=("$@")
if ((${#harnesses[@]} == 0)); then
  for f in build-asan/fuzz/fuzz_*; do [[ -x "$f" ]] && harnesses+=("$(basename "$f")"); done
fi
# cpu_of HARNESS: the CPU seconds of its chunks without a finding that count at HEAD.
cpu_of() {
  local h=$1 total=0 c s
  [[ -f "$ledger" ]] || { echo 0; return; }
  while IFS=$'\t' read -r c s; do
    unchanged_since "$h" "$c" && total=$((total + s))
  done < <(awk -F'\t' -v h="$h" '$1 == h && $7 == "ok" {s[$2] += $4} END {for (c in s) printf "%s\t%d\n", c, s[c]}' "$ledger")
  echo "$total"
}
stop=$PWD/build-asan/STOP
for h in "${harnesses[@]}"; do
  unchanged_since "$h" none 2>/dev/null  # computes the closure once, before the first chunk
  # What this build of the harness runs, recorded beside the ledger for later commits to compare.
  fp=$(fingerprint_of "$h")
  if ! awk -F'\t' -v h="$h" -v c="$commit" '$1 == h && $2 == c {found = 1} END {exit !found}' "$fingerprints" 2>/dev/null; then
    printf '%s\t%s\t%s\n' "$h" "$commit" "$fp" >>"$fingerprints"
  fi
  # shellcheck disable=SC2086
  if [[ -n "$(git status --porcelain -- ${closure_of[$h]})" ]]; then
    echo "fuzz_campaign.sh: $h: its sources have uncommitted changes; commit them first (the ledger names a commit)" >&2
    exit 2
  fi
  while [[ ! -e "$stop" ]] && (( $(cpu_of "$h") < target )); do
    t0=$(date -u +%H:%M:%S)
    out=$( { /usr/bin/time -f "TIME %U %S %e" env FUZZ_NICE="${FUZZ_NICE:-19}" FUZZ_JOBS=1 \
      FUZZ_TIMEOUT="${FUZZ_TIMEOUT:-120}" bash scripts/fuzz.sh "$chunk" "$h"; } 2>&1 )
    rc=$?
    read -r user sys wall < <(echo "$out" | awk '/^TIME/ {print $2, $3, $4}')
    runs=$(echo "$out" | grep -o 'ok, [0-9]* runs' | grep -o '[0-9]*' | awk '{s += $1} END {print s + 0}')
    result=ok
    if ((rc != 0)); then
      result=FAILED
      echo "$out" >>"$ledger.failures"
    fi
    printf '%s\t%s\t%s\t%.0f\t%.0f\t%s\t%s\t%s\n' "$h" "$commit" "$t0" "$(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}')" "$wall" \
      "${runs:-0}" "$result" "w${WORKER:-1}" >>"$ledger"
    ((rc == 0)) || break
  done
done
