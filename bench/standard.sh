#!/usr/bin/env bash
# The performance issue's standard set, each scene naive and accelerated side by side in one
# process (`raymarch bench`): the reference scene at 1920x1080 (AA, 2 bounces) and 3840x2160,
# generated scenes of 10 to 100 000 primitives at 1920x1080 with shadows, the Mandelbulb. The
# 1920x1080 reference-scene run also measures the PSNR of both images against a 16-sample naive
# render. The naive walk of 10 000 primitives and more is timed at 480x270 only (at 1920x1080
# it takes minutes a frame).
# Writes one JSON file per group, a log and the scaling plot (scaling.svg, bench/plot.py) into
# $1 (default: ./bench-out).
#
#   bash bench/standard.sh "$OUT" [path/to/raymarch]    # on the GPU machine: .gpu/raymarch
#   PARTS=0: without the --parts rows (about a third of the time)
set -uo pipefail
out="${1:-bench-out}"
bin="${2:-build/release/raymarch}"
frames="${FRAMES:-10}"
parts=(--parts)
[ "${PARTS:-1}" = 0 ] && parts=()
mkdir -p "$out"
{
  echo "== reference scene, 1920x1080, AA, 2 bounces"
  timeout 300 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames "$frames" "${parts[@]}" \
    --quality --json "$out/thesis_1080p.json"
  echo "== reference scene, 3840x2160, AA, 2 bounces"
  timeout 300 "$bin" bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 --frames "$frames" \
    --json "$out/thesis_4k.json"
  echo "== the Mandelbulb, 1920x1080"
  timeout 300 "$bin" bench scenes/mandelbulb.json --size 1920x1080 --frames "$frames" --json "$out/mandelbulb.json"
  echo "== generated scenes, 1920x1080, soft shadows, AA off"
  # Naive frames of 1 000 primitives take seconds: 16 bands, one dispatch each, so that no
  # dispatch runs long enough for a driver to stop it (the accelerated frame in the same bands,
  # so that the two compare; a band of 1920x68 pixels leaves a GPU's threads half idle, about 3x
  # the frame of one dispatch on an H200). Above that the naive walk is timed at 480x270 only,
  # and the accelerated frames are one dispatch.
  for n in 10 100 1000 10000 100000; do
    "$bin" generate --primitives $n -o "$out/generated_$n.json" >/dev/null
    naive=$frames; bands=1
    [ $n -ge 1000 ] && { naive=2; bands=16; }
    [ $n -ge 10000 ] && { naive=0; bands=1; }
    f=$frames; [ $n -ge 100000 ] && f=3
    timeout 400 "$bin" bench "$out/generated_$n.json" --size 1920x1080 --aa off --frames "$f" "${parts[@]}" \
      --naive-frames $naive --bands $bands --json "$out/generated_$n.bench.json"
  done
  echo "== generated, 10 000 primitives, 480x270: the naive walk at a size it can finish"
  timeout 300 "$bin" bench "$out/generated_10000.json" --size 480x270 --aa off --frames "$frames" --naive-frames 1 \
    --bands 4 --json "$out/generated_10000_480x270.json"
  # The scaling plot of the issue; `|| true` so a plotting failure never loses the measurements.
  python3 "$(dirname "$0")/plot.py" "$out"/generated_*.bench.json -o "$out/scaling.svg" || true
} 2>&1 | tee "$out/standard.log"
