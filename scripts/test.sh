#!/usr/bin/env bash
# Set-up, build, and every test: the Release suite (unit + integration), then the unit
# tests again under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
ctest --test-dir build --output-on-failure -j"$(nproc)"

# -O1 without debug info: enough for the sanitizers, and quicker to compile than -O2 -g.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
      -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_BUILD_BENCH=OFF
cmake --build build-asan -j"$(nproc)" --target shaketraj_tests shaketraj_cli
# The full El Centro solves (Seismic.*) are long numerical runs already covered by the
# Release suite above; every other unit test runs under the sanitizers.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -L unit -E '^Seismic\.'

