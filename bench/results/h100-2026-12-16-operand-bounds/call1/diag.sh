#!/bin/bash
# Diagnostic: where the frame time goes (variants of the scene, one process each).
R=.gpu/raymarch; S=.gpu/scenes; O=$OUT/diag; mkdir -p $O
run() { name=$1; shift; echo "== $name: $*"; timeout 120 "$@" 2>&1 | grep -E "gpu time|work:|warning|error" ; }
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
for v in default noshadow hard nobounce plain spheres; do
  run g10000_$v $R render $S/g10000_$v.json -o /tmp/x.png --size 1920x1080 --aa off --repeat 3
done
run g10000_nobvh env RAYMARCH_GRID_SHADOW_BVH=off $R render $S/g10000_default.json -o /tmp/x.png --size 1920x1080 --aa off --repeat 3
for v in default noshadow hard nobounce plain spheres; do
  run g100_$v $R render $S/g100_$v.json -o /tmp/x.png --size 1920x1080 --aa off --repeat 5
done
for sz in 1920x1080 3840x2160; do
  run thesis_$sz $R render $S/thesis.json -o /tmp/x.png --time 1 --size $sz --aa on --bounces 2 --repeat 5
  run thesis_${sz}_aaoff $R render $S/thesis.json -o /tmp/x.png --time 1 --size $sz --aa off --bounces 2 --repeat 5
  run thesis_${sz}_b0 $R render $S/thesis.json -o /tmp/x.png --time 1 --size $sz --aa on --bounces 0 --repeat 5
  run thesis_${sz}_noshadow $R render $S/thesis_noshadow.json -o /tmp/x.png --time 1 --size $sz --aa on --bounces 2 --repeat 5
  run thesis_${sz}_hard $R render $S/thesis_hard.json -o /tmp/x.png --time 1 --size $sz --aa on --bounces 2 --repeat 5
done
run thesis_4k_steps $R render $S/thesis.json -o $O/thesis_4k_steps.png --time 1 --size 960x540 --aa on --bounces 2 --view steps
run g10000_cost $R render $S/g10000_default.json -o $O/g10000_cost.png --size 960x540 --aa off --view cost
rm -f $O/x.png $O/t.png
cd $OUT && tar czf diag.tgz diag && rm -rf diag
