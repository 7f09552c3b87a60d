#!/usr/bin/env bash
# Runs every test of the project: the Rust tests (release mode: long simulations), the leak
# check of the controller FMU under valgrind, then the fmpy and libcosim checks in tests/fmpy
# against the packed FMUs. Installs fmpy 0.3.32 into .venv, valgrind and chromium (the replay
# test) from the Debian packages before the Rust tests (bench_quick compares against fmpy,
# robust_leaks runs valgrind), and libcosimpy 0.0.6 into .venv before the pytest stage, when
# they are missing; the Slurm test installs slurm-wlm and munge itself
# (scripts/local-slurm.sh). Under CI=true a part that cannot be installed is a failure, never
# a skip.
set -euo pipefail
cd "$(dirname "$0")/.."
under_ci() { [ "${CI:-}" = "true" ]; }

echo "== fmpy venv"
if py="$(scripts/fmpy-venv.sh)"; then
    export FMPY_PYTHON="$py"
else
    py=""
    if under_ci; then
        echo "test.sh: fmpy could not be installed; under CI=true that is a failure" >&2
        exit 1
    fi
    echo "test.sh: fmpy 0.3.32 could not be installed (no network?): the fmpy checks will be SKIPPED" >&2
fi

echo "== valgrind"
if ! command -v valgrind >/dev/null; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    if command -v apt-get >/dev/null; then
        echo "test.sh: installing valgrind from the Debian packages" >&2
        { $sudo apt-get update -qq && $sudo apt-get install -y -qq valgrind; } >&2 || true
    fi
fi
if ! command -v valgrind >/dev/null; then
    if under_ci; then
        echo "test.sh: valgrind could not be installed; under CI=true that is a failure" >&2
        exit 1
    fi
    echo "test.sh: valgrind is missing: the leak checks will be SKIPPED" >&2
fi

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

echo "== leak check (short form)"
if command -v valgrind >/dev/null; then
    scripts/leakcheck.sh 300
fi

echo "== pack the FMUs used by the fmpy and libcosim checks"
cargo run --release --quiet -p controller_fmu --bin pack
cargo run --release --quiet -p plant_fmu --bin pack_fleet
cargo run --release --quiet -p controller_fmu --bin pack -- --fmi-version 3
cargo run --release --quiet -p reference_fmus --bin pack_reference_fmus
if [ -f test_fmus/feedthrough/src/bin/pack.rs ]; then
    cargo run --release --quiet -p feedthrough_fmu --bin pack_feedthrough
fi
cargo build --release --quiet -p harness --bin harness

echo "== fmpy and libcosim checks"
if [ -n "$py" ]; then
    if ! scripts/libcosim-venv.sh >/dev/null; then
        if under_ci; then
            echo "test.sh: libcosimpy could not be installed; under CI=true that is a failure" >&2
            exit 1
        fi
        echo "test.sh: the libcosim checks will be SKIPPED: libcosimpy 0.0.6 could not be installed" >&2
    fi
    "$py" -m pytest tests/fmpy -q -p no:cacheprovider
else
    echo "test.sh: SKIPPED the fmpy checks: fmpy 0.3.32 could not be installed (no network?)" >&2
fi
