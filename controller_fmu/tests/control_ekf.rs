//! The Kalman kind (`ObserverKind::Ekf`, ours): exact recovery of a straight-line
//! neighbour's relative velocity without noise, for a straight and for a turning observer
//! (no distance-dependent lag); with seeded Gaussian position noise, a lower velocity error
//! than the thesis observer (3.9) at K1 = 10, K2 = 100 and a normalised estimation error
//! squared consistent with the filter's covariance; the closed loop on second-order
//! particles.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
use control_support::particles::{settling_time, simulate, start, SEEDS};
use control_support::*;
use controller_fmu::control::{
    kalman, Controller, Formation, Inputs, NeighbourInputs, ObserverIntegrator, ObserverKind,
    OwnInputs, Params,
};
use nalgebra::{Matrix2, Matrix3, Matrix4, Vector2, Vector4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn ekf_params() -> Params {
    observer_params(ObserverKind::Ekf, ObserverIntegrator::Exact, 100.0)
}

/// (1) Noise-free positions, a neighbour on a straight line: the filter's estimate converges
/// to the true relative position and path-frame velocity (3.5) to rounding, as the exact
/// observer's does, while the observer goes straight and while it turns; both integrator
/// settings give the same (the filter is always discretised exactly).
#[test]
fn straight_line_neighbour_is_recovered_exactly() {
    let straight = Track {
        x0: 0.0,
        y0: 0.0,
        course0: 0.4,
        speed: 1.0,
        turn_rate: 0.0,
    };
    let turning = Track {
        turn_rate: -0.3,
        ..straight
    };
    let neighbours = [
        Track {
            x0: 3.0,
            y0: -2.0,
            course0: 2.0,
            speed: 1.3,
            turn_rate: 0.0,
        },
        Track {
            x0: -12.0,
            y0: 9.0,
            course0: -0.7,
            speed: 0.8,
            turn_rate: 0.0,
        },
    ];
    for observer in [straight, turning] {
        for integrator in [ObserverIntegrator::Exact, ObserverIntegrator::Euler] {
            let params = Params {
                observer_integrator: integrator,
                ..ekf_params()
            };
            let worst = run_observer(params, observer, &neighbours, 0.05, 20.0, 10.0);
            eprintln!(
                "turn rate {} {integrator:?}: worst errors after 10 s {worst:?}",
                observer.turn_rate
            );
            for (j, [vel, pos, course]) in worst.iter().copied().enumerate() {
                assert!(
                    vel < 1e-9 && pos < 1e-9 && course < 1e-9,
                    "neighbour {j}: {vel} m/s {pos} m {course} rad"
                );
            }
        }
    }
}

/// A standard normal sample (Box-Muller), from the seeded stream.
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Per axis, the exact sampled white-noise-acceleration model over h: transition
/// [[1, h], [0, 1]] and noise covariance q [[h^3/3, h^2/2], [h^2/2, h]], written here
/// independently of the controller.
fn cv_model(q: f64, h: f64) -> (Matrix2<f64>, Matrix2<f64>) {
    (
        Matrix2::new(1.0, h, 0.0, 1.0),
        Matrix2::new(q * h.powi(3) / 3.0, q * h * h / 2.0, q * h * h / 2.0, q * h),
    )
}

/// The steady-state covariance of a discrete Kalman filter for one axis of that model with
/// position measurements of variance `r`, by iterating the Riccati recursion.
fn kalman_steady_state(q: f64, r: f64, h: f64) -> Matrix2<f64> {
    let (phi, big_q) = cv_model(q, h);
    let mut p = Matrix2::identity();
    for _ in 0..20_000 {
        let pp = phi * p * phi.transpose() + big_q;
        let k = Vector2::new(pp[(0, 0)], pp[(1, 0)]) / (pp[(0, 0)] + r);
        let i_kh = Matrix2::new(1.0 - k[0], 0.0, -k[1], 1.0);
        p = i_kh * pp;
    }
    p
}

/// The steady-state error covariance of one axis of the thesis observer (3.9) integrated
/// exactly with the first-order hold, for that model and white measurement noise of
/// variance `r`. With e = [x_hat - p, s_hat - u] and n the current measurement noise, one
/// step (E = e^{Ah}) is
///   e1 = [n1, w_p/h + (n1 - n0)/h - w_u] + E [e_x - n0, e_s - w_p/h - (n1 - n0)/h],
/// linear in (e_x, e_s, n0) and the new noises (n1, w_p, w_u): a Lyapunov recursion.
fn thesis_steady_state(k1: f64, k2: f64, q: f64, r: f64, h: f64) -> Matrix3<f64> {
    let e = (Matrix2::new(-k1, 1.0, -k2, 0.0) * h).exp();
    // state (e_x, e_s, n0) -> next
    let a = Matrix3::new(
        e[(0, 0)],
        e[(0, 1)],
        -e[(0, 0)] + e[(0, 1)] / h,
        e[(1, 0)],
        e[(1, 1)],
        -1.0 / h - e[(1, 0)] + e[(1, 1)] / h,
        0.0,
        0.0,
        0.0,
    );
    // new noises (n1, w_p, w_u) -> next
    let b = Matrix3::new(
        1.0 - e[(0, 1)] / h,
        -e[(0, 1)] / h,
        0.0,
        1.0 / h - e[(1, 1)] / h,
        1.0 / h - e[(1, 1)] / h,
        -1.0,
        1.0,
        0.0,
        0.0,
    );
    let (_, big_q) = cv_model(q, h);
    let mut sigma = Matrix3::zeros();
    sigma[(0, 0)] = r;
    sigma.fixed_view_mut::<2, 2>(1, 1).copy_from(&big_q);
    let mut c = Matrix3::zeros();
    for _ in 0..20_000 {
        c = a * c * a.transpose() + b * sigma * b.transpose();
    }
    c
}

/// Results of a Monte-Carlo run of noisy observations.
struct NoiseStats {
    /// RMS over all samples after the settling time of |v_hat - v| (2-D, m/s).
    ekf_velocity_rms: f64,
    thesis_velocity_rms: f64,
    /// NEES e^T P^-1 e of the filter at samples spaced `spacing` apart (nearly independent).
    nees_spaced: Vec<f64>,
    /// Mean NEES over all samples after the settling time.
    nees_mean_all: f64,
}

/// `runs` independent runs of `t_end` s at 20 Hz: the observing vehicle on `observer`
/// (course, speed, turn rate known exactly, position measured with noise), one neighbour
/// whose inertial position and velocity follow the exactly sampled white-noise-acceleration
/// model of density q from a random start, both positions measured with independent
/// Gaussian noise of standard deviation sigma per axis. The Kalman kind (told sigma and q)
/// and the thesis observer (K1 = 10, K2 = 100, exact integrator) see the same samples.
fn monte_carlo(sigma: f64, q: f64, observer: Track, runs: u64, t_end: f64) -> NoiseStats {
    let h = 0.05;
    let (settle, spacing) = (6.0, 40usize);
    let ekf = Params {
        ekf_position_noise: sigma,
        ekf_accel_noise: q,
        ..ekf_params()
    };
    let thesis = observer_params(ObserverKind::Thesis, ObserverIntegrator::Exact, 100.0);
    let (_, big_q) = cv_model(q, h);
    let chol = big_q.cholesky().unwrap().l();
    let (mut ekf_sq, mut thesis_sq, mut count) = (0.0, 0.0, 0usize);
    let (mut nees_sum, mut nees_spaced) = (0.0, Vec::new());
    for run in 0..runs {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + run);
        let mut c_ekf = Controller::new(ekf.clone(), 1).unwrap();
        let mut c_thesis = Controller::new(thesis.clone(), 1).unwrap();
        let start = observer.position(0.0);
        let heading = rng.random_range(-PI..PI);
        // Neighbour state per axis: (position, velocity).
        let mut axes = [
            Vector2::new(start[0] + rng.random_range(-8.0..8.0), heading.cos()),
            Vector2::new(start[1] + rng.random_range(-8.0..8.0), heading.sin()),
        ];
        let steps = (t_end / h).round() as usize;
        for n in 0..=steps {
            let t = n as f64 * h;
            let own_true = observer.own_inputs(t);
            let own = OwnInputs {
                x: own_true.x + sigma * normal(&mut rng),
                y: own_true.y + sigma * normal(&mut rng),
                ..own_true
            };
            let nb = NeighbourInputs {
                x: axes[0][0] + sigma * normal(&mut rng),
                y: axes[1][0] + sigma * normal(&mut rng),
                course: 0.0,
                valid: true,
            };
            let inputs = Inputs {
                own,
                neighbours: vec![nb],
            };
            let out_ekf = c_ekf.step(t, &inputs);
            let out_thesis = c_thesis.step(t, &inputs);
            if t >= settle {
                // Truth in B_k, (3.2)-(3.5): r = R(-theta)(p_j - p_k),
                // v = R(-theta)(u_j - u_k) - omega J r.
                let th = observer.course(t);
                let (sn, cs) = th.sin_cos();
                let rot = |v: [f64; 2]| [cs * v[0] + sn * v[1], -sn * v[0] + cs * v[1]];
                let pk = observer.position(t);
                let vk = observer.velocity(t);
                let r = rot([axes[0][0] - pk[0], axes[1][0] - pk[1]]);
                let w = rot([axes[0][1] - vk[0], axes[1][1] - vk[1]]);
                let om = observer.turn_rate;
                let truth = Vector4::new(r[0], r[1], w[0] + om * r[1], w[1] - om * r[0]);
                let e_ekf = Vector4::from(estimate(&out_ekf.neighbours[0])) - truth;
                let e_thesis = Vector4::from(estimate(&out_thesis.neighbours[0])) - truth;
                ekf_sq += e_ekf[2].powi(2) + e_ekf[3].powi(2);
                thesis_sq += e_thesis[2].powi(2) + e_thesis[3].powi(2);
                count += 1;
                let p = c_ekf.estimate_covariance(0).unwrap();
                let p = Matrix4::from_fn(|i, j| p[i][j]);
                let nees = (e_ekf.transpose() * p.try_inverse().unwrap() * e_ekf)[0];
                nees_sum += nees;
                if n % spacing == 0 {
                    nees_spaced.push(nees);
                }
            }
            // The neighbour's exact sampled motion to the next sample.
            let (phi, _) = cv_model(q, h);
            for axis in &mut axes {
                let w = chol * Vector2::new(normal(&mut rng), normal(&mut rng));
                *axis = phi * *axis + w;
            }
        }
    }
    NoiseStats {
        ekf_velocity_rms: (ekf_sq / count as f64).sqrt(),
        thesis_velocity_rms: (thesis_sq / count as f64).sqrt(),
        nees_spaced,
        nees_mean_all: nees_sum / count as f64,
    }
}

