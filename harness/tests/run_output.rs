//! The output directory: timeseries.csv round-trips the logged numbers, summary.json has the
//! fields the README lists and metrics computed independently here, plots are SVG, and a failing
//! run keeps its partial output.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use std::path::Path;

use controller_fmu::control::{
    Formation, Inputs, NeighbourOutputs, ObserverIntegrator, ObserverKind, Outputs, Params,
};
use harness::run::record::{Measurement, TrueState};
use harness::run::{run_with, ControlCommand, ControllerBank, Plant};
use harness::scenario::Scenario;

const RADIUS: f64 = 4.0;
const OMEGA: f64 = 0.25;
const PHASES: [f64; 3] = [0.0, 1.0, 2.5];

fn params(formation: Formation) -> Params {
    Params {
        formation,
        use_observer: true,
        observer_integrator: ObserverIntegrator::Exact,
        observer_kind: ObserverKind::Thesis,
        k: 1.0,
        kp: 1.0,
        omega0: OMEGA,
        k1: 10.0,
        k2: 100.0,
        gain_schedule: false,
        schedule_slope: 9.99,
        schedule_offset: -10.0,
        depth_setpoint: 1.0,
        depth_kp: 0.0,
        depth_ki: 0.0,
        elevator_limit: 1.0,
        thrust: 0.1,
        turn_rate_limit: 1.0,
        ..Params::default()
    }
}

/// Three vehicles on one circle of radius 4 about (2, -1), counter-clockwise at 1 m/s.
struct CirclePlant {
    t: f64,
    dt: f64,
    fail_at: Option<f64>,
}

impl CirclePlant {
    fn state(&self, k: usize) -> TrueState {
        let a = PHASES[k] + OMEGA * self.t;
        TrueState {
            x: 2.0 + RADIUS * a.cos(),
            y: -1.0 + RADIUS * a.sin(),
            depth: 1.0 + 0.01 * k as f64,
            course: a + std::f64::consts::FRAC_PI_2,
            yaw: a + std::f64::consts::FRAC_PI_2,
            speed: RADIUS * OMEGA,
            turn_rate: OMEGA,
            ..Default::default()
        }
    }
}

impl Plant for CirclePlant {
    fn vehicles(&self) -> usize {
        3
    }
    fn truth(&self, k: usize) -> TrueState {
        self.state(k)
    }
    fn measure(&mut self, _t: f64) -> Vec<Measurement> {
        (0..3)
            .map(|k| {
                let s = self.state(k);
                Measurement {
                    valid: true,
                    x: s.x,
                    y: s.y,
                    depth: s.depth,
                    course: s.course,
                    speed: s.speed,
                    turn_rate: s.turn_rate,
                    ..Default::default()
                }
            })
            .collect()
    }
    fn command(&mut self, _k: usize, _c: &ControlCommand) {}
    fn step(&mut self) -> Result<(), harness::run::StepError> {
        if self.fail_at.is_some_and(|f| self.t >= f) {
            return Err("FMU error: fmi2DoStep returned fmi2Error".into());
        }
        self.t += self.dt;
        Ok(())
    }
}

/// Outputs zero estimates, so the estimate errors are the true relative quantities.
struct ZeroBank;

impl ControllerBank for ZeroBank {
    fn backend(&self) -> &'static str {
        "native"
    }
    fn capacity(&self) -> usize {
        2
    }
    fn step(
        &mut self,
        _t: f64,
        _h: f64,
        _inputs: &[Inputs],
        outputs: &mut [Outputs],
    ) -> Result<(), harness::run::StepError> {
        for out in outputs {
            *out = Outputs {
                turn_rate_cmd: OMEGA,
                neighbours: vec![NeighbourOutputs::default(); 2],
                ..Default::default()
            };
        }
        Ok(())
    }
}

fn scenario(duration: f64) -> Scenario {
    scenario_with(duration, "")
}

