//! From the file as written to a checked [`Scenario`]: every rule, each error naming its key.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::file::{self, PlantKind};
use super::{
    default_fmu_path, default_vehicle_path, params, relative_to, ControllerConfig,
    InitialCondition, LogSettings, MocapSettings, ParticleOrder, PlantConfig, RadioSettings, Rates,
    Scenario, ScenarioError, SourceMap, ThesisFigure, VirtualSpec,
};

pub(super) fn resolve(raw: file::ScenarioFile, map: &SourceMap) -> Result<Scenario, ScenarioError> {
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
    let log = check_log(&raw.log, &rates, map)?;
    if !(raw.duration.is_finite() && raw.duration > 0.0) {
        return Err(map.error_at(
            "duration",
            format!(
                "must be a positive number of seconds, got {}",
                number(raw.duration)
            ),
        ));
    }
    let steps = raw.duration * f64::from(rates.physics_hz);
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return Err(map.error_at(
            "duration",
            format!(
                "{} s is not a whole number of physics steps of 1/{} s",
                number(raw.duration),
                rates.physics_hz
            ),
        ));
    }
    let ticks = steps.round();
    if ticks > MAX_TICKS {
        return Err(map.error_at(
            "rates.physics_hz",
            format!(
                "{} s at {} Hz is {} physics steps; more than {} cannot finish in a reasonable time (lower the rate or the duration)",
                number(raw.duration),
                rates.physics_hz,
                number(ticks),
                number(MAX_TICKS)
            ),
        ));
    }
    let mut warnings = Vec::new();
    let plant = check_plant(&raw, map)?;
    let particle = matches!(plant, PlantConfig::Particle { .. });
    if particle && raw.mocap.is_some() {
        return Err(map.error_at(
            "mocap",
            "the particle plant is measured exactly; [mocap] applies to plant = \"submarine\"",
        ));
    }
    if particle && raw.radio.is_some() {
        return Err(map.error_at(
            "radio",
            "the particle plant has no radio link; [radio] applies to plant = \"submarine\"",
        ));
    }
    let radio = match &raw.radio {
        None => None,
        Some(r) => Some(check_radio(r, map)?),
    };
    let initial = check_vehicles(&raw.vehicles, raw.seed, particle, map)?;
    let controller = check_controller(&raw.controller, initial.len(), map)?;
    check_parameters(&raw.controller, &controller, particle, map)?;
    let control_period = 1.0 / f64::from(rates.control_hz);
    let delay = f64::from(controller.latency) * control_period;
    if delay >= raw.duration {
        return Err(map.error_at(
            "controller.latency",
            format!(
                "{} control periods are {} s, as long as the run or longer ({} s): no command would ever act",
                controller.latency,
                number(delay),
                number(raw.duration)
            ),
        ));
    }
    if delay > 0.5 * raw.duration {
        warnings.push(map.error_at(
            "controller.latency",
            format!(
                "the commands arrive {} s late, more than half of the {} s run",
                number(delay),
                number(raw.duration)
            ),
        ));
    }
    if raw.duration < control_period {
        warnings.push(map.error_at(
            "duration",
            format!(
                "{} s is shorter than one control period ({} s): the controllers never act",
                number(raw.duration),
                number(control_period)
            ),
        ));
    }
    if rates.mocap_hz < rates.control_hz {
        warnings.push(map.error_at(
            "rates.mocap_hz",
            format!(
                "motion capture at {} Hz is slower than the controllers at {} Hz: they see each sample several times",
                rates.mocap_hz, rates.control_hz
            ),
        ));
    }
    if let (Some(max_depth), false) = (radio.and_then(|r| r.max_depth), particle) {
        let deepest_setpoint = controller
            .parameters
            .iter()
            .filter_map(|a| params::resolve(a).ok())
            .map(|p| p.depth_setpoint)
            .fold(f64::NEG_INFINITY, f64::max);
        if deepest_setpoint > max_depth {
            warnings.push(map.error_at(
                "radio.max_depth",
                format!(
                    "{} m is shallower than the depth setpoint {} m: the link is lost whenever a vehicle holds its depth",
                    number(max_depth),
                    number(deepest_setpoint)
                ),
            ));
        }
    }
    let mocap = match &raw.mocap {
        None => None,
        Some(m) => Some(check_mocap(m, map)?),
    };
    let mut virtual_vehicles = Vec::new();
    for (i, v) in raw.virtual_vehicles.iter().enumerate() {
        virtual_vehicles.push(VirtualSpec::from_section(v, &format!("virtual[{i}]"), map)?);
    }
    let thesis = match raw.thesis {
        None => None,
        Some(t) => Some(check_thesis(t, map)?),
    };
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
        log,
        mocap,
        radio,
        coupling: raw.coupling.map(|c| c.mode).unwrap_or_default(),
        virtual_vehicles,
        thesis,
        warnings,
    })
}