/// The chi-square quantile for k degrees of freedom at the standard normal quantile z
/// (Wilson-Hilferty, accurate to a fraction of a percent for k in the hundreds).
fn chi_square_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// (2) With Gaussian position noise the Kalman kind's velocity error is lower than the thesis
/// observer's (K1 = 10, K2 = 100), and its NEES is consistent with its covariance.
///
/// The Monte-Carlo RMS errors are checked against independent steady-state predictions:
/// the Riccati recursion of a per-axis constant-velocity Kalman filter (the optimal linear
/// estimator for this model, so it cannot lose) and the Lyapunov recursion of the thesis
/// observer's exact first-order-hold error dynamics. Two regimes: the defaults
/// (sigma = 1 cm, q = 0.25 m^2/s^3), where the thesis gains happen to be near the optimum
/// for this model and the margin is small, and a noisier tracker with slow manoeuvres
/// (sigma = 2 cm, q = 0.01 m^2/s^3), where the filter's lower bandwidth wins clearly.
///
/// A third case has the observing vehicle turning at 0.3 rad/s: the filter's NEES and RMS
/// still match its model (its own-motion terms are exact), while the thesis observer's
/// error grows with the distance of the wandering neighbour (not compared here; see
/// `turning_observer_has_no_distance_dependent_lag`). The velocity error in B_k is
/// e_v = e_u - omega J e_r, so its predicted mean square is 2 (P_uu + omega^2 P_rr).
#[test]
fn noisy_positions_lower_velocity_error_and_consistent_nees() {
    let h = 0.05;
    // (sigma m, q m^2/s^3, observer turn rate rad/s, asserted thesis/Kalman RMS ratio)
    let cases = [
        (0.01, 0.25, 0.0, Some(1.08)),
        (0.02, 0.01, 0.0, Some(2.0)),
        (0.01, 0.25, 0.3, None),
    ];
    for (sigma, q, turn_rate, min_ratio) in cases {
        let observer = Track {
            x0: 0.0,
            y0: 0.0,
            course0: 0.4,
            speed: 1.0,
            turn_rate,
        };
        let stats = monte_carlo(sigma, q, observer, 60, 40.0);
        let r = 2.0 * sigma * sigma;
        let kf = kalman_steady_state(q, r, h);
        let th = thesis_steady_state(10.0, 100.0, q, r, h);
        let kf_rms = (2.0 * (kf[(1, 1)] + turn_rate * turn_rate * kf[(0, 0)])).sqrt();
        let th_rms = (2.0 * th[(1, 1)]).sqrt();
        let samples = stats.nees_spaced.len() as f64;
        let nees_mean = stats.nees_spaced.iter().sum::<f64>() / samples;
        let (lo, hi) = (
            chi_square_quantile(4.0 * samples, -3.29) / samples,
            chi_square_quantile(4.0 * samples, 3.29) / samples,
        );
        eprintln!(
            "sigma {sigma} m, q {q} m^2/s^3, turn rate {turn_rate}: velocity RMS Kalman {:.4} m/s \
             (predicted {kf_rms:.4}), thesis {:.4} m/s (predicted straight {th_rms:.4}), ratio \
             {:.3}; NEES mean over {samples} spaced samples {nees_mean:.3} (99.9 % band \
             {lo:.3}..{hi:.3}), over all samples {:.3}",
            stats.ekf_velocity_rms,
            stats.thesis_velocity_rms,
            stats.thesis_velocity_rms / stats.ekf_velocity_rms,
            stats.nees_mean_all,
        );
        assert!(
            (stats.ekf_velocity_rms / kf_rms - 1.0).abs() < 0.05,
            "Kalman RMS {} vs predicted {kf_rms}",
            stats.ekf_velocity_rms
        );
        assert!((lo..hi).contains(&nees_mean), "NEES {nees_mean}");
        assert!(
            (stats.nees_mean_all - 4.0).abs() < 0.3,
            "NEES over all samples {}",
            stats.nees_mean_all
        );
        if let Some(min_ratio) = min_ratio {
            assert!(
                (stats.thesis_velocity_rms / th_rms - 1.0).abs() < 0.05,
                "thesis RMS {} vs predicted {th_rms}",
                stats.thesis_velocity_rms
            );
            // The filter is the optimal linear estimator for this model: the prediction
            // itself must favour it, and the measurement must show the margin.
            assert!(th_rms > min_ratio * kf_rms);
            assert!(
                stats.thesis_velocity_rms > min_ratio * stats.ekf_velocity_rms,
                "ratio {}",
                stats.thesis_velocity_rms / stats.ekf_velocity_rms
            );
        }
    }
}

