#!/usr/bin/env bash
# Runs every test of the project: the Rust tests (release mode: long simulations), then the
# fmpy and libcosim checks in tests/fmpy against the packed FMUs. Installs fmpy 0.3.32 and
# libcosimpy 0.0.6 into .venv when they are missing. Under CI=true a missing one is a
# failure, never a skip.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test (release)"
cargo test --release --workspace

echo "== pack the FMUs used by the fmpy and libcosim checks"
cargo run --release --quiet -p controller_fmu --bin pack
cargo run --release --quiet -p plant_fmu --bin pack
if [ -f test_fmus/feedthrough/src/bin/pack.rs ]; then
    cargo run --release --quiet -p feedthrough_fmu --bin pack_feedthrough
fi
cargo build --release --quiet -p harness --bin harness

echo "== fmpy and libcosim checks"
if py="$(scripts/fmpy-venv.sh)"; then
    if ! scripts/libcosim-venv.sh >/dev/null; then
        if [ "${CI:-}" = "true" ]; then
            echo "test.sh: libcosimpy could not be installed; under CI=true that is a failure" >&2
            exit 1
        fi
        echo "test.sh: the libcosim checks will be SKIPPED: libcosimpy 0.0.6 could not be installed" >&2
    fi
    "$py" -m pytest tests/fmpy -q -p no:cacheprovider
else
    if [ "${CI:-}" = "true" ]; then
        echo "test.sh: fmpy could not be installed; under CI=true that is a failure" >&2
        exit 1
    fi
    echo "test.sh: SKIPPED the fmpy checks: fmpy 0.3.32 could not be installed (no network?)" >&2
fi
