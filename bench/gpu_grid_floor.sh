#!/usr/bin/env bash
# Two questions of 2026-12-24 (docs/performance.md):
# 1. The slow frames after a compile: the reference scene (1920x1080, AA, 2 bounces) with an
#    empty shader cache, bench --gl-debug (the driver's messages with their times) and each
#    warm-up frame's time in the JSON (warm_up_ms), then once more from the cache.
# 2. The members' grid's frame where it evaluates little: the generated 100 primitives with
#    camera rays and normals alone (shadowMaxSteps 1, --bounces 0; about 2.4 scene evaluations
#    a pixel) took 5.9 ms on an H100, the generated 10 (no grid) 1.6 ms. At three sizes (is
#    it per pixel?), then at 1920x1080 with each of the grid's switches and others, and the
#    generated 10 000 the same way.
# Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_grid_floor.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-floor-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/floor_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/floor_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  cache=$(mktemp -d)
  for run in compiled cached; do
    echo "== reference scene, 1920x1080, AA, 2 bounces: $run"
    __GL_SHADER_DISK_CACHE_PATH="$cache" timeout 100 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on \
      --bounces 2 --frames 30 --naive-frames 2 --gl-debug --json "$res/thesis_$run.json"
    pack
  done
  for n in 10 100 10000; do
    "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null
    sed 's/"shadowMaxSteps": [0-9]*/"shadowMaxSteps": 1/' "${g}_$n.json" >"${g}_${n}_camera.json"
  done
  for s in 480x270 960x540 1920x1080; do
    echo "== camera rays and normals, $s"
    timeout 100 "$bin" bench ${g}_10_camera.json ${g}_100_camera.json ${g}_10000_camera.json --size $s --aa off \
      --bounces 0 --frames "$frames" --naive-frames 0 --json "$res/camera_$s.json"
    pack
  done
  for v in GRID_HINT=off GRID_BALLS=off GRID_ALONG=off GRID_SHADOW_BVH=off GRID_CELLS=2 GRID_CELLS=32 GRID_CHAINS=off \
           PASS_PROGRAMS=off STEP_VOTE=off SCENE_STACK=local PLANE_MARCH=off COMPILED_WALK_MAX=1000; do
    echo "== camera rays and normals, 1920x1080: RAYMARCH_$v"
    env RAYMARCH_$v timeout 100 "$bin" bench ${g}_100_camera.json ${g}_10000_camera.json --size 1920x1080 --aa off \
      --bounces 0 --frames "$frames" --naive-frames 0 --json "$res/camera_$v.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
