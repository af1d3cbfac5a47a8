#!/usr/bin/env bash
# Set-up (packages, build), then the pipeline: tools/run.sh [CONFIG] [cellmap run options...]
# Default: config/default.yaml, which writes out/default/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh"
config="${1:-$root/config/default.yaml}"
[[ $# -gt 0 ]] && shift
exec "${CELLMAP_BUILD_DIR:-$root/build}/tools/cellmap/cellmap" run "$config" "$@"
