#!/usr/bin/env bash
# The standard set's main rows in about a minute of GPU time, for a device call with little
# time left (bench/standard.sh adds --parts, the 3840x2160 frame and the Mandelbulb): the
# reference scene (AA, 2 bounces) and generated scenes of 10 to 1 000 primitives naive beside
# accelerated (the naive 1 000-primitive frame one frame in 16 bands), 10 000 and 100 000
# accelerated, and 40 boxes minus a sphere each (the grid's chains with an operator) with and
# without chains (RAYMARCH_GRID_CHAINS=off). Each its own process. Writes the JSON files, the
# scenes and log.txt into $1 and packs them into $1/res.tgz after each step.
#
#   bash bench/gpu_quick.sh "$OUT" .gpu/raymarch
#   SIZE=48x27 bash bench/gpu_quick.sh /tmp/quick build/release/raymarch
set -uo pipefail
out="${1:-quick-out}"
bin="${2:-.gpu/raymarch}"
size="${SIZE:-1920x1080}"
work=/tmp/quick_results
mkdir -p "$out" "$work"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader 2>/dev/null | tee "$work/gpu.txt"
row() {  # LABEL ARGS...
  local label=$1
  shift
  echo "== $label"
  timeout 90 "$bin" bench "$@" --size "$size" --json "$work/$label.json" 2>&1 |
    grep -E "accelerated|naive|passes|rebuild|error" | grep -v "^wrote"
  tar czf "$out/res.tgz" -C "$work" .
}
for n in 10 100 1000 10000 100000; do "$bin" generate --primitives $n -o "$work/generated_$n.json" >/dev/null; done
carved='{"type": "plane", "offset": -1}'
for i in $(seq 0 39); do
  carved+=", {\"type\": \"subtraction\", \"translate\": [$((3 * (i % 5) - 6)), 0.2, $((3 * (i / 5) - 12))], \"children\": ["
  carved+='{"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 1.25}]}'
done
echo "{\"camera\": {\"position\": [0, 12, 16], \"lookAt\": [0, 0, -3]}, \"lights\": [{\"position\": [10, 30, 20], \"attenuation\": [1, 0, 0]}], \"scene\": {\"type\": \"union\", \"children\": [$carved]}}" >"$work/carved.json"
{
  row thesis scenes/thesis.json --time 1 --aa on --bounces 2 --frames 5
  for n in 10 100; do row "generated_$n" "$work/generated_$n.json" --aa off --frames 3; done
  row generated_1000 "$work/generated_1000.json" --aa off --frames 3 --naive-frames 1 --bands 16
  for n in 10000 100000; do row "generated_$n" "$work/generated_$n.json" --aa off --frames 3 --naive-frames 0; done
  row carved_chains "$work/carved.json" --aa off --frames 3 --naive-frames 0
  RAYMARCH_GRID_CHAINS=off row carved_interpreter "$work/carved.json" --aa off --frames 3 --naive-frames 0
} 2>&1 | tee "$work/log.txt"
tar czf "$out/res.tgz" -C "$work" .
