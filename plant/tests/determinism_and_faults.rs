//! Same inputs give the same bytes; a NaN or runaway state is reported with vehicle and time.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::mocap::{MocapConfig, MotionCapture};
use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::vehicle::VehicleParams;

fn boat(x: f64, yaw: f64) -> InitialState {
    InitialState {
        position: [x, 0.0, 3.0],
        yaw,
        forward_speed: 1.0,
        ..Default::default()
    }
}

/// A 3-boat, 20 s run with noisy, lossy motion capture; every number as bytes.
fn run(seed: u64) -> Vec<u8> {
    let p = VehicleParams::albacore();
    let mut fleet = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(p.clone(), boat(0.0, 0.0))
        .vehicle(p.clone(), boat(5.0, 1.0))
        .vehicle(p, boat(-5.0, -2.0))
        .build()
        .unwrap();
    let config = MocapConfig {
        position_noise_std: 0.005,
        attitude_noise_std: 0.01,
        dropout_probability: 0.02,
        dropout_mean_duration: 0.3,
        derived: true,
    };
    let mut mocap = MotionCapture::new(config, 3, seed);
    let mut bytes = Vec::new();
    let mut push = |x: f64| bytes.extend_from_slice(&x.to_le_bytes());
    for n in 0..4000u32 {
        for k in 0..3 {
            let t = n as f64 * 0.005;
            fleet.set_command(
                k,
                ActuatorCommand {
                    thrust: 0.1 + 0.05 * k as f64,
                    rudder: (0.3 * t + k as f64).sin() * 0.4,
                    elevator: -0.06,
                },
            );
        }
        fleet.step().unwrap();
        if n % 10 == 9 {
            for m in mocap.measure(fleet.time(), &fleet.states()) {
                for x in [
                    m.x,
                    m.y,
                    m.depth,
                    m.roll,
                    m.pitch,
                    m.yaw,
                    m.course,
                    m.speed,
                    m.turn_rate,
                ] {
                    push(x);
                }
                push(m.valid as u8 as f64);
            }
            for s in fleet.states() {
                for x in s.position.iter().chain(&s.velocity).chain(&s.body_rates) {
                    push(*x);
                }
            }
        }
    }
    bytes
}

#[test]
fn same_seed_same_bytes() {
    let a = run(7);
    let b = run(7);
    assert_eq!(a, b);
    let c = run(8);
    assert_ne!(a, c, "the seed must matter");
}

#[test]
fn nan_command_is_a_fault_naming_vehicle_and_time() {
    let p = VehicleParams::albacore();
    let mut fleet = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(p.clone(), boat(0.0, 0.0))
        .vehicle(p, boat(5.0, 0.0))
        .build()
        .unwrap();
    for _ in 0..100 {
        fleet.step().unwrap();
    }
    fleet.set_command(
        1,
        ActuatorCommand {
            thrust: 0.1,
            rudder: f64::NAN,
            elevator: 0.0,
        },
    );
    let fault = fleet.step().unwrap_err();
    println!("{fault}");
    assert_eq!(fault.vehicle, 1);
    assert!((fault.time - 0.5).abs() < 1e-12);
    assert!(fault.last_good.is_finite());
    assert!(fault.to_string().contains("vehicle 1"));
    // The fleet stays stopped.
    assert_eq!(fleet.step().unwrap_err(), fault);
}

#[test]
fn runaway_state_is_a_fault_naming_vehicle_and_time() {
    let p = VehicleParams::albacore();
    let mut rocket = p.clone();
    rocket.max_thrust = 1.0e5;
    let mut fleet = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(p, boat(0.0, 0.0))
        .vehicle(rocket, boat(5.0, 0.0))
        .build()
        .unwrap();
    fleet.set_command(
        0,
        ActuatorCommand {
            thrust: 0.1,
            rudder: 0.0,
            elevator: 0.0,
        },
    );
    fleet.set_command(
        1,
        ActuatorCommand {
            thrust: 1.0,
            rudder: 0.0,
            elevator: 0.0,
        },
    );
    let fault = loop {
        if let Err(f) = fleet.step() {
            break f;
        }
        assert!(fleet.time() < 10.0, "no fault reported");
    };
    println!("{fault}");
    assert_eq!(fault.vehicle, 1);
    // 1e5 N on 7.79 kg passes 50 m/s after about 50 / 12800 s = 4 ms: the first steps.
    assert!(fault.time < 0.05);
    assert!(fault.message.contains("speed"));
    let v = fault.last_good.velocity;
    assert!((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() <= 50.0);
}

#[test]
fn bad_build_inputs_are_errors() {
    let p = VehicleParams::albacore();
    assert!(FleetBuilder::new(0.0).build().is_err());
    assert!(FleetBuilder::new(f64::NAN).build().is_err());
    let mut bad = boat(0.0, 0.0);
    bad.position[1] = f64::INFINITY;
    let e = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(p.clone(), boat(0.0, 0.0))
        .vehicle(p, bad)
        .build()
        .err()
        .unwrap();
    assert!(e.to_string().contains("vehicle 1"), "{e}");
}

#[test]
fn fleet_and_sensors_can_move_between_threads() {
    fn is_send<T: Send>() {}
    is_send::<plant::submarine::Fleet>();
    is_send::<MotionCapture>();
    is_send::<plant::autopilot::YawRateAutopilot>();
}
