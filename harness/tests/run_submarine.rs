//! The submarine closed loop with the native controllers: the default scenario's formation
//! and depth hold, a virtual vehicle leading one boat (section 5.3.1), and the motion capture
//! with noise and tracking loss in the loop. Release mode: `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::Scenario;

use support::{hull_contacts, number_or_nan, rows, run_native, workspace};

/// Rows of the named columns (empty cells as NaN).
fn columns(path: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    rows(path, names, number_or_nan)
        .into_iter()
        .map(|(_, _, values)| values)
        .collect()
}

#[test]
fn default_scenario_aligns_and_holds_depth_natively() {
    let mut scenario =
        Scenario::from_file(&workspace().join("models/scenarios/default.toml")).unwrap();
    scenario.plant = match scenario.plant {
        harness::scenario::PlantConfig::Submarine { tank, .. } => {
            harness::scenario::PlantConfig::Submarine {
                vehicle: workspace().join("models/albacore.toml"),
                tank,
            }
        }
        other => other,
    };
    let dir = tempfile::tempdir().unwrap();
    let s = run_native(&scenario, dir.path());
    let m = &s["metrics"];
    assert!(m["order_parameter_final"].as_f64().unwrap() > 0.99, "{m}");
    // Two boats meet and fly on touching (see run_default.rs): counted, and never inside each
    // other by more than 1.5 cm in a logged sample (rapier's soft contact with the rudder
    // pressing: 1.13 cm measured; the former fixed PI's run, flown as long, 0.98 cm).
    let contacts = hull_contacts(
        &dir.path().join("timeseries.csv"),
        &workspace().join("models/albacore.toml"),
        0.005,
    );
    assert!(
        contacts.deepest_overlap < 0.015,
        "{}",
        contacts.deepest_overlap
    );
    assert!(m["collisions"].as_u64().unwrap() >= contacts.touching_pairs.len() as u64);
    let rows = rows(
        &dir.path().join("timeseries.csv"),
        &["time", "depth", "act_elevator", "act_rudder"],
        number_or_nan,
    );
    let touched = |k: usize| {
        contacts
            .touching_pairs
            .iter()
            .any(|&(i, j)| i == k || j == k)
    };
    let worst = |touching: bool| {
        rows.iter()
            .filter(|(t, k, _)| *t >= 20.0 && touched(*k) == touching)
            .map(|(_, _, r)| (r[1] - 1.0).abs())
            .fold(0.0, f64::max)
    };
    assert!(
        worst(false) < 0.05,
        "depth error {} m after 20 s",
        worst(false)
    );
    assert!(
        worst(true) < 0.1,
        "depth error {} m after 20 s, touching",
        worst(true)
    );
    let rows: Vec<Vec<f64>> = rows.into_iter().map(|(_, _, r)| r).collect();
    // The actuators are logged and move.
    assert!(rows.iter().any(|r| r[3].abs() > 0.05) && rows.iter().all(|r| r[2].is_finite()));
}

const ONE_SUB_AND_A_VIRTUAL_ONE: &str = r#"
name = "virtual_parallel"
plant = "submarine"
duration = 40.0
seed = 3
[submarine]
vehicle = "VEHICLE"
[vehicles]
count = 1
initial = [{ x = 0.0, y = -3.0, course = 1.2, depth = 1.0, speed = 1.2 }]
[controller]
backend = "native"
[controller.parameters]
formation = 1
K = -1.0
depth_setpoint = 1.0
turn_rate_limit = 0.5
[mocap]
position_noise_std = 0.005
attitude_noise_std = 0.005
dropout_probability = 0.02
dropout_mean_duration = 0.2
derived = true
[[virtual]]
kind = "straight"
x = 0.0
y = 0.0
course = 0.0
speed = 1.2
"#;

#[test]
fn a_submarine_follows_a_virtual_vehicle_through_noisy_motion_capture() {
    let text = ONE_SUB_AND_A_VIRTUAL_ONE.replace(
        "VEHICLE",
        workspace().join("models/albacore.toml").to_str().unwrap(),
    );
    let scenario = Scenario::from_toml_str(&text, Path::new("virtual_parallel.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let s = run_native(&scenario, dir.path());
    assert_eq!(s["virtual_vehicles"], 1);
    let rows = columns(
        &dir.path().join("timeseries.csv"),
        &["time", "vehicle", "course", "meas_valid", "meas_x", "x"],
    );
    let sub: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 0.0).collect();
    // Tracking was lost now and then, and the noise is in the measurements.
    let lost = sub.iter().filter(|r| r[3] == 0.0).count();
    assert!(
        lost > 0 && lost < sub.len() / 4,
        "{lost} of {} samples lost",
        sub.len()
    );
    assert!(sub
        .iter()
        .any(|r| r[3] == 1.0 && (r[4] - r[5]).abs() > 1e-4));
    // Started 1.2 rad off; over the last 10 s the course stays near the virtual one's 0.
    let late: Vec<f64> = sub.iter().filter(|r| r[0] >= 30.0).map(|r| r[2]).collect();
    let worst = late.iter().map(|c| c.abs()).fold(0.0, f64::max);
    assert!(worst < 0.1, "course off by {worst} rad in the last 10 s");
    // The virtual vehicle is logged along +x at 1.2 m/s.
    let last_virtual = rows.iter().rev().find(|r| r[1] == 1.0).unwrap();
    assert!((last_virtual[5] - 48.0).abs() < 1e-9);
}