/// More physics steps than this in one run is refused: at the fastest a step takes about a
/// microsecond, so 1e9 steps are a quarter of an hour of the plant alone.
const MAX_TICKS: f64 = 1e9;

/// A number for a message: shortest round-trip form, exponent for very large or small ones
/// (never 300 digits).
pub(crate) fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Every vehicle's parameters resolve (types, enumerations, ranges), and a submarine's
/// depth setpoint is below the surface; an error points at the line where the offending
/// value was set: the vehicle's last override naming it, else `[controller.parameters]`.
fn check_parameters(
    c: &file::ControllerSection,
    controller: &ControllerConfig,
    particle: bool,
    map: &SourceMap,
) -> Result<(), ScenarioError> {
    let key_of = |k: usize, name: &str| {
        c.overrides
            .iter()
            .enumerate()
            .rev()
            .find(|(_, o)| o.vehicles.contains(&k) && o.parameters.contains_key(name))
            .map(|(i, _)| format!("controller.override[{i}].parameters.{name}"))
            .or_else(|| {
                c.parameters
                    .contains_key(name)
                    .then(|| format!("controller.parameters.{name}"))
            })
            .unwrap_or_else(|| "controller.parameters".to_owned())
    };
    for (k, assignments) in controller.parameters.iter().enumerate() {
        let p = params::resolve(assignments)
            .map_err(|e| map.error_at(&key_of(k, &e.name), format!("vehicle {k}: {}", e.error)))?;
        if !particle && p.depth_setpoint < 0.0 {
            return Err(map.error_at(
                &key_of(k, "depth_setpoint"),
                format!(
                    "vehicle {k}: depth_setpoint = {} m is above the surface (depths are positive down)",
                    number(p.depth_setpoint)
                ),
            ));
        }
    }
    Ok(())
}