/// (3) docs/design.md: when the observing vehicle turns, the thesis observer (3.9) lags a distant
/// neighbour (the apparent acceleration in B_k grows with distance). The Kalman kind's
/// model carries the own-motion terms, so for straight-line neighbours near (about 4 m) and
/// far (about 25 m) its error vanishes alike, while the thesis observer's far error is
/// large (about K1 omega^2 R / K2 = 0.16 m/s at 25 m, as in control_feed_forward.rs).
#[test]
fn turning_observer_has_no_distance_dependent_lag() {
    let (observer, nbrs) = turning_observer_scene();
    let thesis = run_observer(
        observer_params(ObserverKind::Thesis, ObserverIntegrator::Exact, 100.0),
        observer,
        &nbrs,
        0.05,
        30.0,
        15.0,
    );
    let ekf = run_observer(ekf_params(), observer, &nbrs, 0.05, 30.0, 15.0);
    eprintln!(
        "velocity error near/far: thesis {:.3e} {:.3e}, Kalman {:.3e} {:.3e}",
        thesis[0][0], thesis[1][0], ekf[0][0], ekf[1][0]
    );
    assert!(thesis[1][0] > 0.12 && thesis[1][0] > 4.0 * thesis[0][0]);
    for (j, e) in ekf.iter().enumerate() {
        assert!(
            e[0] < 1e-9 && e[1] < 1e-9 && e[2] < 1e-9,
            "Kalman neighbour {j}: {e:?}"
        );
    }
}

