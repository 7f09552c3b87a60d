//! The tank: walls and floor as colliders (the water surface is the force model's), contacts
//! counted per run.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::tank::TankSpec;
use plant::vehicle::VehicleParams;

#[test]
fn open_water_has_only_the_hulls_as_colliders() {
    let p = VehicleParams::albacore();
    let build = |hulls: bool| {
        FleetBuilder::new(DEFAULT_PHYSICS_DT)
            .vehicle(p.clone(), InitialState::default())
            .vehicle(
                p.clone(),
                InitialState {
                    position: [3.0, 0.0, 0.0],
                    ..Default::default()
                },
            )
            .hull_contacts(hulls)
            .build()
            .unwrap()
    };
    let f = build(true);
    assert_eq!(f.collider_count(), 2);
    assert_eq!(f.contacts(), Default::default());
    assert_eq!(build(false).collider_count(), 0);
}

#[test]
fn boat_driven_into_the_wall_touches_it_and_stays_inside() {
    let p = VehicleParams::albacore();
    let spec = TankSpec::default();
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            p,
            InitialState {
                position: [5.0, 1.0, 3.0],
                yaw: 0.2,
                forward_speed: 1.5,
                ..Default::default()
            },
        )
        .tank(Some(spec.clone()))
        .build()
        .unwrap();
    assert!(f.collider_count() > spec.wall_segments);
    f.set_command(
        0,
        ActuatorCommand {
            thrust: 0.3,
            rudder: 0.0,
            elevator: -0.06,
        },
    );
    let mut max_r: f64 = 0.0;
    let mut max_reach: f64 = 0.0;
    for _ in 0..(15.0 / f.dt()) as usize {
        f.step().unwrap();
        let s = f.state(0);
        max_r = max_r.max(s.position[0].hypot(s.position[1]));
        // The hull's ends: the centre +- (L/2) b1; the hull's surface is a further radius out
        // sideways, but at the ends the capsule's cap reaches exactly L/2.
        let (b1x, b1y) = (s.yaw.cos() * s.pitch.cos(), s.yaw.sin() * s.pitch.cos());
        for end in [-0.4955, 0.4955] {
            max_reach = max_reach.max((s.position[0] + end * b1x).hypot(s.position[1] + end * b1y));
        }
    }
    let c = f.contacts();
    println!(
        "wall run: {c:?}, max radius of the centre {max_r:.3} m, of a hull end {max_reach:.4} m"
    );
    assert!(c.vehicle_wall >= 1);
    assert_eq!(c.vehicle_vehicle, 0);
    // The centre stays at least a hull radius (0.0825 m) inside the wall, up to the contact
    // solver's slop (a few mm).
    assert!(
        max_r < spec.radius - 0.0825 + 0.01,
        "centre reached {max_r} m"
    );
    assert!(
        max_r > spec.radius - 0.6,
        "the boat never got near the wall"
    );
    assert!(
        max_reach < spec.radius + 0.01,
        "a hull end reached {max_reach} m"
    );
}

#[test]
fn two_boats_colliding_count_one_episode() {
    let p = VehicleParams::albacore();
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            p.clone(),
            InitialState {
                position: [-1.5, 0.05, 3.0],
                yaw: 0.0,
                forward_speed: 1.0,
                ..Default::default()
            },
        )
        .vehicle(
            p,
            InitialState {
                position: [1.5, -0.05, 3.0],
                yaw: std::f64::consts::PI,
                forward_speed: 1.0,
                ..Default::default()
            },
        )
        .tank(Some(TankSpec::default()))
        .build()
        .unwrap();
    for k in 0..2 {
        f.set_command(
            k,
            ActuatorCommand {
                thrust: 0.1,
                rudder: 0.0,
                elevator: -0.063,
            },
        );
    }
    let mut min_gap = f64::MAX;
    for _ in 0..(6.0 / f.dt()) as usize {
        f.step().unwrap();
        let (a, b) = (f.state(0), f.state(1));
        min_gap = min_gap.min((a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]));
    }
    let c = f.contacts();
    println!("head-on: {c:?}, closest centres {min_gap:.3} m");
    assert_eq!(c.vehicle_vehicle, 1);
    assert_eq!(c.vehicle_wall, 0);
    // Capsules of radius 0.0825 m: the hulls never pass through each other.
    assert!(min_gap > 2.0 * 0.0825 - 0.01);
}

#[test]
fn a_stopped_boat_floats_up_and_lies_in_the_surface_without_touching_anything() {
    let p = VehicleParams::albacore();
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            p,
            InitialState {
                position: [0.0, 0.0, 1.0],
                ..Default::default()
            },
        )
        .tank(Some(TankSpec::default()))
        .build()
        .unwrap();
    for _ in 0..(30.0 / f.dt()) as usize {
        f.step().unwrap();
    }
    let s = f.state(0);
    println!("at the surface: depth {:.4} m, {:?}", s.depth, f.contacts());
    // The free surface of the force model (no lid): afloat with the hull's top just out of
    // the water (the draft is checked to 5 mm in plant/tests/surface.rs).
    let (_, radius) = p_hull();
    assert!(
        s.depth > 0.0 && s.depth < radius + 0.01,
        "depth {}",
        s.depth
    );
    assert_eq!(f.contacts(), Default::default());
}

fn p_hull() -> (f64, f64) {
    VehicleParams::albacore().hull_capsule()
}

#[test]
fn starting_outside_the_tank_is_an_error() {
    let p = VehicleParams::albacore();
    let e = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            p,
            InitialState {
                position: [7.5, 0.0, 3.0],
                ..Default::default()
            },
        )
        .tank(Some(TankSpec::default()))
        .build()
        .err()
        .unwrap();
    assert!(e.to_string().contains("vehicle 0"), "{e}");
}
