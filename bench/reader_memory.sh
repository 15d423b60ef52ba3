#!/usr/bin/env bash
# Peak memory of the readers against their content (bench/reader_memory_benchmark.cc), on valid
# inputs of a few sizes made here: rendered PNG / PGM images, OBS.json and DATA.json files (poses
# only, and poses with the points of a chessboard). Each file is measured after a warm-up read of
# the smallest file of its kind.
#   bash bench/reader_memory.sh [BUILD_DIR]      (default ./build)
set -euo pipefail
build=${1:-build}
cli=$build/bin/eyeinhand
mem=$build/bench/reader_memory_benchmark
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-13s %12s %12s %12s %6s  %s\n' kind file_bytes content_bytes peak_bytes ratio file
for size in 160x120 640x480 2048x1536 4096x3072; do
  w=${size%x*}; h=${size#*x}
  # The report's grid seen by a camera of that size (focal length in proportion), with sensor noise.
  f=$((w * 5 / 4))
  echo "{\"model\": \"rr0994\", \"fx\": $f, \"fy\": $f, \"cx\": $((w / 2)), \"cy\": $((h / 2)), \"kd\": 0, \"image_size\": [$w, $h]}" >"$work/cam.json"
  echo '{"rotation_vector_deg": [10, -5, 3], "translation": [-110, -80, 600]}' >"$work/pose.json"
  for ext in png pgm; do
    "$cli" render --camera "$work/cam.json" --pose "$work/pose.json" --noise 2 --out "$work/img_$size.$ext" \
      --truth "$work/truth.json" >/dev/null
  done
done
for size in 640x480 2048x1536 4096x3072; do
  "$mem" image "$work/img_$size.png" "$work/img_160x120.png"
  "$mem" image "$work/img_$size.pgm" "$work/img_160x120.pgm"
done
python3 - "$work" <<'PY'
import json, random, sys
work = sys.argv[1]
rng = random.Random(1)
for n_views, n_points in ((1, 6), (10, 54), (100, 1000), (200, 5000)):
    views = [{"name": f"v{k}", "points": [{"object": [rng.uniform(0, 300), rng.uniform(0, 200), 0.0],
                                             "image": [rng.uniform(0, 640), rng.uniform(0, 480)]}
                                            for _ in range(n_points)]} for k in range(n_views)]
    json.dump({"image_size": [640, 480], "views": views}, open(f"{work}/obs_{n_views}x{n_points}.json", "w"))
for n_poses in (1, 10, 100, 1000, 10000):
    poses = [{"name": f"p{k}",
              "base_from_wrist": {"rotation_vector_deg": [rng.uniform(-90, 90) for _ in range(3)],
                                  "translation": [rng.uniform(-500, 500) for _ in range(3)]},
              "cam_from_object": {"rotation_vector_deg": [rng.uniform(-30, 30) for _ in range(3)],
                                  "translation": [rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(400, 900)]}}
             for k in range(n_poses)]
    json.dump({"poses": poses}, open(f"{work}/data_{n_poses}.json", "w"))
camera = {"model": "opencv", "fx": 800, "fy": 800, "cx": 320, "cy": 240, "image_size": [640, 480]}
for n_poses in (100, 1000):
    poses = [{"name": f"p{k}",
              "base_from_wrist": {"rotation_vector_deg": [rng.uniform(-90, 90) for _ in range(3)],
                                  "translation": [rng.uniform(-500, 500) for _ in range(3)]},
              "points": [{"object": [25.0 * (i % 9), 25.0 * (i // 9), 0.0],
                          "image": [rng.uniform(0, 640), rng.uniform(0, 480)]} for i in range(54)],
              "cam_from_object": {"rotation_vector_deg": [0, 0, 0], "translation": [0, 0, 600]}}
             for k in range(n_poses)]
    json.dump({"camera": camera, "poses": poses}, open(f"{work}/data_points_{n_poses}.json", "w"))
PY
for f in "$work"/obs_{10x54,100x1000,200x5000}.json; do "$mem" observations "$f" "$work/obs_1x6.json"; done
for f in "$work"/data_{10,100,1000,10000,points_100,points_1000}.json; do "$mem" handeye_data "$f" "$work/data_1.json"; done
