#!/usr/bin/env bash
# A/B on a GPU of the pass programs (RAYMARCH_PASS_PROGRAMS: each pass of a frame from a program
# of its own, so that its registers are its own pass's), each variant in its own process on the
# same machine, and the naive/accelerated rows of the generated scenes beside them:
#   1. the generated scenes of 100 / 1 000 / 10 000 / 100 000 primitives, 1920x1080, AA off:
#      pass programs off, on, off, on (two rounds), then on with the branch vote, the grid's
#      entry prefetch and the grid's hint off (switches whose worth may change with the registers);
#   2. the reference scene at 1920x1080 and 3840x2160 (AA, 2 bounces), off and on, twice;
#      the 1920x1080 one on with --parts and --quality (PSNR against a 16-sample naive render);
#   3. the gallery scenes and the Mandelbulb at 1920x1080, off and on;
#   4. naive beside accelerated (pass programs on) for 10, 100 and 1 000 generated primitives
#      at 1920x1080 (the 1 000-primitive naive frame in 16 bands, one frame);
#   5. the reference scene's pass programs' binaries (bench/nv_binary.py).
# Packs what it has into $1/res.tgz after each step, so that a call cut by its limit keeps
# what came before. About five minutes on an H100. Run it with the driver's shader cache on.
#
#   bash bench/gpu_pass_programs.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 8)
set -uo pipefail
out="${1:-pass-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-8}"
res="${RES_DIR:-/tmp/pass_res}"
mkdir -p "$res"
pack() { tar czf "$out/res.tgz" -C "$res" . 2>/dev/null; }
gen() {  # tag, then environment assignments
  local tag=$1
  shift
  echo "== generated 100 / 1 000 / 10 000 / 100 000, 1920x1080, AA off: $tag ($*)"
  env "$@" timeout 150 "$bin" bench /tmp/pass_generated_100.json /tmp/pass_generated_1000.json \
    /tmp/pass_generated_10000.json /tmp/pass_generated_100000.json --size 1920x1080 --aa off --frames "$frames" \
    --naive-frames 0 --json "$res/generated_$tag.json"
  pack
}
thesis() {  # tag pass-programs-value [extra bench arguments]
  local tag=$1 v=$2
  shift 2
  echo "== reference 1920x1080, AA, 2 bounces: $tag (RAYMARCH_PASS_PROGRAMS=$v)"
  RAYMARCH_PASS_PROGRAMS=$v timeout 150 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 2 "$@" --json "$res/thesis_1080p_$tag.json"
  echo "== reference 3840x2160, AA, 2 bounces: $tag (RAYMARCH_PASS_PROGRAMS=$v)"
  RAYMARCH_PASS_PROGRAMS=$v timeout 150 "$bin" bench scenes/thesis.json --time 1 --size 3840x2160 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 1 --json "$res/thesis_4k_$tag.json"
  pack
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  "$bin" info --gpu
  for n in 10 100 1000 10000 100000; do "$bin" generate --primitives $n -o "/tmp/pass_generated_$n.json" >/dev/null; done
  gen off_r1 RAYMARCH_PASS_PROGRAMS=off
  gen on_r1 RAYMARCH_PASS_PROGRAMS=on
  gen off_r2 RAYMARCH_PASS_PROGRAMS=off
  gen on_r2 RAYMARCH_PASS_PROGRAMS=on
  gen on_vote RAYMARCH_PASS_PROGRAMS=on RAYMARCH_BRANCH_VOTE=on
  gen on_prefetch RAYMARCH_PASS_PROGRAMS=on RAYMARCH_GRID_PREFETCH=on
  gen on_hint_off RAYMARCH_PASS_PROGRAMS=on RAYMARCH_GRID_HINT=off
  thesis off_r1 off
  thesis on_r1 on
  thesis off_r2 off
  thesis on_r2 on
  echo "== reference 1920x1080, AA, 2 bounces, the ladder and the image quality (RAYMARCH_PASS_PROGRAMS=on)"
  RAYMARCH_PASS_PROGRAMS=on timeout 150 "$bin" bench scenes/thesis.json --time 1 --size 1920x1080 --aa on --bounces 2 \
    --frames "$frames" --naive-frames 2 --parts --quality --json "$res/thesis_1080p_on_parts.json"
  pack
  for v in off on; do
    echo "== gallery, showcase, csg, Mandelbulb, 1920x1080, AA, 2 bounces (RAYMARCH_PASS_PROGRAMS=$v)"
    RAYMARCH_PASS_PROGRAMS=$v timeout 150 "$bin" bench scenes/gallery.json scenes/showcase.json scenes/csg.json \
      scenes/mandelbulb.json --size 1920x1080 --aa on --bounces 2 --frames "$frames" --naive-frames 2 \
      --json "$res/scenes_$v.json"
    pack
  done
  echo "== generated 10 / 100, naive beside accelerated, 1920x1080, AA off (RAYMARCH_PASS_PROGRAMS=on)"
  RAYMARCH_PASS_PROGRAMS=on timeout 150 "$bin" bench /tmp/pass_generated_10.json /tmp/pass_generated_100.json \
    --size 1920x1080 --aa off --frames "$frames" --naive-frames 2 --json "$res/generated_naive_small.json"
  pack
  echo "== generated 1 000, naive (one frame, 16 bands) beside accelerated, 1920x1080, AA off (RAYMARCH_PASS_PROGRAMS=on)"
  RAYMARCH_PASS_PROGRAMS=on timeout 150 "$bin" bench /tmp/pass_generated_1000.json --size 1920x1080 --aa off \
    --frames "$frames" --naive-frames 1 --bands 16 --json "$res/generated_naive_1000.json"
  pack
  echo "== the reference scene's pass programs' binaries (64x36 render)"
  mkdir -p "$res/bin_thesis"
  RAYMARCH_PASS_PROGRAMS=on RAYMARCH_PROGRAM_BINARY_DIR="$res/bin_thesis" timeout 60 "$bin" render scenes/thesis.json \
    -o /tmp/pass_k.png --size 64x36 --time 1 --aa on --bounces 2 >/dev/null
  python3 bench/nv_binary.py "$res"/bin_thesis/* 2>&1 | head -60
  find "$res/bin_thesis" -size +4M -delete
} 2>&1 | tee "$res/log.txt"
pack
cp "$res/log.txt" "$out/log.txt"
