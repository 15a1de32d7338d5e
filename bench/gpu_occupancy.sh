#!/usr/bin/env bash
# What limits the image pass on a GPU (2026-12-25): three probes, each case its own process.
#  1. Occupancy: RAYMARCH_SHARED_PAD=BYTES gives each work group (32 invocations) that much
#     more shared memory, so that at most about 24, 16 or 8 groups fit an SM (228 KiB of
#     shared memory an SM on an H100, 1 KiB of it reserved a group). Where a pad's frame is no
#     slower than none, no more groups than that ran without it: the registers a thread (not
#     readable from GL) held the SM to that many.
#  2. The chain's state: RAYMARCH_CHAIN_STATE=shared puts radiance's colours and first hit in
#     shared memory (fewer live registers in the loop), against the default, twice. That
#     switch is in commit 354d507 only (measured slower, taken out).
#  3. The primitives' variety: the generated 10 000 with every primitive a sphere of about
#     its size in its place (bench/scenes/spheres.py), against the scene itself.
# The reference scene at 1920x1080 and 3840x2160 (AA, 2 bounces), generated 100 and 10 000
# (1920x1080, AA off). Packs its results into $1/res.tgz.
#
#   bash bench/gpu_occupancy.sh "$OUT" [.gpu/raymarch] [DIR with g100.json g10k.json g10k_spheres.json]
set -uo pipefail
out="${1:-occupancy-out}"
bin="${2:-.gpu/raymarch}"
scenes="${3:-.gpu/probe}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/occupancy_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
run() {  # tag, then bench arguments
  local tag=$1; shift
  echo "== $tag"
  timeout 150 "$bin" bench "$@" --frames "$frames" --naive-frames 0 --json "$res/$tag.json" 2>&1 | grep -v "^\s*$" | tail -4
}
thesis=(scenes/thesis.json --time 1 --aa on --bounces 2)
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for round in 1 2; do
    for state in local shared; do
      export RAYMARCH_CHAIN_STATE=$state
      run "thesis_1080_${state}_$round" "${thesis[@]}" --size 1920x1080
      run "thesis_4k_${state}_$round" "${thesis[@]}" --size 3840x2160
      run "g100_${state}_$round" "$scenes/g100.json" --size 1920x1080 --aa off
      run "g10k_${state}_$round" "$scenes/g10k.json" --size 1920x1080 --aa off
      pack
    done
  done
  unset RAYMARCH_CHAIN_STATE
  # Pads for about 24, 16 and 8 groups an SM: 233472 / G - 1024 - what the pass uses already.
  for groups in 24 16 8; do
    total=$((233472 / groups - 1024))
    export RAYMARCH_SHARED_PAD=$((total - 800))
    run "thesis_1080_pad$groups" "${thesis[@]}" --size 1920x1080
    export RAYMARCH_SHARED_PAD=$((total - 4900))
    run "g10k_pad$groups" "$scenes/g10k.json" --size 1920x1080 --aa off
    pack
  done
  unset RAYMARCH_SHARED_PAD
  run g10k_spheres "$scenes/g10k_spheres.json" --size 1920x1080 --aa off
  run g10k_again "$scenes/g10k.json" --size 1920x1080 --aa off
  mkdir -p "$res/bin"
  RAYMARCH_PROGRAM_BINARY_DIR="$res/bin" timeout 120 "$bin" render "$scenes/g10k.json" -o "$res/bin/g10k.png" --size 64x36 --aa off >/dev/null 2>&1
  python3 bench/nv_binary.py "$res"/bin/*.bin 2>&1 | head -40
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
