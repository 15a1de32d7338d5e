#!/usr/bin/env bash
# How much of the accelerated frame the hit test's tightness costs: the scene's hitEpsilon
# (relative, a hit where d < hitEpsilon t; the reference design's 1e-6) swept over copies of the
# reference scene (1920x1080 and 3840x2160, AA, 2 bounces) and of the generated 100, 1 000 and
# 10 000 (1920x1080, AA off). Times only (no naive rows): an upper bound for a hit test at a
# fraction of the pixel's footprint. Packs what it has into $1/res.tgz after each step.
#
#   bash bench/gpu_hit_epsilon.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
set -uo pipefail
out="${1:-epsilon-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
res="${RES_DIR:-/tmp/epsilon_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
g=/tmp/epsilon_scenes
mkdir -p $g
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  list=""
  for e in 1e-6 1e-5 1e-4 3e-4 1e-3; do
    sed "s/\"hitEpsilon\": 1e-6/\"hitEpsilon\": $e/" scenes/thesis.json >$g/thesis_$e.json
    list="$list $g/thesis_$e.json"
  done
  for s in 1920x1080 3840x2160; do
    echo "== reference $s, AA, 2 bounces, hitEpsilon 1e-6 1e-5 1e-4 3e-4 1e-3"
    timeout 120 "$bin" bench $list --time 1 --size $s --aa on --bounces 2 --frames "$frames" \
      --naive-frames 0 --json "$res/thesis_$s.json"
    pack
  done
  for n in 100 1000 10000; do
    "$bin" generate --primitives $n -o $g/g$n.json >/dev/null
    list=""
    for e in 1e-6 1e-4 5e-4; do
      sed "s/\"render\": { /\"render\": { \"hitEpsilon\": $e, /" $g/g$n.json >$g/g${n}_$e.json
      list="$list $g/g${n}_$e.json"
    done
    echo "== generated $n, 1920x1080, hitEpsilon 1e-6 1e-4 5e-4"
    timeout 120 "$bin" bench $list --size 1920x1080 --frames "$frames" --naive-frames 0 --json "$res/generated_$n.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
pack
