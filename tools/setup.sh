#!/usr/bin/env bash
# Installs the Debian packages cellmap needs (only the missing ones, one
# apt-get update), configures CMake into build/ and builds. Idempotent: a
# second run installs nothing and builds incrementally.
#
#   tools/setup.sh            install + configure + build (Release)
#   CELLMAP_BUILD_TYPE=Debug  another build type
#   CELLMAP_SKIP_INSTALL=1    do not touch packages (a machine you don't own)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLMAP_BUILD_DIR:-$root/build}"
build_type="${CELLMAP_BUILD_TYPE:-Release}"

packages=(
  build-essential cmake pkg-config ninja-build
  libeigen3-dev libyaml-cpp-dev libpcl-dev liboctomap-dev liblzf-dev
  libassimp-dev libembree-dev libopencv-dev
  libcli11-dev libspdlog-dev nlohmann-json3-dev
  libfcl-dev liburdfdom-dev libompl-dev
  libgtest-dev libgmock-dev clang-format libssl-dev
  libopenmpi-dev openmpi-bin
)

if [[ "${CELLMAP_SKIP_INSTALL:-0}" != 1 ]]; then
  missing=()
  for p in "${packages[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)"
    [[ "$status" == "install ok installed" ]] || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    sudo=""
    [[ "$(id -u)" == 0 ]] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
fi

# -Werror in CI; elsewhere the cached choice stays (switching it would rebuild everything).
werror_arg=()
[[ "${CI:-}" == true ]] && werror_arg=(-DCELLMAP_WERROR=ON)

if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "${werror_arg[@]}"
elif ((${#werror_arg[@]})); then
  cmake "$build_dir" "${werror_arg[@]}" >/dev/null
fi
cmake --build "$build_dir" --parallel "$(nproc)"
