# Sourced by the peers' scripts (bench/peers/*.sh, bench/peers/*/*.sh,
# emg/peers/generate.sh): the one way they make their Python.
#
# pinned_venv DIR PACKAGE==VERSION ...
#   Makes the virtual environment DIR with `$PYTHON -m venv` (python3 unless
#   PYTHON says otherwise) if it is not there, and installs the pinned
#   packages from PyPI unless every one is installed at its version already
#   (so a second run needs no network).
pinned_venv() {
    local venv="$1"
    shift
    if [ ! -x "$venv/bin/python" ]; then
        "${PYTHON:-python3}" -m venv "$venv"
    fi
    local current
    current="$("$venv/bin/python" - "$@" 2>/dev/null <<'PY' || true
import importlib.metadata as metadata
import sys

pins = [arg.split("==", 1) for arg in sys.argv[1:]]
print(all(metadata.version(name) == version for name, version in pins))
PY
)"
    if [ "$current" != "True" ]; then
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$@"
    fi
}
