#!/usr/bin/env bash
# The scene walk's group votes on a GPU, each case in its own process, one after the other
# on the same machine, so that the numbers compare: the default (the tree walk's guard vote
# on, the branch vote off), the opt-in branch vote (RAYMARCH_BRANCH_VOTE=on) and the guard
# vote off (RAYMARCH_GUARD_VOTE=off). Each case: the reference scene at 1920x1080 and
# 3840x2160 (AA, 2 bounces) and generated scenes of 100 to 100 000 primitives at 1920x1080
# (AA off, soft shadows), accelerated, with bench's pass times; small images of the generated
# scenes to hold against each other. Writes res.tgz (JSON, images) into $1, again after each
# step.
#
#   bash bench/gpu_votes.sh "$OUT" .gpu/raymarch
#   SIZE=32x18 BIG=32x18 SMALL=32x18 bash bench/gpu_votes.sh /tmp/votes build/release/raymarch
set -uo pipefail
out="${1:-votes-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
big="${BIG:-3840x2160}"
small="${SMALL:-192x108}"
work=/tmp/votes_results
source "$(dirname "$0")/device_cases.sh"
for variant in default:X=1 branch_vote:RAYMARCH_BRANCH_VOTE=on guard_vote_off:RAYMARCH_GUARD_VOTE=off; do
  label=${variant%%:*} environment=${variant#*:}
  bench "${label}_thesis_1080p" "$environment" scenes/thesis.json --time 1 --size "$size" --aa on --bounces 2 \
    --frames 5 --naive-frames 0
  bench "${label}_thesis_4k" "$environment" scenes/thesis.json --time 1 --size "$big" --aa on --bounces 2 \
    --frames 5 --naive-frames 0
  for n in 100 1000 10000 100000; do
    bench "${label}_generated_$n" "$environment" "$scenes/generated_$n.json" --size "$size" --aa off --frames 3 \
      --naive-frames 0
  done
  for n in 100 10000; do
    env "$environment" "$bin" render "$scenes/generated_$n.json" -o "$work/${label}_small_$n.png" --size "$small" \
      --aa off 2>&1 | grep work
  done
done
tar czf "$out/res.tgz" -C "$work" .
