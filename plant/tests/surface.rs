//! The free surface z = 0 of the force model, in open water: a boat let go under water rises
//! as m dv/dt = (B - W) - k v^2 says, reaches the surface and floats at the draft its weight
//! and buoyancy give, settled; a boat may not start out of the water.
//! Release mode: `cargo test --release -p plant --test surface -- --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::submarine::{BuildError, FleetBuilder, InitialState, DEFAULT_PHYSICS_DT};
use plant::vehicle::VehicleParams;
use std::f64::consts::PI;

/// A boat at rest, level, thrust 0, its centre of mass at `depth`.
fn at_rest(depth: f64) -> plant::submarine::Fleet {
    FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            VehicleParams::albacore(),
            InitialState {
                position: [0.0, 0.0, depth],
                ..Default::default()
            },
        )
        .build()
        .unwrap()
}

#[test]
fn the_buoyant_rise_follows_the_closed_form_then_the_boat_floats_at_its_draft() {
    // The hand values, from the vehicle file's constants (models/albacore.toml).
    let (m, rho, v, g): (f64, f64, f64, f64) = (7.79, 998.0, 7.845e-3, 9.81);
    let lift = (rho * v - m) * g; // B - W = 0.386 N
    let k = 0.5 * rho * 0.128 * 1.0; // heave drag q3 S3 Cd3 = k w |w|
    let terminal = (lift / k).sqrt();
    assert!((terminal - 0.0777).abs() < 5e-4, "{terminal}");
    // m dv/dt = F - k v^2 from rest: v = vt tanh(t / tau), risen x = vt tau ln cosh(t / tau),
    // tau = m / sqrt(F k).
    let tau = m / (lift * k).sqrt();
    let risen = |t: f64| terminal * tau * (t / tau).cosh().ln();

    let start = 1.5;
    let mut f = at_rest(start);
    let dt = f.dt();
    let mut worst: f64 = 0.0;
    let mut t_surface = None;
    for i in 1..=(90.0 / dt) as usize {
        f.step().unwrap();
        let t = i as f64 * dt;
        let s = f.state(0);
        // Fully submerged while the hull's top (centre 1 cm above the centre of mass, radius
        // 0.0825 m) is below the water: the closed form holds.
        if s.depth - 0.01 - 0.0825 > 0.0 {
            worst = worst.max((start - s.depth - risen(t)).abs());
            if (t - 10.0).abs() < dt / 2.0 {
                let rate = -s.velocity[2];
                println!("at 10 s: rising at {rate:.5} m/s, terminal {terminal:.5} m/s");
                assert!((rate - terminal).abs() < 1e-4, "{rate}");
            }
        } else if t_surface.is_none() {
            t_surface = Some(t);
        }
    }
    println!("rise: largest departure from the closed form {worst:.2e} m");
    assert!(worst < 1e-3, "{worst}");
    let t_surface = t_surface.expect("the boat reached the surface");

    // Afloat: the hull (a capsule, centre 1 cm above the centre of mass, lying level) displaces
    // the fraction m / (rho V) of its volume. Its wet volume with the centre at depth d:
    // cylinder of length 2a times the circular segment below the water, plus the sphere of the
    // two end caps less its cap of height R - d above the water.
    let (r, a) = (0.0825, 0.4955 - 0.0825);
    let wet = |d: f64| {
        let segment = r * r * (-d / r).acos() + d * (r * r - d * d).sqrt();
        let h = r - d;
        2.0 * a * segment + 4.0 / 3.0 * PI * r.powi(3) - PI * h * h * (3.0 * r - h) / 3.0
    };
    let whole = 2.0 * a * PI * r * r + 4.0 / 3.0 * PI * r.powi(3);
    let target = m / (rho * v) * whole;
    let (mut lo, mut hi) = (-r, r);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if wet(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let draft = 0.5 * (lo + hi) + 0.01;
    let s = f.state(0);
    println!(
        "surfaced at {t_surface:.1} s; afloat at depth {:.4} m (hand {draft:.4} m, freeboard {:.4} m), pitch {:.2e} rad",
        s.depth,
        r - (draft - 0.01),
        s.pitch
    );
    assert!((s.depth - draft).abs() < 0.005, "{} vs {draft}", s.depth);
    // Settled: no heave or pitch left over the last seconds.
    let mut moving: f64 = 0.0;
    for _ in 0..(5.0 / dt) as usize {
        f.step().unwrap();
        let s = f.state(0);
        moving = moving
            .max(s.velocity[2].abs())
            .max(s.body_rates[1].abs())
            .max((s.depth - draft).abs() - 0.005);
    }
    assert!(moving < 1e-3, "{moving}");
}

#[test]
fn a_boat_dropped_from_above_the_waterline_settles_instead_of_bouncing() {
    // Released pitched 0.3 rad with its centre at the waterline: heave and pitch decay.
    let mut f = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(
            VehicleParams::albacore(),
            InitialState {
                position: [0.0, 0.0, 0.0],
                pitch: 0.3,
                ..Default::default()
            },
        )
        .build()
        .unwrap();
    let dt = f.dt();
    let mut last = Vec::new();
    for i in 0..(20.0 / dt) as usize {
        f.step().unwrap();
        if i as f64 * dt > 15.0 {
            let s = f.state(0);
            last.push((s.depth, s.pitch));
        }
    }
    let spread = |k: usize| {
        let vals: Vec<f64> = last
            .iter()
            .map(|p| if k == 0 { p.0 } else { p.1 })
            .collect();
        vals.iter().cloned().fold(f64::MIN, f64::max)
            - vals.iter().cloned().fold(f64::MAX, f64::min)
    };
    let s = f.state(0);
    println!(
        "after 20 s: depth {:.4} m, pitch {:.4} rad; heave band {:.1e} m, pitch band {:.1e} rad",
        s.depth,
        s.pitch,
        spread(0),
        spread(1)
    );
    assert!(s.depth > 0.0 && s.depth < 0.1);
    assert!(spread(0) < 1e-3 && spread(1) < 1e-3);
    assert!(s.pitch.abs() < 0.02, "{}", s.pitch);
}

#[test]
fn starting_out_of_the_water_is_an_error() {
    let e = FleetBuilder::new(DEFAULT_PHYSICS_DT)
        .vehicle(VehicleParams::albacore(), InitialState::default())
        .vehicle(
            VehicleParams::albacore(),
            InitialState {
                position: [3.0, 0.0, -0.2],
                ..Default::default()
            },
        )
        .build()
        .err()
        .unwrap();
    assert_eq!(
        e,
        BuildError::OutOfWater {
            vehicle: 1,
            depth: -0.2
        }
    );
    assert!(e.to_string().contains("vehicle 1") && e.to_string().contains("out of the water"));
}
