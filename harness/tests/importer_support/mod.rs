//! Shared by the importer and simulate tests: the Feedthrough FMU and broken variants of it,
//! packed by `cargo run --release -p feedthrough_fmu --bin pack_feedthrough` (the pack
//! binary builds the cdylib itself). Run through cargo rather than linked as a
//! dev-dependency, so the test build and the FMU build never invalidate each other.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A directory that lives as long as the test binary.
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().expect("temporary directory"))
        .path()
}

/// The Feedthrough FMU, packed once per test binary.
pub fn feedthrough_fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| pack_variant("Feedthrough.fmu", None, None))
}

/// A variant of the Feedthrough FMU in the scratch directory: `guid` declared in its model
/// description instead of the real one, `faults` as its `resources/faults.txt`.
pub fn pack_variant(name: &str, guid: Option<&str>, faults: Option<&str>) -> PathBuf {
    let out = scratch().join(name);
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command
        .args([
            "run",
            "--release",
            "--quiet",
            "-p",
            "feedthrough_fmu",
            "--bin",
            "pack_feedthrough",
            "--manifest-path",
        ])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml"))
        .arg("--")
        .arg("--out")
        .arg(&out);
    if let Some(guid) = guid {
        command.args(["--guid", guid]);
    }
    if let Some(faults) = faults {
        let file = scratch().join(format!("{name}.faults.txt"));
        std::fs::write(&file, faults).unwrap();
        command.arg("--faults").arg(file);
    }
    let output = command.output().expect("running cargo");
    assert!(
        output.status.success(),
        "pack_feedthrough failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    out
}
