//! The controller's laws through `Controller::step`, against hand calculations, and their
//! invariance under rotation and translation of all inputs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
use control_support::*;
use controller_fmu::control::{Controller, Formation, Inputs, NeighbourInputs, OwnInputs, Params};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Parallel, measured courses: own course 0.3, neighbours at +90 deg and +30 deg relative,
/// K = -1, Kp = 1, own turn rate 0.1. nu = (1/3)(1 + 0.5) = 0.5, u = 0.5 - 0.1 = 0.4,
/// |p| = |[1 + 0 + cos 30, 1 + 0.5]| / 3.
#[test]
fn parallel_by_hand() {
    let mut c = Controller::new(Params::default(), 3).unwrap();
    let mut inputs = Inputs {
        own: own(1.0, 2.0, 0.3, 1.0, 0.1),
        neighbours: vec![
            nbr(5.0, 5.0, 0.3 + PI / 2.0),
            nbr(-3.0, 1.0, 0.3 + PI / 6.0),
            NeighbourInputs {
                valid: false,
                course: 2.0,
                ..Default::default()
            },
        ],
    };
    let out = c.step(0.0, &inputs);
    assert!(
        close(out.turn_rate_cmd, 0.5, 1e-15),
        "{}",
        out.turn_rate_cmd
    );
    assert!(close(out.steer_cmd, 0.4, 1e-15));
    let p = (1.0 + (PI / 6.0).cos()).hypot(1.5) / 3.0;
    assert!(close(out.order_estimate, p, 1e-15));
    assert_eq!(out.k_effective, -1.0);
    assert_eq!(out.thrust_cmd, 0.1);
    assert!(close(out.neighbours[0].rel_course, PI / 2.0, 1e-15));
    assert!(close(out.neighbours[1].rel_course, PI / 6.0, 1e-15));
    // The invalid neighbour reads 0 everywhere.
    assert_eq!(out.neighbours[2], Default::default());
    // Without neighbour 2 of the sum (valid -> invalid), N drops to 2: nu = -(-1/2)(1) = 0.5.
    inputs.neighbours[1].valid = false;
    let out = c.step(0.05, &inputs);
    assert!(close(out.turn_rate_cmd, 0.5, 1e-15));
    assert!(close(out.order_estimate, 2f64.sqrt() / 2.0, 1e-15));
    assert_eq!(out.neighbours[1], Default::default());
}

/// The schedule: K = 9.99 |p| - 10 for the parallel law; reported in K_effective.
#[test]
fn gain_schedule_by_hand() {
    let params = Params {
        gain_schedule: true,
        ..Params::default()
    };
    let mut c = Controller::new(params, 1).unwrap();
    let inputs = Inputs {
        own: own(0.0, 0.0, 0.0, 1.0, 0.0),
        neighbours: vec![nbr(1.0, 1.0, PI / 2.0)],
    };
    let out = c.step(0.0, &inputs);
    let p = 2f64.sqrt() / 2.0;
    let k = 9.99 * p - 10.0;
    assert!(close(out.k_effective, k, 1e-14));
    assert!(close(out.turn_rate_cmd, -k / 2.0, 1e-14));
    // Circular: the schedule does not act, K_effective is K.
    let params = Params {
        gain_schedule: true,
        formation: Formation::Circular,
        k: 0.7,
        ..Params::default()
    };
    let mut c = Controller::new(params, 1).unwrap();
    assert_eq!(c.step(0.0, &inputs).k_effective, 0.7);
}

/// Circular, measured courses, omega0 = 0.5, K = 2, speed 1.2: one neighbour 3 m ahead
/// (own course pi/2, so "ahead" is +y) with relative course +90 deg.
/// P_k c . x_k = -(1/2)(3 - 1/0.5) = -0.5, nu = 0.5 (1.2 + 2 (-0.5)) = 0.1.
#[test]
fn circular_by_hand() {
    let params = Params {
        formation: Formation::Circular,
        k: 2.0,
        omega0: 0.5,
        ..Params::default()
    };
    let mut c = Controller::new(params, 1).unwrap();
    let inputs = Inputs {
        own: own(1.0, 1.0, PI / 2.0, 1.2, 0.3),
        neighbours: vec![nbr(1.0, 4.0, PI)],
    };
    let out = c.step(0.0, &inputs);
    assert!(
        close(out.turn_rate_cmd, 0.1, 1e-14),
        "{}",
        out.turn_rate_cmd
    );
    assert!(close(out.steer_cmd, 0.1 - 0.3, 1e-14));
    assert_eq!(out.k_effective, 2.0);
    // Alone the vehicle turns at s_k omega0.
    let mut alone = Controller::new(c.params().clone(), 0).unwrap();
    let out = alone.step(
        0.0,
        &Inputs {
            own: inputs.own,
            neighbours: vec![],
        },
    );
    assert!(close(out.turn_rate_cmd, 0.6, 1e-15));
}

