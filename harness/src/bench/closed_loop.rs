//! Closed loop: `harness run`'s engine ([`crate::run::setup::run_scenario`]) flying the
//! `fig4_2_parallel_sub` scenario (five submarines, law (4.3), 200 s at the default rates),
//! with the controller FMU and with the controllers linked in (native): the difference is
//! what the FMI boundary costs. And the scaling of the loop with the group size N, observers
//! on (each vehicle observes every other: O(N^2) work per control period).
//!
//! The figure is the loop's wall time as `harness run` reports it (`summary.json`'s
//! `wall_time_s`: the scheduler with plant, autopilots, measurements, controllers, metrics
//! and the 20 Hz `timeseries.csv`), and separately the whole run (loading the FMU,
//! instantiating, and drawing the plots at the end).

use anyhow::{anyhow, Context as _};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::run::setup::{run_scenario, RunOptions};
use crate::scenario::{Backend, InitialCondition, ParamValue, Scenario};

use super::stats::{fit_power_law, seconds_since, significant, Spread};
use super::table::Table;
use super::Sizes;

/// The closed-loop case: five submarines flying law (4.3).
pub const SCENARIO: &str = "models/scenarios/fig4_2_parallel_sub.toml";

/// The group sizes of the scaling series.
pub const GROUP_SIZES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// The group sizes of the particle scaling series.
pub const PARTICLE_GROUP_SIZES: [usize; 5] = [5, 16, 64, 256, 1024];

/// The scenario at `path`, or a message that says where to run from.
pub fn load_scenario(path: &Path) -> anyhow::Result<Scenario> {
    if !path.is_file() {
        return Err(anyhow!(
            "{} is missing: run the bench from the project root, or pass --scenario",
            path.display()
        ));
    }
    Ok(Scenario::from_file(path)?)
}

/// (loop seconds, whole-run seconds) of one run of `scenario` with `backend`.
fn fly(scenario: &Scenario, backend: Backend, fmu: &Path) -> anyhow::Result<(f64, f64)> {
    let dir = tempfile::tempdir().context("temporary directory")?;
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        backend: Some(backend),
        fmu: Some(fmu.to_path_buf()),
        progress: false,
        build_missing_fmu: false,
    };
    let start = Instant::now();
    let report = run_scenario(scenario, &options).map_err(|e| {
        anyhow!(
            "{} ({} vehicles, {backend:?}): {e}",
            scenario.name,
            scenario.vehicles()
        )
    })?;
    let whole = seconds_since(start);
    Ok((report.summary.wall_time_s, whole))
}

/// Wall seconds of `harness run` as a process (this executable), timed from outside: start,
/// load the scenario, build and instantiate, fly, write timeseries.csv, summary.json and the
/// plots with the default logging, exit. The scenario is `source` (its text) with `duration`.
fn fly_process(source: &Path, duration: f64, backend: Backend, fmu: &Path) -> anyhow::Result<f64> {
    fly_process_doc(source, scenario_doc(source, duration)?, backend, fmu)
}

/// The scenario file `source` as a TOML table, its duration set to `duration`.
fn scenario_doc(source: &Path, duration: f64) -> anyhow::Result<toml::Table> {
    let text = std::fs::read_to_string(source).with_context(|| source.display().to_string())?;
    let mut doc: toml::Table =
        toml::from_str(&text).with_context(|| source.display().to_string())?;
    doc.insert("duration".into(), toml::Value::Float(duration));
    Ok(doc)
}

/// `repeat` timed runs of `run` per backend, FMU and native alternating after one warm-up
/// of each (so that a change of the machine's speed hits both alike): the FMU's seconds,
/// then the native ones.
fn alternating(
    repeat: usize,
    mut run: impl FnMut(Backend) -> anyhow::Result<f64>,
) -> anyhow::Result<[Vec<f64>; 2]> {
    let mut seconds = [Vec::new(), Vec::new()];
    for round in 0..=repeat.max(1) {
        for (i, backend) in [Backend::Fmu, Backend::Native].into_iter().enumerate() {
            let s = run(backend)?;
            if round > 0 {
                seconds[i].push(s);
            }
        }
    }
    Ok(seconds)
}

