//! Shared by the thesis_* tests: fly a shipped figure scenario (optionally with another seed or
//! an edited line) with the native controllers, and read back its metrics and timeseries.

#![allow(dead_code)]

use std::path::Path;

use harness::metrics::MetricsSummary;
use harness::run::setup::{run_scenario, RunOptions};
use harness::scenario::{Backend, Scenario};

#[path = "../support/mod.rs"]
mod support;
// Not every test binary that includes this module reads the hulls.
#[allow(unused_imports)]
pub use support::hull_contacts;
pub use support::workspace;
use support::{number_or_nan, rows};

/// One finished run: its metrics and the directory holding its output.
pub struct Flown {
    pub metrics: MetricsSummary,
    pub out: tempfile::TempDir,
}

/// The text of `models/scenarios/<name>.toml` with the vehicle file made absolute, the seed
/// replaced (when given; random initial conditions are drawn from it) and each `(from, to)`
/// replaced once (`from` must occur).
pub fn scenario_text(name: &str, seed: Option<u64>, edits: &[(&str, &str)]) -> String {
    let path = workspace().join(format!("models/scenarios/{name}.toml"));
    let mut text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let vehicle = workspace().join("models/albacore.toml");
    text = text.replace(
        "vehicle = \"../albacore.toml\"",
        &format!("vehicle = {:?}", vehicle.to_str().unwrap()),
    );
    if let Some(seed) = seed {
        let line = text
            .lines()
            .find(|l| l.starts_with("seed = "))
            .unwrap_or_else(|| panic!("{name}: no seed line"))
            .to_owned();
        text = text.replacen(&line, &format!("seed = {seed}"), 1);
    }
    for (from, to) in edits {
        assert!(text.contains(from), "{name}: `{from}` not in the scenario");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Fly `name` natively (the FMU flies the same control crate; `run_backends` checks that).
pub fn fly(name: &str, seed: Option<u64>, edits: &[(&str, &str)]) -> Flown {
    let text = scenario_text(name, seed, edits);
    let scenario = Scenario::from_toml_str(&text, Path::new(&format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"));
    let out = tempfile::tempdir().unwrap();
    let options = RunOptions {
        out_dir: Some(out.path().to_path_buf()),
        backend: Some(Backend::Native),
        ..RunOptions::default()
    };
    let report = run_scenario(&scenario, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    Flown {
        metrics: report.summary.metrics,
        out,
    }
}

/// A metric that must apply.
pub fn get(value: Option<f64>, what: &str) -> f64 {
    value.unwrap_or_else(|| panic!("{what} is null"))
}

/// Rows of timeseries.csv as (time, vehicle, the named columns), empty cells as NaN.
pub fn columns(dir: &Path, names: &[&str]) -> Vec<(f64, usize, Vec<f64>)> {
    rows(&dir.join("timeseries.csv"), names, number_or_nan)
}

/// The metrics of `name` flown from each of `seeds`, in their order, on as many threads as
/// the machine has cores (the worker pool of `harness sweep`).
pub fn fly_seeds(name: &str, seeds: &[u64]) -> Vec<MetricsSummary> {
    let mut out = Vec::with_capacity(seeds.len());
    harness::sweep::pool::run_ordered(
        seeds.len(),
        harness::sweep::pool::default_jobs(),
        |i| fly(name, Some(seeds[i]), &[]).metrics,
        |i, result| out.push(result.unwrap_or_else(|e| panic!("{name} seed {}: {e}", seeds[i]))),
        |_| {},
    );
    out
}

/// The least-squares circle through `points` (Kasa's fit, in coordinates centred on the
/// points' mean): (centre, radius). Independent of the course-based centres (2.3) that
/// metrics.rs computes: it sees only positions.
pub fn fit_circle(points: &[[f64; 2]]) -> ([f64; 2], f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let (mut suu, mut suv, mut svv, mut su3, mut sv3, mut suvv, mut svuu) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let (u, v) = (p[0] - mx, p[1] - my);
        suu += u * u;
        suv += u * v;
        svv += v * v;
        su3 += u * u * u;
        sv3 += v * v * v;
        suvv += u * v * v;
        svuu += v * u * u;
    }
    // [suu suv; suv svv] [a; b] = (1/2) [su3 + suvv; sv3 + svuu]
    let (r1, r2) = ((su3 + suvv) / 2.0, (sv3 + svuu) / 2.0);
    let det = suu * svv - suv * suv;
    let a = (r1 * svv - r2 * suv) / det;
    let b = (suu * r2 - suv * r1) / det;
    let radius = (a * a + b * b + (suu + svv) / n).sqrt();
    ([mx + a, my + b], radius)
}

/// Per vehicle, its (x, y) positions over the last `seconds` of the run in
/// `timeseries.csv` of `dir`.
pub fn final_paths(dir: &Path, seconds: f64) -> Vec<Vec<[f64; 2]>> {
    let rows = columns(dir, &["x", "y"]);
    let from = rows.iter().map(|r| r.0).fold(0.0, f64::max) - seconds;
    let mut paths: Vec<Vec<[f64; 2]>> = Vec::new();
    for (t, k, v) in rows {
        if t >= from {
            if paths.len() <= k {
                paths.resize(k + 1, Vec::new());
            }
            paths[k].push([v[0], v[1]]);
        }
    }
    paths
}
