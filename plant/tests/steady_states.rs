//! Steady states of the plant against hand calculations from (4.1), deep under water (30 m:
//! a rising boat stays clear of the free surface for the length of every test).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::submarine::{
    ActuatorCommand, Fleet, FleetBuilder, InitialMotion, InitialState, DEFAULT_PHYSICS_DT,
};
use plant::vehicle::{RotationalDamping, VehicleParams};
use std::f64::consts::{FRAC_PI_4, PI};

fn fleet(params: &VehicleParams, init: InitialState) -> Fleet {
    FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(params.clone(), init)
        .build()
        .unwrap()
}

fn run(f: &mut Fleet, seconds: f64) {
    for _ in 0..(seconds / f.dt()).round() as usize {
        f.step().unwrap();
    }
}

fn at_depth(forward_speed: f64) -> InitialState {
    InitialState {
        position: [0.0, 0.0, 30.0],
        forward_speed,
        ..Default::default()
    }
}

#[test]
fn steady_forward_speed_matches_hand_calculation() {
    let p = VehicleParams::albacore();
    for thrust in [0.1, 0.5, 1.0] {
        let mut f = fleet(&p, at_depth(0.0));
        f.set_command(
            0,
            ActuatorCommand {
                thrust,
                rudder: 0.0,
                elevator: 0.0,
            },
        );
        run(&mut f, 60.0);
        let s = f.state(0);
        // 35 u_t = q1 S1 Cd1, q1 = rho u^2 / 2.
        let hand = (2.0 * 35.0 * thrust / (998.0 * 0.0214 * 0.2)).sqrt();
        let u = s.velocity_body[0];
        println!("thrust {thrust}: u = {u:.6} m/s, hand {hand:.6} m/s");
        assert!(((u - hand) / hand).abs() < 0.005, "u {u} vs {hand}");
        // Level the whole time: (4.1) has no pitching moment in straight flight.
        assert!(s.pitch.abs() < 1e-9 && s.roll.abs() < 1e-9);
    }
}

#[test]
fn stopped_boat_rises_at_terminal_speed_and_stays_upright() {
    let p = VehicleParams::albacore();
    let mut f = fleet(&p, at_depth(0.0));
    run(&mut f, 20.0);
    let s = f.state(0);
    // Net lift (rho V - m) g = q3 S3 Cd3 with q3 = rho w^2 / 2.
    let lift: f64 = (998.0 * 7.845e-3 - 7.79) * 9.81;
    let hand = (2.0 * lift / (998.0 * 0.128 * 1.0)).sqrt();
    let rise = -s.velocity[2];
    println!("rising at {rise:.6} m/s, hand {hand:.6} m/s");
    assert!(((rise - hand) / hand).abs() < 0.005);
    assert!(s.roll.abs() < 1e-9 && s.pitch.abs() < 1e-9);
    assert!(s.speed < 1e-9);
    // Upright even when it starts tilted: the centre of buoyancy above the centre of mass.
    let mut f = fleet(
        &p,
        InitialState {
            position: [0.0, 0.0, 30.0],
            roll: 0.3,
            pitch: -0.2,
            ..Default::default()
        },
    );
    run(&mut f, 60.0);
    let s = f.state(0);
    assert!(
        s.roll.abs() < 0.01 && s.pitch.abs() < 1e-3,
        "roll {} pitch {}",
        s.roll,
        s.pitch
    );
    assert!(((-s.velocity[2] - hand) / hand).abs() < 0.005);
}

/// Times of upward zero crossings of `x`, linearly interpolated.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len())
        .filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]))
        .collect()
}

#[test]
fn rolled_or_pitched_boat_at_rest_returns_level_at_the_restoring_frequency() {
    let p = VehicleParams::albacore();
    // Linearised: I phi'' + c phi' + rho V g h phi = 0 with h = 1 cm (CB above CM).
    let stiffness: f64 = 998.0 * 7.845e-3 * 9.81 * 0.01;
    for (axis, inertia, damping) in [(0, 0.212_f64, 0.087_f64), (1, 0.393, 0.2)] {
        let angle0 = 0.05;
        let init = InitialState {
            position: [0.0, 0.0, 30.0],
            roll: if axis == 0 { angle0 } else { 0.0 },
            pitch: if axis == 1 { angle0 } else { 0.0 },
            ..Default::default()
        };
        let mut f = fleet(&p, init);
        let (mut t, mut a) = (Vec::new(), Vec::new());
        for _ in 0..(60.0 / f.dt()) as usize {
            f.step().unwrap();
            let s = f.state(0);
            t.push(f.time());
            a.push(if axis == 0 { s.roll } else { s.pitch });
        }
        let wn = (stiffness / inertia).sqrt();
        let zeta = damping / (2.0 * (stiffness * inertia).sqrt());
        let hand_period = 2.0 * PI / (wn * (1.0 - zeta * zeta).sqrt());
        let c = upward_crossings(&t, &a);
        let period = c[1] - c[0];
        let last = a.last().unwrap().abs();
        println!(
            "axis {axis}: period {period:.4} s, hand {hand_period:.4} s (zeta {zeta:.3}); |angle| at 60 s {last:.2e}"
        );
        assert!((period - hand_period).abs() < 0.02 * hand_period);
        assert!(last < 1e-3 * angle0.max(1.0));
    }
}

