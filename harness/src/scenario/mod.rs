//! Closed-loop scenarios: the TOML format of `models/scenarios/*.toml`, its checks, and the
//! resolved [`Scenario`] that `harness run` flies.
//!
//! A scenario names the plant (`"submarine"` or `"particle"`), the vehicles and how they
//! start (an explicit list, or random in a box from a seed), the controller (backend, FMU,
//! parameters by FMU variable name with per-vehicle overrides, latency), the rates, the
//! motion-capture model, virtual vehicles and the duration. `models/scenarios/default.toml`
//! is a commented example of every section.
//!
//! Every mistake (an unknown key, a wrong type, a negative count, a rate that does not divide
//! the physics rate, ...) is a [`ScenarioError`] naming the file, the line and the key.

mod file;
pub mod params;
mod source;
mod virtual_path;

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub use file::{Backend, PlantKind};
pub use params::{ParamType, ParamValue};
pub use source::{ScenarioError, SourceMap};
pub use virtual_path::{VirtualSpec, VirtualState};

/// The default controller FMU, relative to the cargo target directory.
pub const DEFAULT_FMU: &str = "fmu/FormationController.fmu";

/// A checked scenario, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// The file it was read from.
    pub source: PathBuf,
    pub plant: PlantConfig,
    /// Simulated time, s (a whole number of physics steps).
    pub duration: f64,
    pub seed: u64,
    /// One initial condition per controlled vehicle.
    pub initial: Vec<InitialCondition>,
    pub controller: ControllerConfig,
    pub rates: Rates,
    /// The motion-capture model (submarine plant); `None`: ideal measurements.
    pub mocap: Option<MocapSettings>,
    /// Scripted vehicles, seen by the others as neighbours after the controlled ones.
    pub virtual_vehicles: Vec<VirtualSpec>,
}

/// Which plant flies the vehicles.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantConfig {
    /// The particle models of chapter 2 at constant `speed`, m/s.
    Particle { order: ParticleOrder, speed: f64 },
    /// The rapier3d submarine of chapter 4 with parameters from `vehicle`.
    Submarine { vehicle: PathBuf, tank: bool },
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
    pub x: f64,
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
    pub physics_hz: u32,
    pub autopilot_hz: u32,
    pub control_hz: u32,
    pub mocap_hz: u32,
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

/// The motion-capture model: noise, tracking loss, and derived (differenced) velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MocapSettings {
    pub position_noise_std: f64,
    pub attitude_noise_std: f64,
    pub dropout_probability: f64,
    pub dropout_mean_duration: f64,
    pub derived: bool,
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
        resolve(raw, &map)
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

/// The default FMU path: `$CARGO_TARGET_DIR/fmu/FormationController.fmu` when that variable
/// is set, else `target/fmu/FormationController.fmu`.
pub fn default_fmu_path() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    target.join(DEFAULT_FMU)
}

fn resolve(raw: file::ScenarioFile, map: &SourceMap) -> Result<Scenario, ScenarioError> {
    if raw.name.is_empty()
        || !raw
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        || raw.name.starts_with('.')
    {
        return Err(map.error_at(
            "name",
            format!(
                "`{}` is not a usable directory name: use letters, digits, `_`, `-`, `.`",
                raw.name
            ),
        ));
    }
    let rates = check_rates(&raw.rates, map)?;
    if !(raw.duration.is_finite() && raw.duration > 0.0) {
        return Err(map.error_at(
            "duration",
            format!("must be a positive number of seconds, got {}", raw.duration),
        ));
    }
    let steps = raw.duration * f64::from(rates.physics_hz);
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return Err(map.error_at(
            "duration",
            format!(
                "{} s is not a whole number of physics steps of 1/{} s",
                raw.duration, rates.physics_hz
            ),
        ));
    }
    let plant = check_plant(&raw, map)?;
    let particle = matches!(plant, PlantConfig::Particle { .. });
    if particle && raw.mocap.is_some() {
        return Err(map.error_at(
            "mocap",
            "the particle plant is measured exactly; [mocap] applies to plant = \"submarine\"",
        ));
    }
    let initial = check_vehicles(&raw.vehicles, raw.seed, particle, map)?;
    let controller = check_controller(&raw.controller, initial.len(), map)?;
    let mocap = match &raw.mocap {
        None => None,
        Some(m) => Some(check_mocap(m, map)?),
    };
    let mut virtual_vehicles = Vec::new();
    for (i, v) in raw.virtual_vehicles.iter().enumerate() {
        virtual_vehicles.push(VirtualSpec::from_section(v, &format!("virtual[{i}]"), map)?);
    }
    Ok(Scenario {
        name: raw.name,
        description: raw.description,
        source: map.file().to_path_buf(),
        plant,
        duration: raw.duration,
        seed: raw.seed,
        initial,
        controller,
        rates,
        mocap,
        virtual_vehicles,
    })
}

