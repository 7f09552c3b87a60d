//! The scenario file as written: serde structs that mirror the TOML one to one. Every table
//! refuses unknown keys. [`super::Scenario::from_toml_str`] turns this into a checked
//! [`super::Scenario`].

use std::collections::BTreeMap;

use serde::Deserialize;

/// The top level of a scenario file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Names the output directory `out/<name>/`.
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// `"submarine"` or `"particle"`.
    pub plant: PlantKind,
    /// Simulated time, s.
    pub duration: f64,
    /// Seed of every random draw in the run (initial conditions, sensor noise).
    #[serde(default)]
    pub seed: u64,
    pub particle: Option<ParticleSection>,
    pub submarine: Option<SubmarineSection>,
    pub vehicles: VehiclesSection,
    pub controller: ControllerSection,
    #[serde(default)]
    pub rates: RatesSection,
    /// `[log]`: what goes to disk besides the per-vehicle `timeseries.csv`.
    #[serde(default)]
    pub log: LogSection,
    pub mocap: Option<MocapSection>,
    /// `[radio]`: the command radio link of section 5.1 (submarine plant).
    pub radio: Option<RadioSection>,
    /// `[coupling]`: how the controllers and the plant exchange values.
    pub coupling: Option<CouplingSection>,
    #[serde(default, rename = "virtual")]
    pub virtual_vehicles: Vec<VirtualSection>,
    /// `[thesis]`: which figure of the thesis the scenario reproduces.
    pub thesis: Option<ThesisSection>,
}

/// `[thesis]`: the figure a scenario reproduces, what the thesis claims there, and where our
/// model disagrees. Read by `harness report`; it does not change the run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisSection {
    /// The figure's number, e.g. `"4.2"`.
    pub figure: String,
    /// The thesis's claim, quoted or paraphrased with its section.
    pub claim: String,
    /// Where our model disagrees with the thesis, and why (empty: nowhere known).
    #[serde(default)]
    pub notes: String,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
/// `plant.kind` of a scenario file.
pub enum PlantKind {
    /// The 6-DOF submarine fleet.
    Submarine,
    /// The planar particles of chapter 2.
    Particle,
}

/// `[particle]`: the planar models of chapter 2.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSection {
    /// 1: first-order steering (2.1), 2: second-order steering (2.5).
    pub order: u8,
    /// Constant speed of every particle, m/s (the thesis uses 1).
    #[serde(default = "one")]
    pub speed: f64,
}

fn one() -> f64 {
    1.0
}

/// `[submarine]`: the rapier3d plant of chapter 4.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubmarineSection {
    /// Vehicle parameter file.
    /// Relative paths from the scenario file's directory; default: the project's
    /// `models/albacore.toml`.
    pub vehicle: Option<String>,
    /// Put the boats in the Neutral Buoyancy Research Facility tank (walls and floor).
    #[serde(default)]
    pub tank: bool,
}

/// `[vehicles]`: how many, and where they start.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehiclesSection {
    pub count: usize,
    /// Explicit initial conditions, one per vehicle.
    pub initial: Option<Vec<InitialEntry>>,
    /// Or random ones, drawn uniformly in a box.
    pub random: Option<RandomBox>,
}

/// One explicit initial condition.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialEntry {
    pub x: f64,
    pub y: f64,
    /// Course (= yaw, no initial sideslip), rad.
    pub course: f64,
    /// Turn rate, rad/s (second-order particle; submarine yaw rate).
    #[serde(default)]
    pub turn_rate: f64,
    /// Depth, m (submarine; default: the vehicle's depth setpoint).
    pub depth: Option<f64>,
    /// Forward speed, m/s (submarine; default 0).
    pub speed: Option<f64>,
}

/// Random initial conditions: every quantity uniform in `[min, max]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomBox {
    pub x: [f64; 2],
    pub y: [f64; 2],
    #[serde(default = "full_circle")]
    pub course: [f64; 2],
    pub turn_rate: Option<[f64; 2]>,
    pub depth: Option<[f64; 2]>,
    pub speed: Option<[f64; 2]>,
    /// Redraw a vehicle until it is at least this far (m, horizontally) from the others.
    #[serde(default)]
    pub min_separation: f64,
    /// Seed of the draw (default: the scenario's seed).
    pub seed: Option<u64>,
}

fn full_circle() -> [f64; 2] {
    [-std::f64::consts::PI, std::f64::consts::PI]
}

/// `[controller]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    /// `"fmu"` (default) or `"native"`.
    #[serde(default)]
    pub backend: Backend,
    /// Path of the controller FMU, relative to the scenario file's directory (default: the
    /// project's `target/fmu/FormationController.fmu`, under `$CARGO_TARGET_DIR` when set).
    pub fmu: Option<String>,
    /// Extra delay of the commands, in whole control periods.
    #[serde(default)]
    pub latency: u32,
    /// Parameters by FMU variable name, for every vehicle.
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// Per-vehicle overrides, applied in order after `parameters`.
    #[serde(default, rename = "override")]
    pub overrides: Vec<OverrideSection>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
