#!/usr/bin/env bash
# What the image loop's registers cost (RAYMARCH_MARCH_ONLY, raymarch.comp.glsl's MARCH_ONLY):
# the generated 100, 10 000 and 100 000 (1920x1080, AA off, bench/device_cases.sh, each case
# its own process) as rendered (full), then with every chain ended at its camera ray's hit,
# the rest of the chain left in the program behind a test the compiler cannot fold (uniform)
# or compiled out (define): the same steps and evaluations, with fewer registers in the last.
# Each case again with the residency probe (RAYMARCH_RESIDENCY=on: work groups an SM at once).
# Packs into $1/res.tgz.
#
#   bash bench/gpu_march_only.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-march-only-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-7}"
warm="${WARM_UP:-0.5}"
work=/tmp/march_only_res
source "$(dirname "$0")/device_cases.sh"
for s in ${SIZES:-generated_100 generated_10000 generated_100000}; do
  scene_bench "$s" full X=1
  scene_bench "$s" uniform RAYMARCH_MARCH_ONLY=uniform
  scene_bench "$s" define RAYMARCH_MARCH_ONLY=define
  RAYMARCH_RESIDENCY=on scene_bench "$s" full_residency X=1
  RAYMARCH_RESIDENCY=on scene_bench "$s" uniform_residency RAYMARCH_MARCH_ONLY=uniform
  RAYMARCH_RESIDENCY=on scene_bench "$s" define_residency RAYMARCH_MARCH_ONLY=define
done