fn check_rates(r: &file::RatesSection, map: &SourceMap) -> Result<Rates, ScenarioError> {
    if r.physics_hz == 0 {
        return Err(map.error_at("rates.physics_hz", "must be a positive rate in Hz"));
    }
    for (key, rate) in [
        ("rates.autopilot_hz", r.autopilot_hz),
        ("rates.control_hz", r.control_hz),
        ("rates.mocap_hz", r.mocap_hz),
        ("rates.log_hz", r.log_hz),
    ] {
        if rate == 0 {
            return Err(map.error_at(key, "must be a positive rate in Hz"));
        }
        if !r.physics_hz.is_multiple_of(rate) {
            return Err(map.error_at(
                key,
                format!(
                    "{rate} Hz does not divide the base clock rates.physics_hz = {} Hz",
                    r.physics_hz
                ),
            ));
        }
    }
    Ok(Rates {
        physics_hz: r.physics_hz,
        autopilot_hz: r.autopilot_hz,
        control_hz: r.control_hz,
        mocap_hz: r.mocap_hz,
        log_hz: r.log_hz,
    })
}

fn check_plant(raw: &file::ScenarioFile, map: &SourceMap) -> Result<PlantConfig, ScenarioError> {
    match raw.plant {
        PlantKind::Particle => {
            if raw.submarine.is_some() {
                return Err(map.error_at("submarine", "[submarine] given but plant = \"particle\""));
            }
            let Some(p) = &raw.particle else {
                return Err(map.error_at(
                    "plant",
                    "plant = \"particle\" needs a [particle] table with `order` (1 or 2)",
                ));
            };
            let order = match p.order {
                1 => ParticleOrder::First,
                2 => ParticleOrder::Second,
                o => {
                    return Err(map.error_at(
                        "particle.order",
                        format!("must be 1 (2.1) or 2 (2.5), got {o}"),
                    ))
                }
            };
            if !(p.speed.is_finite() && p.speed > 0.0) {
                return Err(map.error_at(
                    "particle.speed",
                    format!("must be a positive speed in m/s, got {}", p.speed),
                ));
            }
            Ok(PlantConfig::Particle {
                order,
                speed: p.speed,
            })
        }
        PlantKind::Submarine => {
            if raw.particle.is_some() {
                return Err(map.error_at("particle", "[particle] given but plant = \"submarine\""));
            }
            let (vehicle, tank) = match &raw.submarine {
                Some(s) => (PathBuf::from(&s.vehicle), s.tank),
                None => (PathBuf::from("models/albacore.toml"), false),
            };
            Ok(PlantConfig::Submarine { vehicle, tank })
        }
    }
}

fn check_vehicles(
    v: &file::VehiclesSection,
    scenario_seed: u64,
    particle: bool,
    map: &SourceMap,
) -> Result<Vec<InitialCondition>, ScenarioError> {
    if v.count == 0 {
        return Err(map.error_at("vehicles.count", "must be at least 1"));
    }
    let initial = match (&v.initial, &v.random) {
        (Some(_), Some(_)) => {
            return Err(map.error_at(
                "vehicles.random",
                "give either vehicles.initial or vehicles.random, not both",
            ))
        }
        (None, None) => {
            return Err(map.error_at(
                "vehicles",
                "needs initial conditions: vehicles.initial (a list) or [vehicles.random]",
            ))
        }
        (Some(list), None) => {
            if list.len() != v.count {
                return Err(map.error_at(
                    "vehicles.initial",
                    format!(
                        "lists {} initial conditions for vehicles.count = {}",
                        list.len(),
                        v.count
                    ),
                ));
            }
            let mut out = Vec::new();
            for (i, e) in list.iter().enumerate() {
                let at = |field: &str| format!("vehicles.initial[{i}].{field}");
                for (field, value) in [
                    ("x", e.x),
                    ("y", e.y),
                    ("course", e.course),
                    ("turn_rate", e.turn_rate),
                ] {
                    if !value.is_finite() {
                        return Err(
                            map.error_at(&at(field), format!("must be finite, got {value}"))
                        );
                    }
                }
                for (field, value) in [("depth", e.depth), ("speed", e.speed)] {
                    if let Some(value) = value {
                        if particle {
                            return Err(map.error_at(&at(field), "applies to the submarine plant only (particles are planar, at the [particle] speed)"));
                        }
                        if !value.is_finite() {
                            return Err(
                                map.error_at(&at(field), format!("must be finite, got {value}"))
                            );
                        }
                    }
                }
                out.push(InitialCondition {
                    x: e.x,
                    y: e.y,
                    course: e.course,
                    turn_rate: e.turn_rate,
                    depth: e.depth,
                    speed: e.speed,
                });
            }
            out
        }
        (None, Some(b)) => draw_random(b, v.count, scenario_seed, particle, map)?,
    };
    Ok(initial)
}

