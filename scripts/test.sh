#!/usr/bin/env bash
# Set-up, build, and every test: the Release suite (unit + integration), then the unit
# tests again under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
ctest --test-dir build --output-on-failure -j"$(nproc)"

cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHAKETRAJ_SANITIZE=ON \
      -DSHAKETRAJ_BUILD_BENCH=OFF
cmake --build build-asan -j"$(nproc)" --target shaketraj_tests shaketraj_cli
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -L unit
