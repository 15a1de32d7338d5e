#!/usr/bin/env bash
# On a GPU, the build with the bounce and pixel queues off by default there (2026-12-24), each
# case its own process on the same machine: the default beside RAYMARCH_PIXEL_QUEUE=on,
# RAYMARCH_BOUNCE_QUEUE=on and both on (the default before), on the generated scenes of 100 /
# 1 000 / 10 000 / 100 000 primitives (1920x1080, AA off), the reference scene at 1920x1080 and
# 3840x2160 (AA, 2 bounces) and the gallery, showcase, csg and Mandelbulb scenes (1920x1080,
# AA, 2 bounces). A first round of two frames compiles every variant's programs (a program's
# first frames after its first compile on NVIDIA's driver can run several times slower than
# later ones, or than the same program from the driver's shader cache in the next process);
# the second round measures. Then the reference scene's image quality with the default.
# Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_queues_off.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 8)
#   VARIANTS="default both_on": some of the four (default pixel_on bounce_on both_on)
set -uo pipefail
out="${1:-queues-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-8}"
res="${RES_DIR:-/tmp/queues_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/queues_generated
variant() {  # tag frames, then environment assignments
  local tag=$1 f=$2
  shift 2
  echo "== generated 100 / 1 000 / 10 000 / 100 000, 1920x1080, AA off: $tag ($*)"
  env "$@" timeout 100 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json ${g}_100000.json \
    --size 1920x1080 --aa off --frames "$f" --naive-frames 0 --json "$res/generated_$tag.json"
  for size in 1920x1080 3840x2160; do
    echo "== reference $size, AA, 2 bounces: $tag ($*)"
    env "$@" timeout 100 "$bin" bench scenes/thesis.json --time 1 --size "$size" --aa on --bounces 2 --frames "$f" \
      --naive-frames 1 --json "$res/thesis_${size}_$tag.json"
  done
  echo "== gallery, showcase, csg, Mandelbulb, 1920x1080, AA, 2 bounces: $tag ($*)"
  env "$@" timeout 100 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json scenes/mandelbulb.json \
    --size 1920x1080 --aa on --bounces 2 --frames "$f" --naive-frames 0 --json "$res/scenes_$tag.json"
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  lscpu | grep -E "Model name|^CPU\(s\)"
  "$bin" info --gpu
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for r in 1 2; do
    f=2
    [ $r = 2 ] && f=$frames
    for v in ${VARIANTS:-default pixel_on bounce_on both_on}; do
      case $v in
        default) variant "default_r$r" $f ;;
        pixel_on) variant "pixel_on_r$r" $f RAYMARCH_PIXEL_QUEUE=on ;;
        bounce_on) variant "bounce_on_r$r" $f RAYMARCH_BOUNCE_QUEUE=on ;;
        both_on) variant "both_on_r$r" $f RAYMARCH_PIXEL_QUEUE=on RAYMARCH_BOUNCE_QUEUE=on ;;
      esac
    done
  done
  echo "== reference 1920x1080, AA, 2 bounces, image quality (default)"
  timeout 100 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 3 \
    --naive-frames 2 --quality --json "$res/quality_default.json"
} 2>&1 | tee "$res/log.txt"
pack
cp "$res/log.txt" "$out/log.txt"
