//! What `pack` writes into `resources/` and fmi2Instantiate reads back: the largest fleet
//! (`config.txt`: `max_vehicles = N`) and the vehicle file whose numbers are the start values
//! (`vehicle.toml`). Without a resource location, or without the files, the defaults are
//! [`DEFAULT_MAX_VEHICLES`] boats of `models/albacore.toml`. The GUID hashes both, so a
//! description and resources that do not belong together are refused.
use crate::error::FleetFmuError;
use crate::variables::{DEFAULT_MAX_VEHICLES, MAX_MAX_VEHICLES};
use crate::vehicle_file::VehicleFile;
use std::path::Path;

/// The fleet size's file inside `resources/`.
pub const CONFIG_FILE: &str = "config.txt";
/// The vehicle file's copy inside `resources/`.
pub const VEHICLE_FILE: &str = "vehicle.toml";

/// The configuration of one FMU.
#[derive(Clone, Debug)]
pub struct FleetConfig {
    /// The largest fleet the FMU flies.
    pub max_vehicles: usize,
    /// The boat every vehicle is, with its numbers as parameters.
    pub vehicle: VehicleFile,
}

impl Default for FleetConfig {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            vehicle: VehicleFile::albacore(),
        }
    }
}

/// The text `pack` writes into `config.txt`.
pub fn config_text(max_vehicles: usize) -> String {
    format!(
        "# Written by `pack`: the largest fleet this FMU flies. Must match modelDescription.xml.\n\
         max_vehicles = {max_vehicles}\n"
    )
}

/// Parse `config.txt` (read from `origin`).
pub fn parse_config(text: &str, origin: &str) -> Result<usize, FleetFmuError> {
    let mut max_vehicles = None;
    for (line, key, value) in
        fmi_export::resources::key_values(text, origin).map_err(FleetFmuError::ConfigSyntax)?
    {
        match key {
            "max_vehicles" => {
                let n: usize = value.parse().map_err(|_| FleetFmuError::NotWhole {
                    origin: origin.to_owned(),
                    line,
                    value: value.to_owned(),
                })?;
                if !(1..=MAX_MAX_VEHICLES).contains(&n) {
                    return Err(FleetFmuError::OutOfRange {
                        origin: origin.to_owned(),
                        line,
                        value: n,
                    });
                }
                max_vehicles = Some(n);
            }
            other => {
                return Err(FleetFmuError::UnknownKey {
                    origin: origin.to_owned(),
                    line,
                    key: other.to_owned(),
                })
            }
        }
    }
    max_vehicles.ok_or_else(|| FleetFmuError::NoMaxVehicles {
        origin: origin.to_owned(),
    })
}

fn read(path: &Path) -> Result<Option<String>, FleetFmuError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(error) => Err(FleetFmuError::Read {
            path: path.to_path_buf(),
            error,
        }),
    }
}

/// The configuration in `resources` (`None`: the defaults).
pub fn load(resources: Option<&Path>) -> Result<FleetConfig, FleetFmuError> {
    let mut config = FleetConfig::default();
    let Some(dir) = resources else {
        return Ok(config);
    };
    let path = dir.join(CONFIG_FILE);
    if let Some(text) = read(&path)? {
        config.max_vehicles = parse_config(&text, &path.display().to_string())?;
    }
    let path = dir.join(VEHICLE_FILE);
    if let Some(text) = read(&path)? {
        config.vehicle = VehicleFile::parse(&text, "vehicle.toml")?;
    }
    Ok(config)
}
