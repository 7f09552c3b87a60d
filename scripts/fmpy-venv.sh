#!/usr/bin/env bash
# Make sure the project-local virtual environment .venv has fmpy 0.3.32 and pytest.
# Prints the venv's python on success. Exits non-zero when it cannot be had.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$root/.venv"
py="$venv/bin/python"
want_fmpy="0.3.32"

have() {
    [ -x "$py" ] && "$py" - "$want_fmpy" <<'PY' 2>/dev/null
import sys, importlib.metadata as md
ok = md.version("fmpy") == sys.argv[1]
import pytest, numpy  # noqa: F401
sys.exit(0 if ok else 1)
PY
}

if ! have; then
    echo "fmpy-venv: installing fmpy $want_fmpy and pytest into $venv" >&2
    python3 -m venv "$venv" >&2
    "$py" -m pip install --quiet --disable-pip-version-check \
        "fmpy==$want_fmpy" "pytest>=7,<9" "numpy<3" >&2
    have || { echo "fmpy-venv: fmpy $want_fmpy still missing after install" >&2; exit 1; }
fi
echo "$py"
