//! The flight envelope of the depth controller: the linearised longitudinal dynamics of (4.1)
//! with the speed-scheduled PI (margins at several speeds, the figures of
//! `docs/depth_control.md`), then the closed loop on the 6-DOF plant at every thrust of the
//! envelope: level flight and 1 m setpoint steps with the default parameters.
//! Release mode: `cargo test --release -p harness --test depth_envelope -- --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

#[allow(unused_imports)]
use controller_fmu::control::depth::schedule;
use controller_fmu::control::Params;
use harness::scenario::Scenario;
use plant::forces::{body_wrench, ActuatorCommand, BodyKinematics};
use plant::vehicle::VehicleParams;
use rapier3d_f64::glamx::DVec3;
#[allow(unused_imports)]
use std::path::Path;

#[allow(unused_imports)]
use support::{number, rows, run_native, workspace};

/// The controller's sample interval (s): 20 Hz.
const H: f64 = 0.05;

/// d/dt of the longitudinal state (u, w, q, theta, z) of a boat flying wings level, deep
/// under water, at thrust `thrust` and dive planes `elevator`: Newton-Euler in body axes,
/// m (u' + q w) = F1, m (w' - q u) = F3, I2 q' = M2, theta' = q,
/// z' = -u sin(theta) + w cos(theta), the forces from the plant's (4.1).
fn longitudinal(p: &VehicleParams, x: &[f64; 5], thrust: f64, elevator: f64) -> [f64; 5] {
    let [u, w, q, theta, _] = *x;
    let kin = BodyKinematics {
        velocity: DVec3::new(u, 0.0, w),
        rates: DVec3::new(0.0, q, 0.0),
        down: DVec3::new(-theta.sin(), 0.0, theta.cos()),
        depth: 100.0,
    };
    let act = ActuatorCommand {
        thrust,
        rudder: 0.0,
        elevator,
    };
    let f = body_wrench(p, &kin, &act);
    [
        f.force.x / p.mass - q * w,
        f.force.z / p.mass + q * u,
        f.moment.y / p.inertia[1],
        q,
        -u * theta.sin() + w * theta.cos(),
    ]
}

/// Solves the n x n system `a x = b` by Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c].clone();
        for r in c + 1..n {
            let f = a[r][c] / pivot[c];
            for (x, &p) in a[r].iter_mut().zip(&pivot).skip(c) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Straight and level trim at `thrust`: (state, elevator) with u', w', q', z' = 0 and q = 0,
/// by Newton's method on (u, w, theta, elevator) with a finite-difference Jacobian.
fn trim(p: &VehicleParams, thrust: f64) -> ([f64; 5], f64) {
    let residual = |y: &[f64; 4]| {
        let d = longitudinal(p, &[y[0], y[1], 0.0, y[2], 0.0], thrust, y[3]);
        [d[0], d[1], d[2], d[4]]
    };
    let mut y = [p.steady_speed(thrust), 0.0, 0.0, 0.0];
    for _ in 0..50 {
        let r = residual(&y);
        let jac: Vec<Vec<f64>> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        let mut yp = y;
                        yp[j] += 1e-7;
                        (residual(&yp)[i] - r[i]) / 1e-7
                    })
                    .collect()
            })
            .collect();
        let step = solve(jac, r.iter().map(|v| -v).collect());
        for j in 0..4 {
            y[j] += step[j];
        }
        if step.iter().map(|s| s.abs()).fold(0.0, f64::max) < 1e-13 {
            break;
        }
    }
    let r = residual(&y);
    assert!(
        r.iter().all(|v| v.abs() < 1e-9),
        "no trim at {thrust}: {r:?}"
    );
    ([y[0], y[1], 0.0, y[2], 0.0], y[3])
}

/// (A, B) of the longitudinal dynamics linearised at the trim, by central differences.
fn linearise(p: &VehicleParams, thrust: f64) -> ([[f64; 5]; 5], [f64; 5], [f64; 5], f64) {
    let (x0, e0) = trim(p, thrust);
    let mut a = [[0.0; 5]; 5];
    let d = 1e-6;
    for j in 0..5 {
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += d;
        xm[j] -= d;
        let (fp, fm) = (
            longitudinal(p, &xp, thrust, e0),
            longitudinal(p, &xm, thrust, e0),
        );
        for i in 0..5 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    let (fp, fm) = (
        longitudinal(p, &x0, thrust, e0 + d),
        longitudinal(p, &x0, thrust, e0 - d),
    );
    let b = std::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * d));
    (a, b, x0, e0)
}

