#!/usr/bin/env bash
# The grid's nearest member's reach (gNearRecord in shaders/sdf.lib.glsl, 2026-12-24) against
# RAYMARCH_GRID_NEAR=off, each case its own process, in two rounds of on, off: the generated
# scenes of 100 / 1 000 / 10 000 / 100 000 primitives (1920x1080, AA off, as generated), and the
# generated 100 and 10 000 with camera rays and normals alone (shadowMaxSteps 1, --bounces 0) at
# 480x270 and 1920x1080 (the grid's frame there had a part that did not shrink with the image:
# its grazing rays). Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_near.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10), SIZE=WxH
set -uo pipefail
out="${1:-near-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
size="${SIZE:-1920x1080}"
res="${RES_DIR:-/tmp/near_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/near_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for n in 100 10000; do sed 's/"shadowMaxSteps": [0-9]*/"shadowMaxSteps": 1/' "${g}_$n.json" >"${g}_${n}_camera.json"; done
  for r in 1 2; do
    for v in on off; do
      echo "== generated, $size, AA off: near $v, round $r"
      RAYMARCH_GRID_NEAR=$v timeout 150 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json ${g}_100000.json \
        --size "$size" --aa off --frames "$frames" --naive-frames 0 --json "$res/generated_${v}_r$r.json"
      pack
      for s in 480x270 $size; do
        echo "== camera rays and normals, $s: near $v, round $r"
        RAYMARCH_GRID_NEAR=$v timeout 100 "$bin" bench ${g}_100_camera.json ${g}_10000_camera.json --size $s --aa off \
          --bounces 0 --frames "$frames" --naive-frames 0 --json "$res/camera_${s}_${v}_r$r.json"
        pack
      done
    done
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
