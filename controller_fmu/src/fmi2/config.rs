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
    /// A line that is not `key = value` (the export frame's message).
    #[error("{0}")]
    Syntax(fmi_export::Error),
    /// `max_vehicles` is not a whole number.
    #[error("{origin}:{line}: max_vehicles = `{value}` is not a whole number")]
    NotWhole {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The value given.
        value: String,
    },
    /// `max_vehicles` outside 1..=[`MAX_MAX_VEHICLES`].
    #[error("{origin}:{line}: max_vehicles = {value} is out of range 1..={MAX_MAX_VEHICLES}")]
    OutOfRange {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The value given.
        value: usize,
    },
    /// A key other than `max_vehicles`.
    #[error("{origin}:{line}: unknown key `{key}`")]
    UnknownKey {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The key.
        key: String,
    },
    /// No `max_vehicles` line.
    #[error("{origin}: no max_vehicles line")]
    Missing {
        /// The file.
        origin: String,
    },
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
    let mut max_vehicles = None;
    for (line, key, value) in
        fmi_export::resources::key_values(text, origin).map_err(ConfigError::Syntax)?
    {
        match key {
            "max_vehicles" => {
                let n: usize = value.parse().map_err(|_| ConfigError::NotWhole {
                    origin: origin.to_owned(),
                    line,
                    value: value.to_owned(),
                })?;
                if !(1..=MAX_MAX_VEHICLES).contains(&n) {
                    return Err(ConfigError::OutOfRange {
                        origin: origin.to_owned(),
                        line,
                        value: n,
                    });
                }
                max_vehicles = Some(n);
            }
            other => {
                return Err(ConfigError::UnknownKey {
                    origin: origin.to_owned(),
                    line,
                    key: other.to_owned(),
                })
            }
        }
    }
    max_vehicles.ok_or_else(|| ConfigError::Missing {
        origin: origin.to_owned(),
    })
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
    match std::fs::read_to_string(path) {
        Ok(text) => {
            let n = parse_config(&text, &path.display().to_string())?;
            Ok((n, ConfigSource::File(path.to_path_buf())))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok((
            DEFAULT_MAX_VEHICLES,
            ConfigSource::Missing(path.to_path_buf()),
        )),
        Err(error) => Err(ConfigError::Read {
            path: path.to_path_buf(),
            error,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_of_every_form() {
        for uri in [
            "file:///tmp/x%20y/resources",
            "file:///tmp/x%20y/resources/",
            "file:/tmp/x%20y/resources",
            "file://localhost/tmp/x%20y/resources/",
        ] {
            let dir = resource_dir(uri).unwrap();
            assert_eq!(
                dir.join(CONFIG_FILE),
                Path::new("/tmp/x y/resources/config.txt")
            );
        }
        assert!(resource_dir("http://example.com/r").is_err());
        assert!(resource_dir("file://otherhost/r").is_err());
        assert!(resource_dir("file:///bad%zzescape").is_err());
    }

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
