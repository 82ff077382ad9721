#!/usr/bin/env bash
# Set-up, build, and every test: the Release suite (unit + integration), and, built with
# clang in build-san/, the unit tests again (but for the long numerical ones) under AddressSanitizer +
# UndefinedBehaviorSanitizer and the libFuzzer targets on their fixed-seed corpora.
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
# Left out of the sanitizer build, as long numerical runs of code the other tests cover
# under the sanitizers too (the solvers, through their unit tests and the CLI tests): the
# El Centro solves, the discrete PRONTO's convergence studies, the hybrid / periodic
# solves, the two-thread reproductions and the back-end cross-checks. They run in the
# Release suite above. Under ASan at -O1 they took about 6 of the 13 minutes of the
# sanitizer build and 7 of the 9 CPU minutes of its tests.
SAN_EXCLUDE="test_seismic;test_seismic_backends;test_discrete_pronto;test_hybrid_periodic;test_periodic_optimum"
SAN_EXCLUDE+=";test_periodic_fixed_point;test_periodic_backends;test_pronto_threads"
CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug \
      -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DCMAKE_C_FLAGS_DEBUG=-O1 \
      -DSHAKETRAJ_SANITIZE=ON -DSHAKETRAJ_FUZZ=ON -DSHAKETRAJ_BUILD_BENCH=OFF \
      -DSHAKETRAJ_TEST_EXCLUDE="$SAN_EXCLUDE"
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
