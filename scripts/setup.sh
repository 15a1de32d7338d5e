#!/usr/bin/env bash
# Installs what raymarch needs to build, run and test on Debian 12, then builds it.
# Idempotent: packages already installed are left alone, and apt-get runs only when
# something is missing. Run as root or with sudo available.
#
#   bash scripts/setup.sh            # install missing packages, configure and build (release)
#   RAYMARCH_PRESET=debug bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  libglfw3-dev libglm-dev libepoxy-dev libstb-dev libcli11-dev libgtest-dev libimgui-dev
  libegl-dev libgl-dev glslang-tools
  # Mesa: llvmpipe through EGL's surfaceless platform on machines with no GPU
  libegl-mesa0 libgl1-mesa-dri
  # a virtual X server for windowed runs on machines with no display
  xvfb xauth
  # tests/schema/validate_scenes.py checks docs/scene.schema.json against the loader
  python3 python3-jsonschema
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

preset="${RAYMARCH_PRESET:-release}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
echo "setup: built build/$preset/raymarch"
