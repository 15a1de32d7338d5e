#!/usr/bin/env bash
# A/B of the scene walk's stack layouts on a GPU (RAYMARCH_SCENE_STACK=local, the default,
# against shared): the reference scene at 1920x1080 (AA, 2 bounces) and generated scenes of
# 100 to 10 000 primitives, accelerated, each layout in its own process on the same machine,
# plus each layout's compiled program (RAYMARCH_PROGRAM_BINARY_DIR; on NVIDIA its assembly,
# where `TEMP lmem0[N]` is the local memory an invocation). Writes into $1 (default: ./ab-out).
#
#   bash bench/gpu_ab.sh "$OUT" [path/to/raymarch]    # on the GPU machine: .gpu/raymarch
set -uo pipefail
out="${1:-ab-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-5}"
mkdir -p "$out"
{
  for n in 100 1000 10000; do "$bin" generate --primitives $n -o "$out/generated_$n.json" >/dev/null; done
  for stack in local shared; do
    echo "== scene stack: $stack"
    mkdir -p "$out/binary_$stack"
    RAYMARCH_SCENE_STACK=$stack RAYMARCH_PROGRAM_BINARY_DIR="$out/binary_$stack" \
      "$bin" render scenes/thesis.json -o "$out/probe_$stack.png" --size 64x64 >/dev/null
    RAYMARCH_SCENE_STACK=$stack timeout 120 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on \
      --bounces 2 --frames "$frames" --quality --json "$out/thesis_$stack.json"
    RAYMARCH_SCENE_STACK=$stack timeout 120 "$bin" bench "$out"/generated_{100,1000,10000}.json --size 1920x1080 \
      --aa off --frames "$frames" --naive-frames 0 --json "$out/generated_$stack.json"
  done
  rm -f "$out"/generated_{100,1000,10000}.json
} 2>&1 | tee "$out/ab.log"
