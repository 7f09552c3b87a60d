//! Open water: the direct per-body integration (the fast path) against rapier's pipeline, and
//! contacts between hulls.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::state::VehicleState;
use plant::submarine::{
    ActuatorCommand, Fleet, FleetBuilder, InitialMotion, InitialState, Stepping, DEFAULT_PHYSICS_DT,
};
use plant::vehicle::VehicleParams;

/// Five boats 40 m apart, one of them rolled, pitched and spinning, so that every term of the
/// step (gyroscopic correction included) takes part.
fn spread_fleet(stepping: Stepping, hull_contacts: bool) -> Fleet {
    let p = VehicleParams::albacore();
    let mut b = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .stepping(stepping)
        .hull_contacts(hull_contacts);
    for k in 0..4 {
        b = b.vehicle(
            p.clone(),
            InitialState {
                position: [40.0 * k as f64, -3.0 * k as f64, 2.0 + k as f64],
                yaw: 0.7 * k as f64,
                forward_speed: [0.0, 1.0, 1.28, 2.0][k],
                ..Default::default()
            },
        );
    }
    b.vehicle_in_motion(
        p,
        InitialState {
            position: [-40.0, 10.0, 3.0],
            roll: 0.3,
            pitch: -0.2,
            yaw: 2.5,
            forward_speed: 0.0,
        },
        InitialMotion {
            velocity_body: [1.1, 0.2, -0.1],
            body_rates: [0.8, -0.3, 0.5],
        },
    )
    .build()
    .unwrap()
}

/// A command that changes through the run: thrust, rudder and dive-plane steps per boat.
fn command(k: usize, t: f64) -> ActuatorCommand {
    let phase = (t / 7.0 + k as f64) as i64 % 4;
    ActuatorCommand {
        thrust: [0.1, 0.3, 0.0, -0.2][(k % 4 + phase as usize) % 4],
        rudder: [0.0, 0.4, -0.7, 1.0][phase as usize],
        elevator: [-0.06, 0.2, -0.3, 0.0][(phase as usize + k) % 4],
    }
}

/// Every component of every state, bit for bit (`{:?}` of an f64 round-trips and shows the
/// sign of a zero), and `==`.
fn assert_same(a: &Fleet, b: &Fleet, what: &str) {
    for k in 0..a.len() {
        let (sa, sb) = (a.state(k), b.state(k));
        assert_eq!(sa, sb, "{what}: vehicle {k} at t = {}", a.time());
        assert_eq!(
            format!("{sa:?}"),
            format!("{sb:?}"),
            "{what}: vehicle {k} at t = {}",
            a.time()
        );
        assert_eq!(a.actuators(k), b.actuators(k));
        // The per-step shortcuts of the course, the yaw body rate and the depth are the
        // state's numbers to the bit (a boat at rest takes the course from its yaw).
        assert_eq!(a.course(k).to_bits(), sa.course.to_bits(), "{what}: course");
        assert_eq!(
            a.yaw_body_rate(k).to_bits(),
            sa.body_rates[2].to_bits(),
            "{what}: yaw body rate"
        );
        assert_eq!(a.depth(k).to_bits(), sa.depth.to_bits(), "{what}: depth");
    }
}

#[test]
fn the_fast_path_equals_the_pipeline_bit_for_bit_over_60_s() {
    let mut fast = spread_fleet(Stepping::Auto, true);
    // rapier's pipeline on a world without colliders: the plant as it stepped before hulls
    // had colliders in open water.
    let mut bare = spread_fleet(Stepping::Pipeline, false);
    // And on the same world as the fast path, hull capsules included.
    let mut hulls = spread_fleet(Stepping::Pipeline, true);
    assert_eq!(fast.collider_count(), 5);
    assert_eq!(bare.collider_count(), 0);
    assert_same(&fast, &bare, "start");
    let steps = (60.0 / DEFAULT_PHYSICS_DT).round() as u64;
    for _ in 0..steps {
        let t = fast.time();
        for k in 0..fast.len() {
            for f in [&mut fast, &mut bare, &mut hulls] {
                f.set_command(k, command(k, t));
            }
        }
        fast.step().unwrap();
        bare.step().unwrap();
        hulls.step().unwrap();
        assert_same(&fast, &bare, "fast path vs pipeline without colliders");
        assert_same(&fast, &hulls, "fast path vs pipeline with hull colliders");
    }
    // The boats stayed far apart: every step took the fast path.
    assert_eq!(fast.pipeline_steps(), 0);
    assert_eq!(bare.pipeline_steps(), steps);
    assert_eq!(fast.contacts(), Default::default());
    let s = fast.state(4);
    assert!(s.speed > 0.1 && s.position[0] != -40.0, "{s:?}");
}

