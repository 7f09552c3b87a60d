//! Closed-loop scenarios: the TOML format of `models/scenarios/*.toml`, its checks, and the
//! resolved [`Scenario`] that `harness run` flies.
//!
//! A scenario names the plant (`"submarine"` or `"particle"`), the vehicles and how they
//! start (an explicit list, or random in a box from a seed), the controller (backend, FMU,
//! parameters by FMU variable name with per-vehicle overrides, latency), the rates, the
//! motion-capture model, the command radio link, virtual vehicles and the duration, and
//! optionally (`[thesis]`) the figure of the thesis it reproduces.
//! `models/scenarios/default.toml`
//! is a commented example of every section.
//!
//! Every mistake (an unknown key, a wrong type, a negative count, a rate that does not divide
//! the physics rate, ...) is a [`ScenarioError`] naming the file, the line and the key.

mod check;
mod file;
pub mod params;
mod source;
mod virtual_path;

use std::path::{Path, PathBuf};

pub use file::{Backend, Coupling, PlantKind};
pub use params::{ParamType, ParamValue};
pub use source::{ScenarioError, SourceMap};
pub use virtual_path::{VirtualSpec, VirtualState};

/// The default controller FMU, relative to the cargo target directory.
pub const DEFAULT_FMU: &str = "fmu/FormationController.fmu";

/// A checked scenario, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The scenario's name: its output directory.
    pub name: String,
    /// What it shows.
    pub description: String,
    /// The file it was read from.
    pub source: PathBuf,
    /// Which plant flies the vehicles.
    pub plant: PlantConfig,
    /// Simulated time, s (a whole number of physics steps).
    pub duration: f64,
    /// The seed of every random draw (initial conditions, sensor noise).
    pub seed: u64,
    /// One initial condition per controlled vehicle.
    pub initial: Vec<InitialCondition>,
    /// The controllers and their parameters.
    pub controller: ControllerConfig,
    /// The loop's rates.
    pub rates: Rates,
    /// What is logged besides `timeseries.csv` (`[log]`).
    pub log: LogSettings,
    /// The motion-capture model (submarine plant); `None`: ideal measurements.
    pub mocap: Option<MocapSettings>,
    /// The command radio link (`[radio]`, submarine plant); `None`: always up.
    pub radio: Option<RadioSettings>,
    /// How the controllers and the plant exchange values (`[coupling] mode`).
    pub coupling: Coupling,
    /// Scripted vehicles, seen by the others as neighbours after the controlled ones.
    pub virtual_vehicles: Vec<VirtualSpec>,
    /// The thesis figure the scenario reproduces (`[thesis]`), if any.
    pub thesis: Option<ThesisFigure>,
    /// Legal but surprising settings, each naming its line and key (`harness run` prints them).
    pub warnings: Vec<ScenarioError>,
}

/// `[thesis]`: the figure of the thesis a scenario reproduces. Documentation for readers and
/// for `harness report`; it does not change the run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ThesisFigure {
    /// The figure's number as the thesis prints it, e.g. `"4.2"`.
    pub figure: String,
    /// What the thesis claims the figure shows, quoted or paraphrased, with the section.
    pub claim: String,
    /// Where our model disagrees with the thesis, and why; empty when nowhere known.
    pub notes: String,
}

/// Which plant flies the vehicles.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantConfig {
    /// The particle models of chapter 2 at constant `speed`, m/s.
    Particle {
        /// First-order (2.1) or second-order (2.5) particles.
        order: ParticleOrder,
        /// Their constant speed, m/s.
        speed: f64,
    },
    /// The rapier3d submarine of chapter 4 with parameters from `vehicle`.
    Submarine {
        /// The vehicle file.
        vehicle: PathBuf,
        /// In the 50 ft tank (else open water).
        tank: bool,
    },
}

/// Steering order of the particle model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParticleOrder {
    /// (2.1): the controller's `turn_rate_cmd` is the turn rate.
    First,
    /// (2.5): the controller's `steer_cmd` is the turn acceleration.
    Second,
}

/// Where one vehicle starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialCondition {
    /// North, m.
    pub x: f64,
    /// East, m.
    pub y: f64,
    /// Course (and yaw: no initial sideslip), rad.
    pub course: f64,
    /// Turn rate, rad/s.
    pub turn_rate: f64,
    /// Depth, m; `None`: the vehicle's `depth_setpoint`.
    pub depth: Option<f64>,
    /// Forward speed, m/s (submarine); `None`: 0.
    pub speed: Option<f64>,
}

/// The controller side of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerConfig {
    /// FMU or native.
    pub backend: Backend,
    /// The controller FMU (used by the `fmu` backend).
    pub fmu: PathBuf,
    /// Extra command delay in whole control periods.
    pub latency: u32,
    /// Per vehicle: the parameter assignments, in the order they apply (scenario-wide, then
    /// the overrides). Parameters not named keep the controller's defaults (the FMU's start
    /// values, which equal [`controller_fmu::control::Params::default`]).
    pub parameters: Vec<Vec<(String, ParamValue)>>,
}

