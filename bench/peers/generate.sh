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
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
want="casadi==$CASADI_VERSION sympy==$SYMPY_VERSION"
have="$("$venv/bin/python" -c 'import casadi, sympy; print("casadi==" + casadi.__version__, "sympy==" + sympy.__version__)' 2>/dev/null || true)"
if [ "$have" != "$want" ]; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "casadi==$CASADI_VERSION" "sympy==$SYMPY_VERSION"
fi

# A fixed hash seed: SymPy's cse and printing order must not depend on it, but be sure.
PYTHONHASHSEED=0 "$venv/bin/python" "$here/generate.py" --out "$here/c" "$@"
