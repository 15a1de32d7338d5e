#!/usr/bin/env bash
# The members' grid (render::SceneGrid) on a GPU: its cell density (RAYMARCH_GRID_CELLS, cells
# per member) and margin (RAYMARCH_GRID_MARGIN, a share of a cell) swept over generated scenes
# of 1 000, 10 000 and 100 000 primitives at 1920x1080 with soft shadows (accelerated mode
# only; `raymarch bench --parts` in bench/standard.sh has the grid against the tree walk), each
# setting in its own process. Writes one JSON file per setting and a log into $1.
#
#   FRAMES=3 bash bench/gpu_grid.sh "$OUT" [.gpu/raymarch]
set -uo pipefail
out="${1:-grid-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-5}"
mkdir -p "$out"
{
  for n in 1000 10000 100000; do "$bin" generate --primitives $n -o "/tmp/grid_generated_$n.json" >/dev/null; done
  for setting in "8 0.5" "8 0.25" "8 1" "4 0.5" "16 0.5" "27 1"; do
    set -- $setting
    echo "== $1 cells a member, margin $2 of a cell"
    RAYMARCH_GRID_CELLS=$1 RAYMARCH_GRID_MARGIN=$2 timeout 120 "$bin" bench /tmp/grid_generated_1000.json \
      /tmp/grid_generated_10000.json /tmp/grid_generated_100000.json --size 1920x1080 --aa off --frames "$frames" \
      --naive-frames 0 --json "$out/grid_${1}_$2.json"
  done
  rm -f /tmp/grid_generated_*.json
} 2>&1 | tee "$out/grid.log"
