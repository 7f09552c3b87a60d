//! The rapier plant against an independent RK4 integration of the same 6-DOF equations
//! (tests/reference), on a 60 s run with thrust, a rudder step and a dive-plane step.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod reference;

use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::vehicle::{ActuatorDynamics, VehicleParams};
use reference::{euler_from_quat, norm, quat_from_euler, rk4_step, wrap, RefState};

/// The scripted command at time t (s): thrust throughout, rudder step at 10 s, dive planes at 30 s.
fn command(t: f64) -> (f64, f64, f64) {
    let rudder = if t >= 10.0 { 0.3 } else { 0.0 };
    let elevator = if t >= 30.0 { -0.15 } else { 0.0 };
    (0.1, rudder, elevator)
}

struct Errors {
    position: f64,
    heading_deg: f64,
    depth_travel: f64,
    heading_travel_deg: f64,
}

fn compare(mut params: VehicleParams, physics_dt: f64) -> Errors {
    // The reference applies commands as they are: make the plant's actuators ideal too.
    params.actuators.rudder = ActuatorDynamics::IDEAL;
    params.actuators.elevator = ActuatorDynamics::IDEAL;
    params.actuators.thrust = ActuatorDynamics::IDEAL;
    let init = InitialState {
        position: [1.0, -2.0, 3.0],
        // Start rolled and pitched so that the restoring moments and roll inertia take part.
        roll: 0.25,
        pitch: 0.1,
        yaw: 0.3,
        forward_speed: 1.0,
    };
    let mut fleet = FleetBuilder::new(physics_dt)
        .vehicle(params.clone(), init)
        .build()
        .unwrap();
    let mut r = RefState {
        x: init.position,
        v: [init.forward_speed, 0.0, 0.0],
        q: quat_from_euler(init.roll, init.pitch, init.yaw),
        w: [0.0; 3],
    };
    let h = 5e-4;
    let ref_per_plant = (physics_dt / h).round() as usize;
    assert!((ref_per_plant as f64 * h - physics_dt).abs() < 1e-12);
    let steps = (60.0 / physics_dt).round() as usize;
    let mut max_pos: f64 = 0.0;
    let mut max_heading: f64 = 0.0;
    let start_yaw = init.yaw;
    let mut heading_travel: f64 = 0.0;
    let mut depth_travel: f64 = 0.0;
    for n in 0..steps {
        let t = n as f64 * physics_dt;
        let u = command(t + 1e-9);
        fleet.set_command(
            0,
            ActuatorCommand {
                thrust: u.0,
                rudder: u.1,
                elevator: u.2,
            },
        );
        fleet.step().unwrap();
        for _ in 0..ref_per_plant {
            r = rk4_step(&params, &r, u, h);
        }
        let s = fleet.state(0);
        let dp = [
            s.position[0] - r.x[0],
            s.position[1] - r.x[1],
            s.position[2] - r.x[2],
        ];
        max_pos = max_pos.max(norm(dp));
        let (_, _, ref_yaw) = euler_from_quat(r.q);
        max_heading = max_heading.max(wrap(s.yaw - ref_yaw).abs());
        heading_travel = heading_travel.max(wrap(ref_yaw - start_yaw).abs());
        depth_travel = depth_travel.max((r.x[2] - init.position[2]).abs());
    }
    Errors {
        position: max_pos,
        heading_deg: max_heading.to_degrees(),
        depth_travel,
        heading_travel_deg: heading_travel.to_degrees(),
    }
}

#[test]
fn plant_matches_rk4_reference_table_4_1() {
    let e = compare(VehicleParams::albacore(), DEFAULT_PHYSICS_DT);
    println!(
        "Table 4.1, 200 Hz: max position error {:.3e} m, max heading error {:.3e} deg \
         (reference turned up to {:.0} deg, changed depth up to {:.2} m)",
        e.position, e.heading_deg, e.heading_travel_deg, e.depth_travel
    );
    // The run must actually turn and change depth, or the comparison means little.
    assert!(e.heading_travel_deg > 90.0);
    assert!(e.depth_travel > 0.5);
    assert!(e.position < 0.02, "position error {} m", e.position);
    assert!(e.heading_deg < 1.0, "heading error {} deg", e.heading_deg);
}

#[test]
fn plant_matches_rk4_reference_spheroid_inertia() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/albacore_spheroid.toml"
    );
    let params = VehicleParams::from_file(std::path::Path::new(path)).unwrap();
    let e = compare(params, DEFAULT_PHYSICS_DT);
    println!(
        "I1 = 0.0212, 200 Hz: max position error {:.3e} m, max heading error {:.3e} deg",
        e.position, e.heading_deg
    );
    assert!(e.position < 0.02, "position error {} m", e.position);
    assert!(e.heading_deg < 1.0, "heading error {} deg", e.heading_deg);
}

#[test]
fn error_is_discretisation_and_halves_with_the_physics_step() {
    // rapier moves each body with the velocity at the end of each substep (semi-implicit Euler,
    // first order); the mid-step wrench removes the lag of the forces but not that. So the
    // difference to RK4 must shrink in proportion to dt: it is discretisation, not a modelling
    // difference between the plant and the reference.
    let p = VehicleParams::albacore();
    let coarse = compare(p.clone(), 1.0 / 100.0);
    let fine = compare(p.clone(), 1.0 / 200.0);
    let finer = compare(p, 1.0 / 400.0);
    println!(
        "position error: 100 Hz {:.3e} m, 200 Hz {:.3e} m, 400 Hz {:.3e} m; heading: {:.3e}, {:.3e}, {:.3e} deg",
        coarse.position, fine.position, finer.position, coarse.heading_deg, fine.heading_deg, finer.heading_deg
    );
    for (a, b) in [(&coarse, &fine), (&fine, &finer)] {
        let ratio = a.position / b.position;
        assert!(ratio > 1.8, "position error ratio {ratio} for halving dt");
        let ratio = a.heading_deg / b.heading_deg;
        assert!(ratio > 1.8, "heading error ratio {ratio} for halving dt");
    }
}
