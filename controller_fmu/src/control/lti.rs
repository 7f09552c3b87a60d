//! The per-axis linear system of the observer (3.8)/(3.9) and its exact discretisation.
//!
//! Per axis, (3.9) reads z' = A z + B m(t) with z = [x_hat, s_hat], the measured relative
//! position m, and
//!
//! ```text
//!     A = [[-K1, 1], [-K2, 0]],   B = [K1, K2]^T.
//! ```
//!
//! **First-order hold.** Between two samples (m0 at 0, m1 at h) the measurement is taken on
//! the straight line m(tau) = m0 + mdot tau, mdot = (m1 - m0)/h. The general solution is
//! z(h) = e^{Ah} z0 + G0 m0 + G1 mdot with
//! G0 = A^{-1}(e^{Ah} - I) B and G1 = A^{-1}(A^{-1}(e^{Ah} - I) - h I) B
//! (integrate e^{A(h-tau)} B (m0 + mdot tau) by parts). A simpler exact form follows from a
//! particular solution: the ramp itself, z_p(tau) = [m0 + mdot tau, mdot], satisfies
//! z_p' = [mdot, 0] = A z_p + B m(tau). Hence z - z_p obeys the homogeneous system and
//!
//! ```text
//!     z(h) = [m1, mdot] + e^{Ah} ([x_hat0, s_hat0] - [m0, mdot]).
//! ```
//!
//! (Check: A^{-1} B = [-1, 0]^T, so G0 m0 = (I - e^{Ah}) [m0, 0]^T, and likewise for G1.)
//! This needs e^{Ah} only, with no cancellation in A^{-1}(e^{Ah} - I) - h I for tiny h,
//! and it is exact for a measurement that moves on a straight line: the estimate then
//! converges geometrically to the true position and velocity, for every K1, K2 > 0 and every
//! h (the eigenvalues of e^{Ah} lie inside the unit circle).
//!
//! **Closed form of e^{Ah}.** With a = -K1/2 and N = A - a I = [[-K1/2, 1], [-K2, K1/2]],
//! N^2 = delta I where delta = K1^2/4 - K2, so
//! e^{Ah} = e^{ah} (C I + S N), C = cosh(sqrt(delta) h), S = sinh(sqrt(delta) h)/sqrt(delta)
//! (cos and sin/sqrt(-delta) for delta < 0, i.e. complex eigenvalues; C = 1, S = h for the
//! repeated eigenvalue). For |delta| h^2 <= 1 the even series of C and S are used, which are
//! continuous through delta = 0 and free of cancellation; for delta > 0 beyond that the
//! eigenvalues lambda = a +- sqrt(delta) are formed without cancellation and the matrix is
//! assembled from e^{lambda h}.

/// A 2x2 matrix, rows first.
pub type Matrix2 = [[f64; 2]; 2];

/// e^{Ah} for A = [[-K1, 1], [-K2, 0]] of (3.8), in closed form (see the module docs).
/// Requires K1, K2 > 0 and h >= 0.
pub fn observer_transition(k1: f64, k2: f64, h: f64) -> Matrix2 {
    let a = -0.5 * k1;
    let delta = 0.25 * k1 * k1 - k2;
    let x = delta * h * h;
    // e^{ah} C and e^{ah} S.
    let (ec, es) = if x.abs() <= 1.0 {
        let mut c = 1.0;
        let mut s = 1.0;
        let mut term_c = 1.0;
        let mut term_s = 1.0;
        for n in 1..=20u32 {
            let n = f64::from(n);
            term_c *= x / ((2.0 * n - 1.0) * (2.0 * n));
            term_s *= x / ((2.0 * n) * (2.0 * n + 1.0));
            c += term_c;
            s += term_s;
            if term_c.abs() < 1e-18 * c.abs() && term_s.abs() < 1e-18 * s.abs() {
                break;
            }
        }
        let decay = (a * h).exp();
        (decay * c, decay * h * s)
    } else if delta > 0.0 {
        // Distinct real eigenvalues, both negative; lambda_plus without cancellation.
        let r = delta.sqrt();
        let lambda_minus = a - r;
        let lambda_plus = -k2 / (0.5 * k1 + r);
        let (ep, em) = ((lambda_plus * h).exp(), (lambda_minus * h).exp());
        // E = (ep (A - lambda_minus I) - em (A - lambda_plus I)) / (2 r), with
        // A - lambda_minus I = [[lambda_plus, 1], [-K2, -lambda_minus]].
        let d = ep - em;
        return [
            [
                (ep * lambda_plus - em * lambda_minus) / (2.0 * r),
                d / (2.0 * r),
            ],
            [
                -k2 * d / (2.0 * r),
                (em * lambda_plus - ep * lambda_minus) / (2.0 * r),
            ],
        ];
    } else {
        // Complex pair a +- i w.
        let w = (-delta).sqrt();
        let decay = (a * h).exp();
        (decay * (w * h).cos(), decay * (w * h).sin() / w)
    };
    [[ec - 0.5 * k1 * es, es], [-k2 * es, ec + 0.5 * k1 * es]]
}

