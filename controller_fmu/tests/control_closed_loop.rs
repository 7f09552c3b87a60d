//! Closed loop, Rust only: five second-order particles (2.5) at unit speed, one controller
//! per particle sampled at 20 Hz with the steering command u_k = steer_cmd held over the
//! period, the particles integrated by RK4 at 10 ms. Random starts from fixed seeds:
//! positions uniform in [-5, 5]^2, courses uniform, zero turn rate. The order parameter, the
//! circle centres and the observer's errors are computed here from the true particle states,
//! independently of the controller.
//!
//! Long runs: they are ignored in debug builds and run under `cargo test --release`.
use controller_fmu::control::{
    Controller, Formation, Inputs, NeighbourInputs, ObserverIntegrator, ObserverKind, OwnInputs,
    Params,
};
use plant::particle::{ParticleFleet, ParticleState, SteeringOrder};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const N: usize = 5;
const CONTROL_PERIOD: f64 = 0.05;
const SUBSTEPS: usize = 5;
const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// Time series of one run, one entry per control sample.
struct Run {
    times: Vec<f64>,
    /// |p_theta| of (2.7) from the true courses.
    order: Vec<f64>,
    /// max_k |c_k - mean(c)| from the true states and (2.3), m.
    centre_spread: Vec<f64>,
    /// max over all pairs of |estimated - true relative position| in B_k, m.
    position_error: Vec<f64>,
    /// max over all pairs of |estimated - true path-frame relative velocity| in B_k, m/s.
    velocity_error: Vec<f64>,
    /// max_k |omega_k|, rad/s.
    turn_rate: Vec<f64>,
}

fn start(seed: u64) -> Vec<ParticleState> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N)
        .map(|_| ParticleState {
            x: rng.random_range(-5.0..5.0),
            y: rng.random_range(-5.0..5.0),
            course: rng.random_range(-PI..PI),
            turn_rate: 0.0,
        })
        .collect()
}

fn order_parameter(states: &[ParticleState]) -> f64 {
    let (c, s) = states.iter().fold((0.0, 0.0), |(c, s), p| {
        (c + p.course.cos(), s + p.course.sin())
    });
    c.hypot(s) / states.len() as f64
}

/// (2.3): c_k = r_k + omega0^-1 [-sin, cos].
fn centre_spread(states: &[ParticleState], omega0: f64) -> f64 {
    let centres: Vec<[f64; 2]> = states
        .iter()
        .map(|p| [p.x - p.course.sin() / omega0, p.y + p.course.cos() / omega0])
        .collect();
    let n = centres.len() as f64;
    let mean = centres
        .iter()
        .fold([0.0, 0.0], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
    centres
        .iter()
        .map(|c| (c[0] - mean[0]).hypot(c[1] - mean[1]))
        .fold(0.0, f64::max)
}

/// True relative position and path-frame velocity of j in B_k (unit speed), from
/// (3.2)-(3.5).
fn truth(k: &ParticleState, j: &ParticleState) -> [f64; 4] {
    let (s, c) = k.course.sin_cos();
    let rot = |v: [f64; 2]| [c * v[0] + s * v[1], -s * v[0] + c * v[1]];
    let r = rot([j.x - k.x, j.y - k.y]);
    let w = rot([
        j.course.cos() - k.course.cos(),
        j.course.sin() - k.course.sin(),
    ]);
    [
        r[0],
        r[1],
        w[0] + k.turn_rate * r[1],
        w[1] - k.turn_rate * r[0],
    ]
}

fn simulate(params: &Params, states: Vec<ParticleState>, t_end: f64) -> Run {
    let mut fleet = ParticleFleet::new(SteeringOrder::Second, 1.0, states);
    let mut controllers: Vec<Controller> = (0..N)
        .map(|_| Controller::new(params.clone(), N - 1).unwrap())
        .collect();
    let mut run = Run {
        times: Vec::new(),
        order: Vec::new(),
        centre_spread: Vec::new(),
        position_error: Vec::new(),
        velocity_error: Vec::new(),
        turn_rate: Vec::new(),
    };
    let steps = (t_end / CONTROL_PERIOD).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * CONTROL_PERIOD;
        let states = fleet.states.clone();
        let mut steer = vec![0.0; N];
        let (mut pos_err, mut vel_err) = (0.0f64, 0.0f64);
        for (k, controller) in controllers.iter_mut().enumerate() {
            let me = &states[k];
            let others: Vec<usize> = (0..N).filter(|&j| j != k).collect();
            let inputs = Inputs {
                own: OwnInputs {
                    x: me.x,
                    y: me.y,
                    course: me.course,
                    speed: 1.0,
                    turn_rate: me.turn_rate,
                    depth: params.depth_setpoint,
                },
                neighbours: others
                    .iter()
                    .map(|&j| NeighbourInputs {
                        x: states[j].x,
                        y: states[j].y,
                        course: states[j].course,
                        valid: true,
                    })
                    .collect(),
            };
            let out = controller.step(t, &inputs);
            steer[k] = out.steer_cmd;
            if !params.use_observer {
                // The controller's |p_theta| from relative courses equals the truth.
                let truth = order_parameter(&states);
                assert!(
                    (out.order_estimate - truth).abs() < 1e-12,
                    "t {t}: |p| {truth}"
                );
            }
            for (slot, &j) in others.iter().enumerate() {
                let est = &out.neighbours[slot];
                let tru = truth(me, &states[j]);
                pos_err = pos_err.max((est.est_x - tru[0]).hypot(est.est_y - tru[1]));
                vel_err = vel_err.max((est.est_s - tru[2]).hypot(est.est_v - tru[3]));
            }
        }
        run.times.push(t);
        run.order.push(order_parameter(&states));
        run.centre_spread
            .push(centre_spread(&states, params.omega0));
        run.position_error.push(pos_err);
        run.velocity_error.push(vel_err);
        run.turn_rate
            .push(states.iter().map(|p| p.turn_rate.abs()).fold(0.0, f64::max));
        if n < steps {
            for _ in 0..SUBSTEPS {
                fleet.step(CONTROL_PERIOD / SUBSTEPS as f64, &steer);
            }
        }
    }
    run
}

/// The first sample time from which `ok` holds to the end of the run; None if it fails at
/// the last sample.
fn settling_time(times: &[f64], values: &[f64], ok: impl Fn(f64) -> bool) -> Option<f64> {
    let last_bad = values.iter().rposition(|&v| !ok(v));
    match last_bad {
        None => Some(times[0]),
        Some(i) if i + 1 < times.len() => Some(times[i + 1]),
        Some(_) => None,
    }
}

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

/// DESIGN.md and section 4.3.2 of the thesis: the literal observer (3.9) lags a distant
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
