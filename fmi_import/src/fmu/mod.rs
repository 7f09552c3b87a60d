//! The FMI 2.0 and FMI 3.0 co-simulation importer.
//!
//! [`Fmu::open`] unpacks the archive into a temporary directory (refusing entries that
//! escape it), parses `modelDescription.xml` into a [`ModelDescription`], loads
//! `binaries/linux64/<modelIdentifier>.so` and resolves all 34 fmi2 functions (FMI 3.0:
//! `binaries/x86_64-linux/`, the 62 fmi3 functions of the common and co-simulation
//! interfaces). [`Fmu::instantiate`] makes an [`Instance`], the safe typed API over one
//! instance, passing the GUID (FMI 3.0: the instantiation token) and a `file://` URI of the
//! unpacked `resources/` directory (FMI 3.0: its path with a trailing `/`, as fmpy passes it).
//!
//! The FMU's log goes through a C shim (`logger.c`, the logger is a variadic C function)
//! into a per-instance sink: kept for [`Instance::take_log`] and for the error of the call
//! that logged it, and echoed to stderr with the instance name (warnings and errors by
//! default).

mod archive;
mod error;
mod instance;
mod library;
mod logger;
pub mod model_description;

use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use tempfile::TempDir;

pub use error::FmuError;
pub use instance::{DoStep3, FmuState, Instance};
pub use logger::{status_name, LogEcho, LogMessage};
pub use model_description::{
    Causality, CoSimulation, DefaultExperiment, FmiVersion, Initial, ModelDescription,
    ModelDescriptionError, ScalarVariable, StartValue, UnsupportedType, Value, ValueError,
    Variability, VariableType,
};

use library::{Library, LoadError};

/// The platform directory of this build's binaries.
pub const PLATFORM: &str = "linux64";
/// The platform directory of this build's binaries in an FMI 3.0 FMU.
pub const PLATFORM3: &str = "x86_64-linux";

/// What every instance of one FMU shares. Fields drop in order: the library is unloaded
/// before the unpacked directory is removed.
pub(crate) struct Shared {
    pub path: PathBuf,
    pub model_description: ModelDescription,
    pub library: Library,
    pub guid: CString,
    pub resource_uri: CString,
    pub types_platform: String,
    pub version: String,
    /// Removes `dir` if an FMU crashes the process (dropped before `dir`).
    pub _crash_cleanup: crate::crash::DirRegistration,
    pub dir: TempDir,
}

/// An opened FMU: the unpacked files, the parsed model description and the loaded binary.
/// Instances keep what they need alive, so an `Fmu` may be dropped before them.
pub struct Fmu {
    shared: Arc<Shared>,
}

impl Fmu {
    /// Unpack, parse and load the FMU at `path`.
    pub fn open(path: &Path) -> Result<Fmu, FmuError> {
        let dir = archive::unpack(path)?;
        let md_error = |error: ModelDescriptionError| FmuError::ModelDescription {
            path: path.to_owned(),
            error: Box::new(error),
        };
        let xml = std::fs::read(dir.path().join("modelDescription.xml"))
            .map_err(|e| md_error(ModelDescriptionError::Read(e.to_string())))?;
        let xml = model_description::decode(&xml).map_err(md_error)?;
        let model_description = model_description::parse(&xml).map_err(md_error)?;
        let guid = CString::new(model_description.guid.clone())
            .map_err(|_| md_error(ModelDescriptionError::NulInGuid))?;

        let fmi3 = model_description.version == FmiVersion::Fmi3;
        let platform = if fmi3 { PLATFORM3 } else { PLATFORM };
        let library_name = format!(
            "binaries/{platform}/{}.so",
            model_description.co_simulation.model_identifier
        );
        let library_error = |message: String| FmuError::Library {
            path: path.to_owned(),
            library: library_name.clone(),
            message,
        };
        let library_path = dir.path().join(&library_name);
        if !library_path.is_file() {
            let libraries = libraries(&dir.path().join("binaries").join(platform));
            return Err(library_error(if libraries.is_empty() {
                format!(
                    "there is no such file in the FMU (it has binaries for: {})",
                    platforms(dir.path())
                )
            } else {
                format!(
                    "there is no such file in the FMU, but binaries/{platform} has {}: the modelIdentifier {:?} of <CoSimulation> in modelDescription.xml must be the library's file name without .so",
                    libraries.join(", "),
                    model_description.co_simulation.model_identifier
                )
            }));
        }
        let crash_cleanup = crate::crash::DirRegistration::new(dir.path());
        let site = crate::crash::CallSite::new(path.display().to_string());
        let loading = site.enter("dlopen (the library's initialisers)", f64::NAN);
        let library = Library::load(&library_path, fmi3).map_err(|e| match e {
            LoadError::Open(message) => library_error(format!("cannot load it: {message}")),
            LoadError::Missing(symbols) => FmuError::MissingSymbols {
                path: path.to_owned(),
                library: library_name.clone(),
                symbols,
            },
        })?;
        drop(loading);
        let (types_platform, version) = if fmi3 {
            let _querying = site.enter("fmi3GetVersion", f64::NAN);
            // SAFETY: it takes no arguments and returns a static NUL-terminated string (or
            // NULL, which is handled).
            let version = unsafe { text((library.functions3().get_version)()) };
            (String::new(), version)
        } else {
            let _querying = site.enter("fmi2GetTypesPlatform or fmi2GetVersion", f64::NAN);
            // SAFETY: both functions take no arguments and return static NUL-terminated
            // strings (or NULL, which is handled).
            unsafe {
                (
                    text((library.functions().get_types_platform)()),
                    text((library.functions().get_version)()),
                )
            }
        };
        if fmi3 {
            if version != fmi::fmi3::fmi3Version {
                return Err(library_error(format!(
                    "fmi3GetVersion returns {version:?}, not \"3.0\""
                )));
            }
        } else if types_platform != fmi2TypesPlatform {
            return Err(library_error(format!(
                "fmi2GetTypesPlatform returns {types_platform:?}, this importer needs {fmi2TypesPlatform:?}"
            )));
        }
        if !fmi3 && version != "2.0" {
            return Err(library_error(format!(
                "fmi2GetVersion returns {version:?}, not \"2.0\""
            )));
        }
        let resources = dir.path().join("resources");
        let resource_location = if fmi3 {
            format!("{}/", resources.display())
        } else {
            file_uri(&resources)
        };
        let resource_uri = CString::new(resource_location)
            .map_err(|_| library_error("the temporary directory's path contains NUL".into()))?;
        Ok(Fmu {
            shared: Arc::new(Shared {
                path: path.to_owned(),
                model_description,
                library,
                guid,
                resource_uri,
                types_platform,
                version,
                _crash_cleanup: crash_cleanup,
                dir,
            }),
        })
    }

