#!/usr/bin/env bash
# What to try on from the camera pass (2026-12-25, twenty-ninth session; not yet run on a GPU):
# the generated 10 000, 100 000 and 1 000 (1920x1080, AA off) and the reference scene (3840x2160,
# AA, 2 bounces), each case its own process (bench/device_cases.sh), with the
# residency probe (work groups an SM at once, by pass), as the defaults are (the camera pass
# from 1 000 primitives or 3840x2160), with
# - the members' BVH stack a local array in every pass's program (RAYMARCH_GRID_BVH_LOCAL=on),
#   not the 3.5 KiB of shared memory a group that holds the image pass to 12 groups an SM;
# - the bounce queue (RAYMARCH_BOUNCE_QUEUE=on): the camera hits' reflections in a pass of
#   their own, after the camera pass and the image pass (measured slower before the camera
#   pass, 2026-12-25: +0.1% to +2.8%);
# - the shadow pass (RAYMARCH_SHADOW_PASS=on): the camera hits' normals and first light's
#   shadow rays in a pass of their own after the camera pass (twenty-ninth session, the next
#   day), in two rounds beside the defaults; with the bounce queue; with its program's BVH
#   stack a local array (RAYMARCH_SHADOW_PASS=local).
# Packs into $1/res.tgz.
#
#   bash bench/gpu_after_camera_pass.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-after-camera-pass-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-5}"
warm="${WARM_UP:-0.3}"
work=/tmp/after_camera_pass_res
source "$(dirname "$0")/device_cases.sh"
export RAYMARCH_RESIDENCY=on
for s in ${SIZES:-generated_10000 generated_100000 generated_1000 thesis_4k}; do
  for round in 1 2; do
    scene_bench "$s" "defaults_r$round" X=1
    scene_bench "$s" "shadow_pass_r$round" RAYMARCH_SHADOW_PASS=on
  done
  scene_bench "$s" shadow_pass_local RAYMARCH_SHADOW_PASS=local
done
# EXTRAS=0: the shadow pass alone (above).
[ "${EXTRAS:-1}" = 0 ] && exit 0
for s in ${SIZES:-generated_10000 generated_100000 generated_1000 thesis_4k}; do
  scene_bench "$s" bvh_local RAYMARCH_GRID_BVH_LOCAL=on
  scene_bench "$s" bounce_queue RAYMARCH_BOUNCE_QUEUE=on
  RAYMARCH_SHADOW_PASS=on scene_bench "$s" shadow_pass_bounce_queue RAYMARCH_BOUNCE_QUEUE=on
done
