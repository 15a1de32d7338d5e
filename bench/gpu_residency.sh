#!/usr/bin/env bash
# How many work groups an SM runs at once (RAYMARCH_RESIDENCY=on: each group counts itself on
# its SM, gl_SMIDNV, while it runs; bench prints per pass the most at once, over the SMs), by
# shared-memory pad (RAYMARCH_SHARED_PAD: none, 256 B, 1 KiB, 2 KiB, 4 KiB) and work group
# (8x8): what bench/gpu_occupancy.sh and gpu_shared_sweep.sh could not tell apart (occupancy or
# the L1 cache). The reference scene at 1920x1080 (AA, 2 bounces), generated 10 000
# (1920x1080, AA off); each case its own process (bench/device_cases.sh). Packs into $1/res.tgz.
#
#   bash bench/gpu_residency.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-residency-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
frames="${FRAMES:-10}"
work=/tmp/residency_res
export RAYMARCH_RESIDENCY=on
source "$(dirname "$0")/device_cases.sh"
for c in plain:X=1 pad256:RAYMARCH_SHARED_PAD=256 pad1024:RAYMARCH_SHARED_PAD=1024 pad2048:RAYMARCH_SHARED_PAD=2048 \
         pad4096:RAYMARCH_SHARED_PAD=4096 8x8:RAYMARCH_WORK_GROUP=8x8; do
  bench "thesis_${c%%:*}" "${c#*:}" scenes/thesis.json --time 1 --aa on --bounces 2 --size "$size" \
    --frames "$frames" --naive-frames 0
  bench "generated_10000_${c%%:*}" "${c#*:}" "$scenes/generated_10000.json" --size "$size" --aa off \
    --frames "$frames" --naive-frames 0
done