/// Which controller flies the vehicles.
pub enum Backend {
    #[default]
    /// The controller FMU, one instance per vehicle.
    Fmu,
    /// The control crate linked in (the same numbers as the FMU).
    Native,
}

/// `[[controller.override]]`: parameters for some vehicles only.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OverrideSection {
    /// 0-based vehicle indices.
    pub vehicles: Vec<usize>,
    pub parameters: BTreeMap<String, toml::Value>,
}

/// `[rates]`, all in Hz. The physics rate is the base clock; every other rate divides it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatesSection {
    #[serde(default = "physics_hz")]
    pub physics_hz: u32,
    #[serde(default = "autopilot_hz")]
    pub autopilot_hz: u32,
    #[serde(default = "control_hz")]
    pub control_hz: u32,
    #[serde(default = "control_hz")]
    pub mocap_hz: u32,
    #[serde(default = "control_hz")]
    pub log_hz: u32,
}

fn physics_hz() -> u32 {
    200
}
fn autopilot_hz() -> u32 {
    50
}
fn control_hz() -> u32 {
    20
}

impl Default for RatesSection {
    fn default() -> Self {
        Self {
            physics_hz: physics_hz(),
            autopilot_hz: autopilot_hz(),
            control_hz: control_hz(),
            mocap_hz: control_hz(),
            log_hz: control_hz(),
        }
    }
}

/// `[log]`: the per-neighbour log `neighbours.csv` (off by default: it grows as N^2).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSection {
    /// Write `neighbours.csv`: every controlled vehicle's estimate and the truth of every
    /// neighbour it sees.
    #[serde(default)]
    pub neighbours: bool,
    /// Rows of `neighbours.csv` per second (default: `rates.log_hz`); divides the physics rate.
    pub neighbours_hz: Option<u32>,
}

/// `[mocap]`: the motion-capture sensor model (submarine plant).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MocapSection {
    /// Standard deviation of the position noise, m.
    #[serde(default)]
    pub position_noise_std: f64,
    /// Standard deviation of the attitude noise, rad.
    #[serde(default)]
    pub attitude_noise_std: f64,
    /// Probability per sample that a tracking loss starts.
    #[serde(default)]
    pub dropout_probability: f64,
    /// Mean duration of a tracking loss, s.
    #[serde(default)]
    pub dropout_mean_duration: f64,
    /// Course, speed and turn rate by differencing the measured poses (as the testbed did)
    /// instead of ideal values.
    #[serde(default)]
    pub derived: bool,
}

/// `[radio]`: the 72 MHz command link of section 5.1, lost below a depth and, optionally,
/// at random.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadioSection {
    /// Depth beyond which the link is lost, m; absent: no limit.
    pub max_depth: Option<f64>,
    /// Probability per control period that a vehicle's link is lost for that period.
    #[serde(default)]
    pub dropout_probability: f64,
}

/// `[coupling]`: the co-simulation algorithm of the loop.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSection {
    /// `"sequential"` (default) or `"jacobi"`.
    #[serde(default)]
    pub mode: Coupling,
}

/// How commands and measurements cross between the controllers and the plant.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Coupling {
    /// The controllers step first from the samples at t, and the plant flies their commands
    /// over [t, t + h) (zero-delay sampled-data control).
    #[default]
    Sequential,
    /// Every side steps from t in parallel on the values exchanged at t, and the outputs
    /// cross only after all have stepped (the fixed-step master of the Open Simulation
    /// Platform, libcosim): a command computed from the samples at t reaches the plant at
    /// t + h and is flown over [t + h, t + 2h).
    Jacobi,
}

impl Coupling {
    /// The command delay this coupling adds, in whole control periods.
    pub fn command_delay(self) -> u32 {
        match self {
            Coupling::Sequential => 0,
            Coupling::Jacobi => 1,
        }
    }

    /// The name in the scenario file.
    pub fn name(self) -> &'static str {
        match self {
            Coupling::Sequential => "sequential",
            Coupling::Jacobi => "jacobi",
        }
    }
}

/// `[[virtual]]`: a scripted vehicle the others see as a neighbour; it is not controlled.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VirtualSection {
    /// `"straight"` or `"circle"`.
    pub kind: VirtualKind,
    /// Speed along the path, m/s.
    pub speed: f64,
    /// Straight: start position, m, and course, rad.
    pub x: Option<f64>,
    pub y: Option<f64>,
    pub course: Option<f64>,
    /// Circle: centre, m, radius, m, the polar angle of the start point about the centre,
    /// rad, and the sense (`true`: counter-clockwise seen from above with x right, y up,
    /// i.e. turning from x toward y, positive turn rate).
    pub center: Option<[f64; 2]>,
    pub radius: Option<f64>,
    #[serde(default)]
    pub phase: f64,
    #[serde(default = "yes")]
    pub counter_clockwise: bool,
}

fn yes() -> bool {
    true
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VirtualKind {
    Straight,
    Circle,
}