/// The scenario with `extra` TOML appended.
fn scenario_with(duration: f64, extra: &str) -> Scenario {
    let text = format!(
        r#"
name = "circle_out"
plant = "submarine"
duration = {duration:?}
[vehicles]
count = 3
initial = [{{ x = 0.0, y = 0.0, course = 0.0 }}, {{ x = 1.0, y = 0.0, course = 0.0 }}, {{ x = 2.0, y = 0.0, course = 0.0 }}]
[controller]
backend = "native"
[rates]
physics_hz = 100
control_hz = 20
autopilot_hz = 50
mocap_hz = 20
log_hz = 10
{extra}
"#
    );
    Scenario::from_toml_str(&text, Path::new("circle_out.toml")).unwrap()
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_finished_run_writes_csv_summary_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(20.0);
    let p = vec![params(Formation::Circular); 3];
    let mut plant = CirclePlant {
        t: 0.0,
        dt: 0.01,
        fail_at: None,
    };
    let report = run_with(&s, &p, &mut plant, &mut ZeroBank, None, dir.path(), false).unwrap();

    let (header, rows) = read_csv(&dir.path().join("timeseries.csv"));
    assert_eq!(&header[..3], ["time", "vehicle", "virtual"]);
    assert_eq!(header.len(), 28, "the per-vehicle columns only: {header:?}");
    assert!(!header.iter().any(|h| h.starts_with("nbr")));
    assert!(
        !dir.path().join("neighbours.csv").exists(),
        "written only when asked"
    );
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows.len(), 3 * 201);
    // Logged values are the plant's states, to the bit. The plant accumulates t += 0.01.
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let row = &rows[3 * 57 + 2];
    let mut probe = CirclePlant {
        t: 0.0,
        dt: 0.01,
        fail_at: None,
    };
    for _ in 0..570 {
        probe.t += 0.01;
    }
    let truth = probe.state(2);
    assert_eq!(row[col("time")].parse::<f64>().unwrap(), 5.7);
    assert_eq!(row[col("vehicle")], "2");
    assert_eq!(row[col("x")].parse::<f64>().unwrap(), truth.x);
    assert_eq!(row[col("course")].parse::<f64>().unwrap(), truth.course);
    assert_eq!(row[col("turn_rate_cmd")].parse::<f64>().unwrap(), OMEGA);
    assert_eq!(row[col("act_rudder")], "");

    let json: serde_json::Value =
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
        "metrics",
    ] {
        assert!(json.get(field).is_some(), "summary lacks {field}");
    }
    assert_eq!(json["scenario"], "circle_out");
    assert_eq!(json["vehicles"], 3);
    assert_eq!(json["controller"], "native");
    assert_eq!(json["plant"], "submarine");
    assert!(json["particle_order"].is_null());
    assert!(json["error"].is_null());
    let m = &json["metrics"];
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
        assert!(m.get(field).is_some(), "metrics lack {field}");
    }
    // Independent values: three courses phase + pi/2 + const, |mean of unit vectors|.
    let (c, sn): (f64, f64) = PHASES
        .iter()
        .fold((0.0, 0.0), |(c, s), p| (c + p.cos(), s + p.sin()));
    let order = (c / 3.0).hypot(sn / 3.0);
    assert!((m["order_parameter_final"].as_f64().unwrap() - order).abs() < 1e-12);
    assert!(
        m["time_to_order_0_99_s"].is_null(),
        "circular: no order settling time"
    );
    assert!(m["center_spread_final_m"].as_f64().unwrap() < 1e-12);
    assert_eq!(m["time_to_center_spread_0_05_s"].as_f64().unwrap(), 0.0);
    assert!((m["radius_mean_m"].as_f64().unwrap() - RADIUS).abs() < 1e-12);
    // Depths 1.00, 1.01, 1.02 about a 1 m setpoint: rms = sqrt((0 + 1e-4 + 4e-4) / 3).
    assert!((m["depth_error_rms_m"].as_f64().unwrap() - (5e-4f64 / 3.0).sqrt()).abs() < 1e-12);
    // Zero estimates: co-rotating vehicles are still in each other's path frame, so the
    // velocity error is 0; the position error is the longest chord 2 R sin(2.5 / 2).
    assert!(m["estimate_error_final"].as_f64().unwrap() < 1e-12);
    let chord = 2.0 * RADIUS * (2.5f64 / 2.0).sin();
    assert!((m["position_estimate_error_final_m"].as_f64().unwrap() - chord).abs() < 1e-12);
    assert!(m["collisions"].is_null());

    for plot in [
        "trajectories.svg",
        "order_parameter.svg",
        "center_spread.svg",
        "estimate_errors.svg",
        "depth.svg",
    ] {
        let path = dir.path().join(plot);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{plot}: {e}"));
        assert!(text.contains("<svg") && text.contains("polyline"), "{plot}");
        assert!(report.files.contains(&path));
    }
}

