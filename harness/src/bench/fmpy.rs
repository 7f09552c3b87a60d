//! Master against fmpy: `harness simulate` ([`crate::simulate::simulate`], the function
//! behind the subcommand) against fmpy's `simulate_fmu` on the same FMU and the same input
//! table, timed in the same run, on the controller FMU and on the Feedthrough test FMU.
//! Both results are written as CSV (the harness's writer, fmpy's `write_csv`) and must be
//! the same bytes, or the bench fails.
//!
//! Timed on both sides: opening the FMU (unzip, model description, dlopen), instantiating
//! and the whole co-simulation loop with input interpolation and recording. Not timed:
//! reading the input CSV, writing the result, starting Python and importing fmpy. And
//! `harness simulate` as a process, timed from outside from start to exit (reading the input
//! CSV and writing the result CSV included), against the same fmpy figure; its CSV file is
//! compared with fmpy's too.

use anyhow::{anyhow, Context as _};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::fmu::Fmu;
use crate::simulate::{python_repr, read_signals, simulate, SimulationOptions, SimulationResult};

use super::stats::{samples, seconds_since, Spread};
use super::table::Table;
use super::Sizes;

/// The script run by the venv's Python.
const SCRIPT: &str = include_str!("fmpy_simulate.py");

/// Environment variable naming the Python that has fmpy.
pub const PYTHON_ENV: &str = "FMPY_PYTHON";

/// One FMU and its input table.
struct Case {
    label: &'static str,
    fmu: PathBuf,
    output_interval: f64,
    /// The table as CSV text, one row every `row_every` steps.
    input_csv: String,
    /// (name, value as text for the harness, value as JSON for fmpy).
    start_values: Vec<(&'static str, &'static str, serde_json::Value)>,
}

/// Columns of the Feedthrough FMU's input: a smooth continuous signal, and discrete Real,
/// Integer and Boolean signals that change every 100 rows (each change an input event, on
/// the output grid: 100 events in 10^5 steps).
fn feedthrough_input(steps: usize, h: f64, row_every: usize) -> String {
    let mut out = String::from(
        "\"time\",\"Float64_continuous_input\",\"Float64_discrete_input\",\"Int32_input\",\"Boolean_input\"\n",
    );
    for i in 0..=steps / row_every {
        let t = (i * row_every) as f64 * h;
        out.push_str(&format!(
            "{},{},{},{},{}\n",
            python_repr(t),
            python_repr(10.0 * (0.05 * t).sin()),
            python_repr((i / 100 % 7) as f64 * 0.5),
            i / 100 % 5,
            u8::from(i / 100 % 3 == 0)
        ));
    }
    out
}

