//! Shared by the importer, simulate and robustness tests: the Feedthrough FMU and broken
//! variants of it (repacked archives, and opening one for its error), packed by `cargo run --release -p feedthrough_fmu --bin pack_feedthrough` (the pack
//! binary builds the cdylib itself). Run through cargo rather than linked as a
//! dev-dependency, so the test build and the FMU build never invalidate each other.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use harness::fmu::Fmu;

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

/// Copy the entries of the FMU `src` into a new archive at `out`, letting `edit` drop (None)
/// or replace each entry as (name, bytes), then add `extra` entries.
pub fn rezip(
    src: &Path,
    out: &Path,
    edit: impl Fn(&str, Vec<u8>) -> Option<(String, Vec<u8>)>,
    extra: &[(&str, &[u8])],
) -> PathBuf {
    let mut zip_in = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zip_out = zip::ZipWriter::new(std::fs::File::create(out).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for i in 0..zip_in.len() {
        let mut entry = zip_in.by_index(i).unwrap();
        let name = entry.name().to_owned();
        if entry.is_dir() {
            zip_out.add_directory(name, opts).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if let Some((name, bytes)) = edit(&name, bytes) {
            zip_out.start_file(name, opts).unwrap();
            zip_out.write_all(&bytes).unwrap();
        }
    }
    for (name, bytes) in extra {
        zip_out.start_file(*name, opts).unwrap();
        zip_out.write_all(bytes).unwrap();
    }
    zip_out.finish().unwrap();
    out.to_owned()
}

/// A copy of `src` at `out` whose modelDescription.xml bytes are `f(original text)`.
pub fn with_model_description_bytes(
    src: &Path,
    out: &Path,
    f: impl Fn(&str) -> Vec<u8>,
) -> PathBuf {
    rezip(
        src,
        out,
        |name, bytes| {
            if name == "modelDescription.xml" {
                Some((name.into(), f(std::str::from_utf8(&bytes).unwrap())))
            } else {
                Some((name.into(), bytes))
            }
        },
        &[],
    )
}

/// A copy of `src` at `out` whose modelDescription.xml is `f(original)`.
pub fn with_model_description(src: &Path, out: &Path, f: impl Fn(&str) -> String) -> PathBuf {
    with_model_description_bytes(src, out, |xml| f(xml).into_bytes())
}

/// The error of opening `path`, checked to name the file.
pub fn open_err(path: &Path) -> String {
    match Fmu::open(path) {
        Ok(_) => panic!("{} opened", path.display()),
        Err(e) => {
            let text = e.to_string();
            assert!(
                text.contains(&path.display().to_string()),
                "the error does not name the file: {text}"
            );
            text
        }
    }
}
