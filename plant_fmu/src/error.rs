//! Why the fleet FMU cannot be configured, described, packed or flown: one enum for the
//! crate. The messages name the file and line, the parameter or the step; the export frame's
//! `Model` methods return them as they are (the frame shows their text). A message holds those of the errors inside it, so
//! none is reported as a `source` (a chain printed by anyhow says everything once), except
//! where the variant is the plant's error itself (`transparent`).

use std::path::PathBuf;

use plant::testbed::TestbedError;
use plant::vehicle::ParamsError;

use crate::variables::MAX_MAX_VEHICLES;

/// An error of the fleet FMU.
#[derive(Debug, thiserror::Error)]
pub enum FleetFmuError {
    /// `config.txt` gives no fleet size.
    #[error("{0}")]
    Config(fmi_export::resources::MaxVehiclesError),
    /// A resource file exists but cannot be read.
    #[error("{}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The vehicle file, or the boat its parameters make, is refused by the plant's check.
    #[error(transparent)]
    Vehicle(#[from] ParamsError),
    /// The vehicle file is not TOML.
    #[error("{origin}: {error}")]
    Toml {
        /// The file.
        origin: String,
        /// The parser's message.
        error: toml::de::Error,
    },
    /// The vehicle parameters cannot be written back as TOML.
    #[error("vehicle parameters: {0}")]
    Serialize(toml::ser::Error),
    /// A fleet size outside 1..=[`MAX_MAX_VEHICLES`].
    #[error("max_vehicles = {0} is out of range 1..={MAX_MAX_VEHICLES}")]
    MaxVehicles(usize),
    /// A rate parameter that is not positive.
    #[error("{name} = {value} must be positive")]
    NotPositive {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: i32,
    },
    /// The testbed refused its configuration or stopped in a step.
    #[error(transparent)]
    Testbed(#[from] TestbedError),
    /// A step before the fleet was built.
    #[error("the fleet is not built (internal error)")]
    NotBuilt,
    /// The export frame could not describe or pack the FMU (its message).
    #[error("{0}")]
    Export(fmi_export::Error),
    /// A `vehicles` value set outside 1..=max_vehicles of this FMU.
    #[error("{vehicles} boats: this FMU flies 1 to {max} (repack with --max-vehicles)")]
    Vehicles {
        /// The value set.
        vehicles: i32,
        /// The FMU's `max_vehicles`.
        max: usize,
    },
    /// A rate (`physics_hz`, `autopilot_hz`, `mocap_hz`) set to zero or less, in Hz.
    #[error("{0} Hz: a rate must be positive")]
    Rate(i32),
    /// A negative `seed` set.
    #[error("{0}: the seed must be 0 or more")]
    Seed(i32),
    /// The bytes of a saved state do not read back (the frame's reader).
    #[error(transparent)]
    StateBytes(#[from] fmi_export::Error),
    /// A saved state's `vehicles` outside 1..=max_vehicles of this FMU.
    #[error("vehicles = {0} is out of range")]
    StateVehicles(i32),
    /// Replaying the steps of a saved state stopped.
    #[error("replaying the logged steps: {0}")]
    Replay(Box<FleetFmuError>),
    /// A saved state with logged steps but no fleet.
    #[error("steps logged without a fleet")]
    StepsWithoutFleet,
    /// A saved state in stepComplete with no fleet to step.
    #[error("machine state stepComplete without a fleet")]
    StepCompleteWithoutFleet,
}
