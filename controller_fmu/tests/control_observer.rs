//! The observer through `Controller::step`: the exact integrator against Euler at high
//! gain, variable steps, the bias a zero-order hold would have, and the two kinds agreeing
//! when the observing vehicle goes straight.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
use control_support::*;
use controller_fmu::control::{Controller, Inputs, ObserverIntegrator, ObserverKind};
use nalgebra::{Matrix2, Vector2};

/// At K2 = 1e4, h = 0.05 s the exact observer recovers a constant relative velocity to
/// rounding; forward Euler (|1 + h lambda| = 5 here) diverges.
#[test]
fn exact_is_stable_at_high_gain_and_euler_diverges() {
    let observer = Track {
        x0: 0.0,
        y0: 0.0,
        course0: 0.4,
        speed: 1.0,
        turn_rate: 0.0,
    };
    let neighbour = Track {
        x0: 3.0,
        y0: -2.0,
        course0: 2.0,
        speed: 1.3,
        turn_rate: 0.0,
    };
    for kind in [ObserverKind::Thesis, ObserverKind::OwnTurnFeedForward] {
        let exact = run_observer(
            observer_params(kind, ObserverIntegrator::Exact, 1e4),
            observer,
            &[neighbour],
            0.05,
            10.0,
            5.0,
        );
        let [vel, pos, course] = exact[0];
        assert!(
            vel < 1e-9 && pos < 1e-9 && course < 1e-9,
            "{kind:?} exact: {:?}",
            exact[0]
        );
        let euler = run_observer(
            observer_params(kind, ObserverIntegrator::Euler, 1e4),
            observer,
            &[neighbour],
            0.05,
            10.0,
            5.0,
        );
        assert!(
            euler[0][0].is_nan() || euler[0][0] > 1e6,
            "{kind:?} Euler should diverge: {:?}",
            euler[0]
        );
    }
    // At the thesis's gains Euler is stable (|1 + h lambda| = 0.87) and, with the sample at
    // the previous time, also exact for a constant relative velocity.
    let euler = run_observer(
        observer_params(ObserverKind::Thesis, ObserverIntegrator::Euler, 100.0),
        observer,
        &[neighbour],
        0.05,
        30.0,
        20.0,
    );
    assert!(euler[0][0] < 1e-9, "{:?}", euler[0]);
}

/// Variable steps: the exact observer is exact for any sequence of step sizes.
#[test]
fn exact_with_variable_steps() {
    let observer = Track {
        x0: 1.0,
        y0: 2.0,
        course0: -0.4,
        speed: 0.8,
        turn_rate: 0.0,
    };
    let neighbour = Track {
        x0: -3.0,
        y0: 1.0,
        course0: 1.0,
        speed: 1.1,
        turn_rate: 0.0,
    };
    let mut c = Controller::new(
        observer_params(ObserverKind::Thesis, ObserverIntegrator::Exact, 1e4),
        1,
    )
    .unwrap();
    let mut t = 0.0;
    let steps = [0.05, 0.01, 0.2, 1e-6, 0.033, 0.5];
    let mut out = None;
    for n in 0..300 {
        let inputs = Inputs {
            own: observer.own_inputs(t),
            neighbours: vec![neighbour.neighbour_inputs(t)],
        };
        out = Some(c.step(t, &inputs));
        t += steps[n % steps.len()];
    }
    t -= steps[299 % steps.len()];
    let est = estimate(&out.unwrap().neighbours[0]);
    let tru = truth(&observer, &neighbour, t);
    for i in 0..4 {
        assert!(
            (est[i] - tru[i]).abs() < 1e-9,
            "{i}: {} vs {}",
            est[i],
            tru[i]
        );
    }
}

/// Holding the measurement (zero-order hold) instead of the straight line biases the
/// velocity estimate by about -K2 h^2 / 12 (relative) for a constant relative velocity: 2 %
/// at the thesis's gains, worse than useless at K2 = 1e4. The ZOH step is written here with
/// nalgebra's matrix exponential: z1 = e^{Ah} z0 + A^{-1}(e^{Ah} - I) B m0.
#[test]
fn zero_order_hold_would_be_biased() {
    let zoh_bias = |k1: f64, k2: f64, h: f64| {
        let a = Matrix2::new(-k1, 1.0, -k2, 0.0);
        let b = Vector2::new(k1, k2);
        let e = (a * h).exp();
        let g0 = a.try_inverse().unwrap() * (e - Matrix2::identity()) * b;
        let velocity = 0.7;
        let mut z = Vector2::new(0.0, 0.0);
        for n in 0..20_000 {
            z = e * z + g0 * (velocity * h * n as f64);
        }
        z[1] / velocity - 1.0
    };
    let (h, k1) = (0.05, 10.0);
    let bias = zoh_bias(k1, 100.0, h);
    let predicted = -100.0 * h * h / 12.0;
    assert!(
        (bias - predicted).abs() < 0.05 * predicted.abs(),
        "bias {bias} vs {predicted}"
    );
    assert!(zoh_bias(k1, 1e4, h).abs() > 1.0);
    // The controller's exact observer on the same ramp: no bias (shown above to 1e-9).
}

/// With the observer going straight at constant speed, the feed-forward terms vanish and the
/// two kinds are the same observer.
#[test]
fn kinds_agree_without_own_turn() {
    let observer = Track {
        x0: 2.0,
        y0: 1.0,
        course0: 2.2,
        speed: 1.2,
        turn_rate: 0.0,
    };
    let neighbour = Track {
        x0: -3.0,
        y0: 4.0,
        course0: 0.1,
        speed: 0.9,
        turn_rate: 0.3,
    };
    for integrator in [ObserverIntegrator::Euler, ObserverIntegrator::Exact] {
        let mut a =
            Controller::new(observer_params(ObserverKind::Thesis, integrator, 100.0), 1).unwrap();
        let mut b = Controller::new(
            observer_params(ObserverKind::OwnTurnFeedForward, integrator, 100.0),
            1,
        )
        .unwrap();
        for n in 0..200 {
            let t = 0.05 * n as f64;
            let inputs = Inputs {
                own: observer.own_inputs(t),
                neighbours: vec![neighbour.neighbour_inputs(t)],
            };
            let (ea, eb) = (
                estimate(&a.step(t, &inputs).neighbours[0]),
                estimate(&b.step(t, &inputs).neighbours[0]),
            );
            for i in 0..4 {
                assert!(
                    (ea[i] - eb[i]).abs() < 1e-10,
                    "{integrator:?} step {n}: {ea:?} {eb:?}"
                );
            }
        }
    }
}
