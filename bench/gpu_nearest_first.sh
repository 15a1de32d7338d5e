#!/usr/bin/env bash
# The nearest-first walk of a smooth cluster (2026-12-25, twenty-seventh session; opt-in,
# RAYMARCH_GRID_NEAREST_FIRST=on): a chain of one reach in the members' grid reads its
# primitives' balls, evaluates the nearest first, and goes on after it where the ones before it
# cannot reach the fold (render::SceneGrid's comment). This build (nearest) with it on, and with
# RAYMARCH_GRID_LIST_PROBE=on (an opt-in probe: each cell's ball-nearest one-record member
# evaluated first, then the list in its order without it), beside the last
# session's build (prev: 13b710c's), each case its own process (bench/device_cases.sh), two
# rounds of prev, nearest and the list probe on generated 100 to 100 000 primitives
# (1920x1080, AA off); between them the generated 10 and the gallery of prev beside the build
# the source skip was measured with (skip: it descended into guarded groups); after them the
# residency (RAYMARCH_RESIDENCY=on) of both builds on 10 000. Packs into $1/res.tgz.
# NOTE: the session's one call that found a machine ran a part of it by hand (one round of
# 100, 10 000 and 100 000, 7 frames after 0.5 s, the generated 10), when the nearest-first walk
# was this build's default: its "listprobe" rows have both (bench/results/h100-2026-12-25-nearest-first).
#
#   bash bench/gpu_nearest_first.sh "$OUT" [.gpu/raymarch_]   # PREFIX{nearest,prev,skip}
set -uo pipefail
out="${1:-nearest-first-out}"
prefix="${2:-.gpu/raymarch_}"
bin="${prefix}nearest"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/nearest_first_res
source "$(dirname "$0")/device_cases.sh"
sizes="generated_100 generated_1000 generated_10000 generated_100000"
ab_round() {  # ROUND
  bin="${prefix}prev"
  for s in $sizes; do scene_bench "$s" "prev_$1" X=1; done
  bin="${prefix}nearest"
  for s in $sizes; do scene_bench "$s" "nearest_$1" RAYMARCH_GRID_NEAREST_FIRST=on; done
  for s in $sizes; do scene_bench "$s" "listprobe_$1" RAYMARCH_GRID_LIST_PROBE=on; done
}
ab_round 1
# The source skip's confirmation (the last session's open point), between the rounds.
for b in skip prev; do
  bin="${prefix}$b"
  for s in generated_10 gallery; do scene_bench "$s" "$b" X=1; done
done
for round in $(seq 2 "$rounds"); do ab_round "$round"; done
for b in prev nearest; do
  bin="${prefix}$b"
  scene_bench generated_10000 "residency_$b" RAYMARCH_RESIDENCY=on
done