/// Complex number as (re, im).
type C = (f64, f64);
fn mul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn div(a: C, b: C) -> C {
    let n = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / n, (a.1 * b.0 - a.0 * b.1) / n)
}
fn cis(phi: f64) -> C {
    (phi.cos(), phi.sin())
}

/// The plant's depth response to the dive planes at s = j omega: e_z (j omega I - A)^-1 B,
/// solved as the real 10 x 10 system [[-A, -omega I], [omega I, -A]] [x_re; x_im] = [B; 0].
fn plant_response(a: &[[f64; 5]; 5], b: &[f64; 5], omega: f64) -> C {
    let mut m = vec![vec![0.0; 10]; 10];
    for i in 0..5 {
        for j in 0..5 {
            m[i][j] = -a[i][j];
            m[i + 5][j + 5] = -a[i][j];
        }
        m[i][i + 5] = -omega;
        m[i + 5][i] = omega;
    }
    let mut rhs = vec![0.0; 10];
    rhs[..5].copy_from_slice(b);
    let x = solve(m, rhs);
    (x[4], x[9])
}

/// The loop transfer at omega, broken at the plant input: L = -C(e^{j omega h}) P(j omega)
/// ZOH(j omega), with the PI C(z) = r^3 (kp + ki h z / (z - 1)) (backward rectangle, as
/// coded), the zero-order hold (1 - e^{-j omega h}) / (j omega h), and the minus sign of
/// e = depth - setpoint (a positive command raises the boat).
fn loop_response(a: &[[f64; 5]; 5], b: &[f64; 5], omega: f64, kp: f64, ki: f64, gain: f64) -> C {
    let z = cis(omega * H);
    let integral = div(mul((ki * H, 0.0), z), (z.0 - 1.0, z.1));
    let c = (gain * (kp + integral.0), gain * integral.1);
    let zoh = div(
        (1.0 - cis(-omega * H).0, -cis(-omega * H).1),
        (0.0, omega * H),
    );
    let l = mul(mul(c, plant_response(a, b, omega)), zoh);
    (-l.0, -l.1)
}

/// Margins of the loop at one speed.
#[derive(Debug)]
struct Margins {
    speed: f64,
    crossover: f64,
    phase_margin_deg: f64,
    gain_margin: f64,
    phase_crossover: f64,
}

fn margins(p: &VehicleParams, thrust: f64, kp: f64, ki: f64) -> Margins {
    let (a, b, x0, _) = linearise(p, thrust);
    let (gain, _) = schedule(x0[0] * x0[3].cos());
    // Logarithmic scan from 0.005 rad/s to the Nyquist frequency pi / h, phase unwrapped from
    // the double integrator's -180 degrees at low frequency.
    let n = 20_000;
    let (lo, hi) = (0.005_f64, std::f64::consts::PI / H);
    let mut previous: Option<(f64, f64, f64)> = None;
    let (mut crossover, mut pm, mut gm, mut wpc) = (f64::NAN, f64::NAN, f64::INFINITY, f64::NAN);
    for i in 0..=n {
        let omega = lo * (hi / lo).powf(i as f64 / n as f64);
        let l = loop_response(&a, &b, omega, kp, ki, gain);
        let mag = l.0.hypot(l.1);
        let raw = l.1.atan2(l.0).to_degrees();
        let phase = match previous {
            // Below the PI's zero the loop is a double integrator: start in (-450, -90].
            None => raw - 360.0 * ((raw + 90.0) / 360.0).ceil(),
            Some((_, _, ph)) => raw + 360.0 * ((ph - raw) / 360.0).round(),
        };
        if let Some((_, m0, ph0)) = previous {
            if m0 >= 1.0 && mag < 1.0 && crossover.is_nan() {
                crossover = omega;
                pm = 180.0 + phase;
            }
            // The phase crossover above the PI's lead: the first fall through -180 degrees.
            if ph0 > -180.0 && phase <= -180.0 && wpc.is_nan() {
                wpc = omega;
                gm = 1.0 / mag;
            }
        }
        previous = Some((omega, mag, phase));
    }
    Margins {
        speed: x0[0],
        crossover,
        phase_margin_deg: pm,
        gain_margin: gm,
        phase_crossover: wpc,
    }
}

