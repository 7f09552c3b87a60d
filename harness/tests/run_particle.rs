//! The particle closed loop (native controllers): it equals a master written here from
//! scratch (its own RK4 of (2.5), its own schedule), and the formations of chapters 2 and 3
//! emerge. Long runs: `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use controller_fmu::control::{Controller, Inputs, NeighbourInputs, OwnInputs};
use harness::run::vehicle_params;
use harness::scenario::Scenario;

use support::{number, rows, run_native, workspace};

const LOOP_SCENARIO: &str = r#"
name = "independent_master"
plant = "particle"
duration = 20.0
[particle]
order = 2
speed = 0.8
[vehicles]
count = 4
initial = [
    { x = 0.0, y = 0.0, course = 0.3 },
    { x = 3.0, y = -1.0, course = 2.0, turn_rate = 0.1 },
    { x = -2.0, y = 4.0, course = -1.2 },
    { x = 5.0, y = 5.0, course = 2.9, turn_rate = -0.2 },
]
[controller]
backend = "native"
latency = 1
[controller.parameters]
formation = 2
K = 1.0
omega0 = 0.3
use_observer = true
K1 = 10.0
K2 = 100.0
[[controller.override]]
vehicles = [2]
parameters = { Kp = 2.0 }
[rates]
physics_hz = 100
control_hz = 20
mocap_hz = 20
log_hz = 10
"#;

