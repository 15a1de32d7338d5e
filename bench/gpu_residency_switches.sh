#!/usr/bin/env bash
# Which parts hold the image pass's registers (2026-12-25): with RAYMARCH_RESIDENCY=on, the
# work groups an SM runs at once and the frame's time with each part switched off in turn
# (the A/B switches of docs/gpu.md), on the reference scene at 1920x1080 (AA, 2 bounces) and
# the generated 10 000 (AA off). A part whose removal lets more groups run holds registers
# at the pass's peak. Each case its own process. Packs into $1/res.tgz.
#
#   bash bench/gpu_residency_switches.sh "$OUT" [.gpu/raymarch] [DIR with g10k.json]
set -uo pipefail
out="${1:-residency-switches-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-5}"
res="${RES_DIR:-/tmp/residency_switches_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
export RAYMARCH_RESIDENCY=on
{
  nvidia-smi --query-gpu=name,driver_version --format=csv
  for v in - RAYMARCH_STEP_VOTE=off RAYMARCH_PLANE_MARCH=off RAYMARCH_LIGHT_EXIT=off RAYMARCH_UMBRA_EXIT=off \
           RAYMARCH_FOOTPRINT=0 RAYMARCH_PATTERN_FILTER=off RAYMARCH_GRID_ALONG=off RAYMARCH_GRID_SHADOW_BVH=off \
           RAYMARCH_GRID_BALLS=off; do
    envs=()
    [ "$v" != - ] && envs=("$v")
    tag=${v//=/_}
    echo "== $v: reference 1920x1080"
    env "${envs[@]}" timeout 60 "$bin" bench scenes/thesis.json --time 1 --aa on --bounces 2 --size 1920x1080 \
      --frames "$frames" --naive-frames 0 --warm-up 0.3 --json "$res/thesis_$tag.json" 2>&1 | grep -E "accelerated|pass [0-2]:"
    echo "== $v: generated 10 000"
    env "${envs[@]}" timeout 60 "$bin" bench "$scenes/g10k.json" --size 1920x1080 --aa off \
      --frames "$frames" --naive-frames 0 --warm-up 0.3 --json "$res/g10k_$tag.json" 2>&1 | grep -E "accelerated|pass [0-2]:"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
