#!/usr/bin/env bash
# The frame counters read through a copy (Renderer::lastStats, 2026-12-24) against
# RAYMARCH_STATS_COPY=off (read from the counters and the refine list themselves, which
# NVIDIA's driver then moved from video to host memory at every frame), each case its own
# process, in two rounds of on, off: the reference scene at 1920x1080 and 3840x2160 (AA, 2
# bounces), the gallery, showcase, csg and Mandelbulb (1920x1080, AA, 2 bounces), the
# generated 100 / 1 000 / 10 000 / 100 000 (1920x1080, AA off), with --gl-debug (the driver's
# buffer warnings counted, not kept). Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_stats_copy.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-stats-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/stats_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/stats_generated
run() {  # tag, then bench arguments
  local tag=$1
  shift
  echo "== $tag: $*"
  "$@" --gl-debug --json "$res/$tag.json" 2>"$res/$tag.err"
  echo "   driver messages: $(grep -c 'GL message' "$res/$tag.err"), of them buffer moves: $(grep -c 'copied/moved' "$res/$tag.err")"
  grep -v 'copied/moved' "$res/$tag.err" | head -5
  rm -f "$res/$tag.err"
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for r in 1 2; do
    for v in on off; do
      export RAYMARCH_STATS_COPY=$v
      for s in 1920x1080 3840x2160; do
        run "thesis_${s}_${v}_r$r" timeout 100 "$bin" bench scenes/thesis.json --time 1 --size $s --aa on --bounces 2 \
          --frames "$frames" --naive-frames 0
      done
      run "scenes_${v}_r$r" timeout 100 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json \
        scenes/mandelbulb.json --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 0
      run "generated_${v}_r$r" timeout 150 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json ${g}_100000.json \
        --size 1920x1080 --aa off --frames "$frames" --naive-frames 0
    done
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
