//! Packing the FMU archive: `modelDescription.xml`, `binaries/linux64/Feedthrough.so` and
//! `resources/`. Tests of importers use [`pack`] with [`PackOptions`] to make broken variants.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

use crate::description::{model_description_xml, GUID, MODEL_IDENTIFIER};
use crate::faults;

/// What to put into the FMU besides the library.
#[derive(Clone, Debug, Default)]
pub struct PackOptions {
    /// A GUID to declare in `modelDescription.xml` instead of [`GUID`] (the library still
    /// expects [`GUID`], so instantiation fails).
    pub guid: Option<String>,
    /// The text of `resources/faults.txt` (see [`crate::faults`]); `None`: no such file.
    pub faults: Option<String>,
}

/// Write the FMU to `out` with `library` (the built cdylib) as its linux64 binary.
pub fn pack(library: &Path, out: &Path, options: &PackOptions) -> io::Result<()> {
    let binary = std::fs::read(library)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", library.display())))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = File::create(out)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", out.display())))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let xml = model_description_xml(options.guid.as_deref().unwrap_or(GUID));
    let err = |e: zip::result::ZipError| io::Error::other(format!("{}: {e}", out.display()));
    zip.start_file("modelDescription.xml", opts).map_err(err)?;
    zip.write_all(xml.as_bytes())?;
    zip.add_directory("binaries/", opts).map_err(err)?;
    zip.add_directory("binaries/linux64/", opts).map_err(err)?;
    zip.start_file(
        format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
        opts.unix_permissions(0o755),
    )
    .map_err(err)?;
    zip.write_all(&binary)?;
    zip.add_directory("resources/", opts).map_err(err)?;
    if let Some(text) = &options.faults {
        zip.start_file(format!("resources/{}", faults::FILE_NAME), opts)
            .map_err(err)?;
        zip.write_all(text.as_bytes())?;
    }
    zip.finish().map_err(err)?;
    Ok(())
}

/// The cargo target directory: `$CARGO_TARGET_DIR` when set, else `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        // Cargo reads a relative CARGO_TARGET_DIR from the current directory.
        Some(dir) if !dir.is_empty() => std::path::absolute(PathBuf::from(dir)).unwrap_or_default(),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
    }
}

/// Where the release build puts the library: `<target>/release/libfeedthrough_fmu.so`.
pub fn release_library() -> PathBuf {
    target_dir().join("release").join("libfeedthrough_fmu.so")
}

/// Where the packed FMU goes: `<target>/fmu/Feedthrough.fmu`.
pub fn default_fmu_path() -> PathBuf {
    target_dir()
        .join("fmu")
        .join(format!("{MODEL_IDENTIFIER}.fmu"))
}

/// Build the release cdylib with `cargo` (the `$CARGO` that runs us, else `cargo`):
/// `cargo build --release -p feedthrough_fmu --lib`. A `cargo run` of a binary builds only
/// the rlib, so the pack binary and tests call this first.
pub fn build_release_library() -> io::Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = std::process::Command::new(&cargo)
        .args([
            "build",
            "--release",
            "--quiet",
            "-p",
            "feedthrough_fmu",
            "--lib",
            "--manifest-path",
        ])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.toml"))
        .status()
        .map_err(|e| io::Error::new(e.kind(), format!("running {cargo:?}: {e}")))?;
    if !status.success() {
        return Err(io::Error::other(format!(
            "`cargo build --release -p feedthrough_fmu --lib` failed: {status}"
        )));
    }
    let library = release_library();
    if !library.is_file() {
        return Err(io::Error::other(format!(
            "the build made no {}",
            library.display()
        )));
    }
    Ok(library)
}
