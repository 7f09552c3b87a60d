//! Shared by the robustness tests: broken copies of the Feedthrough FMU, C libraries built
//! with the system compiler, and running the harness binary in a sandbox (a fresh working
//! directory and `$TMPDIR`) to see everything it wrote.
#![allow(dead_code)]

pub mod fixtures;

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::importer_support::rezip;

/// A copy of `src` at `out` with `library` as its binary (named `name` under binaries/linux64).
pub fn with_library(src: &Path, out: &Path, name: &str, library: &[u8]) -> PathBuf {
    let library = library.to_vec();
    rezip(
        src,
        out,
        |entry, bytes| {
            if entry.ends_with(".so") {
                Some((format!("binaries/linux64/{name}"), library.clone()))
            } else {
                Some((entry.into(), bytes))
            }
        },
        &[],
    )
}

/// The binary inside the FMU `src`.
pub fn library_of(src: &Path) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut entry = zip.by_name("binaries/linux64/Feedthrough.so").unwrap();
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).unwrap();
    bytes
}

/// Compile C `source` with the system compiler and `args` (e.g. `-shared -fPIC`), in `dir`;
/// the output file's bytes.
pub fn compile_c(dir: &Path, name: &str, source: &str, args: &[&str]) -> Vec<u8> {
    let c = dir.join(format!("{name}.c"));
    std::fs::write(&c, source).unwrap();
    let out = dir.join(name);
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let output = Command::new(compiler)
        .args(args)
        .arg("-o")
        .arg(&out)
        .arg(&c)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "cc failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    std::fs::read(out).unwrap()
}

/// C source of a library exporting every fmi2 function (each returning fmi2Error, 3).
pub fn all_fmi2_symbols_c() -> String {
    fmi::co_simulation_symbols()
        .map(|name| format!("int {name}(void) {{ return 3; }}\n"))
        .collect()
}

/// A directory tree to run the harness in: `work/` (the working directory), `tmp/` (its
/// `$TMPDIR`) and `fmus/` (where the FMUs under test are put).
pub struct Sandbox {
    root: tempfile::TempDir,
}

impl Sandbox {
    pub fn new() -> Sandbox {
        let root = tempfile::tempdir().unwrap();
        for dir in ["work", "tmp", "fmus"] {
            std::fs::create_dir(root.path().join(dir)).unwrap();
        }
        Sandbox { root }
    }

    pub fn root(&self) -> &Path {
        self.root.path()
    }

    pub fn work(&self) -> PathBuf {
        self.root.path().join("work")
    }

    pub fn tmp(&self) -> PathBuf {
        self.root.path().join("tmp")
    }

    /// Where to put an FMU called `name`.
    pub fn fmu(&self, name: &str) -> PathBuf {
        self.root.path().join("fmus").join(name)
    }

    /// Every file and directory under the root, relative to it.
    pub fn listing(&self) -> BTreeSet<String> {
        fn walk(dir: &Path, root: &Path, out: &mut BTreeSet<String>) {
            for entry in std::fs::read_dir(dir).unwrap().flatten() {
                let path = entry.path();
                out.insert(path.strip_prefix(root).unwrap().display().to_string());
                if entry.file_type().unwrap().is_dir() {
                    walk(&path, root, out);
                }
            }
        }
        let mut out = BTreeSet::new();
        walk(self.root.path(), self.root.path(), &mut out);
        out
    }

    /// Run the harness binary with `args` in `work/` with `$TMPDIR` = `tmp/`.
    pub fn harness(&self, args: &[&std::ffi::OsStr]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_harness"))
            .args(args)
            .current_dir(self.work())
            .env("TMPDIR", self.tmp())
            .output()
            .unwrap()
    }

    /// Run the harness and check that, besides `allowed` (relative to the root), it left
    /// nothing behind: no file outside the output, nothing in `$TMPDIR`.
    pub fn harness_leaving_only(&self, args: &[&std::ffi::OsStr], allowed: &[&str]) -> Output {
        let before = self.listing();
        let output = self.harness(args);
        let after = self.listing();
        let new: Vec<&String> = after
            .difference(&before)
            .filter(|p| !allowed.contains(&p.as_str()))
            .collect();
        assert!(
            new.is_empty(),
            "harness {args:?} left {new:?} (stderr: {})",
            String::from_utf8_lossy(&output.stderr)
        );
        let gone: Vec<&String> = before.difference(&after).collect();
        assert!(gone.is_empty(), "harness {args:?} removed {gone:?}");
        output
    }
}

impl Default for Sandbox {
    fn default() -> Self {
        Sandbox::new()
    }
}
