#!/usr/bin/env bash
# Set-up, build, and the main job on the shipped default example.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
./build/bin/shaketraj describe data/table_a.yaml