/// One RK4 step of (2.5) at speed `s` with the turn acceleration `u` held.
fn rk4(state: [f64; 4], u: f64, s: f64, dt: f64) -> [f64; 4] {
    let f = |q: [f64; 4]| [s * q[2].cos(), s * q[2].sin(), q[3], u];
    let add = |q: [f64; 4], k: [f64; 4], a: f64| {
        [
            q[0] + a * k[0],
            q[1] + a * k[1],
            q[2] + a * k[2],
            q[3] + a * k[3],
        ]
    };
    let k1 = f(state);
    let k2 = f(add(state, k1, dt / 2.0));
    let k3 = f(add(state, k2, dt / 2.0));
    let k4 = f(add(state, k3, dt));
    let mut out = state;
    for i in 0..4 {
        out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// The independent masters' controllers (native, from the scenario's parameters) and the
/// particles' states [x, y, course, turn rate] at the start.
fn controllers_and_states(scenario: &Scenario) -> (Vec<Controller>, Vec<[f64; 4]>) {
    let n = scenario.vehicles();
    let controllers = vehicle_params(scenario)
        .unwrap()
        .into_iter()
        .map(|p| Controller::new(p, n - 1).unwrap())
        .collect();
    let states = scenario
        .initial
        .iter()
        .map(|i| [i.x, i.y, i.course, i.turn_rate])
        .collect();
    (controllers, states)
}

/// Vehicle k's controller inputs from the particle states `seen` (speed 0.8 m/s), the
/// neighbours in index order.
fn inputs_from(k: usize, seen: &[[f64; 4]]) -> Inputs {
    let q = seen[k];
    Inputs {
        own: OwnInputs {
            x: q[0],
            y: q[1],
            course: q[2],
            speed: 0.8,
            turn_rate: q[3],
            depth: 0.0,
        },
        neighbours: (0..seen.len())
            .filter(|&j| j != k)
            .map(|j| NeighbourInputs {
                x: seen[j][0],
                y: seen[j][1],
                course: seen[j][2],
                valid: true,
            })
            .collect(),
    }
}

/// A master's log: (time, vehicle, state, steer command in force).
type MasterRows = Vec<(f64, usize, [f64; 4], f64)>;

/// The largest difference of the harness's x, y, course, turn_rate, steer_cmd rows from a
/// master's, the rows matched by time and vehicle.
fn largest_difference(harness_rows: &[(f64, usize, Vec<f64>)], mine: &MasterRows) -> f64 {
    assert_eq!(harness_rows.len(), mine.len());
    let mut worst: f64 = 0.0;
    for ((t, k, values), (t2, k2, q, u)) in harness_rows.iter().zip(mine) {
        assert_eq!((*t, *k), (*t2, *k2));
        for (a, b) in values.iter().zip(q.iter().chain([u])) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

#[test]
fn particle_loop_equals_an_independent_master() {
    let scenario =
        Scenario::from_toml_str(LOOP_SCENARIO, Path::new("independent_master.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_native(&scenario, dir.path());
    let harness_rows = rows(
        &dir.path().join("timeseries.csv"),
        &["x", "y", "course", "turn_rate", "steer_cmd"],
        number,
    );

    // The master, from the documented schedule: 100 Hz ticks, control every 5, log every 10,
    // commands delayed one control period (zero before), neighbours in index order.
    assert_eq!(vehicle_params(&scenario).unwrap()[2].kp, 2.0);
    let n = 4;
    let (mut controllers, mut states) = controllers_and_states(&scenario);
    let mut steer = vec![0.0; n];
    let mut pending: Option<Vec<f64>> = None;
    let mut mine = MasterRows::new();
    for tick in 0..=2000u64 {
        let t = tick as f64 / 100.0;
        if tick % 5 == 0 && tick < 2000 {
            let computed: Vec<f64> = (0..n)
                .map(|k| controllers[k].step(t, &inputs_from(k, &states)).steer_cmd)
                .collect();
            if let Some(previous) = pending.replace(computed) {
                steer = previous;
            }
        }
        if tick % 10 == 0 {
            for k in 0..n {
                mine.push((t, k, states[k], steer[k]));
            }
        }
        if tick == 2000 {
            break;
        }
        for k in 0..n {
            states[k] = rk4(states[k], steer[k], 0.8, 0.01);
        }
    }
    let worst = largest_difference(&harness_rows, &mine);
    assert!(worst <= 1e-12, "largest difference {worst}");
    // And the loop steered: the commands are not all zero.
    assert!(mine.iter().any(|m| m.3.abs() > 1e-3));
}

/// `[coupling] mode = "jacobi"` is the fixed-step Jacobi algorithm, checked against a master
/// written here in that form: every macro step of h both sides step from t on the values
/// they hold (the controllers on the plant states of t, the plant on the controller outputs
/// of the last step, their values after initialisation, zero steer, before the first), then
/// all outputs are transferred.
#[test]
fn jacobi_coupling_equals_an_independent_jacobi_master() {
    let text = LOOP_SCENARIO.replace("latency = 1\n", "") + "[coupling]\nmode = \"jacobi\"\n";
    let scenario = Scenario::from_toml_str(&text, Path::new("jacobi.toml")).unwrap();
    assert_eq!(scenario.controller.latency, 0);
    let dir = tempfile::tempdir().unwrap();
    let summary = run_native(&scenario, dir.path());
    assert_eq!(summary["coupling"], "jacobi");
    let harness_rows = rows(
        &dir.path().join("timeseries.csv"),
        &["x", "y", "course", "turn_rate", "steer_cmd"],
        number,
    );

    let n = 4;
    let (mut controllers, mut states) = controllers_and_states(&scenario);
    // What each side reads: the controllers' copy of the plant outputs, the plant's copy of
    // the commands. Both set by the initialisation's transfer.
    let mut seen = states.clone();
    let mut plant_input = vec![0.0; n];
    let mut flown = plant_input.clone();
    let mut mine = MasterRows::new();
    let log = |t: f64, states: &[[f64; 4]], u: &[f64], mine: &mut MasterRows| {
        for k in 0..n {
            mine.push((t, k, states[k], u[k]));
        }
    };
    for step in 0..400u64 {
        let t = step as f64 / 20.0;
        if step % 2 == 0 {
            log(t, &states, &plant_input, &mut mine);
        }
        let outputs: Vec<f64> = (0..n)
            .map(|k| controllers[k].step(t, &inputs_from(k, &seen)).steer_cmd)
            .collect();
        for (k, q) in states.iter_mut().enumerate() {
            for _ in 0..5 {
                *q = rk4(*q, plant_input[k], 0.8, 0.01);
            }
        }
        // The transfer after the step.
        flown = std::mem::replace(&mut plant_input, outputs);
        seen = states.clone();
    }
    // The last row (t = duration) logs the commands flown over the last period: nothing
    // flies after it.
    log(20.0, &states, &flown, &mut mine);
    let worst = largest_difference(&harness_rows, &mine);
    assert!(worst <= 1e-12, "largest difference {worst}");

    // The default coupling flies the commands one period earlier: a different run.
    let sequential = LOOP_SCENARIO.replace("latency = 1\n", "");
    let scenario = Scenario::from_toml_str(&sequential, Path::new("seq.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(run_native(&scenario, dir.path())["coupling"], "sequential");
    let other = rows(&dir.path().join("timeseries.csv"), &["x"], number);
    let apart = other
        .iter()
        .zip(&mine)
        .map(|(a, b)| (a.2[0] - b.2[0]).abs())
        .fold(0.0, f64::max);
    assert!(
        apart > 1e-3,
        "sequential and Jacobi runs differ by only {apart} m"
    );
}

fn order_from_csv(path: &Path) -> f64 {
    let rows = rows(path, &["course"], number);
    let last_time = rows.last().unwrap().0;
    let (c, s, n) = rows
        .iter()
        .filter(|r| r.0 == last_time)
        .fold((0.0, 0.0, 0.0), |(c, s, n), r| {
            (c + r.2[0].cos(), s + r.2[0].sin(), n + 1.0)
        });
    (c / n).hypot(s / n)
}

#[test]
fn parallel_particles_align_with_and_without_the_observer() {
    for name in [
        "fig2_2_parallel_particle",
        "fig3_3_parallel_observer_particle",
    ] {
        let scenario =
            Scenario::from_file(&workspace().join(format!("models/scenarios/{name}.toml")))
                .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let summary = run_native(&scenario, dir.path());
        assert_eq!(
            (
                summary["plant"].as_str(),
                summary["particle_order"].as_u64()
            ),
            (Some("particle"), Some(2))
        );
        let p = summary["metrics"]["order_parameter_final"]
            .as_f64()
            .unwrap();
        assert!(p > 0.99, "{name}: |p_theta| = {p}");
        assert!((order_from_csv(&dir.path().join("timeseries.csv")) - p).abs() < 1e-12);
        assert!(
            summary["metrics"]["time_to_order_0_99_s"]
                .as_f64()
                .is_some(),
            "{name}"
        );
        assert!(summary["metrics"]["center_spread_final_m"].is_null());
    }
}

#[test]
fn circular_particles_share_one_circle_of_radius_one_over_omega0() {
    for name in [
        "fig2_3_circular_particle",
        "fig3_4_circular_observer_particle",
    ] {
        let scenario =
            Scenario::from_file(&workspace().join(format!("models/scenarios/{name}.toml")))
                .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let summary = run_native(&scenario, dir.path());
        let m = &summary["metrics"];
        let spread = m["center_spread_final_m"].as_f64().unwrap();
        assert!(spread < 0.05, "{name}: centre spread {spread} m");
        let radius = m["radius_mean_m"].as_f64().unwrap();
        assert!(
            (radius - 4.0).abs() < 0.05 * 4.0,
            "{name}: radius {radius} m"
        );
        // The turn rates settle at s omega0 = 0.25 rad/s.
        let rows = rows(&dir.path().join("timeseries.csv"), &["turn_rate"], number);
        let last = rows.last().unwrap().0;
        for r in rows.iter().filter(|r| r.0 == last) {
            assert!((r.2[0] - 0.25).abs() < 0.01, "{name}: turn rate {}", r.2[0]);
        }
        if name.contains("observer") {
            let e = m["estimate_error_final"].as_f64().unwrap();
            assert!(e < 0.05, "{name}: velocity estimate error {e} m/s");
        }
    }
}