#[test]
fn the_scheduled_loop_keeps_its_margins_over_the_envelope() {
    let p = VehicleParams::albacore();
    let d = Params::default();
    println!(
        "scheduled PI (defaults)                                      | the same PI unscheduled"
    );
    println!("u_t   speed   crossover  phase margin  gain margin (at rad/s)    | phase margin  gain margin");
    let mut all = Vec::new();
    for thrust in [0.02, 0.05, 0.1, 0.2, 0.4, 1.0] {
        let m = margins(&p, thrust, d.depth_kp, d.depth_ki);
        // The fixed PI: the schedule's gain divided out again.
        let (gain, _) = schedule(m.speed);
        let fixed = margins(&p, thrust, d.depth_kp / gain, d.depth_ki / gain);
        println!(
            "{thrust:<5} {:.3}   {:.3}      {:6.1} deg    {:5.2} ({:.2})              | {:6.1} deg    {:5.2}",
            m.speed,
            m.crossover,
            m.phase_margin_deg,
            m.gain_margin,
            m.phase_crossover,
            fixed.phase_margin_deg,
            fixed.gain_margin,
        );
        all.push(m);
    }
    // The design scan of docs/depth_control.md: DEPTH_SCAN=1 prints the margins at u_t = 0.1
    // and 1 for a grid of gains.
    if std::env::var("DEPTH_SCAN").is_ok() {
        for kp in [0.15, 0.2, 0.25, 0.3, 0.4, 0.5] {
            for ki in [0.005, 0.01, 0.02, 0.03, 0.05] {
                let (a, b) = (margins(&p, 0.1, kp, ki), margins(&p, 1.0, kp, ki));
                println!(
                    "kp {kp} ki {ki}: u_t 0.1 PM {:.1} GM {:.2} | u_t 1 PM {:.1} GM {:.2}",
                    a.phase_margin_deg, a.gain_margin, b.phase_margin_deg, b.gain_margin
                );
            }
        }
    }
    // A loop that keeps a gain margin of 2.5 (8 dB: the fin effectiveness, the pitch stiffness
    // and the hull's damping may each be off by tens of per cent) and a phase margin of 25
    // degrees at every speed; the unscheduled PI loses both above u_t = 0.2.
    for m in &all {
        assert!(m.phase_margin_deg > 25.0, "{m:?}");
        assert!(m.gain_margin > 2.5, "{m:?}");
    }
}

