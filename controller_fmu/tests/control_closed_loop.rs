//! Closed loop, Rust only: five second-order particles (2.5) at unit speed, one controller
//! per particle sampled at 20 Hz (the simulation is `control_support::particles`).
//!
//! Long runs: they are ignored in debug builds and run under `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
use control_support::particles::*;
use controller_fmu::control::{Formation, ObserverIntegrator, ObserverKind, Params};
use plant::particle::ParticleState;

fn parallel(use_observer: bool) -> Params {
    Params {
        use_observer,
        ..Params::default()
    }
}

fn circular(use_observer: bool) -> Params {
    Params {
        formation: Formation::Circular,
        k: 1.0,
        omega0: 0.25,
        use_observer,
        ..Params::default()
    }
}

/// Parallel K = -1, Kp = 1 reaches |p_theta| > 0.99 and stays there, with measured relative
/// courses and with the observer (K1 = 10, K2 = 100, exact integrator).
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn parallel_formation_converges() {
    let t_end = 120.0;
    for use_observer in [false, true] {
        for seed in SEEDS {
            let run = simulate(&parallel(use_observer), start(seed), t_end);
            let t = settling_time(&run.times, &run.order, |p| p > 0.99);
            eprintln!(
                "parallel observer={use_observer} seed {seed}: |p| > 0.99 from t = {t:?} s, final |p| = {:.6}",
                run.order.last().unwrap()
            );
            let t =
                t.unwrap_or_else(|| panic!("seed {seed} observer {use_observer}: not converged"));
            assert!(t < t_end - 20.0, "seed {seed}: converged too late ({t} s)");
        }
    }
}

/// Circular omega0 = 0.25, K = 1 brings every circle centre within 0.05 m of their mean,
/// with measured relative courses and with the observer; with the observer the estimate
/// errors tend to zero (Theorem 5, figure 3.4).
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn circular_formation_converges() {
    let t_end = 300.0;
    for use_observer in [false, true] {
        for seed in SEEDS {
            let run = simulate(&circular(use_observer), start(seed), t_end);
            let t = settling_time(&run.times, &run.centre_spread, |s| s < 0.05);
            let last = run.times.len() - 1;
            eprintln!(
                "circular observer={use_observer} seed {seed}: spread < 0.05 m from t = {t:?} s, \
                 final spread {:.3e} m, estimate errors at start {:.2} m {:.2} m/s, at end {:.2e} m {:.2e} m/s",
                run.centre_spread[last],
                run.position_error[0],
                run.velocity_error[1],
                run.position_error[last],
                run.velocity_error[last]
            );
            let t =
                t.unwrap_or_else(|| panic!("seed {seed} observer {use_observer}: not converged"));
            assert!(t < t_end - 20.0, "seed {seed}: converged too late ({t} s)");
            if use_observer {
                // Errors over the last 20 s: tending to zero.
                let tail = run.times.iter().position(|&t| t >= t_end - 20.0).unwrap();
                let pos = run.position_error[tail..]
                    .iter()
                    .fold(0.0f64, |a, &b| a.max(b));
                let vel = run.velocity_error[tail..]
                    .iter()
                    .fold(0.0f64, |a, &b| a.max(b));
                assert!(
                    pos < 1e-4 && vel < 1e-3,
                    "seed {seed}: estimate errors {pos} m {vel} m/s"
                );
                assert!(vel < 1e-3 * run.velocity_error[1], "seed {seed}");
            }
        }
    }
}

