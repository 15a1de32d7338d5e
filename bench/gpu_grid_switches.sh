#!/usr/bin/env bash
# The members' grid's switches again with the hint off (2026-12-25): their earlier runs timed
# camera rays alone (bench/gpu_grid_floor.sh); these are whole frames with shadows and the
# bounce. Default, RAYMARCH_GRID_BALLS=off, RAYMARCH_GRID_CELLS=16 and 32 (cells a member,
# 8 by default), RAYMARCH_GRID_HINT=on, the default again; generated 100, 1 000, 10 000 and
# 100 000 at 1920x1080, AA off; each case its own process. Packs into $1/res.tgz. CASES="tag:VAR=value ..."
# runs those cases instead.
#
#   bash bench/gpu_grid_switches.sh "$OUT" [.gpu/raymarch] [DIR with g100.json g10k.json g100k.json]
set -uo pipefail
out="${1:-grid-switches-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/grid_switches_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
"$bin" generate --primitives 1000 -o /tmp/g1000.json >/dev/null
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  cases=("default:-" "balls_off:RAYMARCH_GRID_BALLS=off" "cells16:RAYMARCH_GRID_CELLS=16" \
         "cells32:RAYMARCH_GRID_CELLS=32" "hint_on:RAYMARCH_GRID_HINT=on" "default_again:-")
  [ -n "${CASES:-}" ] && read -ra cases <<< "$CASES"
  for c in "${cases[@]}"; do
    tag=${c%%:*} vars=${c#*:}
    envs=()
    [ "$vars" != - ] && IFS=, read -ra envs <<< "$vars"
    for n in "$scenes/g100.json" /tmp/g1000.json "$scenes/g10k.json" "$scenes/g100k.json"; do
      name=$(basename "$n" .json)
      echo "== $name $tag ($vars)"
      env "${envs[@]}" timeout 150 "$bin" bench "$n" --size 1920x1080 --aa off --frames "$frames" \
        --naive-frames 0 --json "$res/${name}_$tag.json" 2>&1 | grep -E "accelerated|passes|rebuild" | tail -3
    done
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