#[test]
fn turn_rate_limit_applies_before_steering() {
    let params = Params {
        k: -100.0,
        turn_rate_limit: 0.7,
        kp: 2.0,
        ..Params::default()
    };
    let mut c = Controller::new(params, 1).unwrap();
    let inputs = Inputs {
        own: own(0.0, 0.0, 0.0, 1.0, 0.2),
        neighbours: vec![nbr(1.0, 0.0, 1.0)],
    };
    let out = c.step(0.0, &inputs);
    assert_eq!(out.turn_rate_cmd, 0.7);
    assert!(close(out.steer_cmd, 2.0 * (0.7 - 0.2), 1e-15));
}

/// With the observer, at the first sample the estimate is the measured relative position in
/// B_k with zero velocity, and the relative course is (3.16) with s_k:
/// atan2(omega x, s_k - omega y). The parallel law then uses (3.17), its sine.
#[test]
fn observer_start_and_relative_course_by_hand() {
    let params = Params {
        use_observer: true,
        ..Params::default()
    };
    let mut c = Controller::new(params, 2).unwrap();
    // Own course pi/2: x_k = +y inertial, y_k = -x inertial.
    let inputs = Inputs {
        own: own(1.0, 1.0, PI / 2.0, 1.5, 0.4),
        neighbours: vec![nbr(1.0, 4.0, 0.0), nbr(-1.0, 1.0, 0.0)],
    };
    let out = c.step(0.0, &inputs);
    let n0 = out.neighbours[0];
    assert!(close(n0.est_x, 3.0, 1e-15) && close(n0.est_y, 0.0, 1e-15));
    assert_eq!((n0.est_s, n0.est_v), (0.0, 0.0));
    assert!(close(n0.rel_course, (0.4f64 * 3.0).atan2(1.5), 1e-15));
    let n1 = out.neighbours[1];
    assert!(close(n1.est_x, 0.0, 1e-15) && close(n1.est_y, 2.0, 1e-15));
    assert!(close(n1.rel_course, 0.0f64.atan2(1.5 - 0.8), 1e-15));
    let expected = -(-1.0 / 3.0) * (n0.rel_course.sin() + n1.rel_course.sin());
    assert!(close(out.turn_rate_cmd, expected, 1e-15));
}

/// A new or reacquired neighbour restarts at its measured relative position, zero velocity.
#[test]
fn reacquired_neighbour_restarts() {
    let params = Params {
        use_observer: true,
        ..Params::default()
    };
    let mut c = Controller::new(params, 1).unwrap();
    let mut t = 0.0;
    let mut inputs = Inputs {
        own: own(0.0, 0.0, 0.0, 1.0, 0.0),
        neighbours: vec![nbr(2.0, 1.0, 0.0)],
    };
    for n in 0..40 {
        t = n as f64 * 0.05;
        inputs.own.x = t;
        inputs.neighbours[0].x = 2.0 + 0.5 * t; // slower than us: s = -0.5 in B_k
        c.step(t, &inputs);
    }
    let out = c.step(t, &inputs);
    assert!(
        out.neighbours[0].est_s < -0.3,
        "converging to -0.5: {}",
        out.neighbours[0].est_s
    );
    inputs.neighbours[0].valid = false;
    let out = c.step(t + 0.05, &inputs);
    assert_eq!(out.neighbours[0], Default::default());
    inputs.neighbours[0] = nbr(7.0, -3.0, 0.0);
    inputs.own.x = t + 0.1;
    let out = c.step(t + 0.1, &inputs);
    let n = out.neighbours[0];
    assert!(close(n.est_x, 7.0 - (t + 0.1), 1e-12) && close(n.est_y, -3.0, 1e-15));
    assert_eq!((n.est_s, n.est_v), (0.0, 0.0));
}

/// Rotate every input by `angle` about the origin, then translate by `shift`.
fn transform(inputs: &Inputs, angle: f64, shift: [f64; 2]) -> Inputs {
    let (s, c) = angle.sin_cos();
    let map = |x: f64, y: f64| (c * x - s * y + shift[0], s * x + c * y + shift[1]);
    let (x, y) = map(inputs.own.x, inputs.own.y);
    Inputs {
        own: OwnInputs {
            x,
            y,
            course: inputs.own.course + angle,
            ..inputs.own
        },
        neighbours: inputs
            .neighbours
            .iter()
            .map(|nb| {
                let (x, y) = map(nb.x, nb.y);
                NeighbourInputs {
                    x,
                    y,
                    course: nb.course + angle,
                    valid: nb.valid,
                }
            })
            .collect(),
    }
}

