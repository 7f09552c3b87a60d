//! The yaw-rate autopilot (figure 5.4) in closed loop with the plant at cruise speed.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::autopilot::YawRateAutopilot;
use plant::submarine::{ActuatorCommand, Fleet, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::vehicle::VehicleParams;

const THRUST: f64 = 0.1;

fn cruising_fleet(params: &VehicleParams) -> Fleet {
    FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            params.clone(),
            InitialState {
                position: [0.0, 0.0, 3.0],
                forward_speed: params.steady_speed(THRUST),
                ..Default::default()
            },
        )
        .build()
        .unwrap()
}

/// Runs the autopilot at 50 Hz (every 4th physics step) for `seconds`; returns the yaw rates
/// (gyro, body r) of the last 5 s and the last rudder output.
fn closed_loop(ap: &mut YawRateAutopilot, cmd: f64, seconds: f64) -> (Vec<f64>, f64) {
    let params = VehicleParams::albacore();
    let mut fleet = cruising_fleet(&params);
    let per_tick = (ap.period / fleet.dt()).round() as usize;
    let steps = (seconds / fleet.dt()).round() as usize;
    let mut rudder = 0.0;
    let mut tail = Vec::new();
    for n in 0..steps {
        if n % per_tick == 0 {
            rudder = ap.update(Some(cmd), fleet.state(0).body_rates[2]);
        }
        fleet.set_command(
            0,
            ActuatorCommand {
                thrust: THRUST,
                rudder,
                elevator: 0.0,
            },
        );
        fleet.step().unwrap();
        if fleet.time() > seconds - 5.0 {
            tail.push(fleet.state(0).body_rates[2]);
        }
    }
    (tail, rudder)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn tracks_commanded_turn_rate_within_5_percent_at_cruise() {
    let params = VehicleParams::albacore();
    for cmd in [0.05, 0.2, -0.3] {
        let mut ap = YawRateAutopilot::new(&params);
        let (tail, rudder) = closed_loop(&mut ap, cmd, 40.0);
        let r = mean(&tail);
        let spread = tail.iter().cloned().fold(f64::MIN, f64::max)
            - tail.iter().cloned().fold(f64::MAX, f64::min);
        println!("cmd {cmd:+.3} rad/s: steady yaw rate {r:+.5}, spread {spread:.2e}, rudder {rudder:+.4}");
        assert!(((r - cmd) / cmd).abs() < 0.05, "cmd {cmd}: yaw rate {r}");
        assert!(
            spread < 0.05 * cmd.abs(),
            "cmd {cmd}: still oscillating, spread {spread}"
        );
        // A positive command turns to starboard, which under (4.1) needs a negative rudder.
        assert_eq!(rudder.signum(), -cmd.signum());
    }
}

#[test]
fn proportional_loop_settles_where_the_open_loop_map_says() {
    // The thesis's pure P loop: r = G(u_r) with u_r = -k (cmd - r). Check the closed-loop
    // equilibrium against an open-loop run at the same rudder.
    let params = VehicleParams::albacore();
    let mut ap = YawRateAutopilot::new(&params);
    ap.integral_gain = 0.0;
    ap.gain = 3.0;
    let cmd = 0.2;
    let (tail, rudder) = closed_loop(&mut ap, cmd, 40.0);
    let r_closed = mean(&tail);
    assert!((rudder - (-3.0 * (cmd - r_closed))).abs() < 1e-3);
    let mut fleet = cruising_fleet(&params);
    fleet.set_command(
        0,
        ActuatorCommand {
            thrust: THRUST,
            rudder,
            elevator: 0.0,
        },
    );
    for _ in 0..(40.0 / fleet.dt()) as usize {
        fleet.step().unwrap();
    }
    let r_open = fleet.state(0).body_rates[2];
    let error = (cmd - r_closed) / cmd;
    println!("P only, k = 3: yaw rate {r_closed:.5} (error {:.1} %), open loop at rudder {rudder:.4}: {r_open:.5}", 100.0 * error);
    assert!((r_open - r_closed).abs() < 0.01 * r_closed.abs());
    // And the P loop does leave a real steady-state error (the reason for the integral).
    assert!(error > 0.05);
}

#[test]
fn holds_the_last_command_when_the_link_drops() {
    let params = VehicleParams::albacore();
    let mut ap = YawRateAutopilot::new(&params);
    ap.integral_gain = 0.0;
    let a = ap.update(Some(0.2), 0.0);
    let b = ap.update(None, 0.0);
    assert_eq!(a, b);
    assert_eq!(ap.command(), 0.2);
    assert!((b - (-ap.gain * 0.2)).abs() < 1e-12);
    // NaN on the link counts as no command.
    ap.update(Some(f64::NAN), 0.0);
    assert_eq!(ap.command(), 0.2);
    // Saturation at the fin limit.
    assert_eq!(ap.update(Some(100.0), 0.0), -1.0);
}
