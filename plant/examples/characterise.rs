//! Prints the steady states of the Table 4.1 boat that controller tuning needs: cruise speed,
//! trim elevator to hold depth, steady turn rate and radius per rudder setting.
//!
//! `cargo run --release -p plant --example characterise [path/to/vehicle.toml]`
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example may unwrap

use plant::submarine::{ActuatorCommand, Fleet, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::vehicle::VehicleParams;

fn run(fleet: &mut Fleet, seconds: f64, mut control: impl FnMut(&Fleet) -> ActuatorCommand) {
    let steps = (seconds / fleet.dt()).round() as u64;
    for _ in 0..steps {
        let c = control(fleet);
        fleet.set_command(0, c);
        fleet.step().expect("no fault");
    }
}

fn main() {
    let params = match std::env::args().nth(1) {
        Some(p) => VehicleParams::from_file(std::path::Path::new(&p)).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        }),
        None => VehicleParams::albacore(),
    };
    println!("vehicle: {}", params.name);
    println!("net lift {:.3} N", params.net_lift());
    let thrust = 0.1;
    let init = InitialState {
        position: [0.0, 0.0, 3.0],
        forward_speed: params.steady_speed(thrust),
        ..Default::default()
    };
    // Depth hold with a PI loop on the elevator (u_e > 0 raises a moving boat): the integral
    // settles on the trim.
    let mut fleet = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(params.clone(), init)
        .build()
        .unwrap();
    // Elevator authority grows as u^2: scale the gains from those that work at 1.28 m/s.
    let schedule = |u: f64| (1.28 / u).powi(2);
    let (kp, ki) = (0.3, 0.05);
    let mut integral = 0.0;
    let dt = fleet.dt();
    run(&mut fleet, 120.0, |f| {
        let s = f.state(0);
        let error = s.depth - 3.0; // positive: too deep, raise
        integral += error * dt;
        ActuatorCommand {
            thrust,
            rudder: 0.0,
            elevator: (kp * error + ki * integral).clamp(-1.0, 1.0),
        }
    });
    let s = fleet.state(0);
    println!(
        "thrust {thrust}: trim elevator {:.4} (actual {:.4}), pitch {:.2} deg, speed {:.4} m/s \
         (hand calc {:.4}), depth {:.4} m",
        kp * (s.depth - 3.0) + ki * integral,
        fleet.actuators(0).elevator,
        s.pitch.to_degrees(),
        s.speed,
        params.steady_speed(thrust),
        s.depth
    );
    let trim = fleet.actuators(0).elevator;
    for thrust in [0.05, 0.1, 0.2, 0.5, 1.0] {
        let g = schedule(params.steady_speed(thrust));
        let (kp, ki) = (kp * g, ki * g);
        for rudder in [0.05, 0.1, 0.2, 0.3, 0.5, 1.0] {
            let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
                .vehicle(
                    params.clone(),
                    InitialState {
                        position: [0.0, 0.0, 3.0],
                        forward_speed: params.steady_speed(thrust),
                        ..Default::default()
                    },
                )
                .build()
                .unwrap();
            let mut integral = 0.0;
            run(&mut f, 60.0, |f| {
                let s = f.state(0);
                let error = s.depth - 3.0;
                integral += error * dt;
                ActuatorCommand {
                    thrust,
                    rudder,
                    elevator: (kp * error + ki * integral).clamp(-1.0, 1.0),
                }
            });
            let s = f.state(0);
            let r = s.yaw_rate;
            println!(
                "thrust {thrust:4} rudder {rudder:4}: yaw rate {:+.4} rad/s, speed {:.3} m/s, \
                 radius {:.2} m, sideslip {:+.2} deg, roll {:+.2} deg, depth {:.2}, elevator {:+.4} \
                 (straight-line trim at 0.1: {trim:.4})",
                r,
                s.speed,
                s.speed / r.abs(),
                s.sideslip.to_degrees(),
                s.roll.to_degrees(),
                s.depth,
                f.actuators(0).elevator
            );
        }
    }
}
