#!/usr/bin/env bash
# Where the generated scenes' frame goes (2026-12-24): the frame of 100 / 10 000 / 100 000
# primitives (1920x1080, AA off, soft shadows, 1 bounce as generated) beside the same scene
# with hard shadows, with a shadow ray of one step (shadowMaxSteps 1: about no shadow ray),
# with no bounce, and with neither (the camera ray and its normal alone); and the default with
# RAYMARCH_GRID_SHADOW_BVH=off (soft-shadow rays read the cell's bound alone, another image:
# the BVH's share). A first round of two frames compiles every variant's programs; the second
# measures (from the driver's shader cache). Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_split.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 8), SIZES="100 10000", SIZE=WxH
set -uo pipefail
out="${1:-split-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-8}"
res="${RES_DIR:-/tmp/split_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/split_generated
scenes=()
for n in ${SIZES:-100 10000 100000}; do
  "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null
  sed 's/"shadows": "soft"/"shadows": "hard"/' "${g}_$n.json" >"${g}_${n}_hard.json"
  sed 's/"shadowMaxSteps": [0-9]*/"shadowMaxSteps": 1/' "${g}_$n.json" >"${g}_${n}_noshadow.json"
  scenes+=("${g}_$n.json" "${g}_${n}_hard.json" "${g}_${n}_noshadow.json")
done
run() {  # tag frames bounces-option..., then -- and environment assignments
  local tag=$1 f=$2
  shift 2
  local opts=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do opts+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  echo "== $tag (${opts[*]} $*)"
  env "$@" timeout 200 "$bin" bench "${scenes[@]}" --size "${SIZE:-1920x1080}" --aa off --frames "$f" --naive-frames 0 \
    "${opts[@]}" --json "$res/$tag.json"
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for r in 1 2; do
    f=2
    [ $r = 2 ] && f=$frames
    run "bounce1_r$r" $f
    run "bounce0_r$r" $f --bounces 0
    run "nobvh_r$r" $f -- RAYMARCH_GRID_SHADOW_BVH=off
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
