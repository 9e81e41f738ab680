#!/usr/bin/env bash
# Regenerates tests/fixtures/opensim/*.json: OpenSim 4.6 as the peer of the muscle
# kernels (issue 13; bench/peers/opensim/README.md).
#
# Makes a local virtual environment bench/peers/opensim/.venv (python3 -m venv,
# gitignored) with the pinned opensim and numpy from PyPI, prints the models'
# parameter values and postures with `cargo run -p bench --bin peer-input`, then
# for muscle_hinge, muscle_swivel (paths only: no Hill parameters) and the
# driver arm builds each model in OpenSim and writes
#
#   <model>_paths.json       check_paths.py: lengths and moment arms at many postures
#   <model>_static_opt.json  static_opt.py: StaticOptimization on the Rust statics' torques
#
# Everything but the `timing` entry of each file is deterministic: running this
# twice gives the same numbers (`--check` compares a fresh run with the files
# checked in, ignoring `timing`).
#
#   bench/peers/opensim/generate.sh             # from anywhere; rewrites the fixtures
#   bench/peers/opensim/generate.sh --check     # writes to a temporary directory and compares
#   PYTHON=python3.11 bench/peers/opensim/generate.sh
set -euo pipefail

OPENSIM_VERSION=4.6
NUMPY_VERSION=2.4.6

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
venv="$here/.venv"
check=0
case "${1:-}" in
    "") ;;
    --check) check=1 ;;
    *) echo "usage: $0 [--check]" >&2; exit 2 ;;
esac

# shellcheck source=../venv.sh
. "$here/../venv.sh"
pinned_venv "$venv" "opensim==$OPENSIM_VERSION" "numpy==$NUMPY_VERSION"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
if [ "$check" = 1 ]; then out="$work/out"; mkdir -p "$out"; else out="$root/tests/fixtures/opensim"; mkdir -p "$out"; fi

cd "$root"
cargo build --quiet -p bench --bin peer-input
peer_input="$root/target/debug/peer-input"
run() { PYTHONHASHSEED=0 "$venv/bin/python" "$here/$1" "${@:2}"; }

for model in muscle_hinge muscle_swivel driver_arm; do
    case "$model" in
        muscle_hinge | muscle_swivel) topology="tests/models/$model.toml" ;;
        driver_arm) topology=arm-dynamics/models/driver_arm.toml ;;
    esac
    "$peer_input" "$model" > "$work/$model.json"
    if ! grep -q '^\[\[muscles\]\]' "$topology"; then
        echo "$topology has no [[muscles]] yet: no fixtures for $model" >&2
        continue
    fi
    echo "$model:" >&2
    run check_paths.py "$topology" "$work/$model.json" "$out/${model}_paths.json" --topology-label "$topology"
    # muscle_swivel's muscles have no Hill parameters: paths only.
    if [ "$model" != muscle_swivel ]; then
        run static_opt.py "$topology" "$work/$model.json" "$out/${model}_static_opt.json" --topology-label "$topology"
    fi
done

if [ "$check" = 1 ]; then
    status=0
    for f in "$out"/*.json; do
        name="$(basename "$f")"
        if ! "$venv/bin/python" - "$f" "$root/tests/fixtures/opensim/$name" <<'EOF'
import json, sys
fresh, kept = (json.load(open(p)) for p in sys.argv[1:])
for d in (fresh, kept):
    d.pop("timing", None)
sys.exit(0 if fresh == kept else 1)
EOF
        then
            echo "tests/fixtures/opensim/$name differs from a fresh run (timing aside)" >&2
            status=1
        else
            echo "tests/fixtures/opensim/$name: as a fresh run (timing aside)" >&2
        fi
    done
    exit "$status"
fi
