#!/bin/bash
# Where the frame's time goes, by pass (bench's pass times), and scene variants.
R=.gpu/raymarch; S=/tmp/pscenes; W=/tmp/pres; mkdir -p $S $W
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader | tee $W/gpu.txt
for n in 100 1000 10000 100000; do $R generate --primitives $n -o $S/generated_$n.json >/dev/null; done
b() { local label=$1; shift; echo "== $label"; local t=$(date +%s.%N); timeout 150 "$@" --json $W/$label.json 2>&1 | grep -E "accelerated|naive|ratio|time|error|passes|\+|grid" | grep -v "^wrote"; echo "   wall $(awk "BEGIN{print $(date +%s.%N)-$t}") s"; tar czf $OUT/res.tgz -C $W .; }
b thesis_1080p_parts $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 0 --parts
b thesis_1080p_aaoff $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa off --bounces 2 --frames 5 --naive-frames 0
b thesis_4k $R bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 --frames 5 --naive-frames 0
b thesis_1080p_bounds_off env RAYMARCH_OPERAND_BOUNDS=off $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 0
b thesis_4k_bounds_off env RAYMARCH_OPERAND_BOUNDS=off $R bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 --frames 5 --naive-frames 0
b g100_parts $R bench $S/generated_100.json --size 1920x1080 --aa off --frames 3 --naive-frames 0 --parts
for v in spheres plain nobounce; do
  b g100_$v $R bench .gpu/scenes/g100_$v.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
done
for sz in 480x270 3840x2160; do
  b g100_size_$sz $R bench $S/generated_100.json --size $sz --aa off --frames 3 --naive-frames 0
done
b g100_vote_off env RAYMARCH_GUARD_VOTE=off $R bench $S/generated_100.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
b g1000 $R bench $S/generated_1000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
b g10000 $R bench $S/generated_10000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
for v in spheres plain nobounce; do
  b g10000_$v $R bench .gpu/scenes/g10000_$v.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
done
b g100000 $R bench $S/generated_100000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
b g100_compiled env RAYMARCH_COMPILED_WALK_MAX=200 $R bench $S/generated_100.json --size 1920x1080 --aa off --frames 3 --naive-frames 0
