//! The bench's RK4 floor (harness::bench::rk4, on plant::forces) integrates the same
//! equations as the plant's independent reference model (plant/tests/reference, written
//! from the text with its own force code and quaternion algebra): stepped side by side with
//! the same step, the two trajectories agree to rounding.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

#[path = "../../plant/tests/reference/mod.rs"]
mod reference;

use harness::bench::rk4::{rk4_step, RigidState};
use plant::forces::ActuatorCommand;
use plant::vehicle::VehicleParams;
use rapier3d_f64::glamx::{DQuat, DVec3};
use reference::{quat_from_euler, RefState};

#[test]
fn rk4_floor_follows_the_reference_model() {
    let params = VehicleParams::albacore();
    let (roll, pitch, yaw) = (0.25, 0.1, 0.3);
    let q = quat_from_euler(roll, pitch, yaw);
    let mut theirs = RefState {
        x: [1.0, -2.0, 3.0],
        v: [1.2, 0.1, -0.05],
        q,
        w: [0.2, -0.1, 0.3],
    };
    let mut ours = RigidState {
        position: DVec3::from_array(theirs.x),
        velocity_body: DVec3::from_array(theirs.v),
        attitude: DQuat::from_xyzw(q[1], q[2], q[3], q[0]),
        body_rates: DVec3::from_array(theirs.w),
    };
    let h = 0.005;
    let mut max_position_error: f64 = 0.0;
    let mut max_rate_error: f64 = 0.0;
    let mut path_length = 0.0;
    for n in 0..4000 {
        // Thrust throughout, a rudder step at 5 s, dive planes at 12 s.
        let t = n as f64 * h;
        let u = (
            0.1,
            if t >= 5.0 { 0.3 } else { 0.0 },
            if t >= 12.0 { -0.15 } else { 0.0 },
        );
        let act = ActuatorCommand {
            thrust: u.0,
            rudder: u.1,
            elevator: u.2,
        };
        let before = ours.position;
        ours = rk4_step(&params, &ours, &act, h);
        path_length += (ours.position - before).length();
        theirs = reference::rk4_step(&params, &theirs, u, h);
        max_position_error =
            max_position_error.max((ours.position - DVec3::from_array(theirs.x)).length());
        max_rate_error =
            max_rate_error.max((ours.body_rates - DVec3::from_array(theirs.w)).length());
    }
    // 20 s of a turning, diving boat: it has travelled over 20 m and turns; the two
    // integrations differ only by rounding.
    assert!(path_length > 20.0, "the boat travelled {path_length} m");
    assert!(
        ours.body_rates.z.abs() > 0.05,
        "the boat turns: {}",
        ours.body_rates
    );
    assert!(
        max_position_error < 1e-9,
        "position differs by {max_position_error} m"
    );
    assert!(
        max_rate_error < 1e-9,
        "body rates differ by {max_rate_error} rad/s"
    );
    let dq = ours.attitude - DQuat::from_xyzw(theirs.q[1], theirs.q[2], theirs.q[3], theirs.q[0]);
    assert!(dq.length() < 1e-9, "attitude differs by {dq}");
}
