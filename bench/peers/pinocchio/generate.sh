#!/usr/bin/env bash
# Writes model-gen/tests/fixtures/pinocchio/: for every URDF of example-robot-data
# whose joints model-gen supports (revolute, continuous, prismatic, fixed; no
# mimic joint), Pinocchio's frame placements, frame Jacobians (world and local),
# crba, rnea, gravity and aba at seeded states, plus index.json (which URDFs are
# in, which are skipped and why).
#
# Makes a local virtual environment bench/peers/pinocchio/.venv (python3 -m venv)
# with pinned Pinocchio and example-robot-data from PyPI (not the loaders
# package: it would downgrade the data to 5.0), then runs generate.py. The
# output is deterministic: running this twice gives byte-identical files.
#
#   bench/peers/pinocchio/generate.sh            # from anywhere
#   PYTHON=python3.11 bench/peers/pinocchio/generate.sh
set -euo pipefail

PIN_VERSION=4.1.0
ROBOTS_VERSION=6.0.0

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
venv="$here/.venv"
# shellcheck source=../venv.sh
. "$here/../venv.sh"
pinned_venv "$venv" "pin==$PIN_VERSION" "example-robot-data==$ROBOTS_VERSION"

PYTHONHASHSEED=0 "$venv/bin/python" "$here/generate.py" --out "$root/model-gen/tests/fixtures/pinocchio" "$@"
