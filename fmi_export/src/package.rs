//! The `.fmu` archive and the cdylib that goes into it.
//!
//! Cargo does not build a package's cdylib for `cargo run --bin`, so a pack binary calls
//! [`build_library`] (`$CARGO build --release -p PACKAGE --lib`, into the target directory it
//! was itself built in) and then [`write_fmu`].
use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The path of the library inside the archive.
pub fn library_path_in_fmu(model_identifier: &str) -> String {
    format!("binaries/linux64/{model_identifier}.so")
}

/// Write the FMU to `out`: `modelDescription.xml`, the library (the bytes of the cdylib) as
/// `binaries/linux64/<model_identifier>.so`, and `resources` (file name inside
/// `resources/`, bytes). Entries carry a fixed date, so the same inputs give the same bytes.
pub fn write_fmu(
    out: &Path,
    model_identifier: &str,
    model_description: &str,
    library: &[u8],
    resources: &[(String, Vec<u8>)],
) -> Result<()> {
    write_archive(
        out,
        model_description,
        &library_path_in_fmu(model_identifier),
        library,
        resources,
    )
}

/// The archive of either FMI version: `modelDescription.xml`, the library at
/// `library_path` and `resources`, with a fixed date on every entry.
pub fn write_archive(
    out: &Path,
    model_description: &str,
    library_path: &str,
    library: &[u8],
    resources: &[(String, Vec<u8>)],
) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let file = std::fs::File::create(out).map_err(io(out))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let mut entries: Vec<(String, &[u8], u32)> = vec![
        (
            "modelDescription.xml".into(),
            model_description.as_bytes(),
            0o644,
        ),
        (library_path.to_string(), library, 0o755),
    ];
    for (name, bytes) in resources {
        entries.push((format!("resources/{name}"), bytes, 0o644));
    }
    for (name, bytes, mode) in entries {
        // The shared library is stored, not deflated: an importer unpacks it at every
        // instantiation of the FMU (inflating the controller's 2 MB took 48 M instructions,
        // a fifth of a five-boat run's set-up), and it would shrink only to a third.
        let method = if name == library_path {
            CompressionMethod::Stored
        } else {
            CompressionMethod::Deflated
        };
        zip.start_file(
            name.as_str(),
            options.compression_method(method).unix_permissions(mode),
        )
        .and_then(|()| zip.write_all(bytes).map_err(Into::into))
        .map_err(|source| Error::ZipEntry {
            path: out.to_path_buf(),
            entry: name.clone(),
            source,
        })?;
    }
    zip.finish().map_err(|source| Error::Zip {
        path: out.to_path_buf(),
        source,
    })?;
    Ok(())
}

/// Make the file `out` by `make(tmp)` on a temporary file beside it, then rename it into
/// place, so a reader (or a second pack running at the same time, as parallel tests do) sees
/// either the old archive or the finished new one, never one being written. The temporary
/// file is removed when `make` fails.
///
/// `make`'s error type is the caller's: anything the frame's [`Error`] converts into (its
/// own, or a `String`).
pub fn publish<E: From<Error>>(
    out: &Path,
    make: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| E::from(Error::Io { path, source })
    };
    let dir = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let name = out
        .file_name()
        .ok_or_else(|| Error::NotAFileName(out.to_path_buf()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let made = make(&tmp).and_then(|()| std::fs::rename(&tmp, out).map_err(io(out)));
    if made.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    made
}

/// `$CARGO_TARGET_DIR` (relative to `workspace` when relative), else `<workspace>/target`.
pub fn target_dir(workspace: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        Some(dir) => workspace.join(dir),
        None => workspace.join("target"),
    }
}

/// The workspace of a member crate whose manifest directory is `manifest_dir` (the first
/// ancestor with a `Cargo.toml` holding `[workspace]`).
pub fn workspace_root(manifest_dir: &Path) -> PathBuf {
    manifest_dir
        .ancestors()
        .find(|d| {
            std::fs::read_to_string(d.join("Cargo.toml"))
                .is_ok_and(|t| t.lines().any(|l| l.trim() == "[workspace]"))
        })
        .unwrap_or(manifest_dir)
        .to_path_buf()
}

/// Build the release cdylib of `package` (library file `lib<lib_name>.so`) into `target`
/// with the cargo that runs us, and return its path.
pub fn build_library(
    workspace: &Path,
    target: &Path,
    package: &str,
    lib_name: &str,
) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(workspace)
        .args(["build", "--release", "-p", package, "--lib", "--target-dir"])
        .arg(target)
        .status()
        .map_err(|source| Error::CannotRun {
            program: cargo.to_string_lossy().into_owned(),
            source,
        })?;
    if !status.success() {
        return Err(Error::BuildFailed {
            package: package.to_string(),
            status,
        });
    }
    let library = target.join("release").join(format!("lib{lib_name}.so"));
    if !library.is_file() {
        return Err(Error::NotBuilt(library));
    }
    Ok(library)
}

/// Add `documentation/` (our licence, the Rust standard library's notice and the licence
/// files of every crate compiled into `package`'s library, and an index page) to the packed
/// `fmu`: `$CARGO run --release -p fmu_docs --bin document_fmu -- FMU PACKAGE` from
/// `workspace`, so that the licence tooling stays out of the FMU packages' dependencies.
pub fn add_documentation(workspace: &Path, fmu: &Path, package: &str) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(workspace)
        .args([
            "run",
            "--release",
            "--quiet",
            "-p",
            "fmu_docs",
            "--bin",
            "document_fmu",
            "--",
        ])
        .arg(fmu)
        .arg(package)
        .status()
        .map_err(|source| Error::CannotRun {
            program: cargo.to_string_lossy().into_owned(),
            source,
        })?;
    if status.success() {
        Ok(())
    } else {
        Err(Error::Documentation {
            fmu: fmu.to_path_buf(),
            status,
        })
    }
}
