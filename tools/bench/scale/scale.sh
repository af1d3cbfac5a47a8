#!/usr/bin/env bash
# The scale table of README "Bigger than one machine": the large welding cell (datasets/welding_cell,
# 36.7 M points made here by `cellmap simulate`, never committed) mapped at 3.2 mm
#   - by one process holding the whole map (config/welding_cell.yaml: map.bt, map.ot, Multimap);
#   - as a tile folder by N ranks (config/welding_cell_tiles.yaml under `mpirun -np N`,
#     oversubscribed where N exceeds the cores), no process holding the map: then `cellmap merge`
#     of the folder and `cellmap multimap` straight from it.
# Prints per run the wall time and the peak resident memory of every rank (/usr/bin/time), of the
# merge and of the Multimap from the tiles, and checks that the merged map.bt and map.ot are the
# one process's bytes and the Multimap from the tiles is the one from the whole map's.
#
#   tools/bench/scale/scale.sh [BUILD_DIR] [RANKS...]        default: build/ 1 2 4
#   CELLMAP_SCALE_WORK=/tmp/cellmap_scale                      where the data and maps go (~6 GB)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$root/build}"
shift || true
ranks=("$@")
((${#ranks[@]})) || ranks=(1 2 4)
cellmap="$build/tools/cellmap/cellmap"
work="${CELLMAP_SCALE_WORK:-/tmp/cellmap_scale}"
data="$work/welding_cell"
path="$root/datasets/welding_cell/paths/tee_seams.yaml"
[[ -x "$cellmap" ]] || { echo "scale: $cellmap is missing: build first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scale: /usr/bin/time is missing: apt-get install time" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "scale: mpirun is missing: apt-get install openmpi-bin" >&2; exit 2; }
mkdir -p "$work"
mb() { echo $(($1 / 1024)); }
peak() { cut -d' ' -f1 "$1"; }
wall() { cut -d' ' -f2 "$1"; }

if [[ ! -f "$data/dataset.yaml" ]]; then
  echo "simulating the welding cell into $data ..."
  "$cellmap" simulate "$root/datasets/welding_cell/scene.yaml" -o "$data" -q
fi

echo "| run | ranks | wall s | peak MB per rank | merge s / MB | Multimap from tiles s / MB | same bytes |"
echo "| --- | ---: | ---: | --- | --- | --- | --- |"

one="$work/one"
rm -rf "$one"
/usr/bin/time -f '%M %e' -o "$work/one.time" \
  "$cellmap" run "$root/config/welding_cell.yaml" --set "dataset=$data" -o "$one" -q
"$cellmap" multimap "$one/map.ot" --path "$path" -o "$work/one_multimap.ot" >/dev/null
nodes="$("$cellmap" stats "$one/map.bt" | grep -m1 -i "nodes" || true)"
echo "| one process, whole map | 1 | $(wall "$work/one.time") | $(mb "$(peak "$work/one.time")") | - | - | - |"

for n in "${ranks[@]}"; do
  out="$work/tiles_$n"
  rm -rf "$out" "$work"/rank_"$n".*.time
  start=$(date +%s.%N)
  mpirun -np "$n" --oversubscribe --allow-run-as-root bash -c \
    '/usr/bin/time -f "%M %e" -o "$0.$OMPI_COMM_WORLD_RANK.time" "$1" run "$2" --set "dataset=$3" -o "$4" -q' \
    "$work/rank_$n" "$cellmap" "$root/config/welding_cell_tiles.yaml" "$data" "$out"
  end=$(date +%s.%N)
  per_rank=""
  for ((r = 0; r < n; ++r)); do per_rank+="$(mb "$(peak "$work/rank_$n.$r.time")") "; done
  same=yes
  for map in map.bt map.ot; do
    /usr/bin/time -f '%M %e' -o "$work/merge_$n.time" "$cellmap" merge "$out/tiles" -o "$out/$map" >/dev/null
    cmp -s "$out/$map" "$one/$map" || same="NO ($map)"
  done
  /usr/bin/time -f '%M %e' -o "$work/mm_$n.time" \
    "$cellmap" multimap "$out/tiles" --path "$path" -o "$out/multimap.ot" >/dev/null
  cmp -s "$out/multimap.ot" "$work/one_multimap.ot" || same="NO (Multimap)"
  rm -f "$out/map.ot"
  printf '| tile folder | %d | %.1f | %s| %s / %s | %s / %s | %s |\n' "$n" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" \
    "$per_rank" "$(wall "$work/merge_$n.time")" "$(mb "$(peak "$work/merge_$n.time")")" \
    "$(wall "$work/mm_$n.time")" "$(mb "$(peak "$work/mm_$n.time")")" "$same"
done
echo
echo "one process's map: $nodes"
