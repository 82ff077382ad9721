#!/usr/bin/env bash
# The unit tests, the CLI tests and the libFuzzer targets (fixed-seed runs on their corpora)
# built with clang under AddressSanitizer + UndefinedBehaviorSanitizer, in build-san/.
# Installs clang and its runtimes if missing. About as long as scripts/test.sh again.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build --test-tools --target shaketraj_cli
# -O1 without debug info: enough for the sanitizers, and quicker to compile than -O2 -g
# (-O0 compiles twice as fast but runs the solver tests 10-30 times slower). The long
# numerical studies (tests/slow/, label slow) run code the unit tests cover, and are left
# to the Release suite.
CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
      -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_FUZZ=ON -DSHAKETRAJ_BUILD_BENCH=OFF
cmake --build build-san -j"$(nproc)" --target shaketraj_tests shaketraj_cli fuzz_record fuzz_config
# Shooting.NloptAgreesWithProntoOnASmoothMotion: 80 s under ASan, the same code as the
# shooting unit tests beside it.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-san --output-on-failure -j"$(nproc)" -L 'unit|fuzz' \
        -E '^Shooting\.NloptAgreesWithProntoOnASmoothMotion$'
