//! `harness export SCENARIO --out DIR`: the scenario as an SSP 1.0 system that another
//! co-simulation master runs (libcosim of the Open Simulation Platform, through
//! `CosimExecution.from_ssp_file`):
//!
//! - `DIR/SystemStructure.ssd`, `DIR/resources/SubmarineFleet.fmu` and
//!   `DIR/resources/FormationController.fmu`, and the same zipped as `DIR/<name>.ssp`;
//! - one component `fleet` (the whole fleet in one rapier world, its autopilots and motion
//!   capture inside, stepping at the control period) with the scenario's vehicle file, tank,
//!   rates, seed, motion capture and every boat's initial state as parameter bindings;
//! - one component `controller_K` per vehicle K = 1..N with the scenario's parameters
//!   (scenario-wide, then the overrides);
//! - the connections of `harness run`: controller K's own inputs from boat K's measured
//!   outputs, its neighbour slot `nbr[j]` from the j-th other boat in index order, its
//!   `turn_rate_cmd`, `elevator_cmd` and `thrust_cmd` to boat K's inputs;
//! - every step size the control period: `osp:FixedStepAlgorithm baseStepSize` and an
//!   `osp:StepSizeHint` per component, so libcosim's fixed-step (Jacobi) algorithm steps all
//!   components together and transfers every connection after every step.
//!
//! libcosim couples Jacobi: its run equals `harness run` of the scenario with
//! `[coupling] mode = "jacobi"`. The scenario's own coupling does not change the export.
//!
//! Refused, each naming its key: a particle plant (`plant`; only the submarine has an FMU),
//! virtual vehicles (`virtual`), the radio link (`radio`), a command latency
//! (`controller.latency`; an SSP connection has no delay), a control period that is not a
//! whole number of nanoseconds (`rates.control_hz`; libcosim's clock), a seed beyond the FMU's
//! Integer (`seed`). The `native` controller backend exports as the controller FMU, which
//! computes the same bytes.

mod ssd;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use controller_fmu::control::Params;

use crate::fmu::model_description::{Causality, ModelDescription, VariableType};
use crate::fmu::Fmu;
use crate::run::setup::{ensure_default_fmu, ensure_packed};
use crate::run::vehicle_params;
use crate::scenario::{Coupling, ParamType, ParamValue, PlantConfig, Scenario};

pub use ssd::real as format_real;

/// The fleet FMU, relative to the cargo target directory.
pub const DEFAULT_FLEET_FMU: &str = "fmu/SubmarineFleet.fmu";

/// The component names.
pub const FLEET: &str = "fleet";

/// The name of vehicle `k`'s (0-based) controller component.
pub fn controller_name(k: usize) -> String {
    format!("controller_{}", k + 1)
}

/// The default fleet FMU: `$CARGO_TARGET_DIR/fmu/SubmarineFleet.fmu` when that variable is
/// set, else `target/fmu/SubmarineFleet.fmu`, both under the project root (as the default
/// controller FMU), so that it is found from any working directory.
pub fn default_fleet_fmu_path() -> PathBuf {
    crate::scenario::target_dir().join(DEFAULT_FLEET_FMU)
}

