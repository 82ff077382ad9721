#!/usr/bin/env bash
# Creates bench/casadi/.venv with CasADi from PyPI (its bundled IPOPT + MUMPS). Only the
# peer benchmark needs it; scripts/setup.sh does not install it. Needs python3-venv (apt).
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install -q --upgrade pip
.venv/bin/pip install -q casadi numpy
.venv/bin/python -c "import casadi; print('casadi', casadi.__version__)"