fn draw_random(
    b: &file::RandomBox,
    count: usize,
    scenario_seed: u64,
    particle: bool,
    map: &SourceMap,
) -> Result<Vec<InitialCondition>, ScenarioError> {
    let range = |key: &str, r: [f64; 2]| -> Result<[f64; 2], ScenarioError> {
        if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
            return Err(map.error_at(
                key,
                format!(
                    "must be [min, max] with finite min <= max, got [{}, {}]",
                    r[0], r[1]
                ),
            ));
        }
        Ok(r)
    };
    let x = range("vehicles.random.x", b.x)?;
    let y = range("vehicles.random.y", b.y)?;
    let course = range("vehicles.random.course", b.course)?;
    let turn_rate = b
        .turn_rate
        .map(|r| range("vehicles.random.turn_rate", r))
        .transpose()?;
    let depth = b
        .depth
        .map(|r| range("vehicles.random.depth", r))
        .transpose()?;
    let speed = b
        .speed
        .map(|r| range("vehicles.random.speed", r))
        .transpose()?;
    if particle {
        for (key, given) in [
            ("vehicles.random.depth", depth.is_some()),
            ("vehicles.random.speed", speed.is_some()),
        ] {
            if given {
                return Err(map.error_at(key, "applies to the submarine plant only"));
            }
        }
    }
    if !(b.min_separation.is_finite() && b.min_separation >= 0.0) {
        return Err(map.error_at(
            "vehicles.random.min_separation",
            "must be a distance >= 0 m",
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(b.seed.unwrap_or(scenario_seed));
    let mut draw = |r: [f64; 2]| {
        if r[0] == r[1] {
            r[0]
        } else {
            rng.random_range(r[0]..r[1])
        }
    };
    let mut out: Vec<InitialCondition> = Vec::with_capacity(count);
    const ATTEMPTS: usize = 10_000;
    for _ in 0..count {
        let mut placed = None;
        for _ in 0..ATTEMPTS {
            let (px, py) = (draw(x), draw(y));
            let clear = out
                .iter()
                .all(|o| (o.x - px).hypot(o.y - py) >= b.min_separation);
            if clear {
                placed = Some((px, py));
                break;
            }
        }
        let Some((px, py)) = placed else {
            return Err(map.error_at(
                "vehicles.random.min_separation",
                format!(
                    "cannot place {count} vehicles {} m apart in the box",
                    b.min_separation
                ),
            ));
        };
        out.push(InitialCondition {
            x: px,
            y: py,
            course: draw(course),
            turn_rate: turn_rate.map_or(0.0, &mut draw),
            depth: depth.map(&mut draw),
            speed: speed.map(&mut draw),
        });
    }
    Ok(out)
}

fn check_controller(
    c: &file::ControllerSection,
    count: usize,
    map: &SourceMap,
) -> Result<ControllerConfig, ScenarioError> {
    let mut common = Vec::new();
    for (name, value) in &c.parameters {
        let v = params::convert(name, value)
            .map_err(|m| map.error_at(&format!("controller.parameters.{name}"), m))?;
        common.push((name.clone(), v));
    }
    let mut per_vehicle = vec![common; count];
    for (i, o) in c.overrides.iter().enumerate() {
        let mut assignments = Vec::new();
        for (name, value) in &o.parameters {
            let v = params::convert(name, value).map_err(|m| {
                map.error_at(&format!("controller.override[{i}].parameters.{name}"), m)
            })?;
            assignments.push((name.clone(), v));
        }
        if o.vehicles.is_empty() {
            return Err(map.error_at(
                &format!("controller.override[{i}].vehicles"),
                "names no vehicle",
            ));
        }
        for &k in &o.vehicles {
            let Some(list) = per_vehicle.get_mut(k) else {
                return Err(map.error_at(
                    &format!("controller.override[{i}].vehicles"),
                    format!("vehicle {k} does not exist (vehicles are 0..{})", count - 1),
                ));
            };
            list.extend(assignments.iter().cloned());
        }
    }
    let fmu = match &c.fmu {
        Some(p) => PathBuf::from(p),
        None => default_fmu_path(),
    };
    Ok(ControllerConfig {
        backend: c.backend,
        fmu,
        latency: c.latency,
        parameters: per_vehicle,
    })
}

fn check_mocap(m: &file::MocapSection, map: &SourceMap) -> Result<MocapSettings, ScenarioError> {
    for (key, value) in [
        ("mocap.position_noise_std", m.position_noise_std),
        ("mocap.attitude_noise_std", m.attitude_noise_std),
        ("mocap.dropout_mean_duration", m.dropout_mean_duration),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(map.error_at(key, format!("must be finite and >= 0, got {value}")));
        }
    }
    if !(0.0..=1.0).contains(&m.dropout_probability) {
        return Err(map.error_at(
            "mocap.dropout_probability",
            format!(
                "must be a probability in [0, 1], got {}",
                m.dropout_probability
            ),
        ));
    }
    Ok(MocapSettings {
        position_noise_std: m.position_noise_std,
        attitude_noise_std: m.attitude_noise_std,
        dropout_probability: m.dropout_probability,
        dropout_mean_duration: m.dropout_mean_duration,
        derived: m.derived,
    })
}
