//! Plant: the cost of one physics step per vehicle, the rapier [`plant::submarine::Fleet`]
//! against the RK4 floor of [`super::rk4`] (the same equations and force model, four force
//! evaluations per step and nothing else): in open water on the fast path (the default), in
//! open water through rapier's pipeline every step (as the plant stepped before the fast path,
//! without colliders), and with the tank's colliders.

use anyhow::{anyhow, Context as _};
use std::time::Instant;

use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, Stepping, DEFAULT_PHYSICS_DT};
use plant::tank::TankSpec;
use plant::vehicle::VehicleParams;
use rapier3d_f64::glamx::{DQuat, DVec3};

use super::rk4::{rk4_step, RigidState};
use super::stats::{samples, seconds_since, Spread};
use super::table::Table;
use super::Sizes;

/// The fleet sizes of the open-water rows.
const FLEET_SIZES: [usize; 4] = [1, 5, 16, 64];

/// The fleet sizes of the tank rows (64 boats do not fit the tank's 15 m).
const TANK_SIZES: [usize; 2] = [5, 16];

/// The command every vehicle flies: cruise thrust, a steady turn, a little dive plane.
const COMMAND: ActuatorCommand = ActuatorCommand {
    thrust: 0.1,
    rudder: -0.2,
    elevator: -0.06,
};

/// Where vehicle `k` of `n` starts in open water: on a grid 3 m apart, eight to a row, in two
/// layers 1.5 m apart, all heading the same way at cruise speed. With one command for all, each
/// boat flies the others' path shifted, so no two ever come near (no contact to solve).
fn grid(k: usize) -> InitialState {
    InitialState {
        position: [
            3.0 * (k % 8) as f64,
            3.0 * (k / 8) as f64,
            3.0 + 1.5 * (k % 2) as f64,
        ],
        yaw: 0.3,
        forward_speed: 1.28,
        ..Default::default()
    }
}

/// Where vehicle `k` of `n` starts in the tank: on a 3 m circle at mid depth, in two layers
/// 1.5 m apart, heading along the circle at cruise speed.
fn circle(k: usize, n: usize) -> InitialState {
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

/// The fleets the plant rows measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// Open water with the hulls' colliders, the default stepping.
    FastPath,
    /// Open water without colliders, every step through `PhysicsWorld::step`.
    Pipeline,
    /// The tank's colliders.
    Tank,
}

impl Case {
    /// The case named `name`: `fast`, `pipeline` or `tank`.
    pub fn named(name: &str) -> Option<Case> {
        match name {
            "fast" => Some(Case::FastPath),
            "pipeline" => Some(Case::Pipeline),
            "tank" => Some(Case::Tank),
            _ => None,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Case::FastPath => "rapier Fleet, open water, fast path (default)",
            Case::Pipeline => "rapier Fleet, open water, PhysicsWorld::step every step",
            Case::Tank => "rapier Fleet, tank colliders",
        }
    }
}

/// Seconds per vehicle-step of the rapier fleet of `n` vehicles, and the share of its steps
/// that went through rapier's pipeline.
pub fn fleet_cost(case: Case, n: usize, steps: usize) -> anyhow::Result<(f64, f64)> {
    let params = VehicleParams::albacore();
    let mut builder = FleetBuilder::new(DEFAULT_PHYSICS_DT);
    for k in 0..n {
        let initial = match case {
            Case::Tank => circle(k, n),
            _ => grid(k),
        };
        builder = builder.vehicle(params.clone(), initial);
    }
    let builder = match case {
        Case::FastPath => builder,
        Case::Pipeline => builder.hull_contacts(false).stepping(Stepping::Pipeline),
        Case::Tank => builder.tank(Some(TankSpec::default())),
    };
    let mut fleet = builder
        .build()
        .map_err(|e| anyhow!("plant bench: building {n} vehicles: {e}"))?;
    for k in 0..n {
        fleet.set_command(k, COMMAND);
    }
    let start = Instant::now();
    for _ in 0..steps {
        fleet.step().context("plant bench")?;
    }
    let cost = seconds_since(start) / (steps * n) as f64;
    Ok((cost, fleet.pipeline_steps() as f64 / steps as f64))
}

/// Seconds per vehicle-step of the RK4 floor, `n` vehicles stepped one after the other.
pub fn rk4_cost(n: usize, steps: usize) -> anyhow::Result<f64> {
    let params = VehicleParams::albacore();
    let act = ActuatorCommand {
        thrust: COMMAND.thrust,
        rudder: COMMAND.rudder,
        elevator: COMMAND.elevator,
    };
    let mut states: Vec<RigidState> = (0..n)
        .map(|k| {
            let i = grid(k);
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
        return Err(anyhow!("plant bench: the RK4 floor diverged"));
    }
    Ok(cost)
}

/// The plant section.
pub fn section(sizes: &Sizes) -> anyhow::Result<Table> {
    let steps = sizes.plant_steps;
    let mut table = Table::new(
        "Plant: cost per vehicle per physics step (200 Hz)",
        &[
            "case",
            "vehicles",
            "us per vehicle-step",
            "x RK4 floor",
            "steps through the pipeline",
        ],
    );
    let mut floors = Vec::new();
    for n in FLEET_SIZES {
        let floor = Spread::of(&samples(sizes.repeat, || rk4_cost(n, steps))?).scaled(1e6);
        table.row(vec![
            "RK4 floor, same force model".into(),
            n.to_string(),
            floor.show(""),
            "1".into(),
            "-".into(),
        ]);
        floors.push((n, floor.median));
    }
    let floor_of = |n: usize| {
        floors
            .iter()
            .find(|(m, _)| *m == n)
            .map(|(_, f)| *f)
            .unwrap_or(f64::NAN)
    };
    for case in [Case::FastPath, Case::Pipeline, Case::Tank] {
        let fleet_sizes: &[usize] = if case == Case::Tank {
            &TANK_SIZES
        } else {
            &FLEET_SIZES
        };
        for &n in fleet_sizes {
            let mut share = 0.0;
            let cost = Spread::of(&samples(sizes.repeat, || {
                fleet_cost(case, n, steps).map(|(cost, pipeline)| {
                    share = pipeline;
                    cost
                })
            })?)
            .scaled(1e6);
            table.row(vec![
                case.label().into(),
                n.to_string(),
                cost.show(""),
                format!("{:.2}", cost.median / floor_of(n)),
                format!("{:.0} %", 100.0 * share),
            ]);
        }
    }
    table.note(format!(
        "{steps} steps per sample; median [min, max] over {} samples; x RK4 floor: against the floor with as many vehicles; target: the rapier Fleet within 3x of the RK4 floor in open water",
        sizes.repeat
    ));
    table.note("RK4 floor: one classical RK4 step of the same equations and plant::forces::body_wrench (4 force evaluations), ideal actuators, no engine");
    table.note("open water: boats on a 3 m grid flying one command (no pair ever near, so the fast path takes every step); tank: boats on a 3 m circle; the fast path and PhysicsWorld::step give the same trajectory to the bit (plant/tests/open_water.rs)");
    Ok(table)
}
