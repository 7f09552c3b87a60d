//! The Kalman filter on each neighbour's relative position and velocity (ours, not the
//! thesis's: the estimator its section 6.2 proposes as future work), `ObserverKind::Ekf`.
//!
//! **State.** The same as the observer (3.9): x = [x, y, s, v], the relative position r of
//! neighbour j in the path frame B_k and its path-frame velocity (the derivative seen in
//! B_k), so the relative course (3.16) and every output are computed from it unchanged. The
//! filter also carries the 4x4 covariance P of x, in B_k at the sample.
//!
//! **Process model.** The neighbour's own acceleration a_j is white noise of power spectral
//! density q per horizontal axis (`ekf_accel_noise`, m^2/s^3 = (m/s^2)^2/Hz): the
//! white-noise-acceleration (nearly constant velocity) model. Everything else in the
//! path-frame relative motion is vehicle k's own motion, known from its samples: written in
//! B_k the model is the feed-forward observer's equation (see [`super::observer`])
//!
//! ```text
//!     r' = v,   v' = -2 omega J v + omega^2 r - omega' J r - [s_k', s_k omega_k] + a_j,
//! ```
//!
//! linear in x with coefficients from vehicle k's turn rate and speed. As for the
//! feed-forward observer the step is taken in the frame F0 frozen at the previous sample
//! (origin the vehicle's position, axes those of B_k(t0)), where the same motion reads
//! q' = u, u' = a_j (q the neighbour's position, u its own velocity): a linear,
//! time-invariant model whose exact discretisation over the sample interval h is
//!
//! ```text
//!     Phi = [[I, h I], [0, I]],   Q = q [[h^3/3 I, h^2/2 I], [h^2/2 I, h I]].
//! ```
//!
//! The conversions B_k(t0) -> F0 -> B_k(t1) are the feed-forward observer's
//! (`observer::to_frozen_frame`, `observer::from_frozen_frame`); their
//! linear parts are
//! T(omega) = [[I, 0], [omega J, I]] (u = v + omega J r + [s_k, 0]) and, back, the rotation
//! by the course change followed by T(omega_1)^-1. Q is isotropic, so rotating it changes
//! nothing. Hence, with F = T(omega_1)^-1 Rot(-dtheta) Phi T(omega_0),
//!
//! ```text
//!     P^- = F P F^T + T(omega_1)^-1 Q T(omega_1)^-T.
//! ```
//!
//! **Own displacement.** Between the samples the vehicle's displacement (in F0 axes) is
//! dead-reckoned from its own course, speed and turn rate samples, not differenced from its
//! measured positions as the feed-forward observer does: the course follows the cubic
//! Hermite curve through (theta_0, omega_0) and (theta_1, omega_1), the speed the straight
//! line from s_0 to s_1, and the displacement integral of s [cos, sin](theta - theta_0) is
//! taken by 5-point Gauss-Legendre quadrature. This is exact to rounding for a constant turn
//! rate and for the second-order particles (2.5) (the course is then quadratic between
//! control samples). The reason: a measured own displacement would carry the own position
//! noise of both samples into the prediction, correlated with the noise of the next
//! measurement, and the filter's covariance would no longer describe its error. Own course,
//! speed and turn rate are taken as exact (they are inputs of the model, not measurements):
//! their errors are not in P.
//!
//! **Measurement.** The relative position m = R(-theta_k)(r_j - r_k) in B_k, H = [I, 0].
//! Both positions come from the motion capture, each axis with independent noise of
//! standard deviation sigma (`ekf_position_noise`), so each axis of m has variance
//! 2 sigma^2 (the relative noise is sqrt(2) sigma), the same in every rotated frame, white in
//! time. The observing vehicle's own noise is common to all its neighbours' measurements;
//! each neighbour's filter is separate, so that correlation is ignored (it matters only for
//! quantities combining two neighbours).
//!
//! **Update.** Standard Kalman gain K = P^- H^T (H P^- H^T + R)^-1, and the Joseph form
//! P = (I - K H) P^- (I - K H)^T + K R K^T, symmetrised, which keeps P symmetric positive
//! definite in floating point.
//!
//! **KF or EKF.** Given the own samples the model and the measurement are linear in x, so
//! this is a linear (time-varying) Kalman filter, exact and not linearised; it is called the
//! extended Kalman filter only after the thesis's section 6.2. The nonlinearity
//! the thesis has in mind (the relative velocity does not vary linearly) lives in the
//! rotating-frame terms, which are linear in the state once vehicle k's own motion is known;
//! the relative course (3.16) is a nonlinear function of the estimate, evaluated at the mean.
//!
//! **Initialisation.** At the first valid measurement (and again after every tracking loss,
//! as for the other kinds): x = [m, 0, 0], P = diag(2 sigma^2, 2 sigma^2, sv^2, sv^2) with
//! sv = max(s_k, 0.5 m/s): a neighbour of a formation moves at a speed like ours in an
//! unknown direction, so each axis of its relative velocity is of the order of s_k
//! (the floor keeps the prior wide for a vehicle at rest).
//!
//! **Steady state.** For a neighbour on a straight line and noise-free positions the
//! estimate converges geometrically to the true relative position and velocity, whatever
//! vehicle k does (the prediction is exact and the filter stable). On a circular formation
//! every neighbour accelerates by s_j^2 omega0 toward the centre, which the model calls
//! noise: as the feed-forward observer, the filter keeps a steady velocity error there, the
//! quasi-static error of its steady-state gain under a constant acceleration (0.023 m/s at
//! the defaults, omega0 = 0.25, unit speed), and the circle centres stay about 0.1 m apart
//! (tests/control_ekf.rs predicts and measures it). With noisy positions it beats the thesis
//! observer at K1 = 10, K2 = 100 in velocity error by 10 % at the defaults (where those
//! gains happen to be near the optimum) and by a factor 2.2 for sigma = 2 cm,
//! q = 0.01 m^2/s^3, and its NEES matches its covariance.
use super::laws::{wrap_angle, Vec2};
use super::observer::{from_frozen_frame, relative_position, to_frozen_frame, Estimate, StepEnds};
use super::OwnInputs;
use nalgebra::{Matrix2, Matrix4, Matrix4x2, Vector2};

