#!/usr/bin/env bash
# The grid's entry balls (SceneGrid::entryBalls, 2026-12-24): each list entry's ball loaded with
# the entry, against RAYMARCH_GRID_ENTRY_BALLS=off (the record's ball, loaded after the entry),
# on the generated scenes of 100 / 1 000 / 10 000 / 100 000 primitives (1920x1080, AA off), in
# two rounds of on, off, each case its own process (bench's warm-up of 1 s covers the slow
# first frames after a compile). Then, for the frame of the generated 10 and 100 without
# shadows and bounces (shadowMaxSteps 1, --bounces 0: the camera ray and its normal), the same
# with the plane march off and with the patterns point-sampled; and the reference scene at
# 1920x1080 and 3840x2160 (AA, 2 bounces). Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_entry_balls.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10), SIZE=WxH
set -uo pipefail
out="${1:-entry-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
size="${SIZE:-1920x1080}"
res="${RES_DIR:-/tmp/entry_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/entry_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 10 100 1000 10000 100000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for n in 10 100; do
    sed 's/"shadowMaxSteps": [0-9]*/"shadowMaxSteps": 1/' "${g}_$n.json" >"${g}_${n}_camera.json"
  done
  for r in 1 2; do
    for v in on off; do
      echo "== generated, $size, AA off: entry balls $v, round $r"
      RAYMARCH_GRID_ENTRY_BALLS=$v timeout 150 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json ${g}_100000.json \
        --size "$size" --aa off --frames "$frames" --naive-frames 0 --json "$res/generated_${v}_r$r.json"
      pack
    done
  done
  for v in default PLANE_MARCH=off PATTERN_FILTER=off; do
    echo "== generated 10 and 100, camera rays and normals alone: $v"
    env $([ $v = default ] || echo RAYMARCH_$v) timeout 100 "$bin" bench ${g}_10_camera.json ${g}_100_camera.json \
      ${g}_10.json --size "$size" --aa off --bounces 0 --frames "$frames" --naive-frames 0 --json "$res/camera_${v%%=*}.json"
    pack
  done
  for s in 1920x1080 3840x2160; do
    echo "== reference scene, $s, AA, 2 bounces"
    timeout 100 "$bin" bench scenes/thesis.json --time 1 --size "$s" --aa on --bounces 2 --frames "$frames" \
      --naive-frames 2 --json "$res/thesis_$s.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
