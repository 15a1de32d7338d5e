#!/usr/bin/env bash
# The source skip (2026-12-25, twenty-sixth session): a reflection from a convex member of the
# top-level union marches without it (render::Acceleration::sourceSkip). This build (skip:
# the walk's select per primitive of a convex member) with its default and with
# RAYMARCH_SOURCE_SKIP=off, beside the last session's build (prev: 5db1db6's), each case its
# own process (bench/device_cases.sh), two rounds: the reference scene at 3840x2160 and
# 1920x1080 (AA, 2 bounces), the gallery, the showcase and csg (AA). Then the residency
# (RAYMARCH_RESIDENCY=on) of this build at 3840x2160 and of the gallery. Packs into $1/res.tgz.
# (bench/gpu_refine_order.sh measured the skip's first form, a branch around each such
# primitive, and the refine list's costliest pixels first: both slower, taken out.)
#
#   bash bench/gpu_source_skip.sh "$OUT" [.gpu/raymarch_]   # the builds: PREFIX{skip,prev}
set -uo pipefail
out="${1:-source-skip-out}"
prefix="${2:-.gpu/raymarch_}"
bin="${prefix}skip"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/source_skip_res
source "$(dirname "$0")/device_cases.sh"
for round in $(seq "$rounds"); do
  bin="${prefix}prev"
  for s in thesis_4k thesis_1080 gallery showcase csg; do scene_bench "$s" "prev_$round" X=1; done
  bin="${prefix}skip"
  for s in thesis_4k thesis_1080 gallery showcase csg; do scene_bench "$s" "skip_$round" X=1; done
  for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "noskip_$round" RAYMARCH_SOURCE_SKIP=off; done
done
bin="${prefix}skip"
for s in thesis_4k gallery; do scene_bench "$s" residency RAYMARCH_RESIDENCY=on; done