/// The other observer configurations converge too, on the same starts: the own-turn
/// feed-forward with both integrators, and the thesis observer with the Euler integrator of
/// section 4.3.2 (stable at K2 = 100, h = 0.05).
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn other_observer_configurations_converge() {
    let configs = [
        (ObserverKind::OwnTurnFeedForward, ObserverIntegrator::Exact),
        (ObserverKind::OwnTurnFeedForward, ObserverIntegrator::Euler),
        (ObserverKind::Thesis, ObserverIntegrator::Euler),
    ];
    for (kind, integrator) in configs {
        for seed in SEEDS {
            let with = |p: Params| Params {
                observer_kind: kind,
                observer_integrator: integrator,
                ..p
            };
            let run = simulate(&with(parallel(true)), start(seed), 60.0);
            let tp = settling_time(&run.times, &run.order, |p| p > 0.99);
            let params = with(circular(true));
            let run = simulate(&params, start(seed), 300.0);
            let tc = settling_time(&run.times, &run.centre_spread, |s| s < 0.05);
            let tail = run.times.iter().position(|&t| t >= 250.0).unwrap();
            let tail_max = |v: &[f64]| v[tail..].iter().fold(0.0f64, |a, &b| a.max(b));
            let (spread, vel_err) = (tail_max(&run.centre_spread), tail_max(&run.velocity_error));
            eprintln!(
                "{kind:?} {integrator:?} seed {seed}: |p| > 0.99 from {tp:?} s; circular: spread < 0.05 m \
                 from {tc:?} s, over the last 50 s spread <= {spread:.3e} m, velocity error <= {vel_err:.3e} m/s"
            );
            assert!(
                tp.is_some_and(|t| t < 40.0),
                "{kind:?} {integrator:?} seed {seed}: parallel {tp:?}"
            );
            match kind {
                ObserverKind::Thesis => assert!(
                    tc.is_some_and(|t| t < 280.0),
                    "{kind:?} {integrator:?} seed {seed}: circular {tc:?}"
                ),
                ObserverKind::OwnTurnFeedForward => {
                    // Known limit of the feed-forward observer: on the circle each
                    // neighbour's own centripetal acceleration s^2 omega0 is its remaining
                    // perturbation, a steady velocity-estimate error of about
                    // K1 s^2 omega0 / K2 (quasi-static solution of (3.8)), which shifts the
                    // estimated centres; the thesis observer sees no perturbation there.
                    // Euler's sampling changes the figure (to about 0.77 of it here).
                    let predicted = params.k1 * params.omega0 / params.k2;
                    let ratio = vel_err / predicted;
                    let range = match integrator {
                        ObserverIntegrator::Exact => 0.9..1.1,
                        ObserverIntegrator::Euler => 0.6..1.1,
                    };
                    assert!(
                        range.contains(&ratio),
                        "seed {seed}: velocity error {vel_err} vs {predicted}"
                    );
                    assert!(spread < 0.3, "seed {seed}: spread {spread}");
                }
                ObserverKind::Ekf => unreachable!("the Kalman kind is tested in control_ekf.rs"),
            }
        }
    }
}

/// docs/design.md and section 4.3.2 of the thesis: the literal observer (3.9) lags a distant
/// neighbour when the observer turns, and a parallel formation spread out beyond roughly
/// 0.8 s K2 / (K1 |K| Kp) (8 m at the thesis's gains) settles into a sustained oscillation
/// instead of converging. The same starts scaled by 3 (positions in [-15, 15]^2): with the
/// thesis observer the turn rates and the estimate errors do not die out (|p| stays near 1,
/// so the oscillation is small in course but large in the estimates); with the own-turn
/// feed-forward observer everything converges. At the original scale both converge.
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn spread_out_parallel_formation_oscillates_with_the_thesis_observer() {
    let scaled = |seed: u64, scale: f64| -> Vec<ParticleState> {
        start(seed)
            .into_iter()
            .map(|p| ParticleState {
                x: p.x * scale,
                y: p.y * scale,
                ..p
            })
            .collect()
    };
    let tail_of = |params: &Params, states: Vec<ParticleState>| {
        let run = simulate(params, states, 300.0);
        let tail = run.times.iter().position(|&t| t >= 250.0).unwrap();
        let max = |v: &[f64]| v[tail..].iter().fold(0.0f64, |a, &b| a.max(b));
        (max(&run.turn_rate), max(&run.velocity_error))
    };
    let thesis = parallel(true);
    let feed_forward = Params {
        observer_kind: ObserverKind::OwnTurnFeedForward,
        ..parallel(true)
    };
    for seed in [2, 3] {
        let (rate, vel) = tail_of(&thesis, scaled(seed, 3.0));
        let (ff_rate, ff_vel) = tail_of(&feed_forward, scaled(seed, 3.0));
        let (near_rate, near_vel) = tail_of(&thesis, scaled(seed, 1.0));
        eprintln!(
            "seed {seed}, last 50 s, max |turn rate| and velocity-estimate error: thesis x3 \
             {rate:.2e} rad/s {vel:.2e} m/s, feed-forward x3 {ff_rate:.2e} {ff_vel:.2e}, thesis x1 {near_rate:.2e} {near_vel:.2e}"
        );
        assert!(
            rate > 1e-3 && vel > 1.0,
            "seed {seed}: thesis observer should oscillate"
        );
        assert!(
            ff_rate < 1e-8 && ff_vel < 1e-9,
            "seed {seed}: feed-forward should converge"
        );
        assert!(
            near_rate < 1e-8 && near_vel < 1e-9,
            "seed {seed}: unscaled should converge"
        );
    }
}
