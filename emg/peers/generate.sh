#!/usr/bin/env bash
# Regenerates emg/tests/fixtures/ (scipy's Butterworth designs and filter
# outputs, EDF and EDF+C files written by edfio, and edfio's reading of them)
# from generate.py.
#
# Makes a local virtual environment emg/peers/.venv (python3 -m venv) with
# pinned numpy, scipy and edfio from PyPI, then runs the generator. The output
# is deterministic (fixed seeds, repr floats): running this twice gives
# byte-identical fixtures.
#
#   emg/peers/generate.sh              # from anywhere
#   PYTHON=python3.11 emg/peers/generate.sh
set -euo pipefail

NUMPY_VERSION=2.4.6
SCIPY_VERSION=1.17.1
EDFIO_VERSION=0.4.18

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
# shellcheck source=../../bench/peers/venv.sh
. "$here/../../bench/peers/venv.sh"
pinned_venv "$venv" "numpy==$NUMPY_VERSION" "scipy==$SCIPY_VERSION" "edfio==$EDFIO_VERSION"

PYTHONHASHSEED=0 "$venv/bin/python" "$here/generate.py" --out "$here/../tests/fixtures" "$@"
