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

/// Parse `text` (read from `origin`): `key = value` lines, `#` comments.
pub fn parse_config(text: &str, origin: &str) -> Result<usize, String> {
    let mut max_vehicles = None;
    for (line_no, key, value) in fmi_export::resources::key_values(text, origin)? {
        match key {
            "max_vehicles" => {
                let n: usize = value.parse().map_err(|_| {
                    format!("{origin}:{line_no}: max_vehicles = `{value}` is not a whole number")
                })?;
                if !(1..=MAX_MAX_VEHICLES).contains(&n) {
                    return Err(format!(
                        "{origin}:{line_no}: max_vehicles = {n} is out of range 1..={MAX_MAX_VEHICLES}"
                    ));
                }
                max_vehicles = Some(n);
            }
            other => return Err(format!("{origin}:{line_no}: unknown key `{other}`")),
        }
    }
    max_vehicles.ok_or_else(|| format!("{origin}: no max_vehicles line"))
}

pub use fmi_export::resources::resource_dir;

/// Where the group size came from, for the log.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigSource {
    NoResourceLocation,
    Missing(PathBuf),
    File(PathBuf),
}

/// The group size for an instance whose importer named the resource directory `resources`.
pub fn max_vehicles_for(resources: Option<&Path>) -> Result<(usize, ConfigSource), String> {
    let Some(dir) = resources else {
        return Ok((DEFAULT_MAX_VEHICLES, ConfigSource::NoResourceLocation));
    };
    read_config(&dir.join(CONFIG_FILE))
}

fn read_config(path: &Path) -> Result<(usize, ConfigSource), String> {
    match std::fs::read_to_string(path) {
        Ok(text) => {
            let n = parse_config(&text, &path.display().to_string())?;
            Ok((n, ConfigSource::File(path.to_path_buf())))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok((
            DEFAULT_MAX_VEHICLES,
            ConfigSource::Missing(path.to_path_buf()),
        )),
        Err(e) => Err(format!("{}: {e}", path.display())),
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
        let e = parse_config("max_vehicles = many\n", "cfg").unwrap_err();
        assert!(e.contains("cfg:1") && e.contains("many"), "{e}");
        let e = parse_config("# c\nmax_vehicle = 3\n", "cfg").unwrap_err();
        assert!(e.contains("cfg:2") && e.contains("max_vehicle"), "{e}");
        assert!(parse_config("max_vehicles = 0", "cfg").is_err());
        assert!(parse_config("", "cfg").is_err());
    }
}
