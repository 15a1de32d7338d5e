#!/bin/bash
# After gpu_before_after.sh: bench --parts (the opt-in tile culling beside the default) on the
# reference scene with --quality (PSNR against the 16-sample naive render) and at 10 000.
R=.gpu/raymarch; W=/tmp/before_after_results; S=/tmp/before_after_scenes
echo "== parts_thesis"; timeout 200 $R bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 --frames 5 --naive-frames 3 --parts --quality --json $W/parts_thesis.json 2>&1 | grep -v "^renderer\|^wrote"
echo "== parts_10000"; timeout 200 $R bench $S/generated_10000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0 --parts --json $W/parts_10000.json 2>&1 | grep -v "^renderer\|^wrote"
echo "== parts_100"; timeout 200 $R bench $S/generated_100.json --size 1920x1080 --aa off --frames 5 --naive-frames 0 --parts --json $W/parts_100.json 2>&1 | grep -v "^renderer\|^wrote"
echo "== thesis 4k, the old build's refine pass against this one"; for b in .gpu/old/raymarch $R; do timeout 100 $b render scenes/thesis.json -o /tmp/x.png --time 1 --size 3840x2160 --aa on --bounces 2 --repeat 5 2>&1 | grep "gpu time"; done
rm -f $W/*_grid_*.png $W/new_default_10000.png
tar czf $OUT/res.tgz -C $W .
