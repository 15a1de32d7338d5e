#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest, headless on llvmpipe
# where there is no GPU). This is the README's test command and all that CI runs.
#
#   bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --preset release --timeout 900
