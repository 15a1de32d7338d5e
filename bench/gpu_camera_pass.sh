#!/usr/bin/env bash
# The camera pass (render::Acceleration::cameraPass, on by default; RAYMARCH_CAMERA_PASS=off
# for the camera rays' march in the image pass): two rounds of the reference scene (1920x1080
# and 3840x2160, AA, 2 bounces), the Mandelbulb and the generated 100 to 100 000 (1920x1080,
# AA off), each case its own process (bench/device_cases.sh), with it and without; then the
# residency probe (RAYMARCH_RESIDENCY=on: work groups an SM at once, by pass) on the generated
# 10 000 and the reference scene with it. Packs into $1/res.tgz.
#
#   bash bench/gpu_camera_pass.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-camera-pass-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-7}"
warm="${WARM_UP:-0.5}"
rounds="${ROUNDS:-2}"
work=/tmp/camera_pass_res
source "$(dirname "$0")/device_cases.sh"
sizes="${SIZES:-thesis_1080 thesis_4k mandelbulb generated_100 generated_1000 generated_10000 generated_100000}"
for round in $(seq 1 "$rounds"); do
  for s in $sizes; do
    scene_bench "$s" "camera_$round" X=1
    scene_bench "$s" "fused_$round" RAYMARCH_CAMERA_PASS=off
  done
done
for s in generated_10000 thesis_1080; do
  RAYMARCH_RESIDENCY=on scene_bench "$s" camera_residency X=1
done
