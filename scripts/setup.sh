#!/usr/bin/env bash
# Installs the Debian packages shaketraj needs (idempotent: quick when all are there),
# then configures and builds in build/ (Release).
# Usage: scripts/setup.sh [build-dir] [--test-tools] [--target T]
#   --test-tools  also installs what only the test command needs: clang with its
#                 sanitizer and libFuzzer runtimes (the sanitizer + fuzz build).
#   --target T    builds target T only (e.g. shaketraj_cli); default: every target.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build
TEST_TOOLS=0
TARGETS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --test-tools) TEST_TOOLS=1 ;;
    --target)
      [ $# -ge 2 ] || { echo "setup: --target needs a target name" >&2; exit 2; }
      TARGETS+=(--target "$2"); shift ;;
    -*) echo "setup: unknown option $1" >&2; exit 2 ;;
    *) BUILD_DIR=$1 ;;
  esac
  shift
done

PACKAGES=(build-essential cmake ninja-build pkg-config
          libeigen3-dev libsundials-dev coinor-libipopt-dev libnlopt-dev libnlopt-cxx-dev
          libyaml-cpp-dev libcli11-dev libgtest-dev libbenchmark-dev libsdp-dev zlib1g-dev nlohmann-json3-dev gnuplot-nox)
# clang 14 (Debian 12) with libFuzzer (libclang-rt-14-dev) and OpenMP (SUNDIALS' CMake
# package asks for it).
[ "$TEST_TOOLS" = 1 ] && PACKAGES+=(clang libclang-rt-14-dev libomp-14-dev)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The test executables share one precompiled GoogleTest + Eigen header (this build does not
# use ccache, which would not cache them; docs/performance.md#build-and-ci).
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAKETRAJ_TEST_PCH=ON
cmake --build "$BUILD_DIR" -j"$(nproc)" "${TARGETS[@]}"
