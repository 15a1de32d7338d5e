#!/usr/bin/env bash
# The footprint hit test (render::Acceleration::footprintHit: a camera ray hits where the
# surface is within a share of its sample's footprint) at RAYMARCH_FOOTPRINT=0 (the scene's
# hitEpsilon alone, as before), 0.25 and 0.5 with reflections at hitEpsilon
# (RAYMARCH_FOOTPRINT_BOUNCES=off), and 0.25 with reflections' footprint too (the default);
# each case its own process, 0 first and again last. The
# reference scene at 1920x1080 (with --quality: PSNR against the 16-sample and the converged
# naive renders) and 3840x2160, AA, 2 bounces; gallery, showcase, csg, Mandelbulb (1920x1080,
# AA, 2 bounces); the generated 100, 1 000, 10 000 (1920x1080, AA off). Packs what it has into
# $1/res.tgz after each case.
#
#   bash bench/gpu_footprint.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-footprint-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/footprint_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/footprint_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 100 1000 10000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for c in 0:off 0.25:off 0.5:off 0.25:on 0:off; do
    share=${c%%:*} bounces=${c#*:}
    export RAYMARCH_FOOTPRINT=$share RAYMARCH_FOOTPRINT_BOUNCES=$bounces
    tag="${share}_$bounces"
    [ -e "$res/thesis_1920x1080_$tag.json" ] && tag="${tag}_again"
    echo "== footprint $share, reflections $bounces: reference 1920x1080 (quality), 3840x2160"
    timeout 120 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames "$frames" \
      --naive-frames 3 --quality --json "$res/thesis_1920x1080_$tag.json"
    timeout 100 "$bin" bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 --frames "$frames" \
      --naive-frames 0 --json "$res/thesis_3840x2160_$tag.json"
    echo "== footprint $share, reflections $bounces: gallery, showcase, csg, Mandelbulb"
    timeout 100 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json scenes/mandelbulb.json \
      --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 0 --json "$res/scenes_$tag.json"
    echo "== footprint $share, reflections $bounces: generated 100, 1 000, 10 000"
    timeout 100 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json --size 1920x1080 --aa off \
      --frames "$frames" --naive-frames 0 --json "$res/generated_$tag.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
