#!/usr/bin/env bash
# The cone pre-pass's march capped (RAYMARCH_CONE_STEPS=N, 2026-12-24): without a cap (up to
# the scene's maxSteps), 32 and 16 steps a tile, each case its own process: the generated
# scenes of 100 / 1 000 / 10 000 / 100 000 primitives (1920x1080, AA off) and the reference
# scene at 1920x1080 and 3840x2160 (AA, 2 bounces). Packs what it has into $1/res.tgz.
#
#   bash bench/gpu_cone_steps.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10), CAPS="0 32 16"
set -uo pipefail
out="${1:-cone-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/cone_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/cone_generated
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "${g}_$n.json" >/dev/null; done
  for c in ${CAPS:-0 32 16}; do
    export RAYMARCH_CONE_STEPS=$c
    echo "== generated, 1920x1080, AA off: cone steps ${c/#0/uncapped}"
    timeout 150 "$bin" bench ${g}_100.json ${g}_1000.json ${g}_10000.json ${g}_100000.json --size 1920x1080 --aa off \
      --frames "$frames" --naive-frames 0 --json "$res/generated_$c.json"
    for s in 1920x1080 3840x2160; do
      echo "== reference $s, AA, 2 bounces: cone steps ${c/#0/uncapped}"
      timeout 100 "$bin" bench scenes/thesis.json --time 1 --size $s --aa on --bounces 2 --frames "$frames" \
        --naive-frames 0 --json "$res/thesis_${s}_$c.json"
    done
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
