"""Fixtures of the fmpy checks: the repository root, the packed FMUs, and a helper to run
the project's cargo binaries.

The FMUs live in `<target dir>/fmu/`, where the target directory is `$CARGO_TARGET_DIR`
when set (relative paths taken from the repository root), else `<repo>/target`: the place
`cargo run --release -p controller_fmu --bin pack` writes to. scripts/test.sh packs before
running pytest; a test packs only when the FMU is missing or older than a source file of
controller_fmu (a stale FMU would be compared against a fresh control_replay, the harness's
binary that drives the pure-Rust controller on fmpy's grid).
"""

import os
import subprocess
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]


def target_dir() -> Path:
    configured = os.environ.get("CARGO_TARGET_DIR")
    return REPO_ROOT / configured if configured else REPO_ROOT / "target"


def cargo() -> str:
    return os.environ.get("CARGO", "cargo")


def run_cargo_bin(package: str, binary: str, *args: str) -> subprocess.CompletedProcess:
    """`cargo run --release -p PACKAGE --bin BINARY -- ARGS`, from the repository root.

    Raises with the binary's stderr when it fails."""
    command = [cargo(), "run", "--release", "--quiet", "-p", package, "--bin", binary, "--", *args]
    result = subprocess.run(command, cwd=REPO_ROOT, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({result.returncode}):\n{result.stderr}")
    return result


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def cargo_bin():
    """The helper `run_cargo_bin(package, binary, *args)`."""
    return run_cargo_bin


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    return target_dir() / "fmu"


def newest_source() -> float:
    sources = (REPO_ROOT / "controller_fmu" / "src").rglob("*.rs")
    return max(p.stat().st_mtime for p in sources)


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir) -> Path:
    """The default FormationController.fmu (groups of 16), packed only when missing or stale."""
    path = fmu_dir / "FormationController.fmu"
    if not path.is_file() or path.stat().st_mtime < newest_source():
        run_cargo_bin("controller_fmu", "pack")
    assert path.is_file(), f"pack did not write {path}"
    return path


@pytest.fixture(scope="session")
def controller_fmu_32(tmp_path_factory) -> Path:
    """An FMU packed with --max-vehicles 32 (31 neighbours)."""
    path = tmp_path_factory.mktemp("fmu32") / "FormationController.fmu"
    run_cargo_bin("controller_fmu", "pack", "--out", str(path), "--max-vehicles", "32")
    return path
