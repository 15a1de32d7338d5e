#!/usr/bin/env bash
# Reflections' footprint hit: RAYMARCH_FOOTPRINT_BOUNCES=off (the scene's hitEpsilon), =corner
# (a quarter of the image's smallest sample angle, the twenty-first session's first default) and
# unset (the pixel's own camera ray's tolerance), each case its own process, off first and again
# last: the reference scene at 1920x1080 and 3840x2160, the gallery, showcase and csg (AA, 2
# bounces), the generated 1 000 and 10 000 (AA off). Packs what it has into $1/res.tgz.
#
#   bash bench/gpu_footprint_bounces.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-bounces-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/bounces_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/bounces_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 1000 10000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  r=0
  for mode in off corner pixel off; do
    r=$((r + 1))
    if [ $mode = pixel ]; then unset RAYMARCH_FOOTPRINT_BOUNCES; else export RAYMARCH_FOOTPRINT_BOUNCES=$mode; fi
    echo "== reflections' footprint: $mode ($r)"
    for s in 1920x1080 3840x2160; do
      timeout 60 "$bin" bench scenes/thesis.json --time 1 --size $s --aa on --bounces 2 --frames "$frames" \
        --naive-frames 0 --json "$res/thesis_${s}_${mode}_$r.json"
    done
    timeout 60 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json --size 1920x1080 --aa on \
      --bounces 2 --frames "$frames" --naive-frames 0 --json "$res/scenes_${mode}_$r.json"
    timeout 60 "$bin" bench ${g}_1000.json ${g}_10000.json --size 1920x1080 --aa off --frames "$frames" \
      --naive-frames 0 --json "$res/generated_${mode}_$r.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
