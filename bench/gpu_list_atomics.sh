#!/usr/bin/env bash
# The refine list's atomics (2026-12-25, twenty-fifth session): three builds side by side,
# two rounds, each case its own process (bench/device_cases.sh): base (the primary sample in
# two RGBA32F images: ae23f4e's parent), decoded (5db1db6: one packed texel a pixel, the
# group's tile decoded into shared memory, an atomicAdd and an atomicMax an entry) and atomics
# (5db1db6 with one atomicAdd and one atomicMax a work group with entries: no faster, not
# kept). The reference scene at
# 3840x2160 and 1920x1080 (AA, 2 bounces), the gallery and csg (AA). Packs into $1/res.tgz.
#
#   bash bench/gpu_list_atomics.sh "$OUT" [.gpu/raymarch_]   # the builds: PREFIX{base,decoded,atomics}
set -uo pipefail
out="${1:-list-atomics-out}"
prefix="${2:-.gpu/raymarch_}"
bin="${prefix}base"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/list_atomics_res
source "$(dirname "$0")/device_cases.sh"
for round in $(seq "$rounds"); do
  for build in base decoded atomics; do
    bin="$prefix$build"
    for s in thesis_4k thesis_1080 gallery csg; do scene_bench "$s" "${build}_$round" X=1; done
  done
done