/// The covariance of an [`Estimate`], rows first, in the order (x, y, s, v) of B_k.
pub type Covariance = [[f64; 4]; 4];

/// The filter's noise model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KalmanConfig {
    /// sigma, m: standard deviation of each axis of one vehicle's measured position.
    pub position_noise: f64,
    /// q, m^2/s^3: power spectral density of each axis of the neighbour's acceleration.
    pub accel_noise: f64,
}

impl KalmanConfig {
    /// Variance of each axis of the relative position measurement, 2 sigma^2 (m^2).
    pub fn measurement_variance(&self) -> f64 {
        2.0 * self.position_noise * self.position_noise
    }
}

/// The smallest prior standard deviation of each axis of the relative velocity, m/s.
pub const MIN_INITIAL_VELOCITY_STD: f64 = 0.5;

/// The filter's start at a first valid measurement: the measured relative position, zero
/// relative velocity, P = diag(2 sigma^2, 2 sigma^2, sv^2, sv^2), sv = max(s_k, 0.5 m/s).
pub fn initial_covariance(config: &KalmanConfig, own: &OwnInputs) -> Covariance {
    let position = config.measurement_variance();
    let velocity = own.speed.abs().max(MIN_INITIAL_VELOCITY_STD).powi(2);
    let mut p = [[0.0; 4]; 4];
    for (i, row) in p.iter_mut().enumerate() {
        row[i] = if i < 2 { position } else { velocity };
    }
    p
}

fn to_matrix(p: &Covariance) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| p[i][j])
}

fn from_matrix(m: &Matrix4<f64>) -> Covariance {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// T(omega): the linear part of (r, v) in B_k -> (q, u) in F0, u = v + omega J r + [s_k, 0].
fn to_frozen_jacobian(turn_rate: f64) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    // J r = [-y, x]
    t[(2, 1)] = -turn_rate;
    t[(3, 0)] = turn_rate;
    t
}

/// T(omega)^-1: v = u - omega J r.
fn from_frozen_jacobian(turn_rate: f64) -> Matrix4<f64> {
    to_frozen_jacobian(-turn_rate)
}

/// The rotation R(-turn) of both position and velocity (F0 axes -> B_k(t1) axes).
fn rotation(turn: f64) -> Matrix4<f64> {
    let (s, c) = turn.sin_cos();
    let r = Matrix2::new(c, s, -s, c);
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<2, 2>(0, 0).copy_from(&r);
    m.fixed_view_mut::<2, 2>(2, 2).copy_from(&r);
    m
}

