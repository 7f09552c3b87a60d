//! Packing the FMU archive: `modelDescription.xml`, `binaries/linux64/Feedthrough.so` and
//! `resources/`. Tests of importers use [`pack`] with [`PackOptions`] to make broken variants.

use std::io;
use std::path::{Path, PathBuf};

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
    let xml = model_description_xml(options.guid.as_deref().unwrap_or(GUID));
    let resources: Vec<(String, Vec<u8>)> = options
        .faults
        .iter()
        .map(|text| (faults::FILE_NAME.to_string(), text.clone().into_bytes()))
        .collect();
    fmi_export::package::write_fmu(out, MODEL_IDENTIFIER, &xml, &binary, &resources)
        .map_err(io::Error::other)
}

/// The cargo target directory: `$CARGO_TARGET_DIR` when set, else `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    fmi_export::package::target_dir(&workspace())
}

fn workspace() -> PathBuf {
    fmi_export::package::workspace_root(Path::new(env!("CARGO_MANIFEST_DIR")))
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
    let workspace = workspace();
    fmi_export::package::build_library(
        &workspace,
        &fmi_export::package::target_dir(&workspace),
        "feedthrough_fmu",
        "feedthrough_fmu",
    )
    .map_err(io::Error::other)
}
