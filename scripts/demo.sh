#!/usr/bin/env bash
# Set-up, build, and the main job on the shipped default example: the reference table,
# then the consistent table motion (paper eq. 13) of the synthetic default record.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
./build/bin/shaketraj describe data/table_a.yaml
mkdir -p out/default
./build/bin/shaketraj prepare data/synthetic_default.csv -o out/default/motion.csv --spectra out/default/spectra.csv