fn closed_loop_params(formation: Formation) -> Params {
    Params {
        formation,
        k: match formation {
            Formation::Parallel => -1.0,
            Formation::Circular => 1.0,
        },
        omega0: 0.25,
        ..ekf_params()
    }
}

/// The steady error [position, velocity] of one axis of the steady-state Kalman filter (the
/// Riccati solution above) when the neighbour has a constant acceleration `accel` that the
/// model calls noise: the prediction misses [a h^2/2, a h] every step, so the error's fixed
/// point is e = -(I - (I - K H) Phi)^-1 (I - K H) [a h^2/2, a h].
fn kalman_bias_under_constant_acceleration(q: f64, r: f64, h: f64, accel: f64) -> Vector2<f64> {
    let (phi, big_q) = cv_model(q, h);
    let p_post = kalman_steady_state(q, r, h);
    let pp = phi * p_post * phi.transpose() + big_q;
    let k = Vector2::new(pp[(0, 0)], pp[(1, 0)]) / (pp[(0, 0)] + r);
    let i_kh = Matrix2::new(1.0 - k[0], 0.0, -k[1], 1.0);
    let miss = Vector2::new(accel * h * h / 2.0, accel * h);
    -(Matrix2::identity() - i_kh * phi).try_inverse().unwrap() * (i_kh * miss)
}

