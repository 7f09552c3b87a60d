//! Writing `Feedthrough3.fmu`, `Dahlquist3.fmu` and `Stair3.fmu`: `modelDescription.xml` and
//! the one library as `binaries/x86_64-linux/<model>.so`.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

use crate::description::model_description_xml;
use crate::models::Model;

/// Write the FMU of `model` to `out` with the built library; `token` overrides the
/// instantiation token of the description (a broken variant for tests).
pub fn pack(model: &Model, library: &Path, out: &Path, token: Option<&str>) -> io::Result<()> {
    let binary = std::fs::read(library)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", library.display())))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::File::create(out)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", out.display())))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    let err = |e: zip::result::ZipError| io::Error::other(format!("{}: {e}", out.display()));
    zip.start_file("modelDescription.xml", opts).map_err(err)?;
    zip.write_all(model_description_xml(model, token.unwrap_or(model.token)).as_bytes())?;
    zip.start_file(
        format!("binaries/x86_64-linux/{}.so", model.id),
        opts.unix_permissions(0o755),
    )
    .map_err(err)?;
    zip.write_all(&binary)?;
    zip.finish().map_err(err)?;
    Ok(())
}

/// The cargo target directory: `$CARGO_TARGET_DIR` when set, else `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => std::path::absolute(PathBuf::from(dir)).unwrap_or_default(),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
    }
}

/// Build the release cdylib (`cargo build --release -p fmi3_test_fmus --lib`; `cargo run`
/// of a binary builds only the rlib) and return its path.
pub fn build_release_library() -> io::Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = std::process::Command::new(&cargo)
        .args([
            "build",
            "--release",
            "--quiet",
            "-p",
            "fmi3_test_fmus",
            "--lib",
            "--manifest-path",
        ])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.toml"))
        .status()
        .map_err(|e| io::Error::new(e.kind(), format!("running {cargo:?}: {e}")))?;
    let library = target_dir().join("release").join("libfmi3_test_fmus.so");
    if !status.success() || !library.is_file() {
        return Err(io::Error::other(format!(
            "`cargo build --release -p fmi3_test_fmus --lib` failed ({status}) or made no {}",
            library.display()
        )));
    }
    Ok(library)
}