#[test]
fn a_failing_run_keeps_its_partial_output() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(20.0);
    let p = vec![params(Formation::Parallel); 3];
    let mut plant = CirclePlant {
        t: 0.0,
        dt: 0.01,
        fail_at: Some(3.0),
    };
    let e = run_with(&s, &p, &mut plant, &mut ZeroBank, None, dir.path(), false).unwrap_err();
    // The plant refuses the step taken from t = 3.00 (tick 300 or 301 by accumulation).
    let t = e.time.unwrap();
    assert!((3.0..=3.011).contains(&t), "{t}");
    assert!(e.message.contains("fmi2DoStep"));
    assert_eq!(e.out_dir.as_deref(), Some(dir.path()));
    assert!(e.to_string().contains("simulated t ="));
    let (_, rows) = read_csv(&dir.path().join("timeseries.csv"));
    // Log ticks 0, 0.1, ..., 3.0 were written: 31 samples of 3 vehicles.
    assert_eq!(rows.len(), 3 * 31);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert!(json["error"]["message"]
        .as_str()
        .unwrap()
        .contains("fmi2DoStep"));
    assert_eq!(json["error"]["time_s"].as_f64().unwrap(), t);
    assert_eq!(json["simulated_s"].as_f64().unwrap(), t);
    assert!(json["metrics"]["time_to_order_0_99_s"].is_null());
    assert!(dir.path().join("trajectories.svg").exists());
}

/// `[log] neighbours = true`: neighbours.csv in long format at its own rate, the truth in B_k
/// computed here from the plant's states (3.2), (3.4), the estimates as the controllers gave
/// them; timeseries.csv is the same as without it.
#[test]
fn neighbours_csv_is_written_when_asked_at_its_own_rate() {
    let plain = tempfile::tempdir().unwrap();
    let asked = tempfile::tempdir().unwrap();
    let p = vec![params(Formation::Circular); 3];
    for (dir, extra) in [
        (&plain, ""),
        (&asked, "[log]\nneighbours = true\nneighbours_hz = 5"),
    ] {
        let mut plant = CirclePlant {
            t: 0.0,
            dt: 0.01,
            fail_at: None,
        };
        let s = scenario_with(20.0, extra);
        let report = run_with(&s, &p, &mut plant, &mut ZeroBank, None, dir.path(), false).unwrap();
        assert_eq!(
            report.files.contains(&dir.path().join("neighbours.csv")),
            !extra.is_empty()
        );
    }
    assert!(
        std::fs::read(plain.path().join("timeseries.csv")).unwrap()
            == std::fs::read(asked.path().join("timeseries.csv")).unwrap(),
        "timeseries.csv does not depend on the neighbour log"
    );
    let (header, rows) = read_csv(&asked.path().join("neighbours.csv"));
    assert_eq!(
        header,
        [
            "time",
            "vehicle",
            "neighbour",
            "est_x",
            "est_y",
            "est_s",
            "est_v",
            "est_rel_course",
            "x",
            "y",
            "s",
            "v",
            "rel_course"
        ]
    );
    // 5 Hz over 20 s: 101 ticks, 3 vehicles with 2 neighbours each.
    assert_eq!(rows.len(), 101 * 3 * 2);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let num = |row: &Vec<String>, name: &str| row[col(name)].parse::<f64>().unwrap();
    // t = 5.6 s (tick 28 of the 5 Hz log), vehicle 1: neighbours 0 and 2.
    let at: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[col("time")] == "5.6" && r[col("vehicle")] == "1")
        .collect();
    assert_eq!(at.len(), 2);
    assert_eq!(at[0][col("neighbour")], "0");
    assert_eq!(at[1][col("neighbour")], "2");
    let mut probe = CirclePlant {
        t: 0.0,
        dt: 0.01,
        fail_at: None,
    };
    for _ in 0..560 {
        probe.t += 0.01;
    }
    let k = probe.state(1);
    for (row, j) in at.iter().zip([0, 2]) {
        let n = probe.state(j);
        let (dx, dy) = (n.x - k.x, n.y - k.y);
        let x = k.course.cos() * dx + k.course.sin() * dy;
        let y = -k.course.sin() * dx + k.course.cos() * dy;
        assert!((num(row, "x") - x).abs() < 1e-12);
        assert!((num(row, "y") - y).abs() < 1e-12);
        // Co-rotating on one circle: no relative velocity in B_k (3.4).
        assert!(num(row, "s").abs() < 1e-12 && num(row, "v").abs() < 1e-12);
        // The controllers' (zero) estimates, with valid measurements.
        assert_eq!(num(row, "est_x"), 0.0);
        assert_eq!(num(row, "est_rel_course"), 0.0);
    }
}
