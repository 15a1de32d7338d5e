#!/bin/bash
# Operand bounds A/B (RAYMARCH_OPERAND_BOUNDS=off against the default), one process a case.
R=.gpu/raymarch; S=/tmp/obscenes; O=$OUT/ob; mkdir -p $S $O
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
for n in 100 1000 10000 100000; do $R generate --primitives $n -o $S/g$n.json >/dev/null; done
cp .gpu/scenes/g10000_plain.json $S/
run() { name=$1; shift; echo "== $name: $*"; timeout 200 "$@" 2>&1 | grep -E "gpu time|work:|warning|error|accelerated|naive|ratio|rebuild" ; }
for n in 100 1000 10000 100000; do
  f=5; [ $n -ge 10000 ] && f=3
  for v in on off; do
    run g${n}_$v env RAYMARCH_OPERAND_BOUNDS=$v $R bench $S/g$n.json --size 1920x1080 --aa off --frames $f --naive-frames 0 --json $O/g${n}_$v.json
  done
done
for v in on off; do
  run g10000plain_$v env RAYMARCH_OPERAND_BOUNDS=$v $R render $S/g10000_plain.json -o /tmp/x.png --size 1920x1080 --aa off --repeat 3
  run g1000grid_$v env RAYMARCH_OPERAND_BOUNDS=$v $R render $S/g1000.json -o /tmp/x.png --size 1920x1080 --aa off --grid --repeat 3
done
for n in 1000 10000; do for v in on off; do
  RAYMARCH_OPERAND_BOUNDS=$v $R render $S/g$n.json -o $O/img_${n}_$v.png --size 192x108 --aa off >/dev/null 2>&1
done; done
RAYMARCH_OPERAND_BOUNDS=on $R render $S/g10000.json -o /tmp/big_on.png --size 960x540 --aa off >/dev/null 2>&1
RAYMARCH_OPERAND_BOUNDS=off $R render $S/g10000.json -o /tmp/big_off.png --size 960x540 --aa off >/dev/null 2>&1
md5sum $O/*.png /tmp/big_on.png /tmp/big_off.png
(command -v python3 && python3 .gpu/png.py diff /tmp/big_on.png /tmp/big_off.png $O/big_diff.png) 2>&1
run naive1000 $R bench $S/g1000.json --size 1920x1080 --aa off --frames 5 --naive-frames 1 --json $O/naive1000.json
run parts1000 $R bench $S/g1000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0 --parts --json $O/parts1000.json
run parts100 $R bench $S/g100.json --size 1920x1080 --aa off --frames 5 --naive-frames 0 --parts --json $O/parts100.json
run partsthesis $R bench .gpu/scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 0 --parts --json $O/partsthesis.json
run thesis $R bench .gpu/scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 0 --json $O/thesis.json
cd $OUT && tar czf ob.tgz ob && rm -rf ob
