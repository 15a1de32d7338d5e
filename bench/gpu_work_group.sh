#!/usr/bin/env bash
# Work groups and shared memory (2026-12-25): bench/gpu_occupancy.sh found every frame far
# slower where a work group holds more shared memory (fewer groups an SM, less of the SM's
# L1 cache, which shares its 256 KiB with shared memory). An SM runs at most 32 work groups:
# of 8x4 invocations, 32 warps of its 64. Each case its own process:
#   RAYMARCH_WORK_GROUP=8x8 (two warps a group);
#   RAYMARCH_GRID_BVH_STACK=16 (the soft-shadow BVH's stack, 4 KiB a group of 8x4 at 32);
#   RAYMARCH_SCENE_STACK_DEPTH=scene (the interpreter's stack, 4 KiB at 16 entries).
# The last two switches are in commit 354d507 only (slower or the same, taken out).
# The reference scene at 1920x1080 and 3840x2160 (AA, 2 bounces), generated 100, 10 000 and
# 100 000 (1920x1080, AA off). Packs its results into $1/res.tgz.
#
#   bash bench/gpu_work_group.sh "$OUT" [.gpu/raymarch] [DIR with g100.json g10k.json g100k.json]
set -uo pipefail
out="${1:-work-group-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/work_group_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
run() {  # tag, environment (a=b,c=d or -), then bench arguments
  local tag=$1 vars=$2; shift 2
  echo "== $tag ($vars)"
  local envs=()
  [ "$vars" != - ] && IFS=, read -ra envs <<< "$vars"
  env "${envs[@]}" timeout 150 "$bin" bench "$@" --frames "$frames" --naive-frames 0 --json "$res/$tag.json" 2>&1 |
    grep -E "accelerated|passes" | tail -2
}
thesis=(scenes/thesis.json --time 1 --aa on --bounces 2)
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for round in 1 2; do
    for c in "default:-" "8x8:RAYMARCH_WORK_GROUP=8x8" "bvh16:RAYMARCH_GRID_BVH_STACK=16" \
             "8x8_bvh16:RAYMARCH_WORK_GROUP=8x8,RAYMARCH_GRID_BVH_STACK=16" "depth:RAYMARCH_SCENE_STACK_DEPTH=scene" \
             "8x8_depth:RAYMARCH_WORK_GROUP=8x8,RAYMARCH_SCENE_STACK_DEPTH=scene"; do
      tag=${c%%:*} vars=${c#*:}
      case $tag in
        default|8x8)
          run "thesis_1080_${tag}_$round" "$vars" "${thesis[@]}" --size 1920x1080
          run "thesis_4k_${tag}_$round" "$vars" "${thesis[@]}" --size 3840x2160
          run "g100_${tag}_$round" "$vars" "$scenes/g100.json" --size 1920x1080 --aa off
          run "g10k_${tag}_$round" "$vars" "$scenes/g10k.json" --size 1920x1080 --aa off
          run "g100k_${tag}_$round" "$vars" "$scenes/g100k.json" --size 1920x1080 --aa off ;;
        bvh16|8x8_bvh16)
          run "g10k_${tag}_$round" "$vars" "$scenes/g10k.json" --size 1920x1080 --aa off
          run "g100k_${tag}_$round" "$vars" "$scenes/g100k.json" --size 1920x1080 --aa off ;;
        depth|8x8_depth)
          run "g100_${tag}_$round" "$vars" "$scenes/g100.json" --size 1920x1080 --aa off ;;
      esac
      pack
    done
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
