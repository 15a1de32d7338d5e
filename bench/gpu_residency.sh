#!/usr/bin/env bash
# How many work groups an SM runs at once (RAYMARCH_RESIDENCY=on: each group counts itself on
# its SM, gl_SMIDNV, while it runs; bench prints per pass the most at once, over the SMs), by
# shared-memory pad (RAYMARCH_SHARED_PAD: none, 256 B, 1 KiB, 2 KiB, 4 KiB) and work group
# (8x8): what bench/gpu_occupancy.sh and gpu_shared_sweep.sh could not tell apart (occupancy or
# the L1 cache). The reference scene at 1920x1080 (AA, 2 bounces), generated 10 000
# (1920x1080, AA off); each case its own process. Packs into $1/res.tgz.
#
#   bash bench/gpu_residency.sh "$OUT" [.gpu/raymarch] [DIR with g10k.json]
set -uo pipefail
out="${1:-residency-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/residency_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
export RAYMARCH_RESIDENCY=on
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for c in "plain:-" "pad256:RAYMARCH_SHARED_PAD=256" "pad1024:RAYMARCH_SHARED_PAD=1024" \
           "pad2048:RAYMARCH_SHARED_PAD=2048" "pad4096:RAYMARCH_SHARED_PAD=4096" "8x8:RAYMARCH_WORK_GROUP=8x8"; do
    tag=${c%%:*} vars=${c#*:}
    envs=()
    [ "$vars" != - ] && envs=("$vars")
    echo "== thesis $tag ($vars)"
    env "${envs[@]}" timeout 100 "$bin" bench scenes/thesis.json --time 1 --aa on --bounces 2 --size 1920x1080 \
      --frames "$frames" --naive-frames 0 --json "$res/thesis_$tag.json" 2>&1 | grep -E "accelerated|pass [0-9]:"
    echo "== g10k $tag ($vars)"
    env "${envs[@]}" timeout 100 "$bin" bench "$scenes/g10k.json" --size 1920x1080 --aa off \
      --frames "$frames" --naive-frames 0 --json "$res/g10k_$tag.json" 2>&1 | grep -E "accelerated|pass [0-9]:"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
