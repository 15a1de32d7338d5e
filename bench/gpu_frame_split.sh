#!/usr/bin/env bash
# Where the generated scenes' frame goes (2026-12-25, twenty-eighth session): the generated
# 100, 10 000 and 100 000 (1920x1080, AA off, each case its own process, bench/device_cases.sh)
# as generated (1 bounce, soft shadows of 128 steps), with hard shadows, with no reflection
# (bounces 0), with shadow rays of one step (shadowMaxSteps 1), and with both, so that the
# camera march, the reflections and the shadow rays each show their share of the time; the
# residency probe (RAYMARCH_RESIDENCY=on) on the 10 000's default; its programs' driver binaries
# (RAYMARCH_PROGRAM_BINARY_DIR, read by bench/nv_binary.py) into $1/binary.tgz. Packs the
# rest into $1/res.tgz.
#
#   bash bench/gpu_frame_split.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-frame-split-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-7}"
warm="${WARM_UP:-0.5}"
work=/tmp/frame_split_res
source "$(dirname "$0")/device_cases.sh"
for n in ${SIZES:-100 10000 100000}; do frame_variants generated_$n; done
split_case() {  # SCENE VARIANT
  local file="$scenes/$1${2:+_$2}.json"
  bench "$1_${2:-default}" X=1 "$file" --size "${SIZE:-1920x1080}" --aa off --frames "$frames" --naive-frames 0 --warm-up "$warm"
}
for n in ${SIZES:-10000 100 100000}; do
  for v in "" hard b0 s1 b0s1; do split_case generated_$n "$v"; done
done
bench generated_10000_residency RAYMARCH_RESIDENCY=on "$scenes/generated_10000.json" --size 1920x1080 --aa off \
  --frames "$frames" --naive-frames 0 --warm-up "$warm"
RAYMARCH_GRID_NEAREST_FIRST=on bench generated_10000_residency_nearest RAYMARCH_RESIDENCY=on \
  "$scenes/generated_10000.json" --size 1920x1080 --aa off --frames "$frames" --naive-frames 0 --warm-up "$warm"
mkdir -p "$work/binary"
RAYMARCH_PROGRAM_BINARY_DIR="$work/binary" timeout 120 "$bin" render "$scenes/generated_10000.json" -o "$work/binary/g10k.png" \
  --size 64x36 --aa off >/dev/null 2>&1
python3 "$(dirname "$0")/nv_binary.py" "$work"/binary/*.bin 2>&1 | head -60 | tee "$work/binary/summary.txt"
tar czf "$out/binary.tgz" -C "$work" binary
tar czf "$out/res.tgz" -C "$work" --exclude binary .
