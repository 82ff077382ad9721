#!/usr/bin/env bash
# Installs the Debian packages shaketraj needs (idempotent: quick when all are there),
# then configures and builds in build/ (Release).
# Usage: scripts/setup.sh [build-dir] [--test-tools] [--python] [--target T] [-DNAME=VALUE ...]
#   --test-tools  also installs what only the test command needs: clang with its
#                 sanitizer and libFuzzer runtimes (the sanitizer + fuzz build).
#   --python      also makes <build-dir>/venv (python3 from the PATH) with
#                 python/requirements-dev.txt and builds the Python module in the same
#                 build (SHAKETRAJ_PYTHON, docs/python.md).
#   --target T    builds target T only (e.g. shaketraj_cli); default: every target.
#   -DNAME=VALUE  passed to CMake, e.g. -DSHAKETRAJ_MAX_SPECIMEN_MODES=5 (docs/models.md).
# CC / CXX: the compiler of a new build directory (default clang / clang++, see below).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build
TEST_TOOLS=0
PYTHON=0
TARGETS=()
CMAKE_ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --test-tools) TEST_TOOLS=1 ;;
    --python) PYTHON=1 ;;
    --target)
      [ $# -ge 2 ] || { echo "setup: --target needs a target name" >&2; exit 2; }
      TARGETS+=(--target "$2"); shift ;;
    -D?*=*) CMAKE_ARGS+=("$1") ;;
    -*) echo "setup: unknown option $1" >&2; exit 2 ;;
    *) BUILD_DIR=$1 ;;
  esac
  shift
done

PACKAGES=(build-essential cmake ninja-build pkg-config
          libeigen3-dev libsundials-dev coinor-libipopt-dev libnlopt-dev libnlopt-cxx-dev
          libyaml-cpp-dev libcli11-dev libgtest-dev libbenchmark-dev libsdp-dev zlib1g-dev nlohmann-json3-dev gnuplot-nox)
# The compiler of a new build directory: clang 14 (Debian 12's), with OpenMP for it
# (SUNDIALS' CMake package asks for it), unless CC / CXX name another. It compiles this code
# in about a third less CPU than GCC 12, and the solves it compiles run as fast
# (docs/performance.md#build-and-ci). A build directory keeps the compiler it was made with.
export CC="${CC:-clang}" CXX="${CXX:-clang++}"
[ "$CXX" = clang++ ] && PACKAGES+=(clang libomp-14-dev)
# libFuzzer and the sanitizers' runtimes for clang.
[ "$TEST_TOOLS" = 1 ] && PACKAGES+=(clang libclang-rt-14-dev libomp-14-dev)
# The Python module's headers and a virtual environment for it (docs/python.md).
[ "$PYTHON" = 1 ] && PACKAGES+=(python3-dev python3-venv python3-pip)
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

# The Python module's build and test tools in a virtual environment (Debian's Python is
# externally managed, PEP 668); the module is then built with the rest.
PYTHON_ARGS=()
if [ "$PYTHON" = 1 ]; then
  VENV="$BUILD_DIR/venv"
  [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r python/requirements-dev.txt
  PYTHON_ARGS=(-DSHAKETRAJ_PYTHON=ON "-DPython_EXECUTABLE=$(cd "$VENV/bin" && pwd)/python")
fi

# The test executables share one precompiled GoogleTest + Eigen header (this build does not
# use ccache, which would not cache them; docs/performance.md#build-and-ci).
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHAKETRAJ_TEST_PCH=ON "${PYTHON_ARGS[@]}" "${CMAKE_ARGS[@]}"
cmake --build "$BUILD_DIR" -j"$(nproc)" "${TARGETS[@]}"
