#!/usr/bin/env bash
# Edge-adaptive AA's refine list from shared memory (the default, 2026-12-24) against
# RAYMARCH_REFINE_LIST_SHARED=off (each pixel's neighbours loaded from the images), each case its
# own process, on, off, on: the reference scene at 1920x1080 and 3840x2160 and the gallery,
# showcase, csg and Mandelbulb (1920x1080), AA, 2 bounces. Packs what it has into $1/res.tgz.
#
#   bash bench/gpu_refine_list.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-refine-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/refine_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  r=0
  for v in on off on; do
    r=$((r + 1))
    export RAYMARCH_REFINE_LIST_SHARED=$v
    for s in 1920x1080 3840x2160; do
      echo "== reference $s, AA, 2 bounces: shared $v ($r)"
      timeout 100 "$bin" bench scenes/thesis.json --time 1 --size $s --aa on --bounces 2 --frames "$frames" \
        --naive-frames 0 --json "$res/thesis_${s}_${v}_$r.json"
    done
    echo "== gallery, showcase, csg, Mandelbulb: shared $v ($r)"
    timeout 100 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json scenes/mandelbulb.json \
      --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 0 --json "$res/scenes_${v}_$r.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
