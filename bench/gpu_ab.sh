#!/usr/bin/env bash
# A/B of the scene walk's variants on a GPU, each variant in its own process on the same
# machine, so that the numbers compare:
#   - this build against an older one (optional third argument): before/after;
#   - the interpreter trimmed to the scene's opcodes (the default) against every opcode
#     (RAYMARCH_WALK_OPS=all);
#   - the scene stack in shared memory (the default) against local memory
#     (RAYMARCH_SCENE_STACK=local).
# Each variant: the reference scene at 1920x1080 (AA, 2 bounces; naive and accelerated, with
# --parts, so the compiled walk's own share shows) and generated scenes of 100 and 10 000
# primitives at 1920x1080 (accelerated), and its compiled programs (RAYMARCH_PROGRAM_BINARY_DIR;
# on NVIDIA the assembly as text) with a summary of their size and local memory. Writes into $1.
#
#   bash bench/gpu_ab.sh "$OUT" [.gpu/raymarch] [.gpu/raymarch_old]
set -uo pipefail
out="${1:-ab-out}"
bin="${2:-.gpu/raymarch}"
old="${3:-}"
frames="${FRAMES:-5}"
mkdir -p "$out"
{
  for n in 100 10000; do "$bin" generate --primitives $n -o "/tmp/ab_generated_$n.json" >/dev/null; done
  variant() {  # label binary env...
    local label=$1 b=$2
    shift 2
    echo "== $label"
    mkdir -p "$out/binary_$label"
    env "$@" RAYMARCH_PROGRAM_BINARY_DIR="$out/binary_$label" "$b" render scenes/thesis.json -o /tmp/probe.png --size 64x64 >/dev/null
    env "$@" RAYMARCH_PROGRAM_BINARY_DIR="$out/binary_$label" "$b" render scenes/thesis.json -o /tmp/probe.png --size 64x64 --naive >/dev/null
    env "$@" RAYMARCH_PROGRAM_BINARY_DIR="$out/binary_$label" "$b" render /tmp/ab_generated_100.json -o /tmp/probe.png --size 64x64 >/dev/null
    for f in "$out/binary_$label"/*; do
      [ -f "$f" ] || continue
      echo "$f: $(wc -c <"$f") bytes, $(grep -c ';' "$f") statements, $(grep -o 'TEMP lmem[0-9]*\[[0-9]*\]' "$f" | head -3 | tr '\n' ' ')"
    done
    env "$@" timeout 150 "$b" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames "$frames" \
      --naive-frames 3 --parts --json "$out/thesis_$label.json"
    env "$@" timeout 150 "$b" bench /tmp/ab_generated_100.json /tmp/ab_generated_10000.json --size 1920x1080 --aa off \
      --frames "$frames" --naive-frames 0 --json "$out/generated_$label.json"
  }
  variant new "$bin" RAYMARCH_WALK_OPS=listed
  [ -n "$old" ] && variant old "$old" RAYMARCH_SCENE_STACK=local  # local: the old default
  variant new_all_ops "$bin" RAYMARCH_WALK_OPS=all
  variant new_local_stack "$bin" RAYMARCH_SCENE_STACK=local
  rm -f /tmp/ab_generated_*.json
} 2>&1 | tee "$out/ab.log"
