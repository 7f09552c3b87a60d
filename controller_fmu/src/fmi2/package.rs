//! The `.fmu` archive: `modelDescription.xml`, `binaries/linux64/FormationController.so` and
//! `resources/config.txt` (the group size, see [`super::config`]).
use super::config::{config_text, CONFIG_FILE};
use super::model_description::model_description_xml;
use super::variables::{VariableTable, MODEL_IDENTIFIER};
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The path of the library inside the archive.
pub fn library_path_in_fmu() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Write the FMU for groups of up to `max_vehicles` to `out`, with `library` the bytes of the
/// cdylib. Entries carry a fixed date, so the same inputs give the same bytes.
pub fn write_fmu(out: &Path, library: &[u8], max_vehicles: usize) -> Result<(), String> {
    let table = VariableTable::new(max_vehicles)?;
    let xml = model_description_xml(&table)?;
    write_archive(out, &xml, &library_path_in_fmu(), library, max_vehicles)
}

/// The archive of either version: `modelDescription.xml`, the library at `library_path` and
/// `resources/config.txt`, with a fixed date on every entry.
pub(crate) fn write_archive(
    out: &Path,
    xml: &str,
    library_path: &str,
    library: &[u8],
    max_vehicles: usize,
) -> Result<(), String> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let config = config_text(max_vehicles);
    let entries: [(String, &[u8], u32); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
        (library_path.to_owned(), library, 0o755),
        (format!("resources/{CONFIG_FILE}"), config.as_bytes(), 0o644),
    ];
    for (name, bytes, mode) in entries {
        zip.start_file(name.as_str(), options.unix_permissions(mode))
            .and_then(|()| zip.write_all(bytes).map_err(Into::into))
            .map_err(|e| format!("{}: {name}: {e}", out.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}
