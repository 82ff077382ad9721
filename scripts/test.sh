#!/usr/bin/env bash
# Set-up, build, and every test: the Release suite (every ctest label: unit, slow, and the
# end-to-end runs), and, built with clang in build-san/, the unit tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer with the libFuzzer targets on their
# fixed-seed corpora (labels unit and fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build --test-tools
# The Release suite runs while the sanitizer build compiles: its longest tests (the back-end
# cross-checks on 10 s of record, 30-100 s each) would otherwise leave a core idle. Its log
# is printed, and its result checked, once the sanitizer build is done.
release_log=build/release-ctest.log
ctest --test-dir build --output-on-failure -j"$(nproc)" > "$release_log" 2>&1 &
release_pid=$!
trap 'kill "$release_pid" 2>/dev/null || true' EXIT

# -O1 without debug info: enough for the sanitizers, and quicker to compile than -O2 -g
# (-O0 compiles twice as fast but runs the solver tests 10-30 times slower).
# The sanitizer build compiles the unit tests, the CLI and the fuzzers only: the long
# numerical studies (tests/slow/, label slow) run code the unit tests and the CLI tests
# cover under the sanitizers too, and run in the Release suite above.
CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
      -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_FUZZ=ON -DSHAKETRAJ_BUILD_BENCH=OFF
cmake --build build-san -j"$(nproc)" --target shaketraj_tests shaketraj_cli fuzz_record fuzz_config
release_rc=0
wait "$release_pid" || release_rc=$?
trap - EXIT
cat "$release_log"
if [ "$release_rc" -ne 0 ]; then
  echo "test.sh: the Release suite failed (exit $release_rc); log above, also in $release_log" >&2
  exit "$release_rc"
fi
# Shooting.NloptAgreesWithProntoOnASmoothMotion: 80 s under ASan, the same code as the
# shooting unit tests beside it.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-san --output-on-failure -j"$(nproc)" -L 'unit|fuzz' \
        -E '^Shooting\.NloptAgreesWithProntoOnASmoothMotion$'
