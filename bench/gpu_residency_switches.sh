#!/usr/bin/env bash
# Which parts hold the image pass's registers (2026-12-25): with RAYMARCH_RESIDENCY=on, the
# work groups an SM runs at once and the frame's time with each part switched off in turn
# (the A/B switches of docs/gpu.md), on the reference scene at 1920x1080 (AA, 2 bounces) and
# the generated 10 000 (AA off). A part whose removal lets more groups run holds registers
# at the pass's peak. Each case its own process (bench/device_cases.sh). Packs into $1/res.tgz.
# WARM_UP (seconds, default 1): the run of 2026-12-25 took 0.3, which left the first case's
# frames (those of the process that compiled the programs) slow.
#
#   bash bench/gpu_residency_switches.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-residency-switches-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
frames="${FRAMES:-5}"
warm="${WARM_UP:-1}"
work=/tmp/residency_switches_res
export RAYMARCH_RESIDENCY=on
source "$(dirname "$0")/device_cases.sh"
for v in X=1 RAYMARCH_STEP_VOTE=off RAYMARCH_PLANE_MARCH=off RAYMARCH_LIGHT_EXIT=off RAYMARCH_UMBRA_EXIT=off \
         RAYMARCH_FOOTPRINT=0 RAYMARCH_PATTERN_FILTER=off RAYMARCH_GRID_ALONG=off RAYMARCH_GRID_SHADOW_BVH=off \
         RAYMARCH_GRID_BALLS=off; do
  tag=${v//=/_}
  bench "thesis_$tag" "$v" scenes/thesis.json --time 1 --aa on --bounces 2 --size "$size" --frames "$frames" \
    --naive-frames 0 --warm-up "$warm"
  bench "generated_10000_$tag" "$v" "$scenes/generated_10000.json" --size "$size" --aa off --frames "$frames" \
    --naive-frames 0 --warm-up "$warm"
done
