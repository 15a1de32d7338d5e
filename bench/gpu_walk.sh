#!/usr/bin/env bash
# The scene walk's variants on a GPU, one process per variant (1920x1080, AA off, soft
# shadows, generated scenes of 100 to 100 000 primitives):
#   - the tree walk (the default; `bench`, accelerated mode only);
#   - the compiled walk above its limit (RAYMARCH_COMPILED_WALK_MAX), with the wall time of
#     the process (most of it the driver's compile of the program);
#   - the members' grid (`render --grid --repeat`), with and without its soft-shadow BVH
#     (RAYMARCH_GRID_SHADOW_BVH=off), and the tree walk's image beside it.
# Writes res.tgz (JSON files, images, the log) into $1, again after each step.
#
#   FRAMES=3 bash bench/gpu_walk.sh "$OUT" [.gpu/raymarch]
#   SIZE=32x18 FRAMES=1 COMPILED=0 bash bench/gpu_walk.sh /tmp/out build/release/raymarch  # a dry run
set -uo pipefail
out="${1:-walk-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-3}"
size="${SIZE:-1920x1080}"
compiled="${COMPILED:-1}"  # 0: leave the compiled walk's runs out (minutes on llvmpipe)
work=/tmp/walk_results
scenes=/tmp/walk_scenes
mkdir -p "$out" "$work" "$scenes"
for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "$scenes/generated_$n.json" >/dev/null; done
pack() { tar czf "$out/res.tgz" -C "$work" .; }
seconds() { awk "BEGIN { print $(date +%s.%N) - $1 }"; }
run() {  # NAME TIMEOUT SCENE ENV...
  local name=$1 limit=$2 scene=$3
  shift 3
  echo "== $name: $* $(basename "$scene")"
  local start=$(date +%s.%N)
  env "$@" timeout "$limit" "$bin" bench "$scene" --size "$size" --aa off --frames "$frames" --naive-frames 0 \
    --json "$work/$name.json" 2>&1 | grep -E "accelerated|error|rebuild"
  echo "   wall $(seconds "$start") s"
  pack
}
grid() {  # NAME TIMEOUT SCENE ENV... (render --grid)
  local name=$1 limit=$2 scene=$3
  shift 3
  echo "== $name: $* $(basename "$scene") (render --grid --repeat $frames)"
  local start=$(date +%s.%N)
  env "$@" timeout "$limit" "$bin" render "$scene" -o "$work/$name.png" --size "$size" --aa off --grid \
    --repeat "$frames" 2>&1 | grep -E "time|error"
  echo "   wall $(seconds "$start") s"
  pack
}
{
  run tree_100 60 "$scenes/generated_100.json" X=1
  for n in 1000 10000 100000; do
    run tree_$n 60 "$scenes/generated_$n.json" X=1
    grid grid_$n 90 "$scenes/generated_$n.json" X=1
    grid grid_no_shadow_bvh_$n 60 "$scenes/generated_$n.json" RAYMARCH_GRID_SHADOW_BVH=off
    timeout 60 "$bin" render "$scenes/generated_$n.json" -o "$work/tree_$n.png" --size "$size" --aa off 2>&1 | grep error
  done
  if [ "$compiled" = 1 ]; then
    run compiled_100 120 "$scenes/generated_100.json" RAYMARCH_COMPILED_WALK_MAX=1000000
    run compiled_1000 150 "$scenes/generated_1000.json" RAYMARCH_COMPILED_WALK_MAX=1000000
  fi
} 2>&1 | tee "$work/walk.log"
pack
