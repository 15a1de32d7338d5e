#!/usr/bin/env bash
# On a GPU, the build with the pass programs on by default (2026-12-24), each case its own
# process on the same machine:
#   1. two rounds of the default beside RAYMARCH_PASS_PROGRAMS=off: the generated scenes of
#      100 / 1 000 / 10 000 / 100 000 primitives (1920x1080, AA off), the reference scene at
#      1920x1080 and 3840x2160 (AA, 2 bounces), the gallery, showcase, csg and Mandelbulb scenes
#      (1920x1080, AA, 2 bounces);
#   2. bench/standard.sh with FRAMES=5 (the standard set and its plot), in what time the
#      call has left (STANDARD_S seconds, default 300);
#   3. knobs whose worth may have changed with the pass programs, on the reference scene at
#      1920x1080 and the generated 1 000 / 10 000: the pixel queue off, the bounce queue off,
#      work groups of 8x8 and 16x8 (8x4 the default), the scene stack in local memory.
# Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_defaults.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 8)
set -uo pipefail
out="${1:-defaults-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-8}"
res="${RES_DIR:-/tmp/defaults_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
gen() {  # tag, scenes' sizes, then environment assignments
  local tag=$1 sizes=$2
  shift 2
  local files=()
  for n in $sizes; do files+=("/tmp/defaults_generated_$n.json"); done
  echo "== generated $sizes, 1920x1080, AA off: $tag ($*)"
  env "$@" timeout 150 "$bin" bench "${files[@]}" --size 1920x1080 --aa off --frames "$frames" --naive-frames 0 \
    --json "$res/generated_$tag.json"
  pack
}
thesis() {  # tag sizes, then environment assignments
  local tag=$1 sizes=$2
  shift 2
  for size in $sizes; do
    echo "== reference $size, AA, 2 bounces: $tag ($*)"
    env "$@" timeout 150 "$bin" bench scenes/thesis.json --time 1 --size "$size" --aa on --bounces 2 \
      --frames "$frames" --naive-frames 1 --json "$res/thesis_${size}_$tag.json"
  done
  pack
}
scenes() {  # tag, then environment assignments
  local tag=$1
  shift
  echo "== gallery, showcase, csg, Mandelbulb, 1920x1080, AA, 2 bounces: $tag ($*)"
  env "$@" timeout 150 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json scenes/mandelbulb.json \
    --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 1 --json "$res/scenes_$tag.json"
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  "$bin" info --gpu
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "/tmp/defaults_generated_$n.json" >/dev/null; done
  for r in 1 2; do
    gen "default_r$r" "100 1000 10000 100000"
    gen "off_r$r" "100 1000 10000 100000" RAYMARCH_PASS_PROGRAMS=off
    thesis "default_r$r" "1920x1080 3840x2160"
    thesis "off_r$r" "1920x1080 3840x2160" RAYMARCH_PASS_PROGRAMS=off
    scenes "default_r$r"
    scenes "off_r$r" RAYMARCH_PASS_PROGRAMS=off
  done
  echo "== bench/standard.sh, FRAMES=5"
  FRAMES=5 timeout "${STANDARD_S:-300}" bash bench/standard.sh "$res/standard" "$bin"
  pack
  for knob in RAYMARCH_PIXEL_QUEUE=off RAYMARCH_BOUNCE_QUEUE=off RAYMARCH_WORK_GROUP=8x8 RAYMARCH_WORK_GROUP=16x8 \
    RAYMARCH_SCENE_STACK=local; do
    tag=$(echo "${knob#RAYMARCH_}" | tr 'A-Z=' 'a-z_')
    thesis "$tag" 1920x1080 "$knob"
    gen "$tag" "1000 10000" "$knob"
  done
} 2>&1 | tee "$res/log.txt"
pack
cp "$res/log.txt" "$out/log.txt"
