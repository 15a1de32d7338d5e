#!/usr/bin/env bash
# The reference scene at 3840x2160 (AA, 2 bounces) with this build's defaults, with the
# residency probe (RAYMARCH_RESIDENCY=on: work groups an SM per pass) and with each queue that
# a GPU leaves off (RAYMARCH_PIXEL_QUEUE=on, RAYMARCH_BOUNCE_QUEUE=on), each case its own
# process (bench/device_cases.sh); 2026-12-25, twenty-fifth session. Packs into $1/res.tgz.
#
#   bash bench/gpu_queues_residency.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-queues-residency-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
work=/tmp/queues_residency_res
source "$(dirname "$0")/device_cases.sh"
scene_bench thesis_4k default X=1
scene_bench thesis_4k residency RAYMARCH_RESIDENCY=on
scene_bench thesis_4k pixel_queue RAYMARCH_PIXEL_QUEUE=on
scene_bench thesis_4k bounce_queue RAYMARCH_BOUNCE_QUEUE=on
