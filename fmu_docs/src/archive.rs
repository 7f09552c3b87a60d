//! Adding the `documentation/` entries to a packed `.fmu`.

use crate::{crates_in_binary, documentation_entries, Error, ModelInfo};
use std::io::{Read, Write};
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipArchive, ZipWriter};

fn zip_error(fmu: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: fmu.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// What the index page needs, read from the archive's own `modelDescription.xml` (FMI 2.0 or
/// 3.0): `(modelName, modelIdentifier, description, fmiVersion, version, guid or
/// instantiationToken)`.
fn describe(fmu: &Path, xml: &str) -> Result<[String; 6], Error> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| zip_error(fmu, e))?;
    let root = doc.root_element();
    let attr = |n: roxmltree::Node, a: &str| n.attribute(a).unwrap_or("").to_owned();
    let identifier = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation") || n.has_tag_name("ModelExchange"))
        .map(|n| attr(n, "modelIdentifier"))
        .unwrap_or_default();
    let guid = root
        .attribute("guid")
        .or_else(|| root.attribute("instantiationToken"))
        .unwrap_or("")
        .to_owned();
    Ok([
        attr(root, "modelName"),
        identifier,
        attr(root, "description"),
        attr(root, "fmiVersion"),
        attr(root, "version"),
        guid,
    ])
}

/// Add `documentation/index.html` and `documentation/licenses/` to the packed `fmu`, whose
/// library is built from workspace package `package`. The entries carry a fixed date, so the
/// same inputs give the same archive.
///
/// # Errors
/// When the archive cannot be read or rewritten, or a crate ships no licence text.
pub fn document_fmu(
    fmu: &Path,
    workspace: &Path,
    package: &str,
    version: &str,
) -> Result<(), Error> {
    let file = std::fs::File::open(fmu).map_err(|source| Error::Io {
        path: fmu.display().to_string(),
        source,
    })?;
    let mut archive = ZipArchive::new(file).map_err(|e| zip_error(fmu, e))?;
    let mut xml = String::new();
    archive
        .by_name("modelDescription.xml")
        .map_err(|e| zip_error(fmu, e))?
        .read_to_string(&mut xml)
        .map_err(|e| zip_error(fmu, e))?;
    let [model_name, model_identifier, description, fmi_version, model_version, guid] =
        describe(fmu, &xml)?;
    let model = ModelInfo {
        model_name: &model_name,
        model_identifier: &model_identifier,
        description: &description,
        fmi_version: &fmi_version,
        version: if model_version.is_empty() {
            version
        } else {
            &model_version
        },
        guid: &guid,
        package,
    };
    let crates = crates_in_binary(workspace, package)?;
    let entries = documentation_entries(workspace, &model, &crates)?;
    drop(archive);
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(fmu)
        .map_err(|source| Error::Io {
            path: fmu.display().to_string(),
            source,
        })?;
    let mut zip = ZipWriter::new_append(file).map_err(|e| zip_error(fmu, e))?;
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| zip_error(fmu, e))?;
        zip.write_all(&bytes).map_err(|e| zip_error(fmu, e))?;
    }
    zip.finish().map_err(|e| zip_error(fmu, e))?;
    Ok(())
}
