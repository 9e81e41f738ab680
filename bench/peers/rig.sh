#!/usr/bin/env bash
# The rig against CasADi's IDAS and CVODES (rig.py): makes the pinned venv bench/peers/.venv
# as generate.sh does (CasADi and SymPy from PyPI), builds `rig-run` (the
# code of `driver-arm rig`, bench/src/bin/rig-run.rs) in release, and runs the comparison. Extra arguments go to rig.py, e.g.
#
#   bench/peers/rig.sh --fixture arm-dynamics/tests/fixtures/rig_casadi.csv --rounds 9
set -euo pipefail

CASADI_VERSION=3.8.2
SYMPY_VERSION=1.14.0

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
# shellcheck source=venv.sh
. "$here/venv.sh"
pinned_venv "$venv" "casadi==$CASADI_VERSION" "sympy==$SYMPY_VERSION"
(cd "$root" && cargo build --release -p bench --bin rig-run)
"$venv/bin/python" "$here/rig.py" --rust "$root/target/release/rig-run" "$@"