/// Phi of the constant-velocity model over h.
fn constant_velocity_transition(h: f64) -> Matrix4<f64> {
    let mut phi = Matrix4::identity();
    phi[(0, 2)] = h;
    phi[(1, 3)] = h;
    phi
}

/// Q of white acceleration of spectral density q per axis over h.
fn process_noise(q: f64, h: f64) -> Matrix4<f64> {
    let (qpp, qpv, qvv) = (q * h.powi(3) / 3.0, q * h * h / 2.0, q * h);
    let mut m = Matrix4::zeros();
    for i in 0..2 {
        m[(i, i)] = qpp;
        m[(i, i + 2)] = qpv;
        m[(i + 2, i)] = qpv;
        m[(i + 2, i + 2)] = qvv;
    }
    m
}

/// The 5-point Gauss-Legendre rule on [0, 1] (nodes, weights), from the closed forms of the
/// roots of the Legendre polynomial P5 on [-1, 1]: 0, +-sqrt(5 -+ 2 sqrt(10/7)) / 3, with
/// weights 128/225 and (322 +- 13 sqrt(70)) / 900.
fn gauss_legendre_5() -> ([f64; 5], [f64; 5]) {
    let inner = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let outer = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let w_inner = (322.0 + 13.0 * 70.0f64.sqrt()) / 900.0;
    let w_outer = (322.0 - 13.0 * 70.0f64.sqrt()) / 900.0;
    let x = [-outer, -inner, 0.0, inner, outer];
    let w = [w_outer, w_inner, 128.0 / 225.0, w_inner, w_outer];
    (x.map(|x| 0.5 * (1.0 + x)), w.map(|w| 0.5 * w))
}

/// The vehicle's displacement from the previous sample to the current one in the axes of
/// B_k at the previous sample, dead-reckoned from its own course, speed and turn rate
/// samples (module docs: cubic Hermite course, linear speed, 5-point Gauss-Legendre).
pub fn dead_reckoned_displacement(own0: &OwnInputs, own1: &OwnInputs, h: f64) -> Vec2 {
    let (nodes, weights) = gauss_legendre_5();
    let turn = wrap_angle(own1.course - own0.course);
    let mut d = [0.0, 0.0];
    for (&t, &w) in nodes.iter().zip(&weights) {
        let (t2, t3) = (t * t, t * t * t);
        // Hermite basis h10, h01, h11 (h00 multiplies theta_0 - theta_0 = 0).
        let angle = (t3 - 2.0 * t2 + t) * h * own0.turn_rate
            + (-2.0 * t3 + 3.0 * t2) * turn
            + (t3 - t2) * h * own1.turn_rate;
        let speed = own0.speed + (own1.speed - own0.speed) * t;
        d[0] += w * speed * angle.cos();
        d[1] += w * speed * angle.sin();
    }
    [d[0] * h, d[1] * h]
}

/// One filter step from the previous sample to the current one: predict (module docs), then
/// update with the relative position measured at the current sample.
pub fn advance(
    config: &KalmanConfig,
    estimate: Estimate,
    covariance: &Covariance,
    ends: &StepEnds,
) -> (Estimate, Covariance) {
    let (own0, own1, h) = (ends.own0, ends.own1, ends.h);
    let turn = wrap_angle(own1.course - own0.course);
    // Predicted mean: to F0, constant velocity over h, back to B_k(t1).
    let (q0, u0) = to_frozen_frame(estimate, own0);
    let q1 = [q0[0] + h * u0[0], q0[1] + h * u0[1]];
    let shift = dead_reckoned_displacement(own0, own1, h);
    let predicted = from_frozen_frame(q1, u0, shift, turn, own1);
    // Predicted covariance.
    let back = from_frozen_jacobian(own1.turn_rate);
    let f = back
        * rotation(turn)
        * constant_velocity_transition(h)
        * to_frozen_jacobian(own0.turn_rate);
    let p = to_matrix(covariance);
    let p_pred =
        f * p * f.transpose() + back * process_noise(config.accel_noise, h) * back.transpose();
    let measured = relative_position(own1, ends.neighbour1);
    update(config, predicted, &p_pred, measured)
}

