#!/usr/bin/env bash
# This build against an older one on a GPU, each case in its own process, the two binaries
# one after the other on the same machine, so that the numbers compare:
#   - the program's compile (wall time of a 64x64 render with the driver's shader cache off,
#     __GL_SHADER_DISK_CACHE=0 on NVIDIA) and its size (RAYMARCH_PROGRAM_BINARY_DIR) for the
#     compiled walk (the reference scene), the interpreter (1 000 primitives) and the members'
#     grid (1 000 primitives, --grid);
#   - the reference scene at 1920x1080 (AA, 2 bounces; naive and accelerated) and at 3840x2160
#     (AA, 2 bounces; accelerated);
#   - generated scenes of 100 to 100 000 primitives at 1920x1080 (AA off, soft shadows;
#     accelerated: `bench`'s default, `default_N`; the 1 000 one also naive, one frame);
#   - the members' grid on the 1 000 to 100 000 ones (`render --grid --repeat`).
# VARIANTS="label:NAME=VALUE ..." adds runs of this build with those environment variables
# (an A/B switch of the build), after the two; NAIVE=0 leaves out the naive 1 000 frame.
# Writes res.tgz (JSON files, images, the log) into $1, again after each step.
#
#   bash bench/gpu_before_after.sh "$OUT" .gpu/raymarch .gpu/old/raymarch
#   SIZE=64x36 BIG=64x36 FRAMES=1 bash bench/gpu_before_after.sh /tmp/out build/release/raymarch /tmp/old/raymarch
set -uo pipefail
out="${1:-before-after-out}"
new="${2:-.gpu/raymarch}"
old="${3:-.gpu/old/raymarch}"
frames="${FRAMES:-3}"
size="${SIZE:-1920x1080}"
big="${BIG:-3840x2160}"
work=/tmp/before_after_results
scenes=/tmp/before_after_scenes
mkdir -p "$out" "$work" "$scenes"
for n in 100 1000 10000 100000; do "$new" generate --primitives $n -o "$scenes/generated_$n.json" >/dev/null; done
pack() { tar czf "$out/res.tgz" -C "$work" .; }
seconds() { awk "BEGIN { print $(date +%s.%N) - $1 }"; }
timed() {  # LABEL TIMEOUT COMMAND... : the command's wall time, its summary lines
  local label=$1 limit=$2
  shift 2
  echo "== $label: ${*:2}"
  local start=$(date +%s.%N)
  timeout "$limit" "$@" 2>&1 | grep -E "accelerated|naive|ratio|time|error|rebuild" | grep -v "^wrote"
  echo "   wall $(seconds "$start") s"
  pack
}
compileProbe() {  # LABEL BINARY SCENE ARGS...
  local label=$1 b=$2 scene=$3
  shift 3
  mkdir -p "$work/binary_$label"
  timed "compile_$label" 240 env "$extra" __GL_SHADER_DISK_CACHE=0 MESA_SHADER_CACHE_DISABLE=true \
    RAYMARCH_PROGRAM_BINARY_DIR="$work/binary_$label" "$b" render "$scene" -o "$work/probe_$label.png" --size 64x64 "$@"
  for f in "$work/binary_$label"/*; do [ -f "$f" ] && echo "   $(basename "$f"): $(wc -c <"$f") bytes"; done
}
extra="X=1"  # the environment of the variant being run
variant() {  # LABEL BINARY [NAME=VALUE]
  local label=$1 b=$2
  extra="${3:-X=1}"
  compileProbe "${label}_thesis" "$b" scenes/thesis.json --time 1
  compileProbe "${label}_interpreter" "$b" "$scenes/generated_1000.json"
  compileProbe "${label}_grid" "$b" "$scenes/generated_1000.json" --grid
  timed "${label}_thesis_1080p" 200 env "$extra" "$b" bench scenes/thesis.json --time 1 --size "$size" --aa on --bounces 2 \
    --frames 5 --naive-frames 3 --json "$work/${label}_thesis_1080p.json"
  timed "${label}_thesis_4k" 200 env "$extra" "$b" bench scenes/thesis.json --time 1 --size "$big" --aa on --bounces 2 \
    --frames 5 --naive-frames 0 --json "$work/${label}_thesis_4k.json"
  for n in 100 1000 10000 100000; do
    timed "${label}_default_$n" 120 env "$extra" "$b" bench "$scenes/generated_$n.json" --size "$size" --aa off --frames "$frames" \
      --naive-frames 0 --json "$work/${label}_default_$n.json"
  done
  for n in 1000 10000 100000; do
    # NOTE: the full-size images of the first variant only (the results come back in 8 files).
    local image="$work/${label}_grid_$n.png"
    [ "$label" = new ] || image=/tmp/before_after_grid.png
    timed "${label}_grid_$n" 150 env "$extra" "$b" render "$scenes/generated_$n.json" -o "$image" --size "$size" \
      --aa off --grid --repeat "$frames"
  done
  [ "$label" = new ] && timeout 60 env "$extra" "$b" render "$scenes/generated_10000.json" -o "$work/${label}_default_10000.png" \
    --size "$size" --aa off >/dev/null 2>&1
  # The sizes the llvmpipe runs use, to hold those images against (llvmpipe cuts every loop of
  # an invocation short after 65 535 iterations in all; no GPU driver does).
  timeout 60 env "$extra" "$b" render "$scenes/generated_10000.json" -o "$work/${label}_small_10000.png" --size 96x54 --aa off 2>&1 | grep work
  timeout 60 env "$extra" "$b" render "$scenes/generated_1000.json" -o "$work/${label}_small_1000.png" --size 192x108 --aa off 2>&1 | grep work
  timeout 60 env "$extra" "$b" render "$scenes/generated_1000.json" -o "$work/${label}_small_naive_1000.png" --size 96x54 --aa off --naive 2>&1 | grep work
  pack
}
{
  variant new "$new"
  variant old "$old"
  for v in ${VARIANTS:-}; do variant "${v%%:*}" "$new" "${v#*:}"; done
  [ "${NAIVE:-1}" = 1 ] && timed new_naive_1000 200 "$new" bench "$scenes/generated_1000.json" --size "$size" --aa off --frames 1 \
    --naive-frames 1 --json "$work/new_naive_1000.json"
} 2>&1 | tee "$work/before_after.log"
pack
