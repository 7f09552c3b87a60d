#!/usr/bin/env bash
# Runs every test of the project: the Rust tests (release mode: long simulations), then the
# fmpy and libcosim checks in tests/fmpy against the packed FMUs. Installs fmpy 0.3.32 and
# libcosimpy 0.0.6 into .venv, and Debian's chromium (the replay test), when they are
# missing; the Slurm test installs slurm-wlm and munge itself. Under CI=true a missing one is
# a failure, never a skip.
set -euo pipefail
cd "$(dirname "$0")/.."

# Headless Chromium for the replay test (harness/tests/run_replay.rs): Debian's package.
if ! command -v chromium >/dev/null 2>&1; then
    echo "== installing chromium (Debian package) for the replay test"
    if [ "$(id -u)" = 0 ] && apt-get update -qq &&
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium; then
        :
    elif [ "${CI:-}" = "true" ]; then
        echo "test.sh: chromium could not be installed; under CI=true that is a failure" >&2
        exit 1
    else
        echo "test.sh: chromium could not be installed: the replay test skips its browser part" >&2
    fi
fi
# The Slurm test (harness/tests/sweep_slurm.rs) brings up its own one-node cluster with
# scripts/local-slurm.sh, which installs slurm-wlm and munge when they are missing.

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
