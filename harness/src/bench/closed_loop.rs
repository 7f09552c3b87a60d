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

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::run::setup::{run_scenario, RunOptions};
use crate::scenario::{Backend, InitialCondition, ParamValue, Scenario};

use super::stats::{fit_power_law, seconds_since, significant, Spread};
use super::table::Table;
use super::Sizes;

/// The closed-loop case of the issue.
pub const SCENARIO: &str = "models/scenarios/fig4_2_parallel_sub.toml";

/// The group sizes of the scaling series.
pub const GROUP_SIZES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// The scenario at `path`, or a message that says where to run from.
pub fn load_scenario(path: &Path) -> Result<Scenario, String> {
    if !path.is_file() {
        return Err(format!(
            "{} is missing: run the bench from the project root, or pass --scenario",
            path.display()
        ));
    }
    Scenario::from_file(path).map_err(|e| e.to_string())
}

/// (loop seconds, whole-run seconds) of one run of `scenario` with `backend`.
fn fly(scenario: &Scenario, backend: Backend, fmu: &Path) -> Result<(f64, f64), String> {
    let dir = tempfile::tempdir().map_err(|e| format!("temporary directory: {e}"))?;
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        backend: Some(backend),
        fmu: Some(fmu.to_path_buf()),
        progress: false,
        build_missing_fmu: false,
    };
    let start = Instant::now();
    let report = run_scenario(scenario, &options).map_err(|e| {
        format!(
            "{} ({} vehicles, {backend:?}): {e}",
            scenario.name,
            scenario.vehicles()
        )
    })?;
    let whole = seconds_since(start);
    Ok((report.summary.wall_time_s, whole))
}

/// Loop and whole-run seconds of one backend's runs.
struct Timings {
    loops: Vec<f64>,
    whole: Vec<f64>,
}

/// `repeat` runs with the FMU and `repeat` natively, alternating (after one warm-up run of
/// each), so that a change of the machine's load hits both alike.
fn measure_both(
    scenario: &Scenario,
    fmu: &Path,
    repeat: usize,
) -> Result<(Timings, Timings), String> {
    let mut fmu_runs = Timings {
        loops: Vec::new(),
        whole: Vec::new(),
    };
    let mut native_runs = Timings {
        loops: Vec::new(),
        whole: Vec::new(),
    };
    fly(scenario, Backend::Fmu, fmu)?;
    fly(scenario, Backend::Native, fmu)?;
    for _ in 0..repeat.max(1) {
        for (backend, runs) in [
            (Backend::Fmu, &mut fmu_runs),
            (Backend::Native, &mut native_runs),
        ] {
            let (l, w) = fly(scenario, backend, fmu)?;
            runs.loops.push(l);
            runs.whole.push(w);
        }
    }
    Ok((fmu_runs, native_runs))
}

/// The five-submarine section.
pub fn section(base: &Scenario, fmu: &Path, sizes: &Sizes) -> Result<Table, String> {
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
        ],
    );
    let mut medians = Vec::new();
    let (fmu_runs, native_runs) = measure_both(&scenario, fmu, sizes.repeat)?;
    for (runs, label) in [(fmu_runs, "FMU"), (native_runs, "native")] {
        let (loop_s, whole) = (Spread::of(&runs.loops), Spread::of(&runs.whole));
        medians.push(loop_s.median);
        table.row(vec![
            label.to_owned(),
            significant(scenario.duration),
            loop_s.show(""),
            loop_s.reciprocal(scenario.duration).show(""),
            whole.show(""),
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
        fmu.display()
    ));
    table.note(format!(
        "the FMI boundary costs {:.0} % of the native loop time (FMU / native = {:.2}); target: at least 2000x real time",
        100.0 * (medians[0] / medians[1] - 1.0),
        medians[0] / medians[1]
    ));
    table.note("runs alternate between FMU and native; loop: the scheduler as `harness run` times it, timeseries.csv included; whole run: also loading and instantiating the FMU and drawing the plots");
    Ok(table)
}

