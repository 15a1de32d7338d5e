# Sourced by the device A/B scripts (gpu_votes.sh, gpu_chains.sh, gpu_grid_switches.sh,
# gpu_residency.sh, gpu_residency_switches.sh, ...): with out, bin and work
# set, makes the folders ($work, and $scenes: ${work}_scenes), writes the GPU's name to
# $work/gpu.txt and generated scenes of 100 to 100 000 primitives to $scenes, and defines
# bench LABEL ENV ARGS...: `raymarch bench ARGS` with the one environment variable ENV
# (NAME=VALUE; X=1 for none), its JSON as $work/LABEL.json, its summary lines printed (with
# RAYMARCH_RESIDENCY=on the residency's too), and $out/res.tgz packed again;
# scene_bench SCENE TAG ENV: bench of a named scene with the A/B runs' arguments, labelled
# SCENE_TAG ($frames frames after a warm-up of $warm s, the naive mode left out):
# thesis_1080 and thesis_4k (the reference scene at t=1, AA, 2 bounces, 1920x1080 or
# 3840x2160), gallery, showcase, csg (AA), mandelbulb (its own AA), generated_N (AA off; made in
# $scenes where missing), all 1920x1080 but thesis_4k;
# frame_variants SCENE: beside $scenes/SCENE.json (a generated scene), its variants of the frame
# split (bench/gpu_frame_split.sh): SCENE_hard (hard shadows), SCENE_b0 (no reflection),
# SCENE_s1 (shadow rays of one step), SCENE_b0s1 (both).
scenes="${work}_scenes"
mkdir -p "$out" "$work" "$scenes"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader 2>/dev/null | tee "$work/gpu.txt"
for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "$scenes/generated_$n.json" >/dev/null; done
bench() {  # LABEL ENV ARGS...
  local label=$1 environment=$2
  shift 2
  echo "== $label"
  timeout 150 env "$environment" "$bin" bench "$@" --json "$work/$label.json" 2>&1 |
    grep -E "accelerated|passes|pass [0-9]:|grid:|rebuild|error" | grep -v "^wrote"
  tar czf "$out/res.tgz" -C "$work" .
}
scene_bench() {  # SCENE TAG ENV
  local name=$1 tag=$2 environment=$3
  local args
  case $name in
    thesis_1080) args=(scenes/thesis.json --time 1 --aa on --bounces 2 --size 1920x1080) ;;
    thesis_4k) args=(scenes/thesis.json --time 1 --aa on --bounces 2 --size 3840x2160) ;;
    gallery | showcase | csg) args=("scenes/$name.json" --size 1920x1080 --aa on) ;;
    mandelbulb) args=(scenes/mandelbulb.json --size 1920x1080) ;;
    generated_*)
      [ -f "$scenes/$name.json" ] || "$bin" generate --primitives "${name#generated_}" -o "$scenes/$name.json" >/dev/null
      args=("$scenes/$name.json" --size 1920x1080 --aa off) ;;
    *) echo "scene_bench: no scene named $name" >&2; return 1 ;;
  esac
  bench "${name}_$tag" "$environment" "${args[@]}" --frames "$frames" --naive-frames 0 --warm-up "$warm"
}
frame_variants() {  # SCENE
  local file="$scenes/$1.json"
  local hard='/"render"/s/"shadows": "soft"/"shadows": "hard"/'
  local b0='/"render"/s/"bounces": 1/"bounces": 0/'
  local s1='/"render"/s/"shadowMaxSteps": 128/"shadowMaxSteps": 1/'
  sed -e "$hard" "$file" >"$scenes/$1_hard.json"
  sed -e "$b0" "$file" >"$scenes/$1_b0.json"
  sed -e "$s1" "$file" >"$scenes/$1_s1.json"
  sed -e "$b0" -e "$s1" "$file" >"$scenes/$1_b0s1.json"
}