/// Two boats at depth 3 m, `gap` metres apart along x and `y_offset` sideways, noses toward
/// each other at 1.28 m/s, thrust `thrust`.
fn head_on(gap: f64, y_offset: f64, thrust: f64) -> Fleet {
    head_on_with(gap, y_offset, thrust, true, Stepping::Auto)
}

fn head_on_with(gap: f64, y_offset: f64, thrust: f64, hulls: bool, stepping: Stepping) -> Fleet {
    let a = InitialState {
        position: [-0.5 * gap, 0.0, 3.0],
        forward_speed: 1.28,
        ..Default::default()
    };
    let b = InitialState {
        position: [0.5 * gap, y_offset, 3.0],
        yaw: std::f64::consts::PI,
        forward_speed: 1.28,
        ..Default::default()
    };
    pair(a, b, thrust, hulls, stepping)
}

/// Two boats starting at `a` and `b`, both flying thrust `thrust`, rudder amidships and the
/// dive-plane trim that holds depth.
fn pair(a: InitialState, b: InitialState, thrust: f64, hulls: bool, stepping: Stepping) -> Fleet {
    let p = VehicleParams::albacore();
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .hull_contacts(hulls)
        .stepping(stepping)
        .vehicle(p.clone(), a)
        .vehicle(p, b)
        .build()
        .unwrap();
    for k in 0..2 {
        f.set_command(
            k,
            ActuatorCommand {
                thrust,
                rudder: 0.0,
                elevator: -0.06,
            },
        );
    }
    f
}

/// The hull capsule of the Albacore file: radius 0.0825 m, half-length 0.413 m.
const RADIUS: f64 = 0.0825;
const HALF_LENGTH: f64 = 0.413;

/// How far rapier lets the hulls sink into each other (its contact solver is soft and allows
/// 5 mm of error); stated with a margin.
const PENETRATION_TOLERANCE: f64 = 0.01;

/// How deep the two hull capsules of `a` and `b` overlap (m; negative: the gap between them),
/// from the logged centres and attitudes: twice the radius less the distance of the axis
/// segments, found by alternating projection on the two segments (exact for these convex
/// problems once it settles; 20 rounds are plenty).
fn overlap(a: &VehicleState, b: &VehicleState) -> f64 {
    let axis = |s: &VehicleState| {
        [
            s.yaw.cos() * s.pitch.cos(),
            s.yaw.sin() * s.pitch.cos(),
            -s.pitch.sin(),
        ]
    };
    let (da, db) = (axis(a), axis(b));
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let r: [f64; 3] = std::array::from_fn(|i| a.position[i] - b.position[i]);
    let (mut s, mut t) = (0.0_f64, 0.0_f64);
    for _ in 0..20 {
        // The point of a's axis closest to b's point at t, then the converse.
        s = (-(dot(r, da)) + t * dot(db, da)).clamp(-HALF_LENGTH, HALF_LENGTH);
        t = (dot(r, db) + s * dot(da, db)).clamp(-HALF_LENGTH, HALF_LENGTH);
    }
    let d: [f64; 3] = std::array::from_fn(|i| r[i] + s * da[i] - t * db[i]);
    2.0 * RADIUS - dot(d, d).sqrt()
}

/// Runs `f` for `seconds` and returns the deepest overlap of the two hulls and the time of
/// the first contact.
fn fly_pair(f: &mut Fleet, seconds: f64) -> (f64, Option<f64>) {
    let mut deepest = f64::NEG_INFINITY;
    let mut first_touch = None;
    for _ in 0..(seconds / f.dt()).round() as usize {
        f.step().unwrap();
        let (a, b) = (f.state(0), f.state(1));
        deepest = deepest.max(overlap(&a, &b));
        assert!(
            a.position[0] < b.position[0],
            "the boats passed through each other at t = {}",
            f.time()
        );
        if first_touch.is_none() && f.contacts().vehicle_vehicle > 0 {
            first_touch = Some(f.time());
        }
    }
    (deepest, first_touch)
}

