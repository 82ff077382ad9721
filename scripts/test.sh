#!/usr/bin/env bash
# Set-up, build, and every test: the Release suite (unit + integration), then, built with
# clang in build-san/, the unit tests again under AddressSanitizer +
# UndefinedBehaviorSanitizer and the libFuzzer targets on their fixed-seed corpora.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build --test-tools
ctest --test-dir build --output-on-failure -j"$(nproc)"

# -O1 without debug info: enough for the sanitizers, and quicker to compile than -O2 -g.
CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
      -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_FUZZ=ON -DSHAKETRAJ_BUILD_BENCH=OFF
cmake --build build-san -j"$(nproc)" --target shaketraj_tests shaketraj_cli fuzz_record fuzz_config
# The full El Centro solves (Seismic.*) are long numerical runs already covered by the
# Release suite above; every other unit test runs under the sanitizers.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-san --output-on-failure -j"$(nproc)" -L 'unit|fuzz' -E '^Seismic\.'
