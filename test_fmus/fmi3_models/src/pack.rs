//! Writing `Feedthrough3.fmu`, `Dahlquist3.fmu` and `Stair3.fmu`: `modelDescription.xml` and
//! the one library as `binaries/x86_64-linux/<model>.so`.

use std::io;
use std::path::{Path, PathBuf};

use fmi_export::package::{build_library, workspace_root, write_archive};

use crate::description::model_description_xml;
use crate::models::Model;

/// Write the FMU of `model` to `out` with the built library; `token` overrides the
/// instantiation token of the description (a broken variant for tests).
pub fn pack(model: &Model, library: &Path, out: &Path, token: Option<&str>) -> io::Result<()> {
    let binary = std::fs::read(library)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", library.display())))?;
    let xml = model_description_xml(model, token.unwrap_or(model.token));
    let library_path = format!("binaries/x86_64-linux/{}.so", model.id);
    write_archive(out, &xml, &library_path, &binary, &[]).map_err(io::Error::other)
}

/// The cargo target directory: `$CARGO_TARGET_DIR` when set, else `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    fmi_export::package::target_dir(&workspace())
}

/// The workspace root.
pub fn workspace() -> PathBuf {
    workspace_root(Path::new(env!("CARGO_MANIFEST_DIR")))
}

/// Build the release cdylib (`cargo build --release -p fmi3_test_fmus --lib`; `cargo run`
/// of a binary builds only the rlib) and return its path.
pub fn build_release_library() -> io::Result<PathBuf> {
    let workspace = workspace();
    build_library(
        &workspace,
        &fmi_export::package::target_dir(&workspace),
        "fmi3_test_fmus",
        "fmi3_test_fmus",
    )
    .map_err(io::Error::other)
}