/// The controller's input for a group of five: its own pose along x, four neighbours 3 m
/// away that weave; neighbour 4 is lost by the motion capture for a stretch in the middle.
/// The FMU's other `slots` are given too, invalid, as the closed loop sets them.
fn controller_input(steps: usize, h: f64, row_every: usize, slots: usize) -> String {
    let neighbours = 4;
    let mut header = vec!["x", "y", "course", "speed", "turn_rate", "depth"]
        .into_iter()
        .map(str::to_owned)
        .collect::<Vec<_>>();
    for j in 1..=slots {
        for field in ["x", "y", "course", "valid"] {
            header.push(format!("nbr[{j}].{field}"));
        }
    }
    let quoted: Vec<String> = std::iter::once("time".to_owned())
        .chain(header)
        .map(|n| format!("\"{n}\""))
        .collect();
    let mut out = quoted.join(",") + "\n";
    let rows = steps / row_every;
    for i in 0..=rows {
        let t = (i * row_every) as f64 * h;
        let speed = 1.3;
        let mut cells = vec![
            python_repr(t),
            python_repr(speed * t),
            python_repr(0.2 * (0.03 * t).sin()),
            python_repr(0.006 * (0.03 * t).cos()),
            python_repr(speed),
            python_repr(0.0),
            python_repr(1.0),
        ];
        for j in 0..neighbours {
            let bearing = j as f64 * 1.3;
            let weave = 0.2 * t + j as f64;
            cells.push(python_repr(speed * t + 3.0 * bearing.cos()));
            cells.push(python_repr(3.0 * bearing.sin() + 0.5 * weave.sin()));
            cells.push(python_repr(0.1 * weave.cos()));
            let lost = j == 3 && (rows / 3..rows / 2).contains(&i);
            cells.push(if lost { "0" } else { "1" }.to_owned());
        }
        for _ in neighbours..slots {
            cells.extend(["0.0", "0.0", "0.0", "0"].map(str::to_owned));
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The Python to run fmpy with: `explicit`, else `$FMPY_PYTHON`, else `.venv/bin/python`
/// of the current directory or one of its parents, else of the workspace this was built in.
pub fn find_python(explicit: Option<&Path>) -> Option<PathBuf> {
    if let Some(p) = explicit {
        return Some(p.to_path_buf());
    }
    if let Some(p) = std::env::var_os(PYTHON_ENV).filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let venv = |dir: &Path| Some(dir.join(".venv/bin/python")).filter(|p| p.is_file());
    let cwd = std::env::current_dir().ok();
    let from_cwd = cwd.as_deref().and_then(|d| d.ancestors().find_map(venv));
    from_cwd.or_else(|| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .and_then(venv)
    })
}

/// fmpy's version when `python` can import it; otherwise why not.
fn fmpy_version(python: &Path) -> anyhow::Result<String> {
    let out = Command::new(python)
        .args(["-c", "import fmpy, numpy; print(fmpy.__version__)"])
        .output()
        .map_err(|e| anyhow!("{} cannot be run: {e}", python.display()))?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).trim().to_owned())
    } else {
        let stderr = String::from_utf8_lossy(&out.stderr);
        Err(anyhow!(
            "{} cannot import fmpy: {}",
            python.display(),
            stderr.lines().last().unwrap_or("").trim()
        ))
    }
}

/// The first line where two CSV texts differ, for the failure message.
fn first_difference(a: &str, b: &str) -> String {
    for (i, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        if x != y {
            return format!("line {}:\n  harness: {x}\n  fmpy:    {y}", i + 1);
        }
    }
    format!(
        "{} lines from the harness, {} from fmpy",
        a.lines().count(),
        b.lines().count()
    )
}

/// Time fmpy on `case`; returns its seconds and writes its CSV to `out`.
fn run_fmpy(
    python: &Path,
    script: &Path,
    case: &Case,
    input: &Path,
    out: &Path,
    stop_time: f64,
    repeat: usize,
) -> anyhow::Result<Vec<f64>> {
    let start_values: serde_json::Map<String, serde_json::Value> = case
        .start_values
        .iter()
        .map(|(name, _, json)| ((*name).to_owned(), json.clone()))
        .collect();
    let args = serde_json::json!({
        "fmu": case.fmu,
        "input": input,
        "output": out,
        "stop_time": stop_time,
        "output_interval": case.output_interval,
        "start_values": start_values,
        "repeat": repeat.max(1),
    });
    let result = Command::new(python)
        .arg(script)
        .arg(args.to_string())
        .output()
        .map_err(|e| anyhow!("{} cannot be run: {e}", python.display()))?;
    if !result.status.success() {
        return Err(anyhow!(
            "fmpy's simulate_fmu failed on {} ({}):\n{}",
            case.fmu.display(),
            result.status,
            String::from_utf8_lossy(&result.stderr)
        ));
    }
    let stdout = String::from_utf8_lossy(&result.stdout);
    let reply: serde_json::Value = stdout
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| anyhow!("the fmpy script printed no result: {stdout:?}"))?;
    reply["seconds"]
        .as_array()
        .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
        .filter(|v: &Vec<f64>| !v.is_empty())
        .ok_or_else(|| anyhow!("the fmpy script's result has no times: {reply}"))
}

