#!/usr/bin/env bash
# Renders the foundation's reference frames on a GPU (bench/gpu_tests.sh runs the tests there,
# bench/standard.sh the naive-against-accelerated measurements).
# Expects a portable build (cmake --preset gpu-portable) copied with its libraries into
# .gpu/ (see docs/gpu.md); writes logs and images into $1 (default: ./gpu-out).
#
#   bash bench/gpu_foundation.sh "$OUT"
set -uo pipefail
out="${1:-gpu-out}"
mkdir -p "$out"
bin=.gpu/raymarch
{
  nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv 2>&1
  "$bin" info --gpu
  # The driver's compiled program (NVIDIA: its assembly as text), for the operation count.
  mkdir -p "$out/binary"
  RAYMARCH_PROGRAM_BINARY_DIR="$out/binary" "$bin" render scenes/thesis.json -o /tmp/binary_probe.png --size 64x64 --gpu
  echo "== single frame, as the issue asks"
  "$bin" render scenes/thesis.json -o "$out/thesis_gpu_1080.png" --size 1080x1080 --time 1 --bounces 2 --gpu
  echo "== same frame, median of 20 after the first"
  "$bin" render scenes/thesis.json -o /tmp/thesis_gpu_1080_repeat.png --size 1080x1080 --time 1 --bounces 2 --gpu --repeat 20
  echo "== same frame naive (plain sphere tracing, the baseline), median of 5"
  "$bin" render scenes/thesis.json -o "$out/thesis_gpu_1080_naive.png" --size 1080x1080 --time 1 --bounces 2 --gpu --repeat 5 --naive
  echo "== 1920x1080 AA 2 bounces, median of 20"
  "$bin" render scenes/thesis.json -o /tmp/thesis_gpu_1920.png --size 1920x1080 --time 1 --bounces 2 --gpu --repeat 20
  echo "== 3840x2160 AA 2 bounces, median of 10"
  "$bin" render scenes/thesis.json -o /tmp/thesis_gpu_4k.png --size 3840x2160 --time 1 --bounces 2 --gpu --repeat 10
  echo "== cost view (work per pixel), 1080x1080"
  "$bin" render scenes/thesis.json -o "$out/thesis_gpu_cost.png" --size 1080x1080 --time 1 --bounces 2 --gpu --view cost
  echo "== scene-language scenes, 1920x1080, median of 5"
  for s in gallery csg showcase mandelbulb custom; do
    echo "-- $s"
    timeout 120 "$bin" render "scenes/$s.json" -o "$out/${s}_gpu.png" --size 1920x1080 --gpu --repeat 5
  done
} 2>&1 | tee "$out/render.log"
