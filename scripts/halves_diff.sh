#!/usr/bin/env bash
# Cross-validation of a calibration by two halves (after mrcal): for each real chessboard set of the
# public data, the even and the odd views are calibrated separately (opencv model), and the
# projection difference of the two halves (eyeinhand diff, rotation fitted out) is set against the
# projection uncertainty at infinity of each half. If the model fits and the noise is what the
# residuals say, the median difference is about 1.7 times the median sd (docs/cli.md, "eyeinhand
# diff"); much more means the two halves disagree beyond their noise.
#
#   bash scripts/halves_diff.sh [DATA]      (DATA: the public data sets, default ../shared/data)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin/eyeinhand}
DATA=${1:-$ROOT/../shared/data}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
printf '| set | views per half | median sd at infinity, even / odd (px) | diff median / rms / worst (px) | rotation (deg) | median diff / (1.7 median sd) |\n'
printf '|---|---|---|---|---|---|\n'
run() {  # name folder glob rows cols square
  local name=$1 dir=$2 glob=$3
  echo "{\"type\": \"chessboard\", \"rows\": $4, \"cols\": $5, \"square\": $6, \"units\": \"m\"}" > "$W/$name.target.json"
  "$BIN" detect --target "$W/$name.target.json" --out "$W/$name.obs.json" "$DATA/$dir"/$glob > /dev/null
  python3 - "$W/$name.obs.json" "$W/$name.even.json" "$W/$name.odd.json" <<'PY'
import json, sys
obs = json.load(open(sys.argv[1]))
for k, path in ((0, sys.argv[2]), (1, sys.argv[3])):
    half = dict(obs)
    half["views"] = obs["views"][k::2]
    json.dump(half, open(path, "w"))
PY
  for half in even odd; do
    "$BIN" calibrate "$W/$name.$half.json" --model opencv --uncertainty-distance inf --out "$W/$name.$half.result.json" > /dev/null
  done
  "$BIN" diff "$W/$name.even.result.json" "$W/$name.odd.result.json" --format json > "$W/$name.diff.json"
  python3 - "$name" "$W/$name.even.json" "$W/$name.even.result.json" "$W/$name.odd.result.json" "$W/$name.diff.json" <<'PY'
import json, sys
name, even, a, b, d = sys.argv[1:]
views = len(json.load(open(even))["views"])
sa = json.load(open(a))["projection_uncertainty"]["median_sd_px"]
sb = json.load(open(b))["projection_uncertainty"]["median_sd_px"]
diff = json.load(open(d))
print(f"| {name} | {views} | {sa:.3g} / {sb:.3g} | {diff['median_px']:.3g} / {diff['rms_px']:.3g} / {diff['worst_px']:.3g} "
      f"| {diff['rotation_deg']:.3g} | {diff['median_px'] / (1.7 * 0.5 * (sa + sb)):.2f} |")
PY
}
run visp visp_intrinsic_chessboard 'chessboard-*.jpg' 6 9 0.025
run bouguet bouguet_calib_example 'Image*.tif' 12 13 0.030
run franka visp_handeye_eye_in_hand_franka 'franka_image-*.png' 6 9 0.0236