/// `harness export SCENARIO --out DIR`.
// The field docs are clap's help text, shown as written: `<name>` is a word of the
// help, not an HTML tag.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Args, Debug, Clone)]
pub struct ExportArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output directory: SystemStructure.ssd, resources/*.fmu and <name>.ssp.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Controller FMU, overriding the scenario's.
    #[arg(long, value_name = "FMU")]
    pub fmu: Option<PathBuf>,
    /// The fleet FMU (default target/fmu/SubmarineFleet.fmu, under $CARGO_TARGET_DIR when set).
    #[arg(long, value_name = "FMU")]
    pub fleet_fmu: Option<PathBuf>,
}

/// A connector of a component.
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    /// The variable's name.
    pub name: String,
    /// Input or output.
    pub kind: ConnectorKind,
    /// Its FMI type.
    pub ty: ParamType,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// Which way a connector points.
pub enum ConnectorKind {
    /// Into the component.
    Input,
    /// Out of the component.
    Output,
}

/// One FMU instance of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// The instance's name in the system.
    pub name: String,
    /// The FMU, relative to the `.ssd`.
    pub source: String,
    /// The connectors the connections use.
    pub connectors: Vec<Connector>,
    /// Parameter bindings by variable name, in the order written.
    pub parameters: Vec<(String, ParamValue)>,
}

/// `start` (element, connector) -> `end` (element, connector).
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    /// The (element, connector) the value comes from.
    pub start: (String, String),
    /// The (element, connector) it goes to.
    pub end: (String, String),
}

/// The system of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The system's name (the scenario's).
    pub name: String,
    /// What it is, from the scenario.
    pub description: String,
    /// The tool that wrote it.
    pub generation_tool: String,
    /// The macro step of every component: the control period, s.
    pub step_size: f64,
    /// The default experiment's stop time: the scenario's duration, s.
    pub stop_time: f64,
    /// The FMU instances.
    pub components: Vec<Component>,
    /// The connections between them.
    pub connections: Vec<Connection>,
}

/// Why a scenario was not exported.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ExportError(pub String);

/// What an export wrote.
#[derive(Clone, Debug)]
pub struct ExportReport {
    /// The written `.ssd`.
    pub ssd: PathBuf,
    /// The written `.ssp` archive.
    pub ssp: PathBuf,
    /// The system written.
    pub system: System,
}

/// The file names under `resources/`.
const CONTROLLER_RESOURCE: &str = "resources/FormationController.fmu";
const FLEET_RESOURCE: &str = "resources/SubmarineFleet.fmu";

/// Measured outputs of boat k wired to controller k's own inputs (fleet name, controller name).
const OWN: &[(&str, &str)] = &[
    ("x", "x"),
    ("y", "y"),
    ("course", "course"),
    ("speed", "speed"),
    ("turn_rate", "turn_rate"),
    ("depth", "depth"),
];
/// Measured outputs of boat j wired to a neighbour slot, with their types.
const NEIGHBOUR: &[(&str, ParamType)] = &[
    ("x", ParamType::Real),
    ("y", ParamType::Real),
    ("course", ParamType::Real),
    ("valid", ParamType::Boolean),
];
/// Controller outputs wired to the boat's inputs (same names on both sides).
const COMMANDS: &[&str] = &["turn_rate_cmd", "elevator_cmd", "thrust_cmd"];

/// Refuse what the SSP system cannot express; the message names the scenario key.
pub fn check(scenario: &Scenario) -> Result<(), ExportError> {
    let file = scenario.source.display();
    let refuse = |key: &str, why: String| Err(ExportError(format!("{file}: {key}: {why}")));
    if let PlantConfig::Particle { .. } = scenario.plant {
        return refuse(
            "plant",
            "only the submarine plant has an FMU (SubmarineFleet.fmu); particle scenarios cannot be exported".into(),
        );
    }
    if !scenario.virtual_vehicles.is_empty() {
        return refuse(
            "virtual",
            "virtual vehicles are scripted by harness run and have no FMU; remove the [[virtual]] tables to export".into(),
        );
    }
    if scenario.radio.is_some() {
        return refuse(
            "radio",
            "the radio link is modelled by harness run, not by the fleet FMU; remove [radio] to export".into(),
        );
    }
    if scenario.controller.latency != 0 {
        return refuse(
            "controller.latency",
            format!(
                "{} control period(s) of command delay has no SSP form (connections transfer after every step); set it to 0",
                scenario.controller.latency
            ),
        );
    }
    if 1_000_000_000 % u64::from(scenario.rates.control_hz) != 0 {
        return refuse(
            "rates.control_hz",
            format!(
                "the control period 1/{} s is not a whole number of nanoseconds, libcosim's clock",
                scenario.rates.control_hz
            ),
        );
    }
    if i32::try_from(scenario.seed).is_err() {
        return refuse(
            "seed",
            format!(
                "{} does not fit the fleet FMU's Integer parameter `seed` (at most {})",
                scenario.seed,
                i32::MAX
            ),
        );
    }
    Ok(())
}

/// The system of `scenario`: components, bindings and connections, checked against the two
/// FMUs' model descriptions (every connector and parameter must exist there with its type
/// and causality).
#[expect(
    clippy::expect_used,
    reason = "the scenario check keeps the seed within i32"
)]
pub fn system(
    scenario: &Scenario,
    params: &[Params],
    controller: &ModelDescription,
    fleet: &ModelDescription,
) -> Result<System, ExportError> {
    check(scenario)?;
    let PlantConfig::Submarine { vehicle, tank } = &scenario.plant else {
        unreachable!("check refuses other plants");
    };
    let n = scenario.vehicles();
    let rates = scenario.rates;
    let h = 1.0 / f64::from(rates.control_hz);

    let mut fleet_params: Vec<(String, ParamValue)> = vec![
        ("vehicles".into(), ParamValue::Integer(n as i32)),
        ("tank".into(), ParamValue::Boolean(*tank)),
        ("physics_hz".into(), integer(rates.physics_hz)),
        ("autopilot_hz".into(), integer(rates.autopilot_hz)),
        ("mocap_hz".into(), integer(rates.mocap_hz)),
        (
            "seed".into(),
            ParamValue::Integer(scenario.seed.try_into().expect("checked")),
        ),
        (
            "mocap".into(),
            ParamValue::Boolean(scenario.mocap.is_some()),
        ),
    ];
    if let Some(m) = scenario.mocap {
        fleet_params.extend([
            (
                "mocap_position_noise_std".into(),
                ParamValue::Real(m.position_noise_std),
            ),
            (
                "mocap_attitude_noise_std".into(),
                ParamValue::Real(m.attitude_noise_std),
            ),
            (
                "mocap_dropout_probability".into(),
                ParamValue::Real(m.dropout_probability),
            ),
            (
                "mocap_dropout_mean_duration".into(),
                ParamValue::Real(m.dropout_mean_duration),
            ),
            ("mocap_derived".into(), ParamValue::Boolean(m.derived)),
        ]);
    }
    fleet_params.extend(vehicle_bindings(scenario, vehicle)?);
    for (k, (i, p)) in scenario.initial.iter().zip(params).enumerate() {
        let v = format!("veh[{}]", k + 1);
        fleet_params.extend([
            (format!("{v}.x0"), ParamValue::Real(i.x)),
            (format!("{v}.y0"), ParamValue::Real(i.y)),
            (
                format!("{v}.depth0"),
                ParamValue::Real(i.depth.unwrap_or(p.depth_setpoint)),
            ),
            (format!("{v}.course0"), ParamValue::Real(i.course)),
            (
                format!("{v}.speed0"),
                ParamValue::Real(i.speed.unwrap_or(0.0)),
            ),
        ]);
    }

    let mut fleet_connectors = Vec::new();
    let mut connections = Vec::new();
    let mut controllers = Vec::new();
    for k in 0..n {
        let me = controller_name(k);
        let boat = |j: usize, var: &str| format!("veh[{}].{var}", j + 1);
        let mut connectors = Vec::new();
        let mut wire = |from: (&str, String), to: (&str, String)| {
            connections.push(Connection {
                start: (from.0.to_owned(), from.1),
                end: (to.0.to_owned(), to.1),
            });
        };
        for (out, input) in OWN {
            wire((FLEET, boat(k, out)), (&me, (*input).to_owned()));
            connectors.push(connector(input, ConnectorKind::Input, ParamType::Real));
        }
        for slot in 0..n - 1 {
            let j = if slot < k { slot } else { slot + 1 };
            for (var, ty) in NEIGHBOUR {
                let input = format!("nbr[{}].{var}", slot + 1);
                wire((FLEET, boat(j, var)), (&me, input.clone()));
                connectors.push(connector(&input, ConnectorKind::Input, *ty));
            }
        }
        for cmd in COMMANDS {
            wire((&me, (*cmd).to_owned()), (FLEET, boat(k, cmd)));
            connectors.push(connector(cmd, ConnectorKind::Output, ParamType::Real));
            fleet_connectors.push(connector(
                &boat(k, cmd),
                ConnectorKind::Input,
                ParamType::Real,
            ));
        }
        for (out, _) in OWN {
            fleet_connectors.push(connector(
                &boat(k, out),
                ConnectorKind::Output,
                ParamType::Real,
            ));
        }
        fleet_connectors.push(connector(
            &boat(k, "valid"),
            ConnectorKind::Output,
            ParamType::Boolean,
        ));
        controllers.push(Component {
            name: me,
            source: CONTROLLER_RESOURCE.into(),
            connectors,
            parameters: final_assignments(&scenario.controller.parameters[k]),
        });
    }
    let mut components = vec![Component {
        name: FLEET.into(),
        source: FLEET_RESOURCE.into(),
        connectors: fleet_connectors,
        parameters: fleet_params,
    }];
    components.extend(controllers);
    for c in &components {
        let (md, what) = if c.name == FLEET {
            (fleet, "the fleet FMU")
        } else {
            (controller, "the controller FMU")
        };
        verify(c, md, what, n)?;
    }
    Ok(System {
        name: scenario.name.clone(),
        description: scenario.description.clone(),
        generation_tool: format!("harness {}", env!("CARGO_PKG_VERSION")),
        step_size: h,
        stop_time: scenario.duration,
        components,
        connections,
    })
}

fn integer(v: u32) -> ParamValue {
    ParamValue::Integer(v as i32)
}

fn connector(name: &str, kind: ConnectorKind, ty: ParamType) -> Connector {
    Connector {
        name: name.to_owned(),
        kind,
        ty,
    }
}

/// The value each parameter ends with (the assignments apply in order), in the order each
/// was first named.
fn final_assignments(assignments: &[(String, ParamValue)]) -> Vec<(String, ParamValue)> {
    let mut out: Vec<(String, ParamValue)> = Vec::new();
    for (name, value) in assignments {
        match out.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = *value,
            None => out.push((name.clone(), *value)),
        }
    }
    out
}

/// Every number of the vehicle file as the fleet FMU's `vehicle.<path>` parameter (array
/// elements 1-based: `vehicle.table_4_1.inertia[1]`). The file is checked as `harness run`
/// reads it first.
fn vehicle_bindings(
    scenario: &Scenario,
    vehicle: &Path,
) -> Result<Vec<(String, ParamValue)>, ExportError> {
    let file = scenario.source.display();
    plant::vehicle::VehicleParams::from_file(vehicle)
        .map_err(|e| ExportError(format!("{file}: submarine.vehicle: {e}")))?;
    let text = std::fs::read_to_string(vehicle).map_err(|e| {
        ExportError(format!(
            "{file}: submarine.vehicle: cannot read {}: {e}",
            vehicle.display()
        ))
    })?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| {
        ExportError(format!(
            "{file}: submarine.vehicle: {}: {e}",
            vehicle.display()
        ))
    })?;
    let mut out = BTreeMap::new();
    flatten("vehicle", &toml::Value::Table(table), &mut out);
    Ok(out
        .into_iter()
        .map(|(k, v)| (k, ParamValue::Real(v)))
        .collect())
}

fn flatten(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, f64>) {
    match value {
        toml::Value::Float(v) => {
            out.insert(prefix.to_owned(), *v);
        }
        toml::Value::Integer(v) => {
            out.insert(prefix.to_owned(), *v as f64);
        }
        toml::Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{}]", i + 1), item, out);
            }
        }
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&format!("{prefix}.{k}"), v, out);
            }
        }
        // Names and flags are not numbers of the model.
        toml::Value::String(_) | toml::Value::Boolean(_) | toml::Value::Datetime(_) => {}
    }
}

/// Every connector and parameter of `c` exists in `md` with its causality and type.
fn verify(
    c: &Component,
    md: &ModelDescription,
    what: &str,
    vehicles: usize,
) -> Result<(), ExportError> {
    let missing = |name: &str| {
        let hint = if name.starts_with("veh[") || name.starts_with("nbr[") {
            format!(
                "; it is packed for fewer than the scenario's {vehicles} vehicles: repack it with `--max-vehicles {vehicles}`"
            )
        } else {
            String::new()
        };
        ExportError(format!(
            "{what} ({}) has no variable `{name}`{hint}",
            md.model_name
        ))
    };
    let typed = |ty: ParamType| match ty {
        ParamType::Real => VariableType::Real,
        ParamType::Integer => VariableType::Integer,
        ParamType::Boolean => VariableType::Boolean,
    };
    for k in &c.connectors {
        let v = md.variable(&k.name).ok_or_else(|| missing(&k.name))?;
        let causality = match k.kind {
            ConnectorKind::Input => Causality::Input,
            ConnectorKind::Output => Causality::Output,
        };
        if v.causality != causality || v.ty != typed(k.ty) {
            return Err(ExportError(format!(
                "{what}: `{}` is a {} {}, the export needs a {} {}",
                k.name,
                v.causality.as_str(),
                v.ty,
                causality.as_str(),
                typed(k.ty)
            )));
        }
    }
    for (name, value) in &c.parameters {
        let v = md.variable(name).ok_or_else(|| missing(name))?;
        let ty = match value {
            ParamValue::Real(_) => VariableType::Real,
            ParamValue::Integer(_) => VariableType::Integer,
            ParamValue::Boolean(_) => VariableType::Boolean,
        };
        if v.causality != Causality::Parameter || v.ty != ty {
            return Err(ExportError(format!(
                "{what}: `{name}` is a {} {}, the scenario binds a {ty} parameter",
                v.causality.as_str(),
                v.ty
            )));
        }
        if let ParamValue::Real(x) = value {
            if !x.is_finite() {
                return Err(ExportError(format!(
                    "{}: parameter `{name}` of {} is {x}, not a finite number",
                    c.name, what
                )));
            }
        }
    }
    Ok(())
}

/// Write `system` with its two FMUs into `out`: the `.ssd`, `resources/` and the `.ssp`.
pub fn write(
    system: &System,
    controller_fmu: &Path,
    fleet_fmu: &Path,
    out: &Path,
) -> Result<ExportReport, ExportError> {
    let io = |what: &Path, e: std::io::Error| {
        ExportError(format!("cannot write {}: {e}", what.display()))
    };
    let resources = out.join("resources");
    std::fs::create_dir_all(&resources).map_err(|e| io(&resources, e))?;
    let xml = ssd::write(system);
    let ssd_path = out.join("SystemStructure.ssd");
    std::fs::write(&ssd_path, &xml).map_err(|e| io(&ssd_path, e))?;
    let mut entries: Vec<(&str, Vec<u8>)> = vec![("SystemStructure.ssd", xml.into_bytes())];
    for (source, resource) in [
        (controller_fmu, CONTROLLER_RESOURCE),
        (fleet_fmu, FLEET_RESOURCE),
    ] {
        let bytes = std::fs::read(source)
            .map_err(|e| ExportError(format!("cannot read the FMU {}: {e}", source.display())))?;
        let target = out.join(resource);
        std::fs::write(&target, &bytes).map_err(|e| io(&target, e))?;
        entries.push((resource, bytes));
    }
    let ssp_path = out.join(format!("{}.ssp", system.name));
    let zipped = (|| -> zip::result::ZipResult<()> {
        let mut zip = zip::ZipWriter::new(File::create(&ssp_path)?);
        for (name, bytes) in &entries {
            // FMUs are zip archives already: stored, not compressed again.
            let method = if name.ends_with(".fmu") {
                zip::CompressionMethod::Stored
            } else {
                zip::CompressionMethod::Deflated
            };
            let options = zip::write::SimpleFileOptions::default()
                .compression_method(method)
                .last_modified_time(zip::DateTime::default());
            zip.start_file(*name, options)?;
            zip.write_all(bytes)?;
        }
        zip.finish()?;
        Ok(())
    })();
    zipped.map_err(|e| ExportError(format!("cannot write {}: {e}", ssp_path.display())))?;
    Ok(ExportReport {
        ssd: ssd_path,
        ssp: ssp_path,
        system: system.clone(),
    })
}

/// Export `scenario` with the given FMUs into `out`.
pub fn export(
    scenario: &Scenario,
    controller_fmu: &Path,
    fleet_fmu: &Path,
    out: &Path,
) -> Result<ExportReport, ExportError> {
    check(scenario)?;
    let params = vehicle_params(scenario).map_err(|e| ExportError(e.message))?;
    let read = |path: &Path, what: &str, how: &str| {
        Fmu::read_model_description(path)
            .map(|(md, _)| md)
            .map_err(|e| {
                ExportError(format!(
                    "{what} {}: {e}{}",
                    path.display(),
                    if path.exists() {
                        String::new()
                    } else {
                        format!(" (make it with `{how}`)")
                    }
                ))
            })
    };
    let controller = read(
        controller_fmu,
        "the controller FMU",
        "cargo run --release -p controller_fmu --bin pack",
    )?;
    let fleet = read(
        fleet_fmu,
        "the fleet FMU",
        "cargo run --release -p plant_fmu --bin pack_fleet",
    )?;
    let system = system(scenario, &params, &controller, &fleet)?;
    write(&system, controller_fmu, fleet_fmu, out)
}

/// Run the subcommand; the error is the message for the user.
pub fn execute(args: &ExportArgs) -> anyhow::Result<()> {
    let scenario = Scenario::from_file(&args.scenario)?;
    let controller_fmu = args
        .fmu
        .clone()
        .unwrap_or_else(|| scenario.controller.fmu.clone());
    ensure_default_fmu(&controller_fmu)?;
    let fleet_fmu = args
        .fleet_fmu
        .clone()
        .unwrap_or_else(default_fleet_fmu_path);
    ensure_packed(
        &fleet_fmu,
        &default_fleet_fmu_path(),
        "plant_fmu",
        "pack_fleet",
        "the fleet FMU",
        "--fleet-fmu",
    )?;
    let report = export(&scenario, &controller_fmu, &fleet_fmu, &args.out)?;
    let s = &report.system;
    println!(
        "{}: {} components, {} connections, step {} s, stop {} s",
        s.name,
        s.components.len(),
        s.connections.len(),
        format_real(s.step_size),
        format_real(s.stop_time)
    );
    println!("  {}", report.ssd.display());
    println!("  {}", report.ssp.display());
    if scenario.coupling == Coupling::Sequential {
        eprintln!(
            "harness: note: libcosim couples Jacobi (commands reach the plant one control period later than in the scenario's sequential coupling); `harness run` with [coupling] mode = \"jacobi\" flies the same system"
        );
    }
    Ok(())
}