/// The measurement update with the Joseph form (module docs).
fn update(
    config: &KalmanConfig,
    predicted: Estimate,
    p_pred: &Matrix4<f64>,
    measured: Vec2,
) -> (Estimate, Covariance) {
    let r = config.measurement_variance();
    let innovation = Vector2::new(measured[0] - predicted[0], measured[1] - predicted[1]);
    let s = p_pred.fixed_view::<2, 2>(0, 0).into_owned() + Matrix2::identity() * r;
    // S is symmetric positive definite (P^- is, R > 0): invert it in closed form.
    let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
    let s_inv = Matrix2::new(s[(1, 1)], -s[(0, 1)], -s[(1, 0)], s[(0, 0)]) / det;
    let gain: Matrix4x2<f64> = p_pred.fixed_view::<4, 2>(0, 0).into_owned() * s_inv;
    let correction = gain * innovation;
    let estimate = std::array::from_fn(|i| predicted[i] + correction[i]);
    // I - K H, H = [I, 0]: subtract K from the first two columns.
    let mut i_kh = Matrix4::identity();
    let mut first_columns = i_kh.fixed_view_mut::<4, 2>(0, 0);
    first_columns -= gain;
    let joseph = i_kh * p_pred * i_kh.transpose() + gain * gain.transpose() * r;
    let symmetric = (joseph + joseph.transpose()) * 0.5;
    (estimate, from_matrix(&symmetric))
}

