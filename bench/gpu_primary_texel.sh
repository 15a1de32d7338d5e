#!/usr/bin/env bash
# The refine list's reads (2026-12-25, twenty-fifth session): four builds side by side, each
# case its own process (bench/device_cases.sh), two rounds: base (ae23f4e's parent: the primary
# colour and id in one RGBA32F image, the surface in another, five taps of each a pixel),
# packed (ae23f4e: one RGBA32UI texel a pixel, packPrimary), tile (9a866f9: the packed texels
# of a work group and its ring loaded once into shared memory) and decoded (5db1db6: the tile
# decoded once into shared memory, the list's pass without the group counters, RGB9E5 by
# multiplications). The reference scene at 3840x2160 and 1920x1080 (AA, 2 bounces), the csg
# and gallery (AA) and the Mandelbulb. Packs into $1/res.tgz. (The first run had
# BUILDS="base packed tile", before decoded was built.)
#
#   bash bench/gpu_primary_texel.sh "$OUT" [.gpu/raymarch_]   # the builds: PREFIX{base,packed,tile,decoded}
set -uo pipefail
out="${1:-primary-texel-out}"
prefix="${2:-.gpu/raymarch_}"
bin="${prefix}base"
frames="${FRAMES:-9}"
warm="${WARM_UP:-1}"
rounds="${ROUNDS:-2}"
work=/tmp/primary_texel_res
source "$(dirname "$0")/device_cases.sh"
for round in $(seq "$rounds"); do
  for build in ${BUILDS:-base packed tile decoded}; do
    bin="$prefix$build"
    for s in thesis_4k thesis_1080 csg gallery mandelbulb; do scene_bench "$s" "${build}_$round" X=1; done
  done
done
