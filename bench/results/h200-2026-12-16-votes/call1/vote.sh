#!/bin/bash
# Guard vote A/B (RAYMARCH_GUARD_VOTE on/off), one process each, one call.
R=.gpu/raymarch; S=/tmp/vscenes; W=/tmp/vres; mkdir -p $S $W
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader | tee $W/gpu.txt
for n in 100 1000 10000 100000; do $R generate --primitives $n -o $S/generated_$n.json >/dev/null; done
b() { local label=$1; shift; echo "== $label"; local t=$(date +%s.%N); timeout 150 "$@" 2>&1 | grep -E "accelerated|naive|ratio|time|error|rebuild|work" | grep -v "^wrote"; echo "   wall $(awk "BEGIN{print $(date +%s.%N)-$t}") s"; }
for v in on off; do
  export RAYMARCH_GUARD_VOTE=$v
  nf=0; [ $v = on ] && nf=3
  b ${v}_thesis_1080p $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames $nf --json $W/${v}_thesis_1080p.json
  b ${v}_thesis_4k $R bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 --frames 5 --naive-frames 0 --json $W/${v}_thesis_4k.json
  for n in 100 1000 10000 100000; do
    nf=0; [ $v = on ] && [ $n = 1000 ] && nf=1
    b ${v}_gen_$n $R bench $S/generated_$n.json --size 1920x1080 --aa off --frames 3 --naive-frames $nf --json $W/${v}_gen_$n.json
  done
  $R render $S/generated_10000.json -o $W/${v}_small_10000.png --size 96x54 --aa off 2>&1 | grep work
  $R render $S/generated_1000.json -o $W/${v}_small_1000.png --size 192x108 --aa off 2>&1 | grep work
  $R render $S/generated_100.json -o $W/${v}_small_100.png --size 192x108 --aa off 2>&1 | grep work
  tar czf $OUT/res.tgz -C $W .
done
$R render $S/generated_10000.json -o $W/on_1080_10000.png --size 1920x1080 --aa off 2>&1 | grep work
$R render scenes/thesis.json -o $W/on_thesis_small.png --time 1 --size 320x180 --aa on --bounces 2 2>&1 | grep work
$R render scenes/thesis.json -o $W/on_thesis_small_naive.png --time 1 --size 320x180 --aa on --bounces 2 --naive 2>&1 | grep work
tar czf $OUT/res.tgz -C $W .