/// [`fly_process`] on the scaling section's group of `n` ([`group_of`] of `base`, the
/// scenario of `source`), written out as a scenario file: its explicit starts on the 3 m
/// grid, the observer on.
fn fly_group_process(
    source: &Path,
    base: &Scenario,
    n: usize,
    duration: f64,
    backend: Backend,
    fmu: &Path,
) -> anyhow::Result<f64> {
    let group = group_of(base, n, duration);
    let mut doc = scenario_doc(source, duration)?;
    let initial = group
        .initial
        .iter()
        .map(|c| {
            let mut t = toml::Table::new();
            t.insert("x".into(), toml::Value::Float(c.x));
            t.insert("y".into(), toml::Value::Float(c.y));
            t.insert("course".into(), toml::Value::Float(c.course));
            t.insert("turn_rate".into(), toml::Value::Float(c.turn_rate));
            if let Some(depth) = c.depth {
                t.insert("depth".into(), toml::Value::Float(depth));
            }
            if let Some(speed) = c.speed {
                t.insert("speed".into(), toml::Value::Float(speed));
            }
            toml::Value::Table(t)
        })
        .collect();
    let mut vehicles = toml::Table::new();
    vehicles.insert("count".into(), toml::Value::Integer(n as i64));
    vehicles.insert("initial".into(), toml::Value::Array(initial));
    doc.insert("vehicles".into(), toml::Value::Table(vehicles));
    let parameters = doc
        .get_mut("controller")
        .and_then(toml::Value::as_table_mut)
        .and_then(|c| c.get_mut("parameters"))
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| anyhow!("{}: no [controller.parameters]", source.display()))?;
    parameters.insert("use_observer".into(), toml::Value::Boolean(true));
    parameters.insert("observer_integrator".into(), toml::Value::Integer(2));
    fly_process_doc(source, doc, backend, fmu)
}

