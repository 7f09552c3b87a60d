#!/usr/bin/env bash
# Make sure the project venv (scripts/fmpy-venv.sh) also has libcosimpy 0.0.6, the Python
# wrapper of the Open Simulation Platform's libcosim (the wheel bundles libcosimc.so, built
# for glibc 2.28 or newer on x86_64). Prints the venv's python on success. Exits non-zero
# when it cannot be had or its library does not load.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
py="$("$root/scripts/fmpy-venv.sh")"
want="0.0.6"

have() {
    "$py" - "$want" <<'PY' 2>/dev/null
import sys, importlib.metadata as md
ok = md.version("libcosimpy") == sys.argv[1]
from libcosimpy._internal import libcosimc
libcosimc()  # loads the bundled libcosimc.so
sys.exit(0 if ok else 1)
PY
}

if ! have; then
    echo "libcosim-venv: installing libcosimpy $want into $(dirname "$(dirname "$py")")" >&2
    "$py" -m pip install --quiet --disable-pip-version-check "libcosimpy==$want" >&2
    have || { echo "libcosim-venv: libcosimpy $want missing or its library does not load after install" >&2; exit 1; }
fi
echo "$py"
