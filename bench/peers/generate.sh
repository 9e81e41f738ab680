#!/usr/bin/env bash
# Regenerates bench/peers/c/{casadi_arm.c,sympy_arm.c} from generate.py.
#
# Makes a local virtual environment bench/peers/.venv (python3 -m venv) with
# pinned CasADi and SymPy from PyPI, then runs the generator. The output is
# deterministic: running this twice gives byte-identical C.
#
#   bench/peers/generate.sh            # from anywhere
#   PYTHON=python3.11 bench/peers/generate.sh
set -euo pipefail

CASADI_VERSION=3.8.2
SYMPY_VERSION=1.14.0

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
# shellcheck source=venv.sh
. "$here/venv.sh"
pinned_venv "$venv" "casadi==$CASADI_VERSION" "sympy==$SYMPY_VERSION"

# A fixed hash seed: SymPy's cse and printing order must not depend on it, but be sure.
PYTHONHASHSEED=0 "$venv/bin/python" "$here/generate.py" --out "$here/c" "$@"
