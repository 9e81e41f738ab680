#!/usr/bin/env bash
# fmu/tests/run.sh PYTHON — the FMU's tests under FMPy (fmu/tests/test_fmu.py).
#
# Builds the FMU's shared library and driver-arm in release (driver-arm finds
# the library next to itself), exports the FMU with the defaults into a
# temporary folder, and runs the pytest file with PYTHON, which must have
# fmpy, pytest and numpy installed (pip install fmpy==0.3.32 pytest numpy).
set -euo pipefail
python=${1:?usage: fmu/tests/run.sh PYTHON (a python with fmpy, pytest and numpy)}
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
# The packages whole: `--bin driver-arm` alone would build no cdylib.
cargo build --release --locked -p driver-arm-fmu -p arm-dynamics
target=$(cargo metadata --format-version 1 --no-deps --locked | "$python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
bin=$target/release/driver-arm
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" fmu --out "$tmp/driver_arm.fmu"
DRIVER_ARM_FMU="$tmp/driver_arm.fmu" DRIVER_ARM="$bin" "$python" -m pytest -q -s -p no:cacheprovider "$root/fmu/tests/test_fmu.py"
