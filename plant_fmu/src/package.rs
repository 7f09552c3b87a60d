//! The `.fmu` archive: `modelDescription.xml`, `binaries/linux64/SubmarineFleet.so`,
//! `resources/config.txt` (the largest fleet) and `resources/vehicle.toml` (the vehicle file
//! whose numbers are the start values).
use crate::config::{config_text, FleetConfig, CONFIG_FILE, VEHICLE_FILE};
use crate::error::FleetFmuError;
use crate::variables::{fleet_table, MODEL_IDENTIFIER};
use fmi_export::fmi2::{model_description_xml, Description};
use std::path::Path;

/// What the description says besides the variables.
pub fn description(config: &FleetConfig) -> Description {
    Description {
        model_identifier: MODEL_IDENTIFIER,
        description: format!(
            "The submarine testbed: up to {} boats in one rapier world with their onboard \
             yaw-rate autopilots and the motion capture",
            config.max_vehicles
        ),
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: "plant_fmu pack",
        structured_names: true,
        start_time: 0.0,
        stop_time: 30.0,
        step_size: 0.05,
        variable_step_size: true,
    }
}

/// `modelDescription.xml` for `config`.
pub fn model_description(config: &FleetConfig) -> Result<String, FleetFmuError> {
    let table = fleet_table(config.max_vehicles, &config.vehicle)?;
    model_description_xml(&description(config), &table).map_err(FleetFmuError::Export)
}

/// Write the FMU for `config` with `vehicle_text` (the text of its vehicle file) and `library`
/// (the bytes of the cdylib) to `out`.
pub fn write_fmu(
    out: &Path,
    library: &[u8],
    config: &FleetConfig,
    vehicle_text: &str,
) -> Result<(), FleetFmuError> {
    let xml = model_description(config)?;
    fmi_export::package::write_fmu(
        out,
        MODEL_IDENTIFIER,
        &xml,
        library,
        &[
            (
                CONFIG_FILE.to_string(),
                config_text(config.max_vehicles).into_bytes(),
            ),
            (VEHICLE_FILE.to_string(), vehicle_text.as_bytes().to_vec()),
        ],
    )
    .map_err(FleetFmuError::Export)
}
