#!/usr/bin/env bash
# A/B on a GPU of the work of the tenth to twelfth sessions, each variant in its own process on
# the same machine, so that the numbers compare:
#   new        this build (plane march by zones, filtered patterns)
#   pf_off     RAYMARCH_PATTERN_FILTER=off: patterns point-sampled (the eleventh session's image)
#   plane_off  RAYMARCH_PLANE_MARCH=off: every step of the ground plane sphere-traced
#   both_off   both off (the frame before the tenth session, the queues and umbra exit kept)
#   hint_off   RAYMARCH_GRID_HINT=off: the grid's lists in their order, not from the member nearest
#              at the lane's last evaluation in the cell (the seventeenth session's; generated only)
#   balls_off  RAYMARCH_GRID_BALLS=off: the grid's primitives' operand balls tested from their records
#              in their frames, not from their world balls (the seventeenth session's; generated only)
#   along_off  RAYMARCH_GRID_ALONG=off: the members' grid's camera and reflection rays step by
#              its bound in every direction, not along the ray (the sixteenth session's, the
#              generated scenes only)
#   le_off     RAYMARCH_LIGHT_EXIT=off: shadow rays marched to their end (the fourteenth session's
#              light exit off; plane_off and both_off have none either). The showcase and csg
#              scenes' boxes clear since the fifteenth session's member slacks.
# Round 1: the reference scene at 1920x1080 and 3840x2160 (AA, 2 bounces, --parts), every
# variant; then the plane march test's scenes (bench/scenes: sparse, smooth floor, room), the
# gallery and generated scenes of 100 / 10 000 / 100 000 primitives (new and both_off);
# round 2: the reference scene again;
# last, `bench --quality` at 1920x1080 with the filter on and off (PSNR against a 16-sample
# naive render). Packs what it has into $1/res.tgz after each step, so that a call cut by its
# limit keeps what came before.
#
#   bash bench/gpu_plane_patterns.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 10)
#   SHORT=1: no second round, the quality run with the filter on only (about half the time)
#   MIN=1: the CPU rebuild of 100 000 primitives with RAYMARCH_PARALLEL_FLATTEN on and off, the
#   generated scenes (this build, balls_off, hint_off, along_off), the reference scene's
#   round 1, the grid kernel's binaries and three untried switches, then round 1 with le_off and
#   both_off (about four minutes). NOTE: run it with the driver's shader cache on (the default):
#   each bench process compiles a kernel for each scene, and the timer queries time the GPU alone.
set -uo pipefail
out="${1:-pp-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-10}"
# The results gather outside $1 (the device tool brings back at most 8 files), packed into $1/res.tgz.
res="${RES_DIR:-/tmp/pp_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
env_of() {
  case $1 in
    new) echo "RAYMARCH_PLANE_MARCH=on" ;;
    pf_off) echo "RAYMARCH_PATTERN_FILTER=off" ;;
    plane_off) echo "RAYMARCH_PLANE_MARCH=off" ;;
    both_off) echo "RAYMARCH_PATTERN_FILTER=off RAYMARCH_PLANE_MARCH=off" ;;
    le_off) echo "RAYMARCH_LIGHT_EXIT=off" ;;
    along_off) echo "RAYMARCH_GRID_ALONG=off" ;;
    hint_off) echo "RAYMARCH_GRID_HINT=off" ;;
    balls_off) echo "RAYMARCH_GRID_BALLS=off" ;;
  esac
}
thesis() {  # round variant
  local r=$1 v=$2
  echo "== round $r, $v, reference 1920x1080"
  env $(env_of "$v") timeout 120 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 3 --parts --json "$res/thesis_1080p_${v}_r$r.json"
  echo "== round $r, $v, reference 3840x2160"
  env $(env_of "$v") timeout 120 "$bin" bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 2 --parts --json "$res/thesis_4k_${v}_r$r.json"
  pack
}
along_pair() {  # the generated scenes: this build, then the grid's hint, balls and bound along the ray off
  for v in new balls_off hint_off along_off; do
    echo "== $v, generated 100 / 1 000 / 10 000 / 100 000, 1920x1080, AA off"
    env $(env_of $v) timeout 150 "$bin" bench /tmp/pp_generated_100.json /tmp/pp_generated_1000.json \
      /tmp/pp_generated_10000.json /tmp/pp_generated_100000.json --size 1920x1080 --aa off --frames "$frames" \
      --naive-frames 0 --json "$res/generated_grid_$v.json"
    pack
  done
}
rebuild_ab() {  # the CPU rebuild of 100 000 primitives, the flattening on the machine's threads and on one
  for r in 1 2; do
    for v in on off; do
      echo "== rebuild, 100 000 primitives, RAYMARCH_PARALLEL_FLATTEN=$v, round $r"
      RAYMARCH_PARALLEL_FLATTEN=$v timeout 60 "$bin" bench /tmp/pp_generated_100000.json --size 64x36 --aa off \
        --frames 1 --naive-frames 0 --json "$res/rebuild_flatten_${v}_r$r.json" | grep -o "structure rebuild.*"
    done
  done
  pack
}
kernel_facts() {  # the members' grid's kernel: its driver binary, and the branch vote beside the default
  echo "== the generated 10 000-primitive kernel's binary (64x36 render)"
  mkdir -p "$res/bin"
  RAYMARCH_PROGRAM_BINARY_DIR="$res/bin" timeout 60 "$bin" render /tmp/pp_generated_10000.json -o /tmp/pp_k.png \
    --size 64x36 >/dev/null
  python3 bench/nv_binary.py "$res"/bin/* 2>&1 | head -60
  # keep the largest binary only if small (the copy back has limits)
  find "$res/bin" -size +4M -delete
  # Switches that never ran on a GPU (off by default), beside along_new: the branch vote, one
  # program a pass (its own register count), the grid's entry prefetch.
  for sw in RAYMARCH_BRANCH_VOTE=on RAYMARCH_PASS_PROGRAMS=on RAYMARCH_GRID_PREFETCH=on; do
    echo "== $sw, generated 1 000 / 10 000, 1920x1080, AA off (beside the generated rows of new)"
    env "$sw" timeout 100 "$bin" bench /tmp/pp_generated_1000.json /tmp/pp_generated_10000.json \
      --size 1920x1080 --aa off --frames "$frames" --naive-frames 0 --json "$res/generated_${sw%%=*}.json"
    pack
  done
  echo "== RAYMARCH_PASS_PROGRAMS=on, its binaries (64x36 render)"
  mkdir -p "$res/bin_pass"
  RAYMARCH_PASS_PROGRAMS=on RAYMARCH_PROGRAM_BINARY_DIR="$res/bin_pass" timeout 60 "$bin" render \
    /tmp/pp_generated_10000.json -o /tmp/pp_k.png --size 64x36 >/dev/null
  python3 bench/nv_binary.py "$res"/bin_pass/* 2>&1 | head -60
  find "$res/bin_pass" -size +4M -delete
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  "$bin" info --gpu
  for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "/tmp/pp_generated_$n.json" >/dev/null; done
  if [ -n "${MIN:-}" ]; then
    rebuild_ab
    along_pair
    thesis 1 new
    kernel_facts
    for v in le_off both_off; do thesis 1 "$v"; done
    exit 0
  fi
  along_pair
  kernel_facts
  for v in new le_off pf_off plane_off both_off; do thesis 1 "$v"; done
  echo "== le_off, sparse, smooth-union floor, room, gallery, showcase and csg, 1920x1080, AA, 2 bounces"
  env $(env_of le_off) timeout 150 "$bin" bench bench/scenes/sparse_floor.json bench/scenes/smooth_floor.json \
    bench/scenes/room.json scenes/gallery.json scenes/showcase.json scenes/csg.json --size 1920x1080 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 2 --parts --json "$res/scenes_le_off.json"
  for v in new both_off; do
    echo "== $v, sparse, smooth-union floor, room, gallery, showcase and csg, 1920x1080, AA, 2 bounces"
    env $(env_of "$v") timeout 150 "$bin" bench bench/scenes/sparse_floor.json bench/scenes/smooth_floor.json \
      bench/scenes/room.json scenes/gallery.json scenes/showcase.json scenes/csg.json --size 1920x1080 --aa on --bounces 2 \
      --frames "$frames" --naive-frames 2 --parts --json "$res/scenes_${v}.json"
    echo "== $v, generated 100 / 10 000 / 100 000, 1920x1080, AA off"
    env $(env_of "$v") timeout 150 "$bin" bench /tmp/pp_generated_100.json /tmp/pp_generated_10000.json \
      /tmp/pp_generated_100000.json --size 1920x1080 --aa off --frames "$frames" --naive-frames 0 --parts \
      --json "$res/generated_${v}.json"
    pack
  done
  quality="new pf_off"
  if [ -n "${SHORT:-}" ]; then
    quality=new
  else
    for v in both_off plane_off pf_off new; do thesis 2 "$v"; done
  fi
  for v in $quality; do
    echo "== $v, reference 1920x1080, image quality"
    env $(env_of "$v") timeout 150 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 \
      --frames 3 --naive-frames 2 --quality --json "$res/quality_${v}.json"
    pack
  done
} 2>&1 | tee "$res/log.txt"
pack
cp "$res/log.txt" "$out/log.txt"