/// Rotating and translating all inputs leaves the commands and every relative output
/// unchanged, in every formation, observer, kind and integrator.
#[test]
fn invariant_under_rotation_and_translation() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let samples = random_inputs(&mut rng, 4);
    for params in all_configs() {
        for &(angle, shift) in &[
            (1.3, [10.0, -4.0]),
            (-2.9, [-100.0, 250.0]),
            (PI, [0.0, 0.0]),
        ] {
            let mut a = Controller::new(params.clone(), 4).unwrap();
            let mut b = Controller::new(params.clone(), 4).unwrap();
            for (n, inputs) in samples.iter().enumerate() {
                let t = 0.05 * n as f64;
                let oa = a.step(t, inputs);
                let ob = b.step(t, &transform(inputs, angle, shift));
                let tol = 1e-9;
                let what = format!("{params:?} angle {angle} step {n}");
                assert!(close(oa.turn_rate_cmd, ob.turn_rate_cmd, tol), "{what}");
                assert!(close(oa.steer_cmd, ob.steer_cmd, tol), "{what}");
                assert!(close(oa.order_estimate, ob.order_estimate, tol), "{what}");
                assert!(close(oa.k_effective, ob.k_effective, tol), "{what}");
                assert_eq!(oa.elevator_cmd, ob.elevator_cmd);
                for (na, nb) in oa.neighbours.iter().zip(&ob.neighbours) {
                    let d = (na.rel_course - nb.rel_course).abs();
                    assert!(d.min(2.0 * PI - d) < tol, "{what}");
                    for (u, v) in [
                        (na.est_x, nb.est_x),
                        (na.est_y, nb.est_y),
                        (na.est_s, nb.est_s),
                        (na.est_v, nb.est_v),
                    ] {
                        assert!(close(u, v, 1e-8), "{what}: {u} vs {v}");
                    }
                }
            }
        }
    }
}

/// The depth PI through the controller: positive (nose up) when deeper than the setpoint,
/// integrating with the sample interval while within the integration band (0.4 m) of the
/// setpoint, and outside it only while not closing in on the setpoint; at the reference speed 1.28 m/s of the schedule the gains apply as given, at twice
/// it an eighth of them within a quarter of the limit.
#[test]
fn elevator_by_hand() {
    let params = Params {
        depth_setpoint: 1.0,
        depth_kp: 0.4,
        depth_ki: 0.1,
        ..Params::default()
    };
    let mut c = Controller::new(params.clone(), 0).unwrap();
    let mut inputs = Inputs {
        own: own(0.0, 0.0, 0.0, 1.28, 0.0),
        neighbours: vec![],
    };
    // 0.3 m too deep: P = 0.4 * 0.3 = 0.12, the integral grows by 0.1 * 0.3 * h.
    inputs.own.depth = 1.3;
    assert!(close(c.step(0.0, &inputs).elevator_cmd, 0.12, 1e-15));
    assert!(close(
        c.step(0.5, &inputs).elevator_cmd,
        0.12 + 0.1 * 0.3 * 0.5,
        1e-15
    ));
    assert!(close(c.step(0.5, &inputs).elevator_cmd, 0.135, 1e-15)); // h = 0
    assert!(close(
        c.step(1.5, &inputs).elevator_cmd,
        0.12 + 0.1 * 0.3 * 1.5,
        1e-15
    )); // h = 1
        // Outside the band (0.5 m too deep), moving away from the setpoint (1.3 -> 1.5): P 0.2,
        // the 0.045 kept plus 0.1 * 0.5 * 1 s.
    inputs.own.depth = 1.5;
    assert!(close(
        c.step(2.5, &inputs).elevator_cmd,
        0.2 + 0.045 + 0.05,
        1e-15
    ));
    // Closing in, still outside (1.5 -> 1.45): the integral holds, P 0.18 plus 0.095.
    inputs.own.depth = 1.45;
    assert!(close(
        c.step(3.0, &inputs).elevator_cmd,
        0.18 + 0.095,
        1e-15
    ));
    inputs.own.depth = -10.0;
    assert_eq!(c.step(3.1, &inputs).elevator_cmd, -0.5); // the default limit
    inputs.own.speed = 2.56;
    assert_eq!(c.step(3.2, &inputs).elevator_cmd, -0.125); // a quarter of it
    let mut c = Controller::new(params, 0).unwrap();
    inputs.own.depth = 1.5;
    assert!(close(c.step(0.0, &inputs).elevator_cmd, 0.2 / 8.0, 1e-15));
}
