//! The own-turn feed-forward observer (ours): the distance-dependent lag of the thesis
//! observer when the observing vehicle turns (docs/design.md) and its removal; the path-frame
//! equations of the feed-forward observer checked against an RK4 integration; Euler against
//! exact.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
use control_support::*;
use controller_fmu::control::{Controller, Inputs, ObserverIntegrator, ObserverKind, OwnInputs};

/// docs/design.md: the literal observer (3.9) lags a distant neighbour when the observer turns,
/// because the apparent acceleration in B_k grows with distance; the own-turn feed-forward
/// observer removes the lag. The observer circles at 0.25 rad/s, unit speed (radius 4 m);
/// neighbours move on straight lines, one passing near, one 25 m away.
#[test]
fn thesis_observer_lags_with_distance_and_feed_forward_removes_it() {
    let (observer, nbrs) = turning_observer_scene();
    let (h, t_end, settle) = (0.05, 30.0, 15.0);
    let thesis = run_observer(
        observer_params(ObserverKind::Thesis, ObserverIntegrator::Exact, 100.0),
        observer,
        &nbrs,
        h,
        t_end,
        settle,
    );
    let thesis_euler = run_observer(
        observer_params(ObserverKind::Thesis, ObserverIntegrator::Euler, 100.0),
        observer,
        &nbrs,
        h,
        t_end,
        settle,
    );
    let ff = run_observer(
        observer_params(
            ObserverKind::OwnTurnFeedForward,
            ObserverIntegrator::Exact,
            100.0,
        ),
        observer,
        &nbrs,
        h,
        t_end,
        settle,
    );
    let ff_euler = run_observer(
        observer_params(
            ObserverKind::OwnTurnFeedForward,
            ObserverIntegrator::Euler,
            100.0,
        ),
        observer,
        &nbrs,
        h,
        t_end,
        settle,
    );
    eprintln!("velocity error near/far, relative course error near/far:");
    for (name, r) in [
        ("thesis exact", &thesis),
        ("thesis Euler", &thesis_euler),
        ("ff exact", &ff),
        ("ff Euler", &ff_euler),
    ] {
        eprintln!(
            "  {name:13} {:.3e} {:.3e}   {:.3e} {:.3e}",
            r[0][0], r[1][0], r[0][2], r[1][2]
        );
    }
    // The thesis's lag: steady-state velocity error about K1 a / K2, where the apparent
    // acceleration in B_k of a distant neighbour is about omega^2 R (centrifugal plus
    // Coriolis): 0.1 * 0.0625 * 25 = 0.16 m/s at 25 m.
    assert!(
        thesis[1][0] > 4.0 * thesis[0][0],
        "far {} near {}",
        thesis[1][0],
        thesis[0][0]
    );
    assert!(thesis[1][0] > 0.12, "far velocity error {}", thesis[1][0]);
    assert!(
        thesis[1][2] > 0.05,
        "far relative course error {}",
        thesis[1][2]
    );
    assert!(thesis_euler[1][0] > 0.1);
    // Feed-forward: the only perturbation left is the neighbour's own acceleration, zero
    // here; both integrators are exact in steady state for a straight-line neighbour.
    for (name, r) in [("exact", &ff), ("Euler", &ff_euler)] {
        for (j, e) in r.iter().enumerate() {
            assert!(
                e[0] < 1e-9 && e[1] < 1e-9 && e[2] < 1e-9,
                "ff {name} {j}: {e:?}"
            );
        }
    }
}

