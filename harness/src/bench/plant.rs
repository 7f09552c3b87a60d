//! Plant: the cost of one physics step per vehicle, the rapier [`Fleet`] against the RK4
//! floor of [`super::rk4`] (the same equations and force model, four force evaluations per
//! step and nothing else), in open water and with the tank's colliders.

use std::time::Instant;

use plant::forces::ActuatorPositions;
use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::tank::TankSpec;
use plant::vehicle::VehicleParams;
use rapier3d_f64::glamx::{DQuat, DVec3};

use super::rk4::{rk4_step, RigidState};
use super::stats::{samples, seconds_since, Spread};
use super::table::Table;
use super::Sizes;

/// The fleet sizes of the plant rows.
const FLEET_SIZES: [usize; 3] = [1, 5, 16];

/// The command every vehicle flies: cruise thrust, a steady turn, a little dive plane.
const COMMAND: ActuatorCommand = ActuatorCommand {
    thrust: 0.1,
    rudder: -0.2,
    elevator: -0.06,
};

/// Where vehicle `k` of `n` starts: on a 3 m circle at mid depth, in two layers 1.5 m apart,
/// heading along the circle at cruise speed.
fn initial(k: usize, n: usize) -> InitialState {
    let angle = k as f64 / n as f64 * std::f64::consts::TAU;
    InitialState {
        position: [
            3.0 * angle.cos(),
            3.0 * angle.sin(),
            3.0 + 1.5 * (k % 2) as f64,
        ],
        yaw: angle + std::f64::consts::FRAC_PI_2,
        forward_speed: 1.28,
        ..Default::default()
    }
}

/// Seconds per vehicle-step of the rapier fleet of `n` vehicles, `tank` or open water.
fn fleet_cost(n: usize, tank: bool, steps: usize) -> Result<f64, String> {
    let params = VehicleParams::albacore();
    let mut builder = FleetBuilder::new(DEFAULT_PHYSICS_DT);
    for k in 0..n {
        builder = builder.vehicle(params.clone(), initial(k, n));
    }
    let mut fleet = builder
        .tank(tank.then(TankSpec::default))
        .build()
        .map_err(|e| format!("plant bench: building {n} vehicles: {e}"))?;
    for k in 0..n {
        fleet.set_command(k, COMMAND);
    }
    let start = Instant::now();
    for _ in 0..steps {
        fleet.step().map_err(|e| format!("plant bench: {e}"))?;
    }
    Ok(seconds_since(start) / (steps * n) as f64)
}

/// Seconds per vehicle-step of the RK4 floor, `n` vehicles stepped one after the other.
fn rk4_cost(n: usize, steps: usize) -> Result<f64, String> {
    let params = VehicleParams::albacore();
    let act = ActuatorPositions {
        thrust: COMMAND.thrust,
        rudder: COMMAND.rudder,
        elevator: COMMAND.elevator,
    };
    let mut states: Vec<RigidState> = (0..n)
        .map(|k| {
            let i = initial(k, n);
            RigidState {
                position: DVec3::from_array(i.position),
                velocity_body: DVec3::X * i.forward_speed,
                attitude: DQuat::from_rotation_z(i.yaw),
                body_rates: DVec3::ZERO,
            }
        })
        .collect();
    let start = Instant::now();
    for _ in 0..steps {
        for s in states.iter_mut() {
            *s = rk4_step(&params, s, &act, DEFAULT_PHYSICS_DT);
        }
    }
    let cost = seconds_since(start) / (steps * n) as f64;
    let s = std::hint::black_box(&states[0]);
    if !s.position.is_finite() {
        return Err("plant bench: the RK4 floor diverged".into());
    }
    Ok(cost)
}

/// The plant section.
pub fn section(sizes: &Sizes) -> Result<Table, String> {
    let steps = sizes.plant_steps;
    let mut table = Table::new(
        "Plant: cost per vehicle per physics step (200 Hz)",
        &["case", "vehicles", "us per vehicle-step", "x RK4 floor"],
    );
    let floor = Spread::of(&samples(sizes.repeat, || rk4_cost(5, steps))?).scaled(1e6);
    table.row(vec![
        "RK4 floor, same force model".into(),
        "5".into(),
        floor.show(""),
        "1".into(),
    ]);
    for tank in [false, true] {
        for n in FLEET_SIZES {
            if tank && n == 1 {
                continue;
            }
            let cost =
                Spread::of(&samples(sizes.repeat, || fleet_cost(n, tank, steps))?).scaled(1e6);
            table.row(vec![
                if tank {
                    "rapier Fleet, tank colliders".into()
                } else {
                    "rapier Fleet, open water".into()
                },
                n.to_string(),
                cost.show(""),
                format!("{:.2}", cost.median / floor.median),
            ]);
        }
    }
    table.note(format!(
        "{steps} steps per sample; median [min, max] over {} samples; target: the rapier Fleet within 3x of the RK4 floor",
        sizes.repeat
    ));
    table.note("RK4 floor: one classical RK4 step of the same equations and plant::forces::body_wrench (4 force evaluations), ideal actuators, no engine");
    Ok(table)
}
