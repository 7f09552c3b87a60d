//! The `.fmu` archive: `modelDescription.xml`, `binaries/linux64/FormationController.so` and
//! `resources/config.txt` (the group size, see [`super::config`]).
use super::config::{config_text, CONFIG_FILE};
use super::model_description::model_description_xml;
use super::variables::{VariableTable, MODEL_IDENTIFIER};
use std::path::Path;

/// Why the FMU could not be written; each variant holds the export frame's or the variable
/// table's message, shown as it is.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    /// The variable table refused the group size.
    #[error("{0}")]
    Table(super::variables::TableError),
    /// The frame could not generate `modelDescription.xml`.
    #[error("{0}")]
    Description(fmi_export::Error),
    /// The archive could not be written.
    #[error("{0}")]
    Archive(fmi_export::Error),
}

/// The path of the library inside the archive.
pub fn library_path_in_fmu() -> String {
    fmi_export::package::library_path_in_fmu(MODEL_IDENTIFIER)
}

/// Write the FMU for groups of up to `max_vehicles` to `out`, with `library` the bytes of the
/// cdylib. Entries carry a fixed date, so the same inputs give the same bytes.
pub fn write_fmu(out: &Path, library: &[u8], max_vehicles: usize) -> Result<(), PackError> {
    let table = VariableTable::new(max_vehicles).map_err(PackError::Table)?;
    let xml = model_description_xml(&table)?;
    fmi_export::package::write_fmu(
        out,
        MODEL_IDENTIFIER,
        &xml,
        library,
        &resources(max_vehicles),
    )
    .map_err(PackError::Archive)
}

/// `resources/config.txt` with the group size: the same in both versions' archives.
pub(crate) fn resources(max_vehicles: usize) -> [(String, Vec<u8>); 1] {
    [(
        CONFIG_FILE.to_string(),
        config_text(max_vehicles).into_bytes(),
    )]
}