/// The B_k form of the feed-forward observer in the module docs of
/// `controller_fmu::control::observer`,
///   r_hat' = -K1 D + v_hat,
///   v_hat' = -K2 D + K1 w J D - 2 w J v_hat + w^2 r_hat - w' J r_hat - [s', s w],
/// integrated here by RK4 at 1 ms together with the observer's own motion (turn rate and
/// speed varying in time), agrees with the controller's exact frozen-frame step at the
/// samples: the two forms are the same observer.
#[test]
fn feed_forward_matches_its_path_frame_equations() {
    let omega = |t: f64| 0.2 + 0.3 * (0.5 * t).sin();
    let omega_rate = |t: f64| 0.15 * (0.5 * t).cos();
    let course = |t: f64| 0.2 * t + 0.6 * (1.0 - (0.5 * t).cos());
    let speed = |t: f64| 1.0 + 0.2 * (0.3 * t).cos();
    let speed_rate = |t: f64| -0.06 * (0.3 * t).sin();
    let neighbour = Track {
        x0: 8.0,
        y0: -5.0,
        course0: 2.0,
        speed: 0.7,
        turn_rate: 0.0,
    };
    let (k1, k2) = (10.0, 100.0);
    let perp = |v: [f64; 2]| [-v[1], v[0]];
    // state: own x, y, r_hat (2), v_hat (2)
    let derivative = |t: f64, z: [f64; 6]| -> [f64; 6] {
        let (th, w, s) = (course(t), omega(t), speed(t));
        let pj = neighbour.position(t);
        let d = [pj[0] - z[0], pj[1] - z[1]];
        let r = [
            th.cos() * d[0] + th.sin() * d[1],
            -th.sin() * d[0] + th.cos() * d[1],
        ];
        let (rh, vh) = ([z[2], z[3]], [z[4], z[5]]);
        let delta = [rh[0] - r[0], rh[1] - r[1]];
        let (jd, jv, jr) = (perp(delta), perp(vh), perp(rh));
        let own_acc = [speed_rate(t), s * w];
        let acc = |i: usize| {
            -k2 * delta[i] + k1 * w * jd[i] - 2.0 * w * jv[i] + w * w * rh[i]
                - omega_rate(t) * jr[i]
                - own_acc[i]
        };
        [
            s * th.cos(),
            s * th.sin(),
            -k1 * delta[0] + vh[0],
            -k1 * delta[1] + vh[1],
            acc(0),
            acc(1),
        ]
    };
    let own_at = |t: f64, z: &[f64; 6]| OwnInputs {
        x: z[0],
        y: z[1],
        course: course(t),
        speed: speed(t),
        turn_rate: omega(t),
        depth: 0.0,
    };
    let mut c = Controller::new(
        observer_params(
            ObserverKind::OwnTurnFeedForward,
            ObserverIntegrator::Exact,
            k2,
        ),
        1,
    )
    .unwrap();
    let mut z = [0.0; 6];
    let first = c.step(
        0.0,
        &Inputs {
            own: own_at(0.0, &z),
            neighbours: vec![neighbour.neighbour_inputs(0.0)],
        },
    );
    let e0 = estimate(&first.neighbours[0]);
    z[2..].copy_from_slice(&e0);
    let dt = 1e-3;
    let mut worst = 0.0f64;
    for n in 1..=400 {
        for i in 0..50 {
            let t = (n - 1) as f64 * 0.05 + i as f64 * dt;
            let add = |a: [f64; 6], b: [f64; 6], h: f64| {
                std::array::from_fn::<f64, 6, _>(|m| a[m] + h * b[m])
            };
            let a1 = derivative(t, z);
            let a2 = derivative(t + dt / 2.0, add(z, a1, dt / 2.0));
            let a3 = derivative(t + dt / 2.0, add(z, a2, dt / 2.0));
            let a4 = derivative(t + dt, add(z, a3, dt));
            z = std::array::from_fn(|m| {
                z[m] + dt / 6.0 * (a1[m] + 2.0 * a2[m] + 2.0 * a3[m] + a4[m])
            });
        }
        let t = n as f64 * 0.05;
        let out = c.step(
            t,
            &Inputs {
                own: own_at(t, &z),
                neighbours: vec![neighbour.neighbour_inputs(t)],
            },
        );
        let est = estimate(&out.neighbours[0]);
        for m in 0..4 {
            worst = worst.max((est[m] - z[2 + m]).abs());
        }
    }
    eprintln!("feed-forward: frozen-frame exact vs RK4 of the B_k form: {worst:.3e}");
    assert!(worst < 1e-8, "{worst}");
}

/// The feed-forward Euler integrates the same continuous observer as the exact one: their
/// difference shrinks with the step (first order) for an observer whose turn rate and speed
/// vary.
#[test]
fn feed_forward_euler_converges_to_exact() {
    // Observer with varying turn rate and speed, neighbour on a circle (its own
    // acceleration perturbs both the same way).
    let own_at = |t: f64| {
        let turn_rate = 0.3 * (0.5 * t).sin();
        let speed = 1.0 + 0.2 * (0.3 * t).cos();
        // course = integral of turn_rate; position integrated finely below.
        (0.6 * (1.0 - (0.5 * t).cos()), turn_rate, speed)
    };
    let neighbour = Track {
        x0: 6.0,
        y0: -3.0,
        course0: 1.0,
        speed: 1.0,
        turn_rate: -0.1,
    };
    let run_at = |h: f64, integrator: ObserverIntegrator| {
        let mut c = Controller::new(
            observer_params(ObserverKind::OwnTurnFeedForward, integrator, 100.0),
            1,
        )
        .unwrap();
        let (mut x, mut y) = (0.0, 0.0);
        let fine = 1e-4;
        let steps = (10.0 / h).round() as usize;
        let sub = (h / fine).round() as usize;
        let mut last = [0.0; 4];
        for n in 0..=steps {
            let t = n as f64 * h;
            let (course, turn_rate, speed) = own_at(t);
            let inputs = Inputs {
                own: OwnInputs {
                    x,
                    y,
                    course,
                    speed,
                    turn_rate,
                    depth: 0.0,
                },
                neighbours: vec![neighbour.neighbour_inputs(t)],
            };
            last = estimate(&c.step(t, &inputs).neighbours[0]);
            for i in 0..sub {
                // midpoint rule for the own position
                let (c_mid, _, s_mid) = own_at(t + (i as f64 + 0.5) * fine);
                x += fine * s_mid * c_mid.cos();
                y += fine * s_mid * c_mid.sin();
            }
        }
        last
    };
    let diff = |h: f64| {
        let a = run_at(h, ObserverIntegrator::Euler);
        let b = run_at(h, ObserverIntegrator::Exact);
        (a[2] - b[2]).hypot(a[3] - b[3])
    };
    let (d1, d2) = (diff(0.02), diff(0.01));
    eprintln!("feed-forward Euler - exact, velocity: h 0.02: {d1:.3e}, h 0.01: {d2:.3e}");
    assert!(d2 < 0.7 * d1 && d2 > 0.3 * d1, "first order: {d1} {d2}");
    assert!(d2 < 0.05, "{d2}");
}
