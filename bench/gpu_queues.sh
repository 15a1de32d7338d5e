#!/usr/bin/env bash
# A/B of the umbra exit, the bounce queue and the pixel queue (docs/performance.md, items 8
# to 10 of Acceleration) in about two minutes of GPU time: the reference scene (1920x1080, AA,
# 2 bounces) and generated scenes of 100, 10 000 and 100 000 primitives (AA off), each with
# all three on (the default) and all three off, then each part off alone at 10 000 primitives
# (and the pixel queue off on the reference scene and at 100), each its own process, and the
# images of both builds' defaults compared byte for byte. Writes the JSON files, the images
# and log.txt into $1.
#
#   bash bench/gpu_queues.sh "$OUT" .gpu/raymarch
#   SIZE=96x54 bash bench/gpu_queues.sh /tmp/queues build/release/raymarch
set -uo pipefail
out="${1:-queues-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
start=$(date +%s)
mkdir -p "$out"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader >"$out/gpu.txt" 2>&1
for n in 100 10000 100000; do "$bin" generate --primitives $n -o "$out/generated_$n.json" >/dev/null; done
off=(RAYMARCH_UMBRA_EXIT=off RAYMARCH_BOUNCE_QUEUE=off RAYMARCH_PIXEL_QUEUE=off)
row() {  # LABEL SCENE-ARGS... -- ENV...
  local label=$1 args=() env=()
  shift
  while [ $# -gt 0 ] && [ "$1" != -- ]; do args+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  env=("$@")
  echo "== $label ($(($(date +%s) - start)) s)"
  timeout 60 env "${env[@]}" "$bin" bench "${args[@]}" --size "$size" --naive-frames 0 --json "$out/$label.json" 2>&1 |
    grep -E "accelerated|passes|error"
}
thesis=(scenes/thesis.json --time 1 --aa on --bounces 2 --frames 5)
generated() { echo "$out/generated_$1.json" --aa off --frames 3; }
{
  for n in 10000 100 100000; do
    # shellcheck disable=SC2046
    row "g${n}_default" $(generated $n)
    # shellcheck disable=SC2046
    row "g${n}_all_off" $(generated $n) -- "${off[@]}"
  done
  row thesis_default "${thesis[@]}"
  row thesis_all_off "${thesis[@]}" -- "${off[@]}"
  for part in "${off[@]}"; do
    # shellcheck disable=SC2046
    row "g10000_${part%%=*}" $(generated 10000) -- "$part"
  done
  row thesis_pixel_queue_off "${thesis[@]}" -- RAYMARCH_PIXEL_QUEUE=off
  # shellcheck disable=SC2046
  row g100_pixel_queue_off $(generated 100) -- RAYMARCH_PIXEL_QUEUE=off
  for build in default all_off; do
    env=()
    [ $build = all_off ] && env=("${off[@]}")
    env "${env[@]}" "$bin" render "$out/generated_10000.json" --size 480x270 -o "$out/g10000_$build.png" >/dev/null 2>&1
    env "${env[@]}" "$bin" render scenes/thesis.json --time 1 --bounces 2 --aa on --size 480x270 -o "$out/thesis_$build.png" >/dev/null 2>&1
  done
  for s in g10000 thesis; do
    cmp -s "$out/${s}_default.png" "$out/${s}_all_off.png" && echo "$s: identical images" || echo "$s: the images DIFFER"
  done
  echo "took $(($(date +%s) - start)) s"
} 2>&1 | tee "$out/log.txt"