/// The rates of the loop, Hz. The physics rate is the base clock of the integer tick counter;
/// every other rate divides it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rates {
    /// Physics steps per second: the base clock.
    pub physics_hz: u32,
    /// The onboard autopilot's rate.
    pub autopilot_hz: u32,
    /// The controllers' sample rate.
    pub control_hz: u32,
    /// The motion capture's rate.
    pub mocap_hz: u32,
    /// The rate of the logged rows.
    pub log_hz: u32,
}

impl Rates {
    /// Base ticks per period of `rate_hz` (exact: every rate divides the physics rate).
    pub fn ticks(&self, rate_hz: u32) -> u64 {
        u64::from(self.physics_hz / rate_hz)
    }
    /// The time of base tick `tick`, s: one multiplication, never an accumulated sum.
    pub fn time(&self, tick: u64) -> f64 {
        tick as f64 / f64::from(self.physics_hz)
    }
}

/// `[log]`: the per-neighbour log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogSettings {
    /// Write `neighbours.csv`.
    pub neighbours: bool,
    /// Its rate, Hz (divides the physics rate).
    pub neighbours_hz: u32,
}

/// The motion-capture model: noise, tracking loss, and derived (differenced) velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MocapSettings {
    /// Position noise (standard deviation), m.
    pub position_noise_std: f64,
    /// Attitude noise (standard deviation), rad.
    pub attitude_noise_std: f64,
    /// Chance per sample that tracking of a vehicle is lost.
    pub dropout_probability: f64,
    /// Mean length of a tracking loss, s.
    pub dropout_mean_duration: f64,
    /// Speed, course and turn rate differenced from positions (else measured directly).
    pub derived: bool,
}

/// The command radio of section 5.1 ("72Mhz" link, good to about 3 m depth). A vehicle's
/// link is decided once per control period: it is down when the vehicle is deeper than
/// `max_depth` or when that period's dropout draw (probability `dropout_probability`, one
/// random stream per vehicle from the scenario seed, apart from every other draw) fails.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadioSettings {
    /// Depth beyond which the link is lost, m; `None`: no depth limit.
    pub max_depth: Option<f64>,
    /// Probability per control period and vehicle that the link is lost, in [0, 1].
    pub dropout_probability: f64,
}

impl Scenario {
    /// Read and check the scenario in `path`.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            key: None,
            message: format!("cannot read the scenario: {e}"),
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Check the scenario text `text`, read from `origin` (named in errors).
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, ScenarioError> {
        let map = SourceMap::parse(origin, text)?;
        let raw: file::ScenarioFile =
            toml::from_str(text).map_err(|e| map.deserialize_error(&e))?;
        check::resolve(raw, &map)
    }

    /// Number of controlled vehicles.
    pub fn vehicles(&self) -> usize {
        self.initial.len()
    }

    /// Total number of base ticks in the run.
    pub fn total_ticks(&self) -> u64 {
        (self.duration * f64::from(self.rates.physics_hz)).round() as u64
    }
}

/// The default FMU path, where `pack` puts it: `$CARGO_TARGET_DIR/fmu/FormationController.fmu`
/// when that variable is set (relative to the project root when relative), else
/// `<project root>/target/fmu/FormationController.fmu`.
pub fn default_fmu_path() -> PathBuf {
    target_dir().join(DEFAULT_FMU)
}

/// Where the pack commands put the FMUs' target directory: `$CARGO_TARGET_DIR` (relative to
/// the project root when relative), else `<project root>/target`.
pub fn target_dir() -> PathBuf {
    let root = project_root();
    std::env::var_os("CARGO_TARGET_DIR")
        .filter(|d| !d.is_empty())
        .map_or_else(|| root.join("target"), |d| root.join(d))
}

/// The default vehicle file of the submarine plant: the project's `models/albacore.toml`.
pub fn default_vehicle_path() -> PathBuf {
    project_root().join("models/albacore.toml")
}

/// The project root: the nearest directory at or above the working directory that holds
/// `Cargo.toml` and `models/scenarios/default.toml` (so `harness` works from any
/// subdirectory of the repository); else the source tree the binary was built from, when it
/// is still there; else the working directory.
pub fn project_root() -> PathBuf {
    let is_root = |d: &Path| d.join("Cargo.toml").is_file() && d.join(DEFAULT_SCENARIO).is_file();
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    if let Some(root) = cwd.ancestors().find(|d| is_root(d)) {
        return root.to_path_buf();
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if is_root(&built) {
        return built.canonicalize().unwrap_or(built);
    }
    cwd
}

/// The scenario `harness run` flies when none is named, relative to the project root.
pub const DEFAULT_SCENARIO: &str = "models/scenarios/default.toml";

/// `path` as written in the file `origin`: relative paths are relative to its directory.
pub fn relative_to(origin: &Path, path: &str) -> PathBuf {
    let path = Path::new(path);
    match origin.parent() {
        Some(dir) if path.is_relative() => dir.join(path),
        _ => path.to_path_buf(),
    }
}
