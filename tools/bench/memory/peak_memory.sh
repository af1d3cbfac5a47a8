#!/usr/bin/env bash
# Peak memory (maximum resident set, /usr/bin/time) of the commands a user runs on the shipped
# dataset and, where present, the real recordings in ../shared/data (issue 13: no run of any
# command grows past 4 GB on them unless the user raised a limit). One row per command: its
# exit code, seconds and peak MB; exit 1 if any command went past the budget.
#
#   tools/bench/memory/peak_memory.sh [BUILD_DIR]      default: build/
#   CELLMAP_MEMORY_BUDGET_MB=4096                        the budget
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$root/build}"
cellmap="$build/tools/cellmap/cellmap"
budget="${CELLMAP_MEMORY_BUDGET_MB:-4096}"
shared="$root/../shared/data"
[[ -x "$cellmap" ]] || { echo "peak_memory: $cellmap is missing: build first (tools/setup.sh)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "peak_memory: /usr/bin/time is missing: apt-get install time" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
over=0

run() {  # NAME ARGS...
  local name="$1"; shift
  local log="$work/$name.time" rc=0
  (cd "$work" && /usr/bin/time -f '%M %e' -o "$log" "$cellmap" "$@" >"$work/$name.out" 2>&1) || rc=$?
  read -r kb seconds <"$log" || { kb=0; seconds=0; }
  local mb=$((kb / 1024))
  local verdict=ok
  ((mb > budget)) && { verdict="OVER ${budget} MB"; over=1; }
  printf '| %s | %s | %d | %s | %d | %s |\n' "$name" "cellmap $*" "$rc" "$seconds" "$mb" "$verdict"
}

echo "| command | line | exit | seconds | peak MB | within ${budget} MB |"
echo "| --- | --- | ---: | ---: | ---: | --- |"
run default_run run "$root/config/default.yaml" --output "$work/out" --quiet
run stats_default stats "$work/out/map.bt"
run render_default render "$work/out/map.bt" -o "$work/map.png"
if [[ -d "$shared" ]]; then
  for bt in "$shared"/octomaps/*.bt; do
    n="$(basename "$bt" .bt)"
    run "stats_$n" stats "$bt"
    run "render_$n" render "$bt" -o "$work/$n.png"
  done
  for ply in "$shared"/weldtable_tee_scan/*.ply "$shared"/sick_pointcloud_matching/data.ply; do
    [[ -f "$ply" ]] || continue
    n="$(basename "$ply" .ply)"
    run "render_$n" render "$ply" --cloud-units mm -o "$work/$n.png"
  done
  [[ -f "$shared/openlmd_robot_linescan/downsampled.pcd" ]] &&
    run render_openlmd render "$shared/openlmd_robot_linescan/downsampled.pcd" -o "$work/openlmd.png"
  for json in "$shared"/sick_heightmaps/*.json; do
    n="$(basename "$json" .json)"
    run "import_$n" import sick-json "$json" -o "$work/ds_$n" --row-pitch 1
  done
  [[ -d "$shared/robcal_line_profiles/ScanData" ]] &&
    run import_robcal import robot-profiles "$shared/robcal_line_profiles/ScanData" \
      -o "$work/ds_robcal" --standoff 100
fi
((over == 0)) || { echo "peak_memory: a command went past ${budget} MB" >&2; exit 1; }
