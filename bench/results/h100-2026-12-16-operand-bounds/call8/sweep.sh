#!/bin/bash
# Work-group sizes (RAYMARCH_WORK_GROUP) and the grid's cells and margin (RAYMARCH_GRID_CELLS,
# RAYMARCH_GRID_MARGIN), one process a case.
R=.gpu/raymarch; S=/tmp/swscenes; mkdir -p $S
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
for n in 1000 10000 100000; do $R generate --primitives $n -o $S/g$n.json >/dev/null; done
b() { timeout 120 "$@" 2>&1 | grep -E "accelerated   |rebuild" | sed 's/naive mode left out (--naive-frames 0); //' | tr -s ' ' | tr '\n' ' '; echo; }
for wg in 8x8 8x4 4x8 16x8 16x16 32x2; do
  echo "wg $wg thesis $(b env RAYMARCH_WORK_GROUP=$wg $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 0)"
  echo "wg $wg g1000 $(b env RAYMARCH_WORK_GROUP=$wg $R bench $S/g1000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0)"
  echo "wg $wg g10000 $(b env RAYMARCH_WORK_GROUP=$wg $R bench $S/g10000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0)"
done
for n in 10000 100000; do for c in 2 4 8 16; do for m in 0.25 0.5 1.0; do
  echo "grid $n cells $c margin $m $(b env RAYMARCH_GRID_CELLS=$c RAYMARCH_GRID_MARGIN=$m $R bench $S/g$n.json --size 1920x1080 --aa off --frames 3 --naive-frames 0)"
done; done; done
