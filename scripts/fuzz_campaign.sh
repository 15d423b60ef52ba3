#!/usr/bin/env bash
# A long fuzzing campaign that counts CPU time, not wall time: runs the given fuzz/ harnesses (default
# every one in build-asan/fuzz) one after the other through scripts/fuzz.sh, each in chunks of CHUNK s
# (default 1200) wall clock at idle priority (FUZZ_NICE, default 19) until it has TARGET s (default
# 3600) of CPU time (user + system, the harness and its children) at the current commit; stops early
# when the file STOP beside the ledger exists, and moves to the next harness after a finding.
# Each chunk is one line of the ledger (LEDGER, default build-asan/fuzz-ledger.tsv):
#   harness  commit  start(UTC)  cpu_s  wall_s  runs  ok|FAILED  worker
# A failed chunk (a finding: see scripts/fuzz.sh) is not counted and its output is appended to
# LEDGER.failures. Run two workers with disjoint harness lists to use two cores:
#   WORKER=1 scripts/fuzz_campaign.sh fuzz_image fuzz_json_camera &  WORKER=2 scripts/fuzz_campaign.sh ...
#   scripts/fuzz_campaign.sh --summary      CPU hours, runs and findings per harness and commit
set -uo pipefail
cd "$(dirname "$0")/.."
ledger=${LEDGER:-$PWD/build-asan/fuzz-ledger.tsv}
commit=$(git rev-parse --short HEAD)
if [[ "${1:-}" == "--summary" ]]; then
  [[ -f "$ledger" ]] || { echo "no ledger at $ledger" >&2; exit 2; }
  printf "%-28s %-9s %8s %12s %7s %9s\n" harness commit cpu_h runs chunks findings
  awk -F'\t' '{k=$1"\t"$2; if ($7=="ok") {cpu[k]+=$4; runs[k]+=$6; n[k]++} else bad[k]++; seen[k]=1}
    END {for (k in seen) {split(k, a, "\t"); printf "%-28s %-9s %8.2f %12d %7d %9d\n", a[1], a[2], cpu[k]/3600, runs[k], n[k], bad[k]}}' \
    "$ledger" | sort
  exit 0
fi
chunk=${CHUNK:-1200}
target=${TARGET:-3600}
harnesses=("$@")
if ((${#harnesses[@]} == 0)); then
  for f in build-asan/fuzz/fuzz_*; do [[ -x "$f" ]] && harnesses+=("$(basename "$f")"); done
fi
cpu_of() {
  awk -F'\t' -v h="$1" -v c="$commit" '$1 == h && $2 == c && $7 == "ok" {s += $4} END {printf "%d", s + 0}' \
    "$ledger" 2>/dev/null || echo 0
}
stop=$(dirname "$ledger")/STOP
for h in "${harnesses[@]}"; do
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
