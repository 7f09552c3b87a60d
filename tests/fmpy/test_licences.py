"""Every FMU we pack carries the licence texts of what its binary contains.

Two independent views of "what the binary contains" are checked against the archive's
`documentation/licenses/`:
- `cargo tree` of the FMU's package (normal dependencies, proc macros left out), run here;
- the symbols of the shared library inside the archive: every crate whose code is in the
  binary names itself as the first path segment of a demangled symbol (`zip::write::...`).
  The crates of the Rust standard library (std, core, alloc and their private dependencies)
  are covered by the toolchain's notice, which must be there too.
And fmpy must still find nothing wrong with the archive.
"""

import re
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

# FMU file name -> the workspace package whose library it carries.
PACKED = {
    "FormationController.fmu": "controller_fmu",
    "FormationController3.fmu": "controller_fmu",
    "SubmarineFleet.fmu": "plant_fmu",
    "Feedthrough.fmu": "feedthrough_fmu",
}

# The standard library and the crates it links privately (its backtrace printer, unwinder,
# compiler intrinsics): their notice is rust-std/COPYRIGHT-library.html.
STD_CRATES = {
    "std", "core", "alloc", "panic_unwind", "panic_abort", "unwind", "compiler_builtins",
    "rustc_demangle", "gimli", "addr2line", "object", "std_detect", "miniz_oxide", "adler2",
    "hashbrown", "memchr", "__rustc", "rustc",
}

WORKSPACE_CRATES = {"fmi", "controller_fmu", "feedthrough_fmu", "plant", "plant_fmu",
                    "fmi_export", "control"}


def licence_folders(archive: zipfile.ZipFile) -> dict:
    """`{crate name: {version}}` from documentation/licenses/<name>-<version>/<file>."""
    folders = {}
    for name in archive.namelist():
        m = re.fullmatch(r"documentation/licenses/(.+?)-(\d+\.\d+\.\d+[^/]*)/[^/]+", name)
        if m:
            folders.setdefault(m.group(1), set()).add(m.group(2))
    return folders


def cargo_tree(repo_root: Path, package: str) -> set:
    out = subprocess.run(
        ["cargo", "tree", "-p", package, "-e", "normal,no-proc-macro", "--prefix", "none",
         "--format", "{p}"],
        cwd=repo_root, check=True, capture_output=True, text=True).stdout
    crates = set()
    for line in out.splitlines():
        words = line.split()
        if len(words) >= 2 and words[1].startswith("v"):
            crates.add((words[0], words[1][1:]))
    return crates


def symbol_crates(library: bytes, tmp_path: Path) -> set:
    path = tmp_path / "lib.so"
    path.write_bytes(library)
    out = subprocess.run(["nm", "--demangle", "--defined-only", str(path)],
                         check=True, capture_output=True, text=True).stdout
    crates = set()
    for line in out.splitlines():
        parts = line.split(maxsplit=2)
        if len(parts) < 3:
            continue
        symbol = parts[2].lstrip("<_&*")
        m = re.match(r"([A-Za-z_][A-Za-z0-9_]*)::", symbol)
        if m:
            crates.add(m.group(1))
    return crates


@pytest.mark.parametrize("fmu_name", list(PACKED))
def test_every_crate_in_the_binary_has_its_licence(fmu_name, fmu_dir, repo_root, tmp_path):
    fmu = fmu_dir / fmu_name
    if not fmu.is_file():
        pytest.fail(f"{fmu} is not packed: scripts/test.sh packs every FMU before pytest")
    package = PACKED[fmu_name]
    with zipfile.ZipFile(fmu) as archive:
        names = set(archive.namelist())
        for required in ["documentation/index.html", "documentation/licenses/README.txt",
                         "documentation/licenses/LICENSE-MIT",
                         "documentation/licenses/LICENSE-APACHE",
                         "documentation/licenses/rust-std/COPYRIGHT-library.html"]:
            assert required in names, f"{fmu_name}: {required} missing"
        folders = licence_folders(archive)
        for name in names:
            if name.startswith("documentation/licenses/") and not name.endswith("/"):
                assert archive.read(name).strip(), f"{fmu_name}: {name} is empty"
        libraries = [n for n in names if n.startswith("binaries/") and n.endswith(".so")]
        assert len(libraries) == 1, libraries
        library = archive.read(libraries[0])
        index = archive.read("documentation/index.html").decode()

    # View 1: the dependency graph, as cargo resolves it for this package alone.
    for crate, version in cargo_tree(repo_root, package):
        if crate in WORKSPACE_CRATES:
            continue
        assert version in folders.get(crate, set()), \
            f"{fmu_name}: {crate} {version} is linked but has no licence folder"
        assert crate in index, f"{fmu_name}: index.html does not list {crate}"

    # View 2: the code actually in the binary.
    in_binary = symbol_crates(library, tmp_path)
    assert "std" in in_binary or "core" in in_binary, "no Rust symbols: stripped library?"
    licensed = {c.replace("-", "_") for c in folders}
    missing = sorted(c for c in in_binary - STD_CRATES - WORKSPACE_CRATES if c not in licensed)
    assert not missing, f"{fmu_name}: code of {missing} is in the binary without a licence"


@pytest.mark.parametrize("fmu_name", list(PACKED))
def test_the_documented_fmu_still_validates(fmu_name, fmu_dir):
    fmu = fmu_dir / fmu_name
    if not fmu.is_file():
        pytest.fail(f"{fmu} is not packed")
    assert validate_fmu(str(fmu)) == []
