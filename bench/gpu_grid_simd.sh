#!/usr/bin/env bash
# How full the SIMD groups are in the members' grid (2026-12-25, twenty-eighth session): the
# residency probe with the grid's SIMD counts (RAYMARCH_RESIDENCY=on; bench prints a "grid:"
# row) on the generated 100 to 100 000 (1920x1080, AA off, bench/device_cases.sh, each case
# its own process), as generated and with the frame split's variants of bench/gpu_frame_split.sh
# (b0: no reflection, s1: shadow rays of one step, b0s1: both, the camera rays alone); then,
# timed without the probe, the bounce queue and the pixel queue (RAYMARCH_BOUNCE_QUEUE=on,
# RAYMARCH_PIXEL_QUEUE=on; off by default on a GPU since 2026-12-24) beside the default on
# 1 000, 10 000 and 100 000, two rounds. Packs into $1/res.tgz.
#
#   bash bench/gpu_grid_simd.sh "$OUT" [.gpu/raymarch_probe]
set -uo pipefail
out="${1:-grid-simd-out}"
bin="${2:-.gpu/raymarch_probe}"
frames="${FRAMES:-5}"
warm="${WARM_UP:-0.5}"
work=/tmp/grid_simd_res
source "$(dirname "$0")/device_cases.sh"
probe_case() {  # SCENE VARIANT ENV
  local file="$scenes/$1${2:+_$2}.json"
  bench "$1_${2:-default}_${3%%=*}" "$3" "$file" --size 1920x1080 --aa off --frames "$frames" --naive-frames 0 --warm-up "$warm"
}
for n in 100 1000 10000 100000; do
  s=generated_$n
  frame_variants $s
  for v in "" b0s1 b0 s1; do probe_case $s "$v" RAYMARCH_RESIDENCY=on; done
done
for round in $(seq 1 "${ROUNDS:-2}"); do
  for n in 1000 10000 100000; do
    for e in X=1 RAYMARCH_BOUNCE_QUEUE=on RAYMARCH_PIXEL_QUEUE=on; do
      bench "generated_${n}_${e%%=*}_$round" "$e" "$scenes/generated_$n.json" --size 1920x1080 --aa off \
        --frames "$frames" --naive-frames 0 --warm-up "$warm"
    done
  done
done