/// (4) The closed loop on five second-order particles (`control_support::particles`, 20 Hz,
/// seeds 1 to 5, noise-free positions, the default noise model sigma = 1 cm,
/// q = 0.25 m^2/s^3). Parallel: |p_theta| > 0.99 within 40 s and the estimates exact at the
/// end (every neighbour then moves straight). Circular: the same limit as the feed-forward
/// kind. On the circle every neighbour accelerates by s^2 omega0 = 0.25 m/s^2 toward the
/// centre, which the white-noise-acceleration model cannot tell from noise; the filter keeps
/// the quasi-static error of a fixed-gain filter under constant acceleration (predicted
/// here from the steady-state gain, [`kalman_bias_under_constant_acceleration`]), about
/// 0.023 m/s, and the circle centres stay about 0.1 m apart instead of converging below
/// 0.05 m. The thesis observer has no such bias there (its perturbation vanishes when the
/// neighbours are at rest in B_k); the Kalman kind trades it for the absence of the
/// distance-dependent lag and for its noise rejection.
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn closed_loop_formations_converge() {
    let params = closed_loop_params(Formation::Circular);
    let accel = params.omega0; // s^2 omega0 at unit speed
    let bias = kalman_bias_under_constant_acceleration(
        params.ekf_accel_noise,
        2.0 * params.ekf_position_noise.powi(2),
        0.05,
        accel,
    );
    // In B_k the velocity error is e_u - omega J e_r, with e_r along e_u.
    let predicted = bias[1].hypot(params.omega0 * bias[0]);
    for seed in SEEDS {
        let run = simulate(&closed_loop_params(Formation::Parallel), start(seed), 60.0);
        let tp = settling_time(&run.times, &run.order, |p| p > 0.99);
        let last = run.times.len() - 1;
        eprintln!(
            "Kalman parallel seed {seed}: |p| > 0.99 from {tp:?} s, final |p| {:.6}, \
             estimate errors {:.2e} m {:.2e} m/s",
            run.order[last], run.position_error[last], run.velocity_error[last]
        );
        assert!(tp.is_some_and(|t| t < 40.0), "seed {seed}: parallel {tp:?}");
        assert!(run.order[last] > 0.999_999, "seed {seed}");
        assert!(
            run.velocity_error[last] < 1e-9 && run.position_error[last] < 1e-9,
            "seed {seed}"
        );
        let run = simulate(&params, start(seed), 300.0);
        let tc = settling_time(&run.times, &run.centre_spread, |s| s < 0.05);
        let tail = run.times.iter().position(|&t| t >= 250.0).unwrap();
        let tail_max = |v: &[f64]| v[tail..].iter().fold(0.0f64, |a, &b| a.max(b));
        let (spread, vel_err) = (tail_max(&run.centre_spread), tail_max(&run.velocity_error));
        eprintln!(
            "Kalman circular seed {seed}: spread < 0.05 m from {tc:?} s; last 50 s: spread <= \
             {spread:.3e} m, velocity error <= {vel_err:.3e} m/s (predicted bias {predicted:.3e}), \
             position error <= {:.3e} m (predicted {:.3e})",
            tail_max(&run.position_error),
            bias[0].abs()
        );
        let ratio = vel_err / predicted;
        assert!(
            (0.9..1.1).contains(&ratio),
            "seed {seed}: velocity error {vel_err}"
        );
        assert!(spread < 0.15, "seed {seed}: spread {spread}");
    }
}

