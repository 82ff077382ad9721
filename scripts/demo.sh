#!/usr/bin/env bash
# Set-up, build, and the main job on the shipped default example: the reference table,
# then the compatible trajectory (paper Example I) of table A for the synthetic default
# record (data/synthetic.yaml), written to out/synthetic/. Builds the command-line tool
# only (the tests, benchmarks and examples are built by scripts/test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build --target shaketraj_cli
./build/bin/shaketraj describe data/table_a.yaml
./build/bin/shaketraj solve data/synthetic.yaml