    /// Only parse the model description of the FMU at `path` (nothing unpacked or loaded),
    /// with the platforms it has binaries for. A Model-Exchange-only FMU is read too
    /// (`has_co_simulation` false), for `harness info` to describe.
    pub fn read_model_description(
        path: &Path,
    ) -> Result<(ModelDescription, Vec<String>), FmuError> {
        let (xml, platforms) = archive::read_model_description(path)?;
        let md =
            model_description::parse_any(&xml).map_err(|error| FmuError::ModelDescription {
                path: path.to_owned(),
                error: Box::new(error),
            })?;
        Ok((md, platforms))
    }

    /// The path the FMU was opened from.
    pub fn path(&self) -> &Path {
        &self.shared.path
    }

    /// The parsed `modelDescription.xml`.
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.model_description
    }

    /// The directory the archive was unpacked into (removed when the last user drops).
    pub fn unpacked_dir(&self) -> &Path {
        self.shared.dir.path()
    }

    /// The `fmuResourceLocation` passed to `fmi2Instantiate`: `file:///.../resources`
    /// (FMI 3.0: the `resourcePath` `/.../resources/`).
    pub fn resource_uri(&self) -> &str {
        self.shared.resource_uri.to_str().unwrap_or_default()
    }

    /// What `fmi2GetTypesPlatform` and `fmi2GetVersion` return.
    pub fn platform_and_version(&self) -> (&str, &str) {
        (&self.shared.types_platform, &self.shared.version)
    }

    /// `fmi2Instantiate` a co-simulation instance (not visible). `logging_on` turns on the
    /// FMU's debug logging and echoes all its messages to stderr (see [`Instance::set_log_echo`]).
    pub fn instantiate(&self, instance_name: &str, logging_on: bool) -> Result<Instance, FmuError> {
        Instance::new(Arc::clone(&self.shared), instance_name, logging_on)
    }
}

use fmi::fmi2TypesPlatform;

/// A C string returned by the FMU, empty for NULL.
///
/// # Safety
/// `s` is null or NUL-terminated.
pub(crate) unsafe fn text(s: *const std::ffi::c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// The shared libraries (`*.so`) in `dir`, sorted.
fn libraries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".so"))
        .collect();
    names.sort();
    names
}

/// The platforms an unpacked FMU has binaries for.
fn platforms(dir: &Path) -> String {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("binaries"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// `file://` URI of an absolute path, percent-encoding what is not unreserved (as Python's
/// `pathlib.Path.as_uri`, which fmpy uses).
pub fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut uri = String::from("file://");
    for &b in path.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.shared.path)
            .field("model", &self.shared.model_description.model_name)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_encode_what_they_must() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/résources")),
            "file:///tmp/a%20b/r%C3%A9sources"
        );
        assert_eq!(file_uri(Path::new("/x/y_z-1.2~")), "file:///x/y_z-1.2~");
    }
}
