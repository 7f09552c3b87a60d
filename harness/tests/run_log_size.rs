//! The output grows as N, not N^2, and stays bounded in a long run: the default log is the
//! per-vehicle timeseries.csv, every plot is drawn from thinned series (no SVG over 1 MB),
//! and the per-neighbour log is written only when asked.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::Scenario;
use support::run_native;

/// `count` second-order particles with the observer, parallel law, in a box that grows
/// with the group.
fn particles(count: usize, duration: f64, physics_hz: u32, log_hz: u32, extra: &str) -> Scenario {
    let half = 2.0 * (count as f64).sqrt();
    let text = format!(
        r#"
name = "log_size"
plant = "particle"
duration = {duration:?}
seed = 3
[particle]
order = 2
[vehicles]
count = {count}
random = {{ x = [-{half}, {half}], y = [-{half}, {half}] }}
[controller]
backend = "native"
[controller.parameters]
formation = 1
use_observer = true
observer_integrator = 2
[rates]
physics_hz = {physics_hz}
control_hz = 20
mocap_hz = 20
log_hz = {log_hz}
{extra}
"#
    );
    Scenario::from_toml_str(&text, Path::new("log_size.toml")).unwrap()
}

fn sizes(dir: &Path) -> Vec<(String, u64)> {
    let mut files: Vec<(String, u64)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().unwrap().len(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn five_particles_for_300_s_at_100_hz_draw_no_svg_over_1_mb() {
    let dir = tempfile::tempdir().unwrap();
    let json = run_native(&particles(5, 300.0, 100, 100, ""), dir.path());
    assert!(json["error"].is_null(), "{json}");
    let files = sizes(dir.path());
    let svgs: Vec<&(String, u64)> = files.iter().filter(|(n, _)| n.ends_with(".svg")).collect();
    // Trajectories, order parameter, estimate errors (20 pairs, 30001 samples each).
    assert!(svgs.len() >= 3, "{files:?}");
    for (name, size) in &svgs {
        assert!(*size < 1_000_000, "{name}: {size} bytes");
    }
    let csv = files.iter().find(|(n, _)| n == "timeseries.csv").unwrap().1;
    // 30001 ticks of 5 rows of 28 columns, at most about 20 characters a number.
    assert!(csv < 30_001 * 5 * 28 * 20, "{csv}");
    assert!(!files.iter().any(|(n, _)| n == "neighbours.csv"));
}

/// The default log grows as N: doubling the group doubles timeseries.csv (within the
/// varying lengths of the numbers), while neighbours.csv, when asked, grows as N (N - 1).
#[test]
fn the_default_log_grows_as_n_and_the_neighbour_log_as_n_squared() {
    let mut csv = Vec::new();
    let mut neighbours = Vec::new();
    for n in [8, 16] {
        let dir = tempfile::tempdir().unwrap();
        let extra = "[log]\nneighbours = true";
        let json = run_native(&particles(n, 10.0, 200, 20, extra), dir.path());
        assert!(json["error"].is_null(), "{json}");
        let files = sizes(dir.path());
        let get = |name: &str| files.iter().find(|(f, _)| f == name).unwrap().1 as f64;
        csv.push(get("timeseries.csv"));
        neighbours.push(get("neighbours.csv"));
        let lines = std::fs::read_to_string(dir.path().join("neighbours.csv"))
            .unwrap()
            .lines()
            .count();
        assert_eq!(lines, 1 + 201 * n * (n - 1));
    }
    let series = csv[1] / csv[0];
    let pairs = neighbours[1] / neighbours[0];
    assert!((1.8..2.2).contains(&series), "{series}");
    assert!(
        (16.0 * 15.0 / 56.0 * 0.9..16.0 * 15.0 / 56.0 * 1.1).contains(&pairs),
        "{pairs}"
    );
}
