#!/usr/bin/env bash
# On NVIDIA's driver a program's first frames after its first compile ran several times slower
# than the same program read from the driver's shader cache by the next process (2026-12-24,
# docs/performance.md). This tells the two readings apart: is it the first seconds after a
# compile (a frame series that speeds up), or every frame of the process that compiled it (a
# series slow throughout, fast in the next process)? Each case its own process, with a shader
# cache of its own (__GL_SHADER_DISK_CACHE_PATH, empty at the start): the reference scene
# (1920x1080, AA, 2 bounces) and the csg scene, 600 frames each, twice (compiled, then from the
# cache), then once more with the cache off (__GL_SHADER_DISK_CACHE=0). Prints each series'
# medians over frames 1-10, 11-100 and 101-600 and the time from the first frame to the first
# of 10 in a row within 10% of the last 100 frames' median; the JSON keeps every frame's time.
# Last, the reference scene's passes at 1920x1080 and 3840x2160 from the cache: the refine
# time's list and samples apart. About a minute on an H100.
#
#   bash bench/gpu_first_frames.sh "$OUT" [.gpu/raymarch]     # FRAMES=N (default 600), SIZE=WxH
set -uo pipefail
out="${1:-first-out}"
bin="${2:-.gpu/raymarch}"
frames="${FRAMES:-600}"
res="${RES_DIR:-/tmp/first_res}"
mkdir -p "$res"
cache=$(mktemp -d)
summary() {  # JSON file
  python3 - "$1" <<'PY'
import json, statistics, sys
d = json.load(open(sys.argv[1]))
for s in d["scenes"]:
    f = s["accelerated"]["frame_ms"]
    tail = statistics.median(f[-100:])
    settled, run = None, 0
    for i, ms in enumerate(f):
        run = run + 1 if abs(ms - tail) <= 0.1 * tail else 0
        if run == 10:
            settled = i - 9
            break
    at = sum(f[:settled]) if settled is not None else float("nan")
    print(f"  {s['scene']}: frames 1-10 {statistics.median(f[:10]):.3f} ms, 11-100 {statistics.median(f[10:100]):.3f} ms,"
          f" 101-{len(f)} {statistics.median(f[100:]):.3f} ms; settled from frame {settled} ({at:.0f} ms of frames)")
PY
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv
  for run in compiled cached nocache; do
    extra=()
    [ $run = nocache ] && extra=(__GL_SHADER_DISK_CACHE=0)
    echo "== $run"
    env __GL_SHADER_DISK_CACHE_PATH="$cache" "${extra[@]}" timeout 120 "$bin" bench scenes/thesis.json scenes/csg.json \
      --time 1 --size "${SIZE:-1920x1080}" --aa on --bounces 2 --frames "$frames" --naive-frames 0 --json "$res/$run.json"
    summary "$res/$run.json"
    tar czf "$out/res.tgz" -C "$res" . 2>/dev/null
  done
  # The refine time's two parts (the refine list's pass over the whole image, the samples) at
  # both sizes, from the cache.
  for size in 1920x1080 3840x2160; do
    echo "== the reference scene's passes, $size"
    env __GL_SHADER_DISK_CACHE_PATH="$cache" timeout 60 "$bin" bench scenes/thesis.json --time 1 --size "$size" --aa on \
      --bounces 2 --frames 20 --naive-frames 0 --json "$res/passes_$size.json"
  done
  tar czf "$out/res.tgz" -C "$res" . 2>/dev/null
} 2>&1 | tee "$res/log.txt"
cp "$res/log.txt" "$out/log.txt"
