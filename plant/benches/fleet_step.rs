//! Cost of one fleet step, printed (not asserted: the machines are shared and noisy).
//!
//! `cargo bench -p plant --bench fleet_step`
#![allow(clippy::unwrap_used, clippy::expect_used)] // a bench may unwrap

use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::tank::TankSpec;
use plant::vehicle::VehicleParams;
use std::time::Instant;

fn main() {
    let p = VehicleParams::albacore();
    for tank in [false, true] {
        for n in [1usize, 2, 4, 8, 16] {
            let mut b = FleetBuilder::new(DEFAULT_PHYSICS_DT);
            for k in 0..n {
                let angle = k as f64 / n as f64 * std::f64::consts::TAU;
                b = b.vehicle(
                    p.clone(),
                    InitialState {
                        position: [3.0 * angle.cos(), 3.0 * angle.sin(), 3.0],
                        yaw: angle + 1.6,
                        forward_speed: 1.28,
                        ..Default::default()
                    },
                );
            }
            let mut fleet = b.tank(tank.then(TankSpec::default)).build().unwrap();
            for k in 0..n {
                fleet.set_command(
                    k,
                    ActuatorCommand {
                        thrust: 0.1,
                        rudder: -0.2,
                        elevator: -0.06,
                    },
                );
            }
            let steps = 20_000;
            let start = Instant::now();
            for _ in 0..steps {
                fleet.step().unwrap();
            }
            let per_step = start.elapsed().as_secs_f64() / steps as f64;
            println!(
                "{:>10} N = {n:2}: {:7.2} us per step, {:6.2} us per vehicle, {:6.0}x real time at 200 Hz",
                if tank { "tank" } else { "open water" },
                per_step * 1e6,
                per_step * 1e6 / n as f64,
                DEFAULT_PHYSICS_DT / per_step
            );
        }
    }
}
