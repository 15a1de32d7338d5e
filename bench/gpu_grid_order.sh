#!/usr/bin/env bash
# The members' grid's cell lists in the order of their members' kinds (RAYMARCH_GRID_ORDER=type,
# render::GridOptions::orderByKind) against the scene's order, with and without the grid's
# hint (RAYMARCH_GRID_HINT=off: each list from its start, so that the invocations of a SIMD
# group in one cell take its members together). bench/gpu_occupancy.sh found the generated
# 10 000 a third faster with every primitive a sphere. Generated 10 000 and 100 000, 1920x1080,
# AA off; each case its own process, the default first and last. Packs into $1/res.tgz.
# RAYMARCH_GRID_ORDER is in commit 354d507 only (no gain, taken out); the hint is off by
# default since then (RAYMARCH_GRID_HINT=on brings it back), so run that build for its cases.
#
#   bash bench/gpu_grid_order.sh "$OUT" [.gpu/raymarch] [DIR with g10k.json g100k.json]
set -uo pipefail
out="${1:-grid-order-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/grid_order_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for c in "default:-" "type:RAYMARCH_GRID_ORDER=type" "type_nohint:RAYMARCH_GRID_ORDER=type,RAYMARCH_GRID_HINT=off" \
           "nohint:RAYMARCH_GRID_HINT=off" "default_again:-"; do
    tag=${c%%:*} vars=${c#*:}
    envs=()
    [ "$vars" != - ] && IFS=, read -ra envs <<< "$vars"
    for n in g10k g100k; do
      echo "== $n $tag ($vars)"
      env "${envs[@]}" timeout 150 "$bin" bench "$scenes/$n.json" --size 1920x1080 --aa off --frames "$frames" \
        --naive-frames 0 --json "$res/${n}_$tag.json" 2>&1 | grep -E "accelerated|passes" | tail -2
    done
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
