#!/usr/bin/env bash
# Each cell's list nearest first (2026-12-25, twenty-eighth session; GridOptions::sortedLists,
# on by default, RAYMARCH_GRID_SORT=off for the lists in record order) and ended by its bounds
# (SceneGrid::entryBounds; RAYMARCH_GRID_LIST_BOUNDS=off walks each to its end), and the
# chains' exits (GridOptions::chainExits; RAYMARCH_GRID_CHAIN_EXIT=off): two rounds of the
# generated 100 to 100 000 (1920x1080, AA off, bench/device_cases.sh, each case its own
# process) with all three (the defaults), without the exits, without the bounds, and without
# any (the last session's grid), then the residency probe with the grid's SIMD counts
# (RAYMARCH_RESIDENCY=on) on 10 000 and 100 000 with this build's defaults. Packs into
# $1/res.tgz.
# NOTE: the first run (bench/results/h100-2026-12-25-grid-sort) had the sorted lists opt-in
# (RAYMARCH_GRID_SORT=on) and no bounds: its rows "lists" and "sorted".
#
#   bash bench/gpu_grid_sort.sh "$OUT" [.gpu/raymarch_exit]
set -uo pipefail
out="${1:-grid-sort-out}"
bin="${2:-.gpu/raymarch_exit}"
frames="${FRAMES:-7}"
warm="${WARM_UP:-0.5}"
rounds="${ROUNDS:-2}"
work=/tmp/grid_sort_res
source "$(dirname "$0")/device_cases.sh"
sizes="${SIZES:-generated_100 generated_1000 generated_10000 generated_100000}"
for round in $(seq 1 "$rounds"); do
  for s in $sizes; do
    scene_bench "$s" "all_$round" X=1
    scene_bench "$s" "noexit_$round" RAYMARCH_GRID_CHAIN_EXIT=off
    scene_bench "$s" "nobounds_$round" RAYMARCH_GRID_LIST_BOUNDS=off
    RAYMARCH_GRID_SORT=off scene_bench "$s" "none_$round" RAYMARCH_GRID_CHAIN_EXIT=off
  done
done
for s in generated_10000 generated_100000; do scene_bench "$s" probe_all RAYMARCH_RESIDENCY=on; done
