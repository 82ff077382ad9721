#!/usr/bin/env bash
# Set-up, build, and every test in the Release build: every ctest label (unit, slow, fuzz,
# and the end-to-end runs of the CLI, the embedding example and the installed package).
# The fuzz targets run here on their corpora and a fixed-seed sequence of mutants
# (fuzz/replay_main.cpp). The same unit and fuzz tests under AddressSanitizer +
# UndefinedBehaviorSanitizer with clang's libFuzzer: scripts/sanitize.sh (not part of this
# command: it doubles its time; CONTRIBUTING.md says when to run it).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
ctest --test-dir build --output-on-failure -j"$(nproc)"