/// `base` with `n` vehicles on a 3 m grid, courses spread over the circle, observers on.
pub fn group_of(base: &Scenario, n: usize, duration: f64) -> Scenario {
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
    assignments.push(("use_observer".into(), ParamValue::Boolean(true)));
    assignments.push(("observer_integrator".into(), ParamValue::Integer(2)));
    s.controller.parameters = vec![assignments; n];
    s
}

/// The controller FMU for groups of up to `max_vehicles` at `out`: used as it is when it is
/// newer than `reference` (the default FMU), else packed by
/// `$CARGO run --release -p controller_fmu --bin pack -- --out OUT --max-vehicles N` from the
/// project root.
pub fn large_fmu(reference: &Path, out: &Path, max_vehicles: usize) -> Result<PathBuf, String> {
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
            format!("cannot run `{how}` ({e}); run it from the project root, or pass --fmu-64")
        })?;
    if !status.success() || !out.is_file() {
        return Err(format!(
            "`{how}` failed ({status}); run it from the project root, or pass --fmu-64"
        ));
    }
    Ok(out.to_path_buf())
}

/// The number of neighbour slots of the controller FMU at `path`.
pub fn slots_of(path: &Path) -> Result<usize, String> {
    let (md, _) = crate::fmu::Fmu::read_model_description(path).map_err(|e| e.to_string())?;
    Ok(super::fmu_step::neighbour_slots(&md))
}

/// The scaling section: `sizes.group_sizes` vehicles, FMU `large_fmu` (enough slots for the
/// largest group) and native.
pub fn scaling_section(base: &Scenario, large_fmu: &Path, sizes: &Sizes) -> Result<Table, String> {
    let duration = sizes.scaling_duration;
    let largest = sizes.group_sizes.iter().copied().max().unwrap_or(1);
    let slots = slots_of(large_fmu)?;
    if slots + 1 < largest {
        return Err(format!(
            "{} serves groups of up to {} vehicles, the scaling needs {largest} (pack it with --max-vehicles {largest})",
            large_fmu.display(),
            slots + 1
        ));
    }
    let mut table = Table::new(
        "Scaling: wall time per simulated second against the group size N",
        &[
            "N",
            "FMU ms per simulated s",
            "FMU x real time",
            "native ms per simulated s",
            "native x real time",
        ],
    );
    let mut fmu_points = Vec::new();
    let mut native_points = Vec::new();
    for &n in sizes.group_sizes {
        let scenario = group_of(base, n, duration);
        let (fmu_runs, native_runs) = measure_both(&scenario, large_fmu, sizes.repeat)?;
        let (fmu_loop, native_loop) = (Spread::of(&fmu_runs.loops), Spread::of(&native_runs.loops));
        let per_s = |s: Spread| s.scaled(1e3 / duration);
        fmu_points.push((n as f64, fmu_loop.median / duration));
        native_points.push((n as f64, native_loop.median / duration));
        table.row(vec![
            n.to_string(),
            per_s(fmu_loop).show(""),
            fmu_loop.reciprocal(duration).show(""),
            per_s(native_loop).show(""),
            native_loop.reciprocal(duration).show(""),
        ]);
    }
    let exponent = |points: &[(f64, f64)], from: f64| {
        let tail: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0 >= from).collect();
        fit_power_law(&tail).map_or("n/a".to_owned(), |(p, _)| format!("{p:.2}"))
    };
    table.note(format!(
        "fitted growth, wall time ~ N^p (least squares on log-log, all N): FMU p = {}, native p = {}; from N = 8 on: FMU p = {}, native p = {}",
        exponent(&fmu_points, 0.0),
        exponent(&native_points, 0.0),
        exponent(&fmu_points, 8.0),
        exponent(&native_points, 8.0),
    ));
    table.note(format!(
        "{duration} s simulated per run at the default rates, FMU and native runs alternating; fig4_2_parallel_sub's parameters with the observer (3.9) on (exact discretisation); vehicles on a 3 m grid; FMU {} for every N; target: N = 64 at least 50x real time",
        large_fmu.display()
    ));
    Ok(table)
}
