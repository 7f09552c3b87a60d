//! The FMI 3.0 `.fmu` archive: `modelDescription.xml` (FMI 3.0),
//! `binaries/x86_64-linux/FormationController.so` (the same library as the FMI 2.0 FMU's,
//! which exports both versions' functions) and `resources/config.txt`.
use super::model_description::model_description_xml3;
use crate::fmi2::package::{resources, PackError};
use crate::fmi2::variables::{VariableTable, MODEL_IDENTIFIER};
use std::path::Path;

/// The path of the library inside an FMI 3.0 archive (FMI 3.0's platform tuple).
pub fn library_path_in_fmu3() -> String {
    fmi_export::fmi3::library_path_in_fmu3(MODEL_IDENTIFIER)
}

/// Write the FMI 3.0 FMU for groups of up to `max_vehicles` to `out`, with `library` the
/// bytes of the cdylib; the same inputs give the same bytes.
pub fn write_fmu3(out: &Path, library: &[u8], max_vehicles: usize) -> Result<(), PackError> {
    let table = VariableTable::new(max_vehicles).map_err(PackError::Table)?;
    let xml = model_description_xml3(&table)?;
    fmi_export::package::write_archive(
        out,
        &xml,
        &library_path_in_fmu3(),
        library,
        &resources(max_vehicles),
    )
    .map_err(PackError::Archive)
}