#[test]
fn steady_turn_settles_and_balances_moment_and_side_force() {
    let p = VehicleParams::albacore();
    let (thrust, rudder) = (0.1, 0.3);
    let mut f = fleet(&p, at_depth(p.steady_speed(thrust)));
    f.set_command(
        0,
        ActuatorCommand {
            thrust,
            rudder,
            elevator: 0.0,
        },
    );
    run(&mut f, 30.0);
    let a = f.state(0);
    run(&mut f, 10.0);
    let s = f.state(0);
    let [u, v, _] = s.velocity_body;
    let r = s.body_rates[2];
    println!(
        "steady turn: r = {r:.6} rad/s, u = {u:.4}, v = {v:.4}, radius {:.3} m",
        s.speed / r.abs()
    );
    // Settled: nothing changes over the last 10 s.
    assert!((a.body_rates[2] - r).abs() < 1e-6 && (a.speed - s.speed).abs() < 1e-6);
    // Turning to port (negative yaw rate) for a positive rudder: (4.1)'s sign.
    assert!(r < -0.1);
    // Yaw moment balance, by hand: x_f * 2 q1 Sr sin(u_r pi/4) = damping.
    let q1 = 0.5 * 998.0 * u * u;
    let rudder_force = 2.0 * q1 * 0.0019 * (rudder * FRAC_PI_4).sin();
    let d: RotationalDamping = p.rotational_damping;
    let damping = d.linear[2] * r + d.speed[2] * u * r + d.quadratic[2] * r * r.abs();
    let residual = -0.42 * rudder_force - damping;
    assert!(
        residual.abs() < 1e-4 * (0.42 * rudder_force),
        "yaw moment residual {residual}"
    );
    // Side force: m (r u - p w) = F_r - q2 S2 Cd2 (body frame, steady).
    let q2 = 0.5 * 998.0 * v * v.abs();
    let side = rudder_force - q2 * 0.128 * 1.0;
    let centripetal = 7.79 * r * u;
    assert!(
        (side - centripetal).abs() < 1e-3 * centripetal.abs(),
        "{side} vs {centripetal}"
    );
}

#[test]
fn free_rotation_conserves_angular_momentum_and_precesses_as_a_symmetric_top() {
    let mut p = VehicleParams::albacore();
    // No forces at all.
    p.gravity = 0.0;
    p.drag_coefficients = [0.0; 3];
    p.max_thrust = 0.0;
    p.rudder_area = 0.0;
    p.elevator_area = 0.0;
    p.rotational_damping = RotationalDamping {
        linear: [0.0; 3],
        speed: [0.0; 3],
        quadratic: [0.0; 3],
    };
    let rates0 = [1.5, 0.8, 0.0];
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle_in_motion(
            p.clone(),
            InitialState {
                position: [0.0, 0.0, 30.0],
                ..Default::default()
            },
            InitialMotion {
                velocity_body: [0.0; 3],
                body_rates: rates0,
            },
        )
        .build()
        .unwrap();
    let momentum = |f: &Fleet| {
        let s = f.state(0);
        let w = s.body_rates;
        let hb = [
            p.inertia[0] * w[0],
            p.inertia[1] * w[1],
            p.inertia[2] * w[2],
        ];
        let q = s.attitude();
        q * plant_glam::DVec3::from_array(hb)
    };
    let h0 = momentum(&f);
    let seconds = 20.0;
    let mut worst: f64 = 0.0;
    for _ in 0..(seconds / f.dt()) as usize {
        f.step().unwrap();
        worst = worst.max((momentum(&f) - h0).length() / h0.length());
    }
    // Symmetric top (I2 = I3 = I): Euler's equations give p' = 0, q' = lambda r, r' = -lambda q
    // with lambda = (I - I1) p / I, so (q, r) turns at -lambda in the body frame.
    let s = f.state(0);
    let lambda = (0.393 - 0.212) / 0.393 * rates0[0];
    let angle = s.body_rates[2].atan2(s.body_rates[1]);
    let expected = plant_wrap(-lambda * seconds);
    println!(
        "free rotation: worst |dH|/|H| {worst:.2e}; p {:.6} (was {}); transverse angle {angle:.4} vs {expected:.4}",
        s.body_rates[0], rates0[0]
    );
    assert!(worst < 1e-3, "angular momentum drift {worst}");
    // rapier integrates the gyroscopic term explicitly, first order, rescaled to keep |I w|:
    // at 200 Hz, 20 s and |w| = 1.7 rad/s, p drifts 0.3 % and the precession angle (13.8 rad) 0.15 % (measured);
    // these bounds catch a missing or wrong-signed term (which would be off by 100 %).
    assert!((s.body_rates[0] - rates0[0]).abs() < 0.005 * rates0[0]);
    assert!(
        plant_wrap(angle - expected).abs() < 0.005 * lambda * seconds,
        "precession angle {angle} vs {expected}"
    );
}

use plant::state::wrap_angle as plant_wrap;
use rapier3d_f64::glamx as plant_glam;
