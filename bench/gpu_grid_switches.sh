#!/usr/bin/env bash
# The members' grid's switches again with the hint off (2026-12-25): their earlier runs timed
# camera rays alone (bench/gpu_grid_floor.sh); these are whole frames with shadows and the
# bounce. Default, RAYMARCH_GRID_BALLS=off, RAYMARCH_GRID_CELLS=16 and 32 (cells a member,
# 8 by default), RAYMARCH_GRID_HINT=on, the default again; generated 100, 1 000, 10 000 and
# 100 000 at 1920x1080, AA off; each case its own process (bench/device_cases.sh). Packs into
# $1/res.tgz. CASES="tag:VAR=value ..." runs those cases instead (tag:X=1 for the default).
#
#   bash bench/gpu_grid_switches.sh "$OUT" [.gpu/raymarch]
#   SIZE=32x18 FRAMES=1 CASES="default:X=1" bash bench/gpu_grid_switches.sh /tmp/gs build/release/raymarch
set -uo pipefail
out="${1:-grid-switches-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
frames="${FRAMES:-10}"
work=/tmp/grid_switches_res
source "$(dirname "$0")/device_cases.sh"
cases=(default:X=1 balls_off:RAYMARCH_GRID_BALLS=off cells16:RAYMARCH_GRID_CELLS=16 cells32:RAYMARCH_GRID_CELLS=32
       hint_on:RAYMARCH_GRID_HINT=on default_again:X=1)
[ -n "${CASES:-}" ] && read -ra cases <<< "$CASES"
for c in "${cases[@]}"; do
  for n in 100 1000 10000 100000; do
    bench "generated_${n}_${c%%:*}" "${c#*:}" "$scenes/generated_$n.json" --size "$size" --aa off --frames "$frames" \
      --naive-frames 0
  done
done