/// True when `p` is symmetric positive definite (it has a Cholesky factor).
pub fn is_positive_definite(p: &Covariance) -> bool {
    let m = to_matrix(p);
    m == m.transpose() && m.cholesky().is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::observer::OwnFrames;

    fn own(x: f64, y: f64, course: f64, speed: f64, turn_rate: f64) -> OwnInputs {
        OwnInputs {
            x,
            y,
            course,
            speed,
            turn_rate,
            depth: 0.0,
        }
    }

    /// Constant turn rate and speed: the arc s [sin(w h), 1 - cos(w h)] / w; constant turn
    /// acceleration (the second-order particle, course quadratic) and varying speed: a
    /// 100 000-step midpoint integration.
    #[test]
    fn dead_reckoning_is_exact_for_arcs_and_quadratic_courses() {
        let (s, w, h) = (1.3, 0.7, 0.05);
        let d = dead_reckoned_displacement(
            &own(0.0, 0.0, 2.0, s, w),
            &own(0.0, 0.0, 2.0 + w * h, s, w),
            h,
        );
        let arc = [s * (w * h).sin() / w, s * (1.0 - (w * h).cos()) / w];
        assert!((d[0] - arc[0]).abs() < 1e-15 && (d[1] - arc[1]).abs() < 1e-15);
        // course(t) = c0 + w0 t + u t^2 / 2, speed linear; wrapped across +-pi.
        let (c0, w0, u, s0, s1, h) = (3.1, 0.4, -2.0, 1.0, 1.2, 0.1);
        let c1 = c0 + w0 * h + u * h * h / 2.0;
        let d = dead_reckoned_displacement(
            &own(0.0, 0.0, c0, s0, w0),
            &own(0.0, 0.0, wrap_angle(c1), s1, w0 + u * h),
            h,
        );
        let n = 100_000;
        let mut reference = [0.0, 0.0];
        for i in 0..n {
            let t = (i as f64 + 0.5) * h / n as f64;
            let angle = w0 * t + u * t * t / 2.0;
            let speed = s0 + (s1 - s0) * t / h;
            reference[0] += speed * angle.cos() * h / n as f64;
            reference[1] += speed * angle.sin() * h / n as f64;
        }
        assert!(
            (d[0] - reference[0]).abs() < 1e-11 && (d[1] - reference[1]).abs() < 1e-11,
            "{d:?} {reference:?}"
        );
    }

    fn step_ends<'a>(own0: &'a OwnInputs, own1: &'a OwnInputs, nb: Vec2) -> StepEnds<'a> {
        StepEnds {
            own0,
            own1,
            neighbour0: nb,
            neighbour1: nb,
            h: 0.05,
            frames: OwnFrames::new(own0, own1),
        }
    }

    /// The covariance is propagated with the linear part of the mean's map: the prediction
    /// of a perturbed estimate differs from the unperturbed one by F delta, which shows in
    /// the updated estimate as (I - K H) F delta. Checked by finite differences against the
    /// gain recovered from the covariances.
    #[test]
    fn covariance_propagation_matches_the_mean_map() {
        let config = KalmanConfig {
            position_noise: 0.02,
            accel_noise: 0.3,
        };
        let own0 = own(1.0, 2.0, 0.3, 1.1, 0.4);
        let own1 = own(1.05, 2.03, 0.32, 1.15, 0.45);
        let ends = step_ends(&own0, &own1, [4.0, -1.0]);
        let base = [2.0, -3.5, 0.3, -0.2];
        let p = [
            [0.5, 0.1, 0.05, 0.0],
            [0.1, 0.4, 0.0, -0.02],
            [0.05, 0.0, 0.9, 0.1],
            [0.0, -0.02, 0.1, 0.7],
        ];
        let (x0, p1) = advance(&config, base, &p, &ends);
        assert!(is_positive_definite(&p1));
        // The update is linear in the estimate with the same gain for any estimate: the
        // Jacobian of the whole step, (I - K H) F, is what the finite differences give.
        let mut jacobian = Matrix4::zeros();
        for k in 0..4 {
            let mut e = base;
            e[k] += 1e-3;
            let (x, _) = advance(&config, e, &p, &ends);
            for i in 0..4 {
                jacobian[(i, k)] = (x[i] - x0[i]) / 1e-3;
            }
        }
        let back = from_frozen_jacobian(own1.turn_rate);
        let turn = own1.course - own0.course;
        let f = back
            * rotation(turn)
            * constant_velocity_transition(0.05)
            * to_frozen_jacobian(own0.turn_rate);
        let p_pred = f * to_matrix(&p) * f.transpose()
            + back * process_noise(config.accel_noise, 0.05) * back.transpose();
        let s =
            p_pred.fixed_view::<2, 2>(0, 0) + Matrix2::identity() * config.measurement_variance();
        let gain = p_pred.fixed_view::<4, 2>(0, 0) * s.try_inverse().unwrap();
        let mut kh = Matrix4::zeros();
        kh.fixed_view_mut::<4, 2>(0, 0).copy_from(&gain);
        let expected = (Matrix4::identity() - kh) * f;
        assert!(
            (jacobian - expected).abs().max() < 1e-9,
            "{jacobian} {expected}"
        );
    }

    /// The Joseph form equals the textbook P = P^- - K S K^T for the optimal gain, stays
    /// symmetric positive definite, and shrinks the position variance below the
    /// measurement's.
    #[test]
    fn joseph_update_equals_the_optimal_form() {
        let config = KalmanConfig {
            position_noise: 0.01,
            accel_noise: 0.25,
        };
        let p_pred = Matrix4::new(
            2e-4, 1e-5, 3e-4, 0.0, 1e-5, 3e-4, 0.0, 2e-4, 3e-4, 0.0, 0.02, 1e-3, 0.0, 2e-4, 1e-3,
            0.03,
        );
        let (_, p) = update(&config, [1.0, 2.0, 0.0, 0.0], &p_pred, [1.01, 1.99]);
        let r = config.measurement_variance();
        let s = p_pred.fixed_view::<2, 2>(0, 0) + Matrix2::identity() * r;
        let gain = p_pred.fixed_view::<4, 2>(0, 0) * s.try_inverse().unwrap();
        let textbook = p_pred - gain * s * gain.transpose();
        let p = to_matrix(&p);
        assert!((p - textbook).abs().max() < 1e-15, "{p} {textbook}");
        assert!(is_positive_definite(&from_matrix(&p)));
        assert!(p[(0, 0)] < r && p[(1, 1)] < r);
    }

    #[test]
    fn initial_covariance_is_documented_diagonal() {
        let config = KalmanConfig {
            position_noise: 0.03,
            accel_noise: 1.0,
        };
        let p = initial_covariance(&config, &own(0.0, 0.0, 0.0, 1.3, 0.0));
        assert_eq!(p[0][0], 2.0 * 0.03 * 0.03);
        assert_eq!(p[1][1], 2.0 * 0.03 * 0.03);
        assert_eq!(p[2][2], 1.3 * 1.3);
        assert_eq!(p[3][3], 1.3 * 1.3);
        let slow = initial_covariance(&config, &own(0.0, 0.0, 0.0, 0.1, 0.0));
        assert_eq!(slow[2][2], 0.25);
        assert!(is_positive_definite(&p));
        let mut not_pd = p;
        not_pd[0][0] = -1.0;
        assert!(!is_positive_definite(&not_pd));
    }
}