#[test]
fn boats_aimed_at_each_other_touch_once_and_bounce_apart() {
    // Engines off: the boats coast into each other, bounce (restitution 0.2) and drift apart.
    let mut f = head_on(3.0, 0.0, 0.0);
    let (deepest, first_touch) = fly_pair(&mut f, 20.0);
    println!(
        "head-on, coasting: first touch at {first_touch:?} s, deepest overlap {deepest:.5} m, {} of {} steps through the pipeline",
        f.pipeline_steps(),
        f.steps()
    );
    assert_eq!(f.contacts().vehicle_vehicle, 1, "{:?}", f.contacts());
    assert!(deepest < PENETRATION_TOLERANCE, "overlap {deepest} m");
    // 2 m of water between the noses at 2.56 m/s closing, slowing by drag: about a second.
    let t = first_touch.unwrap();
    assert!((0.7..1.5).contains(&t), "first touch at t = {t} s");
    // They parted: the noses are apart and opening.
    let (a, b) = (f.state(0), f.state(1));
    assert!(b.position[0] - a.position[0] > 2.0 * (HALF_LENGTH + RADIUS) + 0.05);
    assert!(a.velocity[0] < 0.0 && b.velocity[0] > 0.0, "{a:?} {b:?}");
    // The fast path carried the approach and the retreat; the pipeline the steps near contact.
    assert!(f.pipeline_steps() > 0 && f.pipeline_steps() < f.steps() / 2);
}

#[test]
fn boats_driven_into_each_other_push_but_do_not_pass_through() {
    // Engines on: they bounce, close again and push nose against nose (which is unstable: the
    // hulls slide and tilt). The hulls stay apart throughout.
    let mut f = head_on(6.0, 0.0, 0.1);
    let (deepest, first_touch) = fly_pair(&mut f, 20.0);
    println!(
        "head-on, driven: first touch at {first_touch:?} s, deepest overlap {deepest:.5} m, {:?}",
        f.contacts()
    );
    assert!(deepest < PENETRATION_TOLERANCE, "overlap {deepest} m");
    assert!(f.contacts().vehicle_vehicle >= 1);
}

#[test]
fn boats_started_at_the_same_point_are_a_contact_and_get_pushed_apart() {
    let p = VehicleParams::albacore();
    let start = InitialState {
        position: [0.0, 0.0, 2.0],
        forward_speed: 1.0,
        ..Default::default()
    };
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(p.clone(), start)
        .vehicle(p, start)
        .build()
        .unwrap();
    let start_overlap = overlap(&f.state(0), &f.state(1));
    for _ in 0..(15.0 / f.dt()) as usize {
        f.step().unwrap();
    }
    assert_eq!(f.contacts().vehicle_vehicle, 1, "{:?}", f.contacts());
    // The solver works a full overlap (the hull's whole diameter) out within seconds.
    let end_overlap = overlap(&f.state(0), &f.state(1));
    println!("same start point: overlap {start_overlap:.4} m -> {end_overlap:.4} m after 15 s");
    assert!((start_overlap - 2.0 * RADIUS).abs() < 1e-12);
    assert!(end_overlap < 0.002, "overlap {end_overlap} m after 15 s");
}

#[test]
fn two_boats_far_apart_stay_on_the_fast_path_and_fly_as_without_colliders() {
    // Parallel, 2 m apart sideways: the hulls never come near.
    let build = |hulls: bool, stepping: Stepping| {
        let at = |y: f64| InitialState {
            position: [0.0, y, 2.0],
            forward_speed: 1.28,
            ..Default::default()
        };
        pair(at(0.0), at(2.0), 0.1, hulls, stepping)
    };
    let mut with = build(true, Stepping::Auto);
    let mut without = build(false, Stepping::Pipeline);
    for _ in 0..(30.0 / with.dt()) as usize {
        with.step().unwrap();
        without.step().unwrap();
        assert_same(&with, &without, "far apart");
    }
    assert_eq!(with.pipeline_steps(), 0);
    assert_eq!(with.contacts(), Default::default());
}

#[test]
fn boats_passing_side_by_side_within_reach_use_the_pipeline_without_touching() {
    // Head-on but 0.5 m apart sideways: the bounding spheres (0.4955 m each) overlap while
    // they pass, the hulls (0.165 m thick) do not touch.
    let mut f = head_on(6.0, 0.5, 0.1);
    let mut reference = head_on_with(6.0, 0.5, 0.1, false, Stepping::Pipeline);
    for _ in 0..(6.0 / f.dt()) as usize {
        f.step().unwrap();
        reference.step().unwrap();
    }
    assert_eq!(f.contacts().vehicle_vehicle, 0);
    assert!(f.pipeline_steps() > 0, "the pass went unnoticed");
    // No contact was solved: the trajectory is that of hulls without colliders.
    assert_same(&f, &reference, "a pass without contact");
}
