#!/usr/bin/env bash
# Set-up, build, and every test in the Release build: every ctest label (unit, slow, fuzz,
# python, and the end-to-end runs of the CLI, the embedding example and the installed
# package), with the Python package installed into build/venv by pip.
# The fuzz targets run here on their corpora and a fixed-seed sequence of mutants
# (fuzz/replay_main.cpp). The same unit and fuzz tests under AddressSanitizer +
# UndefinedBehaviorSanitizer with clang's libFuzzer: scripts/sanitize.sh (not part of this
# command: it doubles its time; CONTRIBUTING.md says when to run it).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build --python
# `pip install .` into build/venv from the build tree above (no second compile), then an
# import from outside the repository; the pytest run is the ctest test `python`.
build/venv/bin/python -m pip install -q --disable-pip-version-check --no-build-isolation -C build-dir=build .
root=$(pwd)
(cd / && "$root/build/venv/bin/python" -c "import shaketraj; print('shaketraj', shaketraj.__version__, 'installed')")
ctest --test-dir build --output-on-failure -j"$(nproc)"