/// One boat in open water at thrust `thrust`, starting level at `start_depth` at its steady
/// speed, ideal measurements, the controller's default parameters (plus `extra` parameter
/// lines); its (time, depth) samples at 20 Hz.
fn fly(thrust: f64, start_depth: f64, duration: f64, extra: &str) -> Vec<(f64, f64)> {
    let vehicle = workspace().join("models/albacore.toml");
    let speed = VehicleParams::albacore().steady_speed(thrust);
    let text = format!(
        r#"
name = "envelope"
plant = "submarine"
duration = {duration:.1}
seed = 3
[submarine]
vehicle = "{}"
[vehicles]
count = 1
initial = [ {{ x = 0.0, y = 0.0, course = 0.0, depth = {start_depth}, speed = {speed} }} ]
[controller]
backend = "native"
[controller.parameters]
thrust = {thrust}
{extra}
[rates]
control_hz = 20
log_hz = 20
"#,
        vehicle.display()
    );
    let scenario = Scenario::from_toml_str(&text, Path::new("envelope.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    run_native(&scenario, dir.path());
    rows(&dir.path().join("timeseries.csv"), &["depth"], number)
        .into_iter()
        .map(|(t, _, c)| (t, c[0]))
        .collect()
}

/// Largest |depth - setpoint| from `from` on.
fn worst_after(track: &[(f64, f64)], setpoint: f64, from: f64) -> f64 {
    track
        .iter()
        .filter(|(t, _)| *t >= from)
        .map(|(_, d)| (d - setpoint).abs())
        .fold(0.0, f64::max)
}

#[test]
fn level_flight_holds_the_setpoint_at_every_thrust_of_the_envelope() {
    let setpoint = Params::default().depth_setpoint;
    let mut failures = Vec::new();
    for thrust in [0.05, 0.1, 0.2, 0.4, 1.0] {
        let track = fly(thrust, setpoint, 60.0, "");
        let last = worst_after(&track, setpoint, 50.0);
        let overall = worst_after(&track, setpoint, 0.0);
        let after20 = worst_after(&track, setpoint, 20.0);
        println!("u_t {thrust}: last 10 s within {last:.4} m, after 20 s {after20:.4} m, whole run {overall:.4} m");
        if last >= 0.05 {
            failures.push((thrust, last));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// One boat driven by the depth controller directly (no formation): the plant at 200 Hz,
/// the controller at 20 Hz on ideal depth and speed, rudder 0, thrust from the controller.
/// Flies `trim_time` s at `from` m (the integral finds the trim), then the setpoint steps to
/// the default setpoint; the (time since the step, depth) samples of the next `after` s.
fn step_response(thrust: f64, from: f64, trim_time: f64, after: f64) -> Vec<(f64, f64)> {
    use controller_fmu::control::{Controller, Inputs, OwnInputs};
    use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
    let p = VehicleParams::albacore();
    let mut fleet = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            p.clone(),
            InitialState {
                position: [0.0, 0.0, from],
                forward_speed: p.steady_speed(thrust),
                ..Default::default()
            },
        )
        .build()
        .unwrap();
    let target = Params::default();
    let mut params = Params {
        thrust,
        depth_setpoint: from,
        ..target.clone()
    };
    let mut c = Controller::new(params.clone(), 0).unwrap();
    let per_control = 10; // 200 Hz / 20 Hz
    let mut samples = Vec::new();
    let total = ((trim_time + after) / (DEFAULT_PHYSICS_DT * per_control as f64)).round() as usize;
    for k in 0..=total {
        let t = k as f64 * DEFAULT_PHYSICS_DT * per_control as f64;
        if k as f64 * 0.05 >= trim_time && params.depth_setpoint != target.depth_setpoint {
            params.depth_setpoint = target.depth_setpoint;
            c.set_params(params.clone()).unwrap();
        }
        let s = fleet.state(0);
        if t >= trim_time {
            samples.push((t - trim_time, s.depth));
        }
        let out = c.step(
            t,
            &Inputs {
                own: OwnInputs {
                    x: s.position[0],
                    y: s.position[1],
                    course: s.course,
                    speed: s.speed,
                    turn_rate: s.yaw_rate,
                    depth: s.depth,
                },
                neighbours: vec![],
            },
        );
        fleet.set_command(
            0,
            ActuatorCommand {
                thrust: out.thrust_cmd,
                rudder: 0.0,
                elevator: out.elevator_cmd,
            },
        );
        for _ in 0..per_control {
            fleet.step().unwrap();
        }
    }
    samples
}

#[test]
fn a_one_metre_step_settles_within_5_cm_in_20_s_with_under_20_percent_overshoot() {
    let setpoint = Params::default().depth_setpoint;
    let mut failures = Vec::new();
    for thrust in [0.1, 0.4, 0.05, 1.0] {
        // Trimmed for 60 s at 1 m above the setpoint, then told to dive 1 m.
        let track = step_response(thrust, setpoint - 1.0, 60.0, 40.0);
        let overshoot = track.iter().map(|(_, d)| d - setpoint).fold(0.0, f64::max);
        let settled = track
            .iter()
            .rev()
            .find(|(_, d)| (d - setpoint).abs() >= 0.05)
            .map(|(t, _)| *t)
            .unwrap_or(0.0);
        println!(
            "u_t {thrust}: overshoot {:.1} %, within 5 cm after {settled:.2} s",
            100.0 * overshoot
        );
        // Held to the bounds at 0.1 and 0.4 (docs/depth_control.md); the others are printed.
        if [0.1, 0.4].contains(&thrust) && (overshoot >= 0.2 || settled >= 20.0) {
            failures.push((thrust, overshoot, settled));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
