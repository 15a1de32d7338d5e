set -u
out=$1; b=.gpu/raymarch; w=/tmp/gw; mkdir -p $w
for n in 1000 10000 100000; do $b generate --primitives $n -o /tmp/g$n.json >/dev/null; done
for n in 1000 10000 100000; do
  echo "== tree $n"; $b render /tmp/g$n.json -o $w/tree_$n.png --size 1920x1080 --aa off --repeat 3 | grep -E "work|gpu time"
  echo "== grid $n"; $b render /tmp/g$n.json -o $w/grid_$n.png --size 1920x1080 --aa off --grid --repeat 3 | grep -E "work|gpu time"
  echo "== grid one site $n"; RAYMARCH_GRID_ONE_SITE=on $b render /tmp/g$n.json -o $w/grid1_$n.png --size 1920x1080 --aa off --grid --repeat 3 | grep -E "work|gpu time"
  echo "== grid one site no bvh $n"; RAYMARCH_GRID_ONE_SITE=on RAYMARCH_GRID_SHADOW_BVH=off $b render /tmp/g$n.json -o $w/grid1n_$n.png --size 1920x1080 --aa off --grid --repeat 3 | grep -E "work|gpu time"
  cmp $w/grid_$n.png $w/grid1_$n.png && echo "grid and one site: same image"
done
for n in 1000 10000; do
  $b render /tmp/g$n.json -o $w/s_grid_$n.png --size 96x54 --aa off --grid | grep work
  RAYMARCH_GRID_ONE_SITE=on $b render /tmp/g$n.json -o $w/s_grid1_$n.png --size 96x54 --aa off --grid | grep work
  cmp $w/s_grid_$n.png $w/s_grid1_$n.png && echo "small $n: same image"
done
rm -f $w/tree_1000.png $w/grid_1000.png $w/grid1_1000.png $w/grid1n_1000.png $w/*100000.png
tar czf $out/res.tgz -C $w . ; ls -la $out
