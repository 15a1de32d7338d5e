#!/usr/bin/env bash
# Runs the GPU-side tests on a GPU machine from a portable build copied into .gpu/ (see
# docs/gpu.md); the CLI and glslang tests need the build tree and run on CI instead. Writes the
# log and any failure diff images into $1 (default: ./gpu-out).
#
#   bash bench/gpu_tests.sh "$OUT"
set -uo pipefail
out="${1:-gpu-out}"
mkdir -p "$out"
echo "== GPU-side tests (the CLI and glslang tests need the build tree and run on CI instead)"
RAYMARCH_SOURCE_DIR=$PWD RAYMARCH_TEST_OUTPUT_DIR="$out/tests" .gpu/raymarch_tests \
  --gtest_filter='Analytic*:Golden*:Renderer*:Scene*:DebugView*:Sdf*:Domain*:Material*:CustomFunction*:Acceleration*:Grid*:Walk*:FrameStats*:Shaders.CompileError*' 2>&1 | tee "$out/tests.log" | tail -30
