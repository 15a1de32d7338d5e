#!/usr/bin/env bash
# The members' grid's chains (GridOptions::chains: a smooth cluster listed as its primitives)
# against the grid's ranges for the interpreter (RAYMARCH_GRID_CHAINS=off), and the walk's
# opt-in branch vote (RAYMARCH_BRANCH_VOTE=on) against the default, each case in its own
# process, one after the other on the same machine, so that the numbers compare. The grid:
# generated scenes of 1 000 to 100 000 primitives at 1920x1080 (AA off, soft shadows), with
# bench's pass times and rebuild, and the 100-primitive one with the grid (`render --grid`); small
# images of each to hold against each other; at 10 000 and 100 000 primitives also with 16 cells a
# member (RAYMARCH_GRID_CELLS=16; the default is 8) and without the soft-shadow BVH
# (RAYMARCH_GRID_SHADOW_BVH=off: its cost). The vote:
# the reference scene (AA, 2 bounces) and 100 generated primitives (the tree walk). Writes
# res.tgz (JSON, images, log) into $1, again after each step.
#
#   bash bench/gpu_chains.sh "$OUT" .gpu/raymarch
#   SIZE=32x18 SMALL=32x18 bash bench/gpu_chains.sh /tmp/chains build/release/raymarch
set -uo pipefail
out="${1:-chains-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
small="${SMALL:-192x108}"
work=/tmp/chains_results
source "$(dirname "$0")/device_cases.sh"
for variant in chains:X=1 ranges:RAYMARCH_GRID_CHAINS=off; do
  label=${variant%%:*} environment=${variant#*:}
  echo "== ${label}_generated_100_grid"
  timeout 120 env "$environment" "$bin" render "$scenes/generated_100.json" -o "$work/${label}_grid_100.png" \
    --size "$size" --aa off --grid --repeat 3 2>&1 | grep -E "gpu time|work|error"
  for n in 1000 10000 100000; do
    bench "${label}_generated_$n" "$environment" "$scenes/generated_$n.json" --size "$size" --aa off --frames 3 \
      --naive-frames 0
    env "$environment" "$bin" render "$scenes/generated_$n.json" -o "$work/${label}_small_$n.png" --size "$small" \
      --aa off 2>&1 | grep work
  done
done
for n in 10000 100000; do  # the chains' grid with twice the cells a member, and without its shadow BVH
  bench "cells16_generated_$n" RAYMARCH_GRID_CELLS=16 "$scenes/generated_$n.json" --size "$size" --aa off --frames 3 \
    --naive-frames 0
  bench "nobvh_generated_$n" RAYMARCH_GRID_SHADOW_BVH=off "$scenes/generated_$n.json" --size "$size" --aa off \
    --frames 3 --naive-frames 0
done
for variant in default:X=1 branch_vote:RAYMARCH_BRANCH_VOTE=on; do
  label=${variant%%:*} environment=${variant#*:}
  bench "${label}_thesis_1080p" "$environment" scenes/thesis.json --time 1 --size "$size" --aa on --bounces 2 \
    --frames 5 --naive-frames 0
  bench "${label}_generated_100" "$environment" "$scenes/generated_100.json" --size "$size" --aa off --frames 3 \
    --naive-frames 0
done
tar czf "$out/res.tgz" -C "$work" .
