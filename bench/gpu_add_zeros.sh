#!/usr/bin/env bash
# The work groups' counters added to the frame's only where nonzero (addGroupToFrame, the
# default, 2026-12-24) against RAYMARCH_ADD_ZEROS=on (added all the same, as before), each case
# its own process, skip / add / skip: the reference scene at 1920x1080 and 3840x2160 and the
# gallery, showcase, csg and Mandelbulb (1920x1080), AA, 2 bounces, and the generated 100 and
# 1 000 (AA off). Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_add_zeros.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-zeros-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/zeros_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/zeros_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 100 1000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  r=0
  for v in off on off; do
    r=$((r + 1))
    export RAYMARCH_ADD_ZEROS=$v
    for s in 1920x1080 3840x2160; do
      echo "== reference $s, AA, 2 bounces: add zeros $v ($r)"
      timeout 100 "$bin" bench scenes/thesis.json --time 1 --size $s --aa on --bounces 2 --frames "$frames" \
        --naive-frames 0 --json "$res/thesis_${s}_${v}_$r.json"
    done
    echo "== gallery, showcase, csg, Mandelbulb: add zeros $v ($r)"
    timeout 100 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json scenes/mandelbulb.json \
      --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 0 --json "$res/scenes_${v}_$r.json"
    echo "== generated 100, 1 000: add zeros $v ($r)"
    timeout 100 "$bin" bench ${g}_100.json ${g}_1000.json --size 1920x1080 --aa off --frames "$frames" \
      --naive-frames 0 --json "$res/generated_${v}_$r.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
