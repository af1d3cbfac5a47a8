#!/usr/bin/env bash
# Builds every reader's fuzz target with clang, libFuzzer, ASan and UBSan in build-fuzz/ (its own
# build folder) and fuzzes each for a given time. tools/fuzz/README.md says what each target reads.
#
#   tools/fuzz/run.sh [SECONDS] [TARGET...]   default: 60 s each, every target (fuzz_<name>)
#   CELLMAP_FUZZ_JOBS=N                         targets fuzzed at once (default: nproc)
#   CELLMAP_FUZZ_BUILD_DIR=DIR                  another build folder (default: build-fuzz)
#
# Per target, in the build folder: corpus/<t>/ (grown by the fuzzer; seeded from the regression
# corpus tools/fuzz/corpus/<t>/ and the files tools/fuzz/seeds.txt names: shipped datasets and,
# where present, ../shared/data), findings/<t>/ (crash-, leak-, timeout-, oom- inputs) and
# logs/<t>.log. Limits: 10 s per input, 2 GB per allocation and in all. At the end, one table row
# per target: executions, coverage (edges, features), corpus size, findings. Exit 1 if any target
# found something: copy the input into tools/fuzz/corpus/<t>/ (the test build replays it), fix.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-60}"
shift || true
build="${CELLMAP_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${CELLMAP_FUZZ_JOBS:-$(nproc)}"

clang=""
for c in clang++-14 clang++; do command -v "$c" >/dev/null && { clang="$c"; break; }; done
if [[ -z "$clang" ]]; then
  echo "fuzz: clang++ is missing: apt-get install clang-14 libclang-rt-14-dev" >&2
  exit 2
fi
cc="${clang/clang++/clang}"

flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$clang" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCELLMAP_FUZZ=ON "${launcher[@]}" >/dev/null || { rm -f "$build/CMakeCache.txt"; exit 2; }
fi

targets=("$@")
if ((${#targets[@]} == 0)); then
  mapfile -t targets < <(sed -n 's/^cellmap_fuzz_target(\([a-z0-9_]*\) .*/\1/p' "$root/tools/fuzz/CMakeLists.txt")
fi
cmake --build "$build" --parallel "$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

mkdir -p "$build/logs"
fuzz_one() {
  local t="$1"
  local corpus="$build/corpus/$t" seeds="$build/seeds/$t" findings="$build/findings/$t"
  rm -rf "$seeds" "$findings"
  mkdir -p "$corpus" "$seeds" "$findings"
  # Seeds: the regression corpus, and every file seeds.txt names for this target that exists.
  [[ -d "$root/tools/fuzz/corpus/$t" ]] && cp -r "$root/tools/fuzz/corpus/$t/." "$seeds/"
  local n=0
  while read -r target pattern; do
    [[ "$target" == "$t" ]] || continue
    for f in $root/$pattern; do
      [[ -f "$f" ]] && cp "$f" "$seeds/seed$((n++))_$(basename "$f")"
    done
  done < <(grep -v '^#' "$root/tools/fuzz/seeds.txt" | grep -v '^$')
  ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0:max_allocation_size_mb=2048" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/tools/fuzz/fuzz_$t" "$corpus" "$seeds" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$findings/" >"$build/logs/$t.log" 2>&1 || true
}
export -f fuzz_one
export root build seconds
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'fuzz_one {}'

status=0
printf '\n| target | seconds | executions | coverage (edges) | features | corpus | findings |\n'
printf '| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n'
for t in "${targets[@]}"; do
  log="$build/logs/$t.log"
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1 || true)"
  cov="$( (grep -ao 'cov: [0-9]*' "$log" || true) | tail -1 | cut -d' ' -f2)"
  ft="$( (grep -ao 'ft: [0-9]*' "$log" || true) | tail -1 | cut -d' ' -f2)"
  corpus="$(find "$build/corpus/$t" -type f | wc -l)"
  found="$(find "$build/findings/$t" -type f | wc -l)"
  ((found == 0)) || status=1
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$t" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$corpus" "$found"
done
if ((status)); then
  echo
  echo "fuzz: findings (the input and the log say what):"
  find "$build/findings" -type f | sed 's/^/  /'
fi
exit $status