/// Time the harness on `case`; returns its seconds and the last result.
#[expect(clippy::expect_used, reason = "samples runs the closure at least once")]
fn run_harness(
    case: &Case,
    input: &Path,
    stop_time: f64,
    repeat: usize,
) -> anyhow::Result<(Vec<f64>, SimulationResult)> {
    let options = SimulationOptions {
        start_time: Some(0.0),
        stop_time: Some(stop_time),
        output_interval: Some(case.output_interval),
        start_values: case
            .start_values
            .iter()
            .map(|(n, v, _)| ((*n).to_owned(), (*v).to_owned()))
            .collect(),
        input: Some(read_signals(input)?),
        ..SimulationOptions::default()
    };
    let mut last = None;
    let seconds = samples(repeat, || {
        let start = Instant::now();
        let fmu = Fmu::open(&case.fmu)?;
        let result = simulate(&fmu, &options)
            .map_err(|e| anyhow!("harness simulate {}: {e}", case.fmu.display()))?;
        let elapsed = seconds_since(start);
        last = Some(result);
        Ok::<f64, anyhow::Error>(elapsed)
    })?;
    Ok((seconds, last.expect("at least one run")))
}

/// Time `harness simulate` as a process (this executable) on `case`, from outside: start,
/// read the input CSV, simulate, write the result CSV to `out`, exit. One warm-up run, then
/// `repeat` timed ones.
fn run_harness_process(
    case: &Case,
    input: &Path,
    out: &Path,
    stop_time: f64,
    repeat: usize,
) -> anyhow::Result<Vec<f64>> {
    let exe = std::env::current_exe().context("this executable")?;
    let mut command = Command::new(&exe);
    command
        .arg("simulate")
        .arg(&case.fmu)
        .arg("--input-file")
        .arg(input)
        .arg("--output-file")
        .arg(out)
        .args(["--start-time", "0", "--stop-time"])
        .arg(python_repr(stop_time))
        .arg("--output-interval")
        .arg(python_repr(case.output_interval));
    for (name, value, _) in &case.start_values {
        command.arg("--start-value").arg(format!("{name}={value}"));
    }
    let mut once = || {
        let start = Instant::now();
        let result = command
            .output()
            .with_context(|| exe.display().to_string())?;
        let seconds = seconds_since(start);
        if !result.status.success() {
            return Err(anyhow!(
                "`harness simulate {}` failed ({}): {}",
                case.fmu.display(),
                result.status,
                String::from_utf8_lossy(&result.stderr)
            ));
        }
        Ok(seconds)
    };
    once()?;
    (0..repeat.max(1)).map(|_| once()).collect()
}

