# Sourced by the device A/B scripts (gpu_votes.sh, gpu_chains.sh, gpu_grid_switches.sh,
# gpu_residency.sh, gpu_residency_switches.sh): with out, bin and work
# set, makes the folders ($work, and $scenes: ${work}_scenes), writes the GPU's name to
# $work/gpu.txt and generated scenes of 100 to 100 000 primitives to $scenes, and defines
# bench LABEL ENV ARGS...: `raymarch bench ARGS` with the one environment variable ENV
# (NAME=VALUE; X=1 for none), its JSON as $work/LABEL.json, its summary lines printed (with
# RAYMARCH_RESIDENCY=on the residency's too), and $out/res.tgz packed again.
scenes="${work}_scenes"
mkdir -p "$out" "$work" "$scenes"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader 2>/dev/null | tee "$work/gpu.txt"
for n in 100 1000 10000 100000; do "$bin" generate --primitives $n -o "$scenes/generated_$n.json" >/dev/null; done
bench() {  # LABEL ENV ARGS...
  local label=$1 environment=$2
  shift 2
  echo "== $label"
  timeout 150 env "$environment" "$bin" bench "$@" --json "$work/$label.json" 2>&1 |
    grep -E "accelerated|passes|pass [0-9]:|rebuild|error" | grep -v "^wrote"
  tar czf "$out/res.tgz" -C "$work" .
}
