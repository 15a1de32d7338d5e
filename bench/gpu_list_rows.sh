#!/usr/bin/env bash
# The refine list's rows an invocation (2026-12-25, twenty-fifth session): RAYMARCH_LIST_ROWS
# 1, 2, 4 and 8 of a build on 5db1db6 that let an invocation decide that many pixels of a
# column (slower at 2 and more: not kept, nor its switch) against the base build (the primary
# sample in two RGBA32F images: ae23f4e's parent), two rounds, each case its own process
# (bench/device_cases.sh). The reference scene at 3840x2160 and 1920x1080 (AA, 2 bounces) and
# the gallery (AA). Packs into $1/res.tgz.
#
#   bash bench/gpu_list_rows.sh "$OUT" [.gpu/raymarch_rows] [.gpu/raymarch_base]
set -uo pipefail
out="${1:-list-rows-out}"
build="${2:-.gpu/raymarch_rows}"
base="${3:-.gpu/raymarch_base}"
bin="$build"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/list_rows_res
source "$(dirname "$0")/device_cases.sh"
for round in $(seq "$rounds"); do
  bin="$base"
  for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "base_$round" X=1; done
  bin="$build"
  for rows in 1 2 4 8; do
    for s in thesis_4k thesis_1080 gallery; do scene_bench "$s" "rows${rows}_$round" "RAYMARCH_LIST_ROWS=$rows"; done
  done
done
