#!/usr/bin/env bash
# Set-up (packages, build), then every test through CTest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)
bash "$root/tools/setup.sh"
built=$(date +%s)
cd "${CELLMAP_BUILD_DIR:-$root/build}"
ctest --output-on-failure --parallel "$(nproc)" "$@"
echo "test.sh: set-up and build $((built - start)) s, tests $(( $(date +%s) - built )) s"
