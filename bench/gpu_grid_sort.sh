#!/usr/bin/env bash
# Each cell's list nearest first (2026-12-25, twenty-eighth session; GridOptions::sortedLists,
# on by default, RAYMARCH_GRID_SORT=off for the lists in record order), the lists ended by their
# bounds (SceneGrid::entryBounds; opt-in, RAYMARCH_GRID_LIST_BOUNDS=on) and the chains' exits
# (GridOptions::chainExits; opt-in, RAYMARCH_GRID_CHAIN_EXIT=on): two rounds of the generated
# 100 to 100 000 (1920x1080, AA off, bench/device_cases.sh, each case its own process) with the
# defaults, with the bounds, with the exits, with both, and in record order (the last session's
# grid), then the residency probe with the grid's SIMD counts (RAYMARCH_RESIDENCY=on) on 10 000
# and 100 000 with both. Packs into $1/res.tgz.
# NOTE: the session's one run of it (bench/results/h100-2026-12-25-grid-sort) had the sorted
# lists opt-in (RAYMARCH_GRID_SORT=on) and neither of the others: its rows "lists" (record
# order) and "sorted". Its second run (h200-2026-12-25-grid-bounds-exits, this form) timed the
# bounds and the exits: both slower, both stay off.
#
#   bash bench/gpu_grid_sort.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-grid-sort-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-7}"
warm="${WARM_UP:-0.5}"
rounds="${ROUNDS:-2}"
work=/tmp/grid_sort_res
source "$(dirname "$0")/device_cases.sh"
sizes="${SIZES:-generated_100 generated_1000 generated_10000 generated_100000}"
for round in $(seq 1 "$rounds"); do
  for s in $sizes; do
    scene_bench "$s" "sorted_$round" X=1
    scene_bench "$s" "bounds_$round" RAYMARCH_GRID_LIST_BOUNDS=on
    scene_bench "$s" "exits_$round" RAYMARCH_GRID_CHAIN_EXIT=on
    RAYMARCH_GRID_LIST_BOUNDS=on scene_bench "$s" "both_$round" RAYMARCH_GRID_CHAIN_EXIT=on
    scene_bench "$s" "lists_$round" RAYMARCH_GRID_SORT=off
  done
done
for s in generated_10000 generated_100000; do
  RAYMARCH_GRID_LIST_BOUNDS=on RAYMARCH_GRID_CHAIN_EXIT=on scene_bench "$s" probe_both RAYMARCH_RESIDENCY=on
done
