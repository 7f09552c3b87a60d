//! `harness run` with no scenario: five submarines, observer-based parallel formation through
//! the controller FMU (packed on demand). Release mode: `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::process::Command;

use support::{hull_contacts, workspace};

/// How deep two hulls may sink into each other in a logged sample: rapier's contact solver is
/// soft, and here boats 0 and 1 meet at 118 s and the rudder presses them together until the
/// run ends, 1.13 cm deep at 119.85 s. The depth law does not set it: the former fixed PI's
/// run meets 0.6 s later and ends 0.15 cm in, and flown 10 s longer reaches 0.98 cm
/// (docs/depth_control.md). So the bound is 1.5 cm (as in run_submarine.rs).
const PENETRATION_TOLERANCE: f64 = 0.015;

#[test]
fn the_default_scenario_runs_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args(["run", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("default: 5 submarine"), "{stdout}");

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    for field in [
        "scenario",
        "plant",
        "vehicles",
        "duration_s",
        "seed",
        "controller",
        "wall_time_s",
        "realtime_factor",
    ] {
        assert!(!s[field].is_null(), "summary.{field}");
    }
    assert_eq!(s["scenario"], "default");
    assert_eq!(s["plant"], "submarine");
    assert_eq!(s["vehicles"], 5);
    assert_eq!(s["controller"], "fmu");
    assert_eq!(s["duration_s"], 120.0);
    assert!(s["error"].is_null());
    // The factor is the simulated time over the wall time, both reported (a speed is shown by
    // the benchmarks, not asserted; this checks the summary's arithmetic).
    let wall = s["wall_time_s"].as_f64().unwrap();
    let factor = s["realtime_factor"].as_f64().unwrap();
    assert!(wall > 0.0, "{wall}");
    assert!(
        (factor * wall / 120.0 - 1.0).abs() < 1e-9,
        "{factor} x {wall} s"
    );
    let m = &s["metrics"];
    for field in [
        "order_parameter_final",
        "time_to_order_0_99_s",
        "center_spread_final_m",
        "time_to_center_spread_0_05_s",
        "radius_mean_m",
        "depth_error_rms_m",
        "estimate_error_final",
        "collisions",
    ] {
        assert!(m.get(field).is_some(), "metrics.{field}");
    }
    // Parallel: the circle metrics do not apply; the submarine ones do.
    assert!(m["center_spread_final_m"].is_null() && m["radius_mean_m"].is_null());
    // The hulls' contacts, counted for real: in this run two boats close in on each other and
    // fly on side by side, touching. Checked from the logged poses: the hulls never sink into
    // each other, and every pair the log shows touching started at least one episode.
    let contacts = hull_contacts(
        &dir.path().join("timeseries.csv"),
        &workspace().join("models/albacore.toml"),
        0.005,
    );
    let collisions = m["collisions"].as_u64().unwrap();
    assert!(
        contacts.deepest_overlap < PENETRATION_TOLERANCE,
        "hulls overlapping by {} m",
        contacts.deepest_overlap
    );
    assert!(
        !contacts.touching_pairs.is_empty() && collisions >= contacts.touching_pairs.len() as u64,
        "{collisions} contact episodes, touching in the log: {:?}",
        contacts.touching_pairs
    );
    assert!(
        stdout.contains(&format!("collisions {collisions}")),
        "{stdout}"
    );
    // The point of the default: the scheduled observer-based formation aligns.
    let p = m["order_parameter_final"].as_f64().unwrap();
    assert!(p > 0.99, "|p_theta| = {p}");
    assert!(m["time_to_order_0_99_s"].as_f64().unwrap() < 60.0);

    // Depth held within 5 cm of the 1 m setpoint after the transient (20 s), from the CSV, by
    // the boats that touched no other; within 10 cm by those rubbing along a neighbour's hull.
    let mut reader = csv::Reader::from_path(dir.path().join("timeseries.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let depth = header.iter().position(|h| h == "depth").unwrap();
    let touched = |k: usize| {
        contacts
            .touching_pairs
            .iter()
            .any(|&(i, j)| i == k || j == k)
    };
    let (mut free, mut touching): (f64, f64) = (0.0, 0.0);
    let mut rows = 0;
    for r in reader.records() {
        let r = r.unwrap();
        if r[0].parse::<f64>().unwrap() >= 20.0 {
            let error = (r[depth].parse::<f64>().unwrap() - 1.0).abs();
            if touched(r[1].parse().unwrap()) {
                touching = touching.max(error);
            } else {
                free = free.max(error);
            }
            rows += 1;
        }
    }
    assert_eq!(rows, 5 * 2001);
    assert!(free < 0.05, "depth error {free} m after 20 s");
    assert!(
        touching < 0.1,
        "depth error {touching} m after 20 s, hulls touching"
    );
    for plot in [
        "trajectories.svg",
        "order_parameter.svg",
        "estimate_errors.svg",
        "depth.svg",
    ] {
        assert!(dir.path().join(plot).exists(), "{plot}");
    }
}
