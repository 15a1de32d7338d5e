#!/usr/bin/env bash
# Two parts of the twenty-sixth session (2026-12-25), this build beside the last session's
# (prev: 5db1db6's), each case its own process (bench/device_cases.sh), two rounds:
#  - the source skip (RAYMARCH_SOURCE_SKIP=off against on): a reflection from a convex member
#    marches without it;
#  - the refine pass's costliest pixels first (RAYMARCH_REFINE_HEAVY=8 or 16 against 0: the
#    pixels whose own or a neighbour's primary chain cost within that many eighths of an octave
#    of the frame's costliest first).
# The reference scene at 3840x2160 and 1920x1080 (AA, 2 bounces), the gallery (AA). Then the
# reference scene at 1920x1080 with the naive mode and the PSNR (bench --quality), and the
# gallery's residency (RAYMARCH_RESIDENCY=on) in base (6802831: the primary sample in
# two RGBA32F images) and this build. Packs into $1/res.tgz.
#
# NOTE: RAYMARCH_REFINE_HEAVY (the costliest first) and the skip's branches are in commit
# 54ab40e only (measured slower: docs/performance.md, first section; bench/gpu_source_skip.sh
# measured the skip as kept).
#
#   bash bench/gpu_refine_order.sh "$OUT" [.gpu/raymarch_]   # the builds: PREFIX{order,prev,base}
set -uo pipefail
out="${1:-refine-order-out}"
prefix="${2:-.gpu/raymarch_}"
bin="${prefix}order"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/refine_order_res
source "$(dirname "$0")/device_cases.sh"
for round in $(seq "$rounds"); do
  bin="${prefix}prev"
  for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "prev_$round" X=1; done
  bin="${prefix}order"
  for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "noskip_span0_$round" RAYMARCH_SOURCE_SKIP=off; done
  for s in thesis_4k thesis_1080; do scene_bench "$s" "skip_span0_$round" RAYMARCH_REFINE_HEAVY=0; done
  for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "skip_span8_$round" RAYMARCH_REFINE_HEAVY=8; done
  scene_bench thesis_4k "skip_span16_$round" RAYMARCH_REFINE_HEAVY=16
done
# This build's defaults beside the naive mode, with the image's PSNR (bench --quality).
bin="${prefix}order"
bench thesis_1080_quality X=1 scenes/thesis.json --time 1 --aa on --bounces 2 --size 1920x1080 --frames "$frames" \
  --naive-frames 5 --warm-up "$warm" --quality
for build in base order; do
  bin="$prefix$build"
  scene_bench gallery "${build}_residency" RAYMARCH_RESIDENCY=on
done
