//! The group size known to the binary at run time: `resources/config.txt`.
//!
//! One shared library serves FMUs packed for any group size: `pack --max-vehicles N` writes
//! `max_vehicles = N` into `resources/config.txt`, and fmi2Instantiate reads it through
//! `fmuResourceLocation`. Without a resource location, or without the file, the size is
//! [`DEFAULT_MAX_VEHICLES`]. The GUID then ties the two together: fmi2Instantiate compares
//! the importer's GUID with the one of the variable table for that size, so an FMU whose
//! config and modelDescription.xml disagree is refused instead of mis-addressing variables.
//! (Chosen over a compile-time constant so that one build packs every size, and over parsing
//! modelDescription.xml at run time so that the .so needs no XML parser.)
use super::variables::{DEFAULT_MAX_VEHICLES, MAX_MAX_VEHICLES};
use std::path::{Path, PathBuf};

/// The file name inside `resources/`.
pub const CONFIG_FILE: &str = "config.txt";

/// The text `pack` writes.
pub fn config_text(max_vehicles: usize) -> String {
    format!(
        "# Written by `pack`: the largest group this FMU serves, the vehicle itself\n\
         # included (M = max_vehicles - 1 neighbour slots). Must match modelDescription.xml.\n\
         max_vehicles = {max_vehicles}\n"
    )
}

/// Why `resources/config.txt` gives no group size. The messages name the file and line.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file's text gives no size.
    #[error("{0}")]
    Parse(fmi_export::resources::MaxVehiclesError),
    /// The file exists but cannot be read.
    #[error("{}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// The model's `configure` reports errors as text to the export frame.
impl From<ConfigError> for String {
    fn from(e: ConfigError) -> String {
        e.to_string()
    }
}

/// Parse `text` (read from `origin`): `key = value` lines, `#` comments.
pub fn parse_config(text: &str, origin: &str) -> Result<usize, ConfigError> {
    fmi_export::resources::parse_max_vehicles(text, origin, MAX_MAX_VEHICLES)
        .map_err(ConfigError::Parse)
}

pub use fmi_export::resources::resource_dir;

/// Where the group size came from, for the log.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigSource {
    /// The importer gave no resource location: the default size.
    NoResourceLocation,
    /// The resource directory has no config file: the default size.
    Missing(PathBuf),
    /// The size was read from this file.
    File(PathBuf),
}

/// The group size for an instance whose importer named the resource directory `resources`.
pub fn max_vehicles_for(resources: Option<&Path>) -> Result<(usize, ConfigSource), ConfigError> {
    let Some(dir) = resources else {
        return Ok((DEFAULT_MAX_VEHICLES, ConfigSource::NoResourceLocation));
    };
    read_config(&dir.join(CONFIG_FILE))
}

fn read_config(path: &Path) -> Result<(usize, ConfigSource), ConfigError> {
    let text = fmi_export::resources::read_if_present(path).map_err(|error| ConfigError::Read {
        path: path.to_path_buf(),
        error,
    })?;
    match text {
        Some(text) => {
            let n = parse_config(&text, &path.display().to_string())?;
            Ok((n, ConfigSource::File(path.to_path_buf())))
        }
        None => Ok((
            DEFAULT_MAX_VEHICLES,
            ConfigSource::Missing(path.to_path_buf()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_round_trip_and_errors() {
        assert_eq!(parse_config(&config_text(32), "c").unwrap(), 32);
        let e = parse_config("max_vehicles = many\n", "cfg")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cfg:1") && e.contains("many"), "{e}");
        let e = parse_config("# c\nmax_vehicle = 3\n", "cfg")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cfg:2") && e.contains("max_vehicle"), "{e}");
        assert!(parse_config("max_vehicles = 0", "cfg").is_err());
        assert!(parse_config("", "cfg").is_err());
    }
}