/// The filter's covariance is part of the saved state (format version 2): a controller
/// restored mid-run continues bit for bit; a state whose covariance is not positive
/// definite is refused, naming the neighbour; reacquisition restarts the filter at the
/// documented initial covariance.
#[test]
fn state_round_trip_and_reacquisition() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let samples = random_inputs(&mut rng, 3);
    let params = Params {
        use_observer: true,
        ..ekf_params()
    };
    let mut a = Controller::new(params.clone(), 3).unwrap();
    for (n, inputs) in samples[..20].iter().enumerate() {
        a.step(n as f64 * 0.05, inputs);
    }
    let mut bytes = Vec::new();
    a.serialize_state(&mut bytes);
    let mut b = Controller::new(params.clone(), 3).unwrap();
    assert_eq!(b.restore_state(&bytes), Ok(bytes.len()));
    for (n, inputs) in samples.iter().enumerate().skip(20) {
        let t = n as f64 * 0.05;
        assert_eq!(a.step(t, inputs), b.step(t, inputs));
        assert_eq!(a.estimate_covariance(0), b.estimate_covariance(0));
    }
    // Neighbour 2 (index 1) is lost at steps 10..14: untracked then, restarted at step 14
    // with the initial covariance, tracked and much more certain at the end.
    let config = kalman::KalmanConfig {
        position_noise: params.ekf_position_noise,
        accel_noise: params.ekf_accel_noise,
    };
    let mut d = Controller::new(params.clone(), 3).unwrap();
    for (n, inputs) in samples[..=14].iter().enumerate() {
        d.step(n as f64 * 0.05, inputs);
        let p = d.estimate_covariance(1);
        match n {
            10..=13 => assert_eq!(p, None),
            0 | 14 => assert_eq!(
                p,
                Some(kalman::initial_covariance(&config, &inputs.own)),
                "step {n}"
            ),
            _ => assert!(p.is_some_and(|p| p[2][2] < 0.5 * inputs.own.speed.powi(2))),
        }
    }
    let p = a.estimate_covariance(1).unwrap();
    assert!(p[2][2] < 0.1 && p[3][3] < 0.1, "{p:?}");
    // A covariance with a negative variance: refused, and the controller unchanged.
    let mut c = Controller::new(params.clone(), 3).unwrap();
    c.restore_state(&bytes).unwrap();
    // magic, version, capacity, has-previous, previous time, 6 previous own inputs, the
    // depth integral and the held-off integral (state version 3)
    let header = 4 + 2 + 4 + 1 + 8 + 6 * 8 + 8 + 8;
    let per_neighbour = 1 + 3 * 8 + 1 + 4 * 8 + 10 * 8;
    let xx = header + 1 + 3 * 8 + 1 + 4 * 8; // neighbour 1's first covariance entry
    assert_eq!(bytes.len(), header + 3 * per_neighbour);
    let mut bad = bytes.clone();
    bad[xx..xx + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    let before = c.estimate_covariance(0);
    assert!(before.is_some());
    let err = c.restore_state(&bad).unwrap_err();
    assert!(err.to_string().contains("neighbour 1 covariance"), "{err}");
    assert_eq!(c.estimate_covariance(0), before);
}

/// The new parameters are range-checked by name.
#[test]
fn noise_parameters_are_validated() {
    for (params, name) in [
        (
            Params {
                ekf_position_noise: 0.0,
                ..Params::default()
            },
            "ekf_position_noise",
        ),
        (
            Params {
                ekf_accel_noise: f64::NAN,
                ..Params::default()
            },
            "ekf_accel_noise",
        ),
        (
            Params {
                ekf_accel_noise: -1.0,
                ..Params::default()
            },
            "ekf_accel_noise",
        ),
    ] {
        let err = Controller::new(params, 1).unwrap_err();
        assert_eq!(err.name, name);
    }
}