/// [`fly_process`] of the scenario `doc` (read from `source`, whose directory its relative
/// paths start from).
fn fly_process_doc(
    source: &Path,
    mut doc: toml::Table,
    backend: Backend,
    fmu: &Path,
) -> anyhow::Result<f64> {
    let dir = tempfile::tempdir().context("temporary directory")?;
    // Paths in a scenario are relative to its file: keep the vehicle file the source names.
    let origin = std::path::absolute(source).unwrap_or_else(|_| source.to_path_buf());
    for (_, value) in doc.iter_mut() {
        let Some(table) = value.as_table_mut() else {
            continue;
        };
        let Some(vehicle) = table.get("vehicle").and_then(toml::Value::as_str) else {
            continue;
        };
        let resolved = crate::scenario::relative_to(&origin, vehicle);
        table.insert(
            "vehicle".into(),
            toml::Value::String(resolved.to_string_lossy().into_owned()),
        );
    }
    let scenario = dir.path().join("scenario.toml");
    std::fs::write(&scenario, doc.to_string()).with_context(|| scenario.display().to_string())?;
    let exe = std::env::current_exe().context("this executable")?;
    let start = Instant::now();
    let out = Command::new(&exe)
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(dir.path().join("out"))
        .arg("--quiet")
        .arg("--controller")
        .arg(match backend {
            Backend::Fmu => "fmu",
            Backend::Native => "native",
        })
        .arg("--fmu")
        .arg(fmu)
        .output()
        .with_context(|| exe.display().to_string())?;
    let seconds = seconds_since(start);
    if !out.status.success() {
        return Err(anyhow!(
            "`harness run {}` failed ({}): {}",
            source.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(seconds)
}

/// Loop and whole-run seconds of one backend's runs.
struct Timings {
    loops: Vec<f64>,
    whole: Vec<f64>,
}

/// `repeat` runs with the FMU and `repeat` natively, alternating (after one warm-up run of
/// each), so that a change of the machine's load hits both alike.
#[expect(clippy::expect_used, reason = "measure with an FMU times it")]
fn measure_both(
    scenario: &Scenario,
    fmu: &Path,
    repeat: usize,
) -> anyhow::Result<(Timings, Timings)> {
    measure(scenario, Some(fmu), repeat).map(|(f, n)| (f.expect("with an FMU"), n))
}

/// [`measure_both`], or the native runs only without an FMU.
fn measure(
    scenario: &Scenario,
    fmu: Option<&Path>,
    repeat: usize,
) -> anyhow::Result<(Option<Timings>, Timings)> {
    let mut fmu_runs = Timings {
        loops: Vec::new(),
        whole: Vec::new(),
    };
    let mut native_runs = Timings {
        loops: Vec::new(),
        whole: Vec::new(),
    };
    let backends: &[Backend] = if fmu.is_some() {
        &[Backend::Fmu, Backend::Native]
    } else {
        &[Backend::Native]
    };
    // The native runs do not open the FMU; any path will do for them.
    let path = fmu.unwrap_or(Path::new(""));
    for &backend in backends {
        fly(scenario, backend, path)?;
    }
    for _ in 0..repeat.max(1) {
        for &backend in backends {
            let runs = match backend {
                Backend::Fmu => &mut fmu_runs,
                Backend::Native => &mut native_runs,
            };
            let (l, w) = fly(scenario, backend, path)?;
            runs.loops.push(l);
            runs.whole.push(w);
        }
    }
    Ok((fmu.is_some().then_some(fmu_runs), native_runs))
}

/// The five-submarine section. `source` is the scenario's file (the process runs read it).
pub fn section(base: &Scenario, source: &Path, fmu: &Path, sizes: &Sizes) -> anyhow::Result<Table> {
    let mut scenario = base.clone();
    scenario.duration = sizes.closed_loop_duration;
    let mut table = Table::new(
        "Closed loop: five submarines (fig4_2_parallel_sub), default rates",
        &[
            "controllers",
            "simulated s",
            "loop wall s",
            "x real time",
            "whole run s",
            "process s",
            "process x real time",
        ],
    );
    let mut medians = Vec::new();
    let (fmu_runs, native_runs) = measure_both(&scenario, fmu, sizes.repeat)?;
    // The process runs, alternating too.
    let process = alternating(sizes.repeat, |backend| {
        fly_process(source, scenario.duration, backend, fmu)
    })?;
    for ((runs, label), process) in [(fmu_runs, "FMU"), (native_runs, "native")]
        .into_iter()
        .zip(&process)
    {
        let (loop_s, whole) = (Spread::of(&runs.loops), Spread::of(&runs.whole));
        let process = Spread::of(process);
        medians.push(loop_s.median);
        table.row(vec![
            label.to_owned(),
            significant(scenario.duration),
            loop_s.show(""),
            loop_s.reciprocal(scenario.duration).show(""),
            whole.show(""),
            process.show(""),
            process.reciprocal(scenario.duration).show(""),
        ]);
    }
    let r = &scenario.rates;
    table.note(format!(
        "rates: physics {} Hz, autopilot {} Hz, control {} Hz, motion capture {} Hz, log {} Hz; FMU {}",
        r.physics_hz,
        r.autopilot_hz,
        r.control_hz,
        r.mocap_hz,
        r.log_hz,
        super::shown(fmu)
    ));
    table.note(format!(
        "the FMI boundary costs {:.0} % of the native loop time (FMU / native = {:.2}); target: at least 2000x real time",
        100.0 * (medians[0] / medians[1] - 1.0),
        medians[0] / medians[1]
    ));
    table.note("runs alternate between FMU and native; loop: the scheduler as `harness run` times it, timeseries.csv included; whole run: also loading and instantiating the FMU and drawing the plots; process: `harness run SCENARIO --quiet` started as a process and timed from outside, default logging (timeseries.csv, summary.json, every plot)");
    Ok(table)
}

/// `base` with `n` vehicles on a 3 m grid, courses spread over the circle, observers on.
pub fn group_of(base: &Scenario, n: usize, duration: f64) -> Scenario {
    group_with(base, n, duration, true)
}

/// [`group_of`] with the observer (3.9) on or off.
pub fn group_with(base: &Scenario, n: usize, duration: f64, observer: bool) -> Scenario {
    let mut s = base.clone();
    s.name = format!("{}_n{n}", base.name);
    s.duration = duration;
    let side = (n as f64).sqrt().ceil() as usize;
    let spacing = 3.0;
    let offset = 0.5 * spacing * (side - 1) as f64;
    s.initial = (0..n)
        .map(|k| InitialCondition {
            x: (k % side) as f64 * spacing - offset,
            y: (k / side) as f64 * spacing - offset,
            // The golden-ratio sequence spreads the courses evenly without a pattern.
            course: (k as f64 * 0.618_033_988_75).fract() * std::f64::consts::TAU
                - std::f64::consts::PI,
            turn_rate: 0.0,
            depth: Some(1.0),
            speed: Some(1.0),
        })
        .collect();
    let mut assignments = base.controller.parameters[0].clone();
    assignments.push(("use_observer".into(), ParamValue::Boolean(observer)));
    assignments.push(("observer_integrator".into(), ParamValue::Integer(2)));
    s.controller.parameters = vec![assignments; n];
    s
}

/// The controller FMU for groups of up to `max_vehicles` at `out`: used as it is when it is
/// newer than `reference` (the default FMU), else packed by
/// `$CARGO run --release -p controller_fmu --bin pack -- --out OUT --max-vehicles N` from the
/// project root.
pub fn large_fmu(reference: &Path, out: &Path, max_vehicles: usize) -> anyhow::Result<PathBuf> {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if let (Some(ours), Some(theirs)) = (modified(out), modified(reference)) {
        if ours >= theirs {
            return Ok(out.to_path_buf());
        }
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let how = format!(
        "cargo run --release -p controller_fmu --bin pack -- --out {} --max-vehicles {max_vehicles}",
        out.display()
    );
    eprintln!("harness bench: packing the FMU for {max_vehicles} vehicles: {how}");
    let status = Command::new(&cargo)
        .current_dir(crate::scenario::project_root())
        .args([
            "run",
            "--release",
            "--quiet",
            "-p",
            "controller_fmu",
            "--bin",
            "pack",
            "--",
        ])
        .arg("--out")
        .arg(out)
        .arg("--max-vehicles")
        .arg(max_vehicles.to_string())
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| {
            anyhow!("cannot run `{how}` ({e}); run it from the project root, or pass --fmu-64")
        })?;
    if !status.success() || !out.is_file() {
        return Err(anyhow!(
            "`{how}` failed ({status}); run it from the project root, or pass --fmu-64"
        ));
    }
    Ok(out.to_path_buf())
}

/// The number of neighbour slots of the controller FMU at `path`.
pub fn slots_of(path: &Path) -> anyhow::Result<usize> {
    let (md, _) = crate::fmu::Fmu::read_model_description(path)?;
    Ok(super::fmu_step::neighbour_slots(&md))
}

/// The scaling section: `sizes.group_sizes` vehicles, FMU `large_fmu` (enough slots for the
/// largest group) and native.
pub fn scaling_section(
    base: &Scenario,
    source: &Path,
    large_fmu: &Path,
    sizes: &Sizes,
) -> anyhow::Result<Table> {
    let duration = sizes.scaling_duration;
    let mut table = scaling_series(
        "Scaling: wall time per simulated second against the group size N",
        sizes.group_sizes,
        large_fmu,
        false,
        sizes.repeat,
        |n| (group_of(base, n, duration), duration),
    )?;
    table.note(format!(
        "{duration} s simulated per run at the default rates, FMU and native runs alternating; fig4_2_parallel_sub's parameters with the observer (3.9) on (exact discretisation); vehicles on a 3 m grid; FMU {} for every N; target: N = 64 at least 50x real time",
        super::shown(large_fmu)
    ));
    // The target is timed from outside: the largest group as a `harness run` process too.
    if let Some(&n) = sizes.group_sizes.iter().max() {
        let process = alternating(sizes.repeat, |backend| {
            fly_group_process(source, base, n, duration, backend, large_fmu)
        })?;
        let [fmu_s, native_s] = process.map(|p| Spread::of(&p));
        table.note(format!(
            "N = {n} as a process (`harness run` of that group written as a scenario file, timed from outside: loading, {n} instances, the loop, timeseries.csv, summary.json and the plots), {duration} s simulated: FMU {} s, {}x real time; native {} s, {}x",
            fmu_s.show(""),
            fmu_s.reciprocal(duration).show(""),
            native_s.show(""),
            native_s.reciprocal(duration).show(""),
        ));
    }
    Ok(table)
}

/// The largest group the controller FMU can be packed for (`pack --max-vehicles`).
pub const MAX_FMU_GROUP: usize = 1000;

/// The particle scenario of the particle scaling table.
pub const PARTICLE_SCENARIO: &str = "models/scenarios/fig2_2_parallel_particle.toml";

/// Simulated seconds per run of the particle series at group size `n`: `longest` up to
/// N = 64, then less in proportion, so that each run takes about as long (at least 1 s).
pub fn particle_duration(longest: f64, n: usize) -> f64 {
    (longest * 64.0 / n.max(64) as f64).max(longest.min(1.0))
}

/// The particle scaling section: `sizes.particle_sizes` second-order particles (2.5) with the
/// parallel law (2.6) and the full state (no observer), FMU `large_fmu` (for the groups it
/// holds: the FMU is packed for at most [`MAX_FMU_GROUP`]) and native.
pub fn particle_section(base: &Scenario, large_fmu: &Path, sizes: &Sizes) -> anyhow::Result<Table> {
    let longest = sizes.particle_duration;
    let mut table = scaling_series(
        "Scaling, particle plant: wall time per simulated second against the group size N",
        sizes.particle_sizes,
        large_fmu,
        true,
        sizes.repeat,
        |n| {
            let duration = particle_duration(longest, n);
            (group_with(base, n, duration, false), duration)
        },
    )?;
    table.note(format!(
        "fig2_2_parallel_particle's law and rates (physics 200 Hz, control and log 20 Hz), observer off: every vehicle steers by the courses of all the others, O(N^2) per control period; {longest} s simulated per run up to N = 64, then 64 / N as much (at least 1 s); vehicles on a 3 m grid; FMU {} for every N; default logging (timeseries.csv) and the plots",
        super::shown(large_fmu)
    ));
    Ok(table)
}

/// Runs at each group size of `groups` (the scenario and its duration from `scenario_for`),
/// FMU and native alternating, as a table of wall time per simulated second with the fitted
/// growth exponents.
fn scaling_series(
    title: &str,
    groups: &[usize],
    large_fmu: &Path,
    native_beyond_fmu: bool,
    repeat: usize,
    scenario_for: impl Fn(usize) -> (Scenario, f64),
) -> anyhow::Result<Table> {
    let largest = groups.iter().copied().max().unwrap_or(1);
    let slots = slots_of(large_fmu)?;
    if slots + 1 < largest && !native_beyond_fmu {
        return Err(anyhow!(
            "{} serves groups of up to {} vehicles, the scaling needs {largest} (pack it with --max-vehicles {largest})",
            large_fmu.display(),
            slots + 1
        ));
    }
    let mut table = Table::new(
        title,
        &[
            "N",
            "simulated s",
            "FMU ms per simulated s",
            "FMU x real time",
            "native ms per simulated s",
            "native x real time",
        ],
    );
    let mut fmu_points = Vec::new();
    let mut native_points = Vec::new();
    for &n in groups {
        let (scenario, duration) = scenario_for(n);
        let fmu = (n <= slots + 1).then_some(large_fmu);
        let (fmu_runs, native_runs) = measure(&scenario, fmu, repeat)?;
        let native_loop = Spread::of(&native_runs.loops);
        let per_s = |s: Spread| s.scaled(1e3 / duration);
        native_points.push((n as f64, native_loop.median / duration));
        let (fmu_ms, fmu_rate) = match fmu_runs {
            Some(runs) => {
                let fmu_loop = Spread::of(&runs.loops);
                fmu_points.push((n as f64, fmu_loop.median / duration));
                (
                    per_s(fmu_loop).show(""),
                    fmu_loop.reciprocal(duration).show(""),
                )
            }
            None => (
                format!("n/a (the FMU holds {} at most)", slots + 1),
                "n/a".to_owned(),
            ),
        };
        table.row(vec![
            n.to_string(),
            significant(duration),
            fmu_ms,
            fmu_rate,
            per_s(native_loop).show(""),
            native_loop.reciprocal(duration).show(""),
        ]);
    }
    let exponent = |points: &[(f64, f64)], from: f64| {
        let tail: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0 >= from).collect();
        fit_power_law(&tail).map_or("n/a".to_owned(), |(p, _)| format!("{p:.2}"))
    };
    let from = groups
        .get(groups.len().saturating_sub(4))
        .copied()
        .unwrap_or(1) as f64;
    table.note(format!(
        "fitted growth, wall time ~ N^p (least squares on log-log, all N): FMU p = {}, native p = {}; from N = {from} on: FMU p = {}, native p = {}",
        exponent(&fmu_points, 0.0),
        exponent(&native_points, 0.0),
        exponent(&fmu_points, from),
        exponent(&native_points, from),
    ));
    Ok(table)
}