/// The master-against-fmpy section. `None` for the Python: skipped with the reason.
pub fn section(
    controller: &Path,
    feedthrough: &Path,
    python: Option<&Path>,
    sizes: &Sizes,
) -> anyhow::Result<Table> {
    let steps = sizes.simulate_steps;
    let mut table = Table::new(
        "Master against fmpy: harness simulate vs fmpy simulate_fmu",
        &[
            "FMU",
            "steps",
            "harness s",
            "harness process s",
            "fmpy s",
            "fmpy / harness",
            "fmpy / process",
            "outputs",
        ],
    );
    let python = match python {
        Some(p) => p,
        None => {
            table.note(format!(
                "SKIPPED: no Python with fmpy found (pass --python, set {PYTHON_ENV}, or make .venv with scripts/fmpy-venv.sh)"
            ));
            return Ok(table);
        }
    };
    let version = match fmpy_version(python) {
        Ok(v) => v,
        Err(why) => {
            table.note(format!("SKIPPED: {why:#}"));
            return Ok(table);
        }
    };
    let dir = tempfile::tempdir().context("temporary directory")?;
    let script = dir.path().join("fmpy_simulate.py");
    std::fs::write(&script, SCRIPT).with_context(|| script.display().to_string())?;
    let row_every = 10;
    let slots =
        Fmu::open(controller).map(|f| super::fmu_step::neighbour_slots(f.model_description()))?;
    if slots < 4 {
        return Err(anyhow!(
            "{}: {slots} neighbour slots; the fmpy case needs 4",
            controller.display()
        ));
    }
    let cases = [
        Case {
            label: "FormationController (4 neighbours, observer on)",
            fmu: controller.to_path_buf(),
            output_interval: 0.05,
            input_csv: controller_input(steps, 0.05, row_every, slots),
            start_values: vec![
                ("use_observer", "true", serde_json::Value::Bool(true)),
                ("observer_integrator", "2", serde_json::json!(2)),
            ],
        },
        Case {
            label: "Feedthrough",
            fmu: feedthrough.to_path_buf(),
            output_interval: 0.01,
            input_csv: feedthrough_input(steps, 0.01, row_every),
            start_values: Vec::new(),
        },
    ];
    for (k, case) in cases.iter().enumerate() {
        let input = dir.path().join(format!("input{k}.csv"));
        std::fs::write(&input, &case.input_csv).with_context(|| input.display().to_string())?;
        let stop_time = steps as f64 * case.output_interval;
        let (harness_s, result) = run_harness(case, &input, stop_time, sizes.repeat)?;
        let fmpy_csv = dir.path().join(format!("fmpy{k}.csv"));
        let fmpy_s = run_fmpy(
            python,
            &script,
            case,
            &input,
            &fmpy_csv,
            stop_time,
            sizes.repeat,
        )?;
        let mut ours = Vec::new();
        result
            .write_csv(&mut ours)
            .context("writing the harness's CSV")?;
        let ours = String::from_utf8(ours)?;
        let theirs =
            std::fs::read_to_string(&fmpy_csv).with_context(|| fmpy_csv.display().to_string())?;
        let process_csv = dir.path().join(format!("process{k}.csv"));
        let process_s = run_harness_process(case, &input, &process_csv, stop_time, sizes.repeat)?;
        let written = std::fs::read_to_string(&process_csv)
            .with_context(|| process_csv.display().to_string())?;
        if written != theirs {
            return Err(anyhow!(
                "MISMATCH: the CSV `harness simulate` wrote and fmpy's write_csv differ on {} ({}); first difference at {}",
                case.fmu.display(),
                case.label,
                first_difference(&written, &theirs)
            ));
        }
        if ours != theirs {
            return Err(anyhow!(
                "MISMATCH: harness simulate and fmpy's simulate_fmu gave different outputs on {} ({}); first difference at {}",
                case.fmu.display(),
                case.label,
                first_difference(&ours, &theirs)
            ));
        }
        let rows = ours.lines().count() - 1;
        let harness = Spread::of(&harness_s);
        let process = Spread::of(&process_s);
        let fmpy = Spread::of(&fmpy_s);
        table.row(vec![
            case.label.to_owned(),
            (rows - 1).to_string(),
            harness.show(""),
            process.show(""),
            fmpy.show(""),
            format!("{:.0}", fmpy.median / harness.median),
            format!("{:.0}", fmpy.median / process.median),
            format!("identical CSV, {} columns", result.columns.len() + 1),
        ]);
    }
    table.note(format!(
        "fmpy {version} via {}; both timed in this run, median [min, max] over {} runs each, after one warm-up run",
        python.display(),
        sizes.repeat
    ));
    table.note("harness s and fmpy s: open the FMU, instantiate, the co-simulation loop with input interpolation and recording of every output (not reading the input CSV, writing the result or starting Python); harness process s: `harness simulate FMU --input-file IN --output-file OUT ...` timed from outside, start to exit (reading the input CSV and writing the result included), against the same fmpy figure");
    table.note(format!(
        "input table: one row every {row_every} steps; the CSVs written by the harness (in memory and by the process) and by fmpy's write_csv were compared byte for byte; target: fmpy / harness >= 100, both ways"
    ));
    Ok(table)
}