/// Apply a 2x2 matrix to a vector.
pub fn apply(m: &Matrix2, v: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

/// One exact first-order-hold step of one axis of (3.9): from the estimate
/// `[position, velocity]` at the sample `m0` to the sample `m1` a time `h` later, with
/// `transition` = e^{Ah} (see the module docs). Requires h > 0.
pub fn first_order_hold_step(
    transition: &Matrix2,
    estimate: [f64; 2],
    m0: f64,
    m1: f64,
    h: f64,
) -> [f64; 2] {
    let slope = (m1 - m0) / h;
    let error = apply(transition, [estimate[0] - m0, estimate[1] - slope]);
    [m1 + error[0], slope + error[1]]
}

/// e^{Ah} cached for the last (K1, K2, h): the step size may vary, but usually does not.
#[derive(Clone, Debug, Default)]
pub struct TransitionCache {
    key: Option<(f64, f64, f64)>,
    value: Matrix2,
}

impl TransitionCache {
    /// e^{Ah} for these gains and this step, recomputed only when one of them changed.
    pub fn get(&mut self, k1: f64, k2: f64, h: f64) -> Matrix2 {
        if self.key != Some((k1, k2, h)) {
            self.value = observer_transition(k1, k2, h);
            self.key = Some((k1, k2, h));
        }
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2 as NaMatrix2;

    fn reference(k1: f64, k2: f64, h: f64) -> NaMatrix2<f64> {
        (NaMatrix2::new(-k1, 1.0, -k2, 0.0) * h).exp()
    }

    /// Compare the closed form with nalgebra's Pade scaling-and-squaring exponential over
    /// complex, real, repeated and nearly repeated eigenvalues and step sizes from 1e-9 s
    /// to 10 s.
    #[test]
    fn closed_form_matches_pade_exponential() {
        let gains = [
            (10.0, 100.0),
            (10.0, 1e4),
            (10.0, 25.0),                // repeated eigenvalue -5
            (10.0, 25.0 * (1.0 + 1e-9)), // nearly repeated, complex
            (10.0, 25.0 * (1.0 - 1e-9)), // nearly repeated, real
            (100.0, 1.0),                // widely spread real eigenvalues
            (1.0, 0.01),
            (0.5, 1e4),
        ];
        let steps = [1e-9, 1e-6, 1e-3, 0.01, 0.05, 0.2, 1.0, 10.0];
        for &(k1, k2) in &gains {
            for &h in &steps {
                let e = observer_transition(k1, k2, h);
                let r = reference(k1, k2, h);
                let scale = r.abs().max().max(1e-300);
                for i in 0..2 {
                    for j in 0..2 {
                        let err = (e[i][j] - r[(i, j)]).abs();
                        assert!(
                            err <= 1e-12 * scale.max(1.0) || err <= 1e-13 * scale,
                            "K1 {k1} K2 {k2} h {h} entry {i}{j}: {} vs {}",
                            e[i][j],
                            r[(i, j)]
                        );
                    }
                }
            }
        }
    }

    /// The particular-solution form equals the G0/G1 form of the brief, with G0 and G1
    /// computed from nalgebra's exponential and inverse.
    #[test]
    fn first_order_hold_equals_g0_g1_form() {
        for &(k1, k2, h) in &[(10.0, 100.0, 0.05), (10.0, 1e4, 0.05), (3.0, 2.0, 0.3)] {
            let a = NaMatrix2::new(-k1, 1.0, -k2, 0.0);
            let b = nalgebra::Vector2::new(k1, k2);
            let e = (a * h).exp();
            let a_inv = a.try_inverse().unwrap();
            let identity = NaMatrix2::identity();
            let g0 = a_inv * (e - identity) * b;
            let g1 = a_inv * (a_inv * (e - identity) - identity * h) * b;
            let z0 = nalgebra::Vector2::new(0.3, -1.2);
            let (m0, m1) = (0.7, 0.9);
            let expected = e * z0 + g0 * m0 + g1 * ((m1 - m0) / h);
            let got =
                first_order_hold_step(&observer_transition(k1, k2, h), [z0[0], z0[1]], m0, m1, h);
            assert!((got[0] - expected[0]).abs() < 1e-12, "{got:?} {expected:?}");
            assert!((got[1] - expected[1]).abs() < 1e-10, "{got:?} {expected:?}");
        }
    }

    #[test]
    fn zero_step_is_identity_and_long_step_decays() {
        assert_eq!(
            observer_transition(10.0, 100.0, 0.0),
            [[1.0, 0.0], [0.0, 1.0]]
        );
        let e = observer_transition(10.0, 1e4, 1e3);
        assert!(e.iter().flatten().all(|v| v.abs() < 1e-300));
    }

    #[test]
    fn cache_recomputes_on_change() {
        let mut cache = TransitionCache::default();
        let a = cache.get(10.0, 100.0, 0.05);
        assert_eq!(a, observer_transition(10.0, 100.0, 0.05));
        let b = cache.get(10.0, 100.0, 0.04);
        assert_eq!(b, observer_transition(10.0, 100.0, 0.04));
        let c = cache.get(10.0, 1e4, 0.04);
        assert_eq!(c, observer_transition(10.0, 1e4, 0.04));
    }
}