/// `[thesis]`: `figure` and `claim` must say something.
fn check_thesis(t: file::ThesisSection, map: &SourceMap) -> Result<ThesisFigure, ScenarioError> {
    if t.figure.trim().is_empty() {
        return Err(map.error_at("thesis.figure", "must name the figure, e.g. \"4.2\""));
    }
    if t.claim.trim().is_empty() {
        return Err(map.error_at(
            "thesis.claim",
            "must state what the thesis claims the figure shows",
        ));
    }
    Ok(ThesisFigure {
        figure: t.figure.trim().to_owned(),
        claim: t.claim.trim().to_owned(),
        notes: t.notes.trim().to_owned(),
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

fn check_log(
    l: &file::LogSection,
    rates: &Rates,
    map: &SourceMap,
) -> Result<LogSettings, ScenarioError> {
    let neighbours_hz = l.neighbours_hz.unwrap_or(rates.log_hz);
    if neighbours_hz == 0 {
        return Err(map.error_at("log.neighbours_hz", "must be a positive rate in Hz"));
    }
    if !rates.physics_hz.is_multiple_of(neighbours_hz) {
        return Err(map.error_at(
            "log.neighbours_hz",
            format!(
                "{neighbours_hz} Hz does not divide the base clock rates.physics_hz = {} Hz",
                rates.physics_hz
            ),
        ));
    }
    Ok(LogSettings {
        neighbours: l.neighbours,
        neighbours_hz,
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
                    format!("must be a positive speed in m/s, got {}", number(p.speed)),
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
                Some(s) => (
                    s.vehicle
                        .as_deref()
                        .map_or_else(default_vehicle_path, |v| relative_to(map.file(), v)),
                    s.tank,
                ),
                None => (default_vehicle_path(), false),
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
                        return Err(map.error_at(
                            &at(field),
                            format!("must be finite, got {}", number(value)),
                        ));
                    }
                }
                for (field, value) in [("depth", e.depth), ("speed", e.speed)] {
                    if let Some(value) = value {
                        if particle {
                            return Err(map.error_at(&at(field), "applies to the submarine plant only (particles are planar, at the [particle] speed)"));
                        }
                        if !value.is_finite() {
                            return Err(map.error_at(
                                &at(field),
                                format!("must be finite, got {}", number(value)),
                            ));
                        }
                        if value < 0.0 {
                            return Err(map.error_at(
                                &at(field),
                                match field {
                                    "depth" => format!(
                                        "{} m is above the surface (depths are positive down)",
                                        number(value)
                                    ),
                                    _ => {
                                        format!(
                                            "must be >= 0 m/s (the forward speed), got {}",
                                            number(value)
                                        )
                                    }
                                },
                            ));
                        }
                    }
                }
                if let Some(j) = out.iter().position(|o: &InitialCondition| {
                    (o.x - e.x).hypot(o.y - e.y) < DUPLICATE_DISTANCE
                }) {
                    return Err(map.error_at(
                        &format!("vehicles.initial[{i}]"),
                        format!(
                            "vehicle {i} starts at ({}, {}), where vehicle {j} starts: two vehicles cannot start at one point",
                            number(e.x),
                            number(e.y)
                        ),
                    ));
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

/// Two explicit starting points closer than this (m) are the same point.
const DUPLICATE_DISTANCE: f64 = 1e-6;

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
                    number(r[0]),
                    number(r[1])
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
    for (key, r) in [
        ("vehicles.random.depth", depth),
        ("vehicles.random.speed", speed),
    ] {
        if let Some(r) = r.filter(|r| r[0] < 0.0) {
            return Err(map.error_at(
                key,
                if key.ends_with("depth") {
                    format!(
                        "[{}, {}] reaches above the surface (depths are positive down)",
                        r[0], r[1]
                    )
                } else {
                    format!("[{}, {}]: a forward speed must be >= 0 m/s", r[0], r[1])
                },
            ));
        }
    }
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
            .map_err(|m| map.error_at(&format!("controller.parameters.{name}"), m.to_string()))?;
        common.push((name.clone(), v));
    }
    let mut per_vehicle = vec![common; count];
    for (i, o) in c.overrides.iter().enumerate() {
        let mut assignments = Vec::new();
        for (name, value) in &o.parameters {
            let v = params::convert(name, value).map_err(|m| {
                map.error_at(
                    &format!("controller.override[{i}].parameters.{name}"),
                    m.to_string(),
                )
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
        Some(p) => relative_to(map.file(), p),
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
            return Err(map.error_at(
                key,
                format!("must be finite and >= 0, got {}", number(value)),
            ));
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

fn check_radio(r: &file::RadioSection, map: &SourceMap) -> Result<RadioSettings, ScenarioError> {
    if let Some(depth) = r.max_depth {
        if !(depth.is_finite() && depth >= 0.0) {
            return Err(map.error_at(
                "radio.max_depth",
                format!("must be a depth in m, finite and >= 0, got {depth}"),
            ));
        }
    }
    if !(0.0..=1.0).contains(&r.dropout_probability) {
        return Err(map.error_at(
            "radio.dropout_probability",
            format!(
                "must be a probability in [0, 1], got {}",
                r.dropout_probability
            ),
        ));
    }
    Ok(RadioSettings {
        max_depth: r.max_depth,
        dropout_probability: r.dropout_probability,
    })
}
