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
    fmi_export::resources::parse_max_vehicles(text, origin, MAX_MAX_VEHICLES)
        .map_err(FleetFmuError::Config)
}

fn read(path: &Path) -> Result<Option<String>, FleetFmuError> {
    fmi_export::resources::read_if_present(path).map_err(|error| FleetFmuError::Read {
        path: path.to_path_buf(),
        error,
    })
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
