# After bench/gpu_before_after.sh: the compiled walk above its limit (compile and frame), and
# bench --parts at 10 000 primitives (the tree walk's row beside the grid's).
set -u
out=$1; b=.gpu/raymarch; w=/tmp/before_after_results; s=/tmp/before_after_scenes
for n in 100 1000; do
  echo "== compiled walk $n: compile (cache off)"; st=$(date +%s.%N)
  RAYMARCH_COMPILED_WALK_MAX=1000000 __GL_SHADER_DISK_CACHE=0 timeout 200 $b render $s/generated_$n.json -o /tmp/c.png --size 64x64 | grep -E "work|gpu time"
  echo "   wall $(awk "BEGIN { print $(date +%s.%N) - $st }") s"
  echo "== compiled walk $n: bench"
  RAYMARCH_COMPILED_WALK_MAX=1000000 timeout 200 $b bench $s/generated_$n.json --size 1920x1080 --aa off --frames 3 --naive-frames 0 | grep -E "accel"
done
echo "== parts 10000"
timeout 200 $b bench $s/generated_10000.json --size 1920x1080 --aa off --frames 3 --naive-frames 0 --parts --json $w/parts_10000.json | grep -vE "^scene"
tar czf $out/res.tgz -C $w .
