#!/usr/bin/env bash
# The sanitizer builds, with clang. Installs clang and its runtimes if missing.
#   scripts/sanitize.sh [asan|tsan|all]     (default: all)
# asan: the unit tests, the CLI tests and the libFuzzer targets (fixed-seed runs on their
#       corpora) under AddressSanitizer + UndefinedBehaviorSanitizer, in build-san/. About as
#       long as scripts/test.sh again.
# tsan: the online tests (the loop and the planner threads and their lock-free handoff;
#       docs/online.md) under ThreadSanitizer, in build-tsan/: the library, the CLI and those
#       two test files only.
set -euo pipefail
cd "$(dirname "$0")/.."
WHAT=${1:-all}
case "$WHAT" in asan|tsan|all) ;; *) echo "sanitize: expected asan, tsan or all, got $WHAT" >&2; exit 2 ;; esac
scripts/setup.sh build --test-tools --target shaketraj_cli
# -O1 without debug info: enough for the sanitizers, and quicker to compile than -O2 -g
# (-O0 compiles twice as fast but runs the solver tests 10-30 times slower).
if [ "$WHAT" != tsan ]; then
  # The long numerical studies (tests/slow/, label slow) run code the unit tests cover, and
  # are left to the Release suite.
  CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
        -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_FUZZ=ON -DSHAKETRAJ_BUILD_BENCH=OFF
  cmake --build build-san -j"$(nproc)" --target shaketraj_tests shaketraj_cli fuzz_record fuzz_config
  # Shooting.NloptAgreesWithProntoOnASmoothMotion: 80 s under ASan, the same code as the
  # shooting unit tests beside it.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-san --output-on-failure -j"$(nproc)" -L 'unit|fuzz' \
          -E '^Shooting\.NloptAgreesWithProntoOnASmoothMotion$'
fi
if [ "$WHAT" != asan ]; then
  CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
        -DSHAKETRAJ_TSAN=ON -DSHAKETRAJ_BUILD_BENCH=OFF -DSHAKETRAJ_BUILD_EXAMPLES=OFF
  cmake --build build-tsan -j"$(nproc)" --target shaketraj_tests shaketraj_cli
  # one test at a time: the slow-planner test is paced by the wall clock
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
    ctest --test-dir build-tsan --output-on-failure -j1 -R '^(Online|CliOnline)\.'
fi
