#!/usr/bin/env bash
# How the frame depends on a work group's shared memory (2026-12-25): RAYMARCH_SHARED_PAD in
# small steps (256 B to 6 KiB) on the reference frame and the generated 10 000, and the
# soft-shadow BVH's stack at 32 (the default's depth, through the override: a control of the
# define alone), 28, 24 and 20 entries on the generated 10 000 and 100 000. The stack's
# override (RAYMARCH_GRID_BVH_STACK) is not in the code: run a build with it as $3
# (commit 354d507 has it). Each case its own process. Packs into $1/res.tgz.
#
#   bash bench/gpu_shared_sweep.sh "$OUT" [.gpu/raymarch] [.gpu/raymarch_x] [DIR with g10k.json g100k.json]
set -uo pipefail
out="${1:-shared-sweep-out}"
bin="${2:-.gpu/raymarch}"
xbin="${3:-.gpu/raymarch_x}"
scenes="${4:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/shared_sweep_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
run() {  # tag, binary, environment (a=b or -), bench arguments
  local tag=$1 b=$2 vars=$3; shift 3
  local envs=()
  [ "$vars" != - ] && envs=("$vars")
  echo "== $tag ($vars)"
  env "${envs[@]}" timeout 150 "$b" bench "$@" --frames "$frames" --naive-frames 0 --json "$res/$tag.json" 2>&1 |
    grep -E "accelerated|passes" | tail -2
}
thesis=(scenes/thesis.json --time 1 --aa on --bounces 2 --size 1920x1080)
g10k=("$scenes/g10k.json" --size 1920x1080 --aa off)
g100k=("$scenes/g100k.json" --size 1920x1080 --aa off)
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  run thesis_default "$bin" - "${thesis[@]}"
  run g10k_default "$bin" - "${g10k[@]}"
  for pad in 256 1024 2048 4096 6144; do
    run "thesis_pad$pad" "$bin" "RAYMARCH_SHARED_PAD=$pad" "${thesis[@]}"
    run "g10k_pad$pad" "$bin" "RAYMARCH_SHARED_PAD=$pad" "${g10k[@]}"
    pack
  done
  run g100k_default "$bin" - "${g100k[@]}"
  for depth in 32 28 24 20; do
    run "g10k_bvh$depth" "$xbin" "RAYMARCH_GRID_BVH_STACK=$depth" "${g10k[@]}"
    run "g100k_bvh$depth" "$xbin" "RAYMARCH_GRID_BVH_STACK=$depth" "${g100k[@]}"
    pack
  done
  run g10k_default_again "$bin" - "${g10k[@]}"
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
