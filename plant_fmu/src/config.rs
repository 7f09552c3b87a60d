//! What `pack` writes into `resources/` and fmi2Instantiate reads back: the largest fleet
//! (`config.txt`: `max_vehicles = N`) and the vehicle file whose numbers are the start values
//! (`vehicle.toml`). Without a resource location, or without the files, the defaults are
//! [`DEFAULT_MAX_VEHICLES`] boats of `models/albacore.toml`. The GUID hashes both, so a
//! description and resources that do not belong together are refused.
use crate::variables::{DEFAULT_MAX_VEHICLES, MAX_MAX_VEHICLES};
use crate::vehicle_file::VehicleFile;
use std::path::Path;

pub const CONFIG_FILE: &str = "config.txt";
pub const VEHICLE_FILE: &str = "vehicle.toml";

/// The configuration of one FMU.
#[derive(Clone, Debug)]
pub struct FleetConfig {
    pub max_vehicles: usize,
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
pub fn parse_config(text: &str, origin: &str) -> Result<usize, String> {
    let mut max_vehicles = None;
    for (line, key, value) in fmi_export::resources::key_values(text, origin)? {
        match key {
            "max_vehicles" => {
                let n: usize = value.parse().map_err(|_| {
                    format!("{origin}:{line}: max_vehicles = `{value}` is not a whole number")
                })?;
                if !(1..=MAX_MAX_VEHICLES).contains(&n) {
                    return Err(format!(
                        "{origin}:{line}: max_vehicles = {n} is out of range 1..={MAX_MAX_VEHICLES}"
                    ));
                }
                max_vehicles = Some(n);
            }
            other => return Err(format!("{origin}:{line}: unknown key `{other}`")),
        }
    }
    max_vehicles.ok_or_else(|| format!("{origin}: no max_vehicles line"))
}

fn read(path: &Path) -> Result<Option<String>, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// The configuration in `resources` (`None`: the defaults).
pub fn load(resources: Option<&Path>) -> Result<FleetConfig, String> {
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
