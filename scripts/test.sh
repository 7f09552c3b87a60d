#!/usr/bin/env bash
# Runs every test of the project: the Rust tests (release mode: long simulations), then the
# fmpy checks in tests/fmpy against the packed FMUs. Installs fmpy 0.3.32 into .venv when it
# is missing. Under CI=true a missing fmpy is a failure, never a skip.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test (release)"
cargo test --release --workspace

echo "== pack the FMUs used by the fmpy checks"
cargo run --release --quiet -p controller_fmu --bin pack
cargo run --release --quiet -p controller_fmu --bin pack -- --fmi-version 3
cargo run --release --quiet -p fmi3_test_fmus --bin pack_fmi3_test_fmus
if [ -f test_fmus/feedthrough/src/bin/pack.rs ]; then
    cargo run --release --quiet -p feedthrough_fmu --bin pack_feedthrough
fi
cargo build --release --quiet -p harness --bin harness

echo "== fmpy checks"
if py="$(scripts/fmpy-venv.sh)"; then
    "$py" -m pytest tests/fmpy -q -p no:cacheprovider
else
    if [ "${CI:-}" = "true" ]; then
        echo "test.sh: fmpy could not be installed; under CI=true that is a failure" >&2
        exit 1
    fi
    echo "test.sh: SKIPPED the fmpy checks: fmpy 0.3.32 could not be installed (no network?)" >&2
fi
