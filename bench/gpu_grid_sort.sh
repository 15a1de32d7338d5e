#!/usr/bin/env bash
# Each cell's list nearest first (2026-12-25, twenty-eighth session; GridOptions::sortedLists,
# on by default, RAYMARCH_GRID_SORT=off for the lists in record order): two rounds of the
# generated 100 to 100 000 (1920x1080, AA off, bench/device_cases.sh, each case its own
# process) sorted and in record order, then the residency probe with the grid's SIMD counts
# (RAYMARCH_RESIDENCY=on) on 10 000 and 100 000. Packs into $1/res.tgz.
# NOTE: its runs: bench/results/h100-2026-12-25-grid-sort (the sort opt-in then) and
# h200-2026-12-25-grid-bounds-exits, which also timed the lists' bounds and the chains' exits
# (RAYMARCH_GRID_LIST_BOUNDS=on, RAYMARCH_GRID_CHAIN_EXIT=on): both slower, both since taken out.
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
    scene_bench "$s" "lists_$round" RAYMARCH_GRID_SORT=off
  done
done
for s in generated_10000 generated_100000; do
  scene_bench "$s" probe_sorted RAYMARCH_RESIDENCY=on
done
