//! The formation laws, written in relative quantities only (chapter 2, section 3.3, (4.4)).
//!
//! Everything here is a pure function of relative positions in the path frame B_k (x_k along
//! the vehicle's velocity, y_k = z_k x x_k to the left), relative courses
//! theta_j - theta_k, and the vehicle's own speed and turn rate. Rotating or translating all
//! inputs therefore leaves the results unchanged.
use std::f64::consts::PI;

/// A planar vector [x, y].
pub type Vec2 = [f64; 2];

/// Wrap an angle to (-pi, pi].
pub fn wrap_angle(angle: f64) -> f64 {
    // [0, pi] maps to itself (the remainder below returns such an angle unchanged): skip the
    // division for the half of the circle, the result is the same.
    if (0.0..=PI).contains(&angle) {
        return angle;
    }
    let r = angle.rem_euclid(2.0 * PI);
    if r > PI {
        r - 2.0 * PI
    } else {
        r
    }
}

/// The components of `v` (inertial) in a frame rotated by `course`: R(-course) v, as in (3.2).
pub fn rotate_into(course: f64, v: Vec2) -> Vec2 {
    Turn::of(course).into_frame(v)
}

/// A rotation of the plane by an angle, its sine and cosine computed once: the frame of a
/// vehicle's course serves every neighbour of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turn {
    sin: f64,
    cos: f64,
}

impl Turn {
    /// The rotation by `angle` (rad).
    pub fn of(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { sin, cos }
    }

    /// The components of `v` in the frame rotated by the angle: [`rotate_into`].
    pub fn into_frame(&self, v: Vec2) -> Vec2 {
        let (s, c) = (self.sin, self.cos);
        [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
    }
}

/// R(angle) v.
pub fn rotate_by(angle: f64, v: Vec2) -> Vec2 {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// z x v in the plane: [-v_y, v_x].
pub fn perp(v: Vec2) -> Vec2 {
    [-v[1], v[0]]
}

/// The relative course theta_j - theta_k seen through the observer, (3.16) generalised to
/// the observing vehicle's speed s_k, as the pair (s_j sin d, s_j cos d).
///
/// Derivation. The inertial velocity of j relative to k, in components of B_k, is
/// R(-theta_k)(s_j [cos theta_j, sin theta_j] - s_k [cos theta_k, sin theta_k])
/// = [s_j cos d - s_k, s_j sin d] with d = theta_j - theta_k ((3.2) with the speeds kept).
/// The transport equation (3.3), written in B_k as (3.4)/(3.5), equates this to the
/// path-frame velocity [s, v] plus omega_k z_k x r_{j/k} = omega_k [-y, x]:
///
/// ```text
///     [s_j cos d - s_k, s_j sin d] = [s - omega_k y, v + omega_k x],
/// ```
///
/// so s_j sin d = v + omega_k x and s_j cos d = s_k + s - omega_k y. With the estimates in
/// place of the true values, d = atan2(v_hat + omega_k x_hat, s_k + s_hat - omega_k y_hat):
/// the thesis's (3.16) with its 1 (the unit speed of (2.1)) replaced by s_k. The
/// four-quadrant atan2 also recovers relative courses beyond +-pi/2 (a neighbour heading the
/// other way), which the one-argument arctan of (3.16) folds back.
pub fn estimated_course_components(
    estimate: [f64; 4],
    own_speed: f64,
    own_turn_rate: f64,
) -> (f64, f64) {
    let [x, y, s, v] = estimate;
    (v + own_turn_rate * x, own_speed + s - own_turn_rate * y)
}

/// (3.16) generalised (see [`estimated_course_components`]), wrapped to (-pi, pi].
pub fn estimated_relative_course(estimate: [f64; 4], own_speed: f64, own_turn_rate: f64) -> f64 {
    let (sine, cosine) = estimated_course_components(estimate, own_speed, own_turn_rate);
    wrap_angle(sine.atan2(cosine))
}

/// (3.17) generalised: sin of the estimated relative course without forming the angle,
/// (v + omega x) / sqrt((v + omega x)^2 + (s_k + s - omega y)^2); 0 when both vanish
/// (as atan2(0, 0) = 0).
pub fn estimated_relative_course_sine(
    estimate: [f64; 4],
    own_speed: f64,
    own_turn_rate: f64,
) -> f64 {
    let (sine, cosine) = estimated_course_components(estimate, own_speed, own_turn_rate);
    let norm = sine.hypot(cosine);
    if norm > 0.0 {
        sine / norm
    } else {
        0.0
    }
}

/// The parallel law (2.2): nu_k = -(K/N) sum_j sin(theta_j - theta_k), given the sines of the
/// relative courses of the valid neighbours (the j = k term is zero); N = 1 + their number.
pub fn parallel_turn_rate(k: f64, sines: &[f64]) -> f64 {
    let n = (1 + sines.len()) as f64;
    -k / n * sines.iter().sum::<f64>()
}

/// One neighbour's term of the circular law in B_k: its measured relative position along
/// x_k and the sine of its relative course.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircularTerm {
    /// x_{j/k}, m: the relative position along the vehicle's velocity.
    pub along: f64,
    /// sin(theta_j - theta_k).
    pub course_sine: f64,
}

/// P_k c . [cos theta_k, sin theta_k] of (2.4) in B_k, m.
///
/// With the centres (2.3) c_j = r_j + omega0^{-1} [-sin theta_j, cos theta_j], in components
/// of B_k relative to r_k: c_j - r_k = [x_jk - sin(d_j)/omega0, y_jk + cos(d_j)/omega0] and
/// c_k - r_k = [0, 1/omega0]. P_k c = c_k - mean(c), so its x_k component is
/// -(1/N) sum_j (x_jk - sin(d_j)/omega0), the j = k term being zero. No neighbour speed is
/// needed.
pub fn centre_offset_along(omega0: f64, terms: &[CircularTerm]) -> f64 {
    let n = (1 + terms.len()) as f64;
    -terms
        .iter()
        .map(|t| t.along - t.course_sine / omega0)
        .sum::<f64>()
        / n
}

/// The circular law (2.4) with the thesis's speed generalisation (4.4):
/// nu_k = omega0 (s_k + K P_k c . [cos theta_k, sin theta_k]). In the formation P_k c = 0 and
/// the vehicle turns at s_k omega0 on a circle of radius 1/|omega0|.
pub fn circular_turn_rate(k: f64, omega0: f64, own_speed: f64, terms: &[CircularTerm]) -> f64 {
    omega0 * (own_speed + k * centre_offset_along(omega0, terms))
}

/// |p_theta| = |(1/N) sum_j [cos, sin](theta_j - theta_k)| over the vehicle itself (d = 0) and
/// its valid neighbours: the order parameter of (2.7), rotation-invariant, in [0, 1].
pub fn order_parameter(relative_courses: &[f64]) -> f64 {
    let n = (1 + relative_courses.len()) as f64;
    let (mut sum_cos, mut sum_sin) = (1.0, 0.0);
    for d in relative_courses {
        let (s, c) = d.sin_cos();
        sum_cos += c;
        sum_sin += s;
    }
    sum_cos.hypot(sum_sin) / n
}

/// The gain schedule of section 4.3.2: K = slope |p_theta_hat| + offset.
pub fn scheduled_gain(slope: f64, offset: f64, order: f64) -> f64 {
    slope * order + offset
}

/// The turn-rate command limited to +-limit, and the second-order steering command
/// u_k = Kp (nu_k - omega_k) of (2.6)/(2.11) from the limited command.
pub fn steering(turn_rate: f64, limit: f64, kp: f64, own_turn_rate: f64) -> (f64, f64) {
    let limited = turn_rate.clamp(-limit, limit);
    (limited, kp * (limited - own_turn_rate))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn rotations_are_inverse() {
        let v = [1.3, -0.4];
        let w = rotate_by(0.7, rotate_into(0.7, v));
        assert!((w[0] - v[0]).abs() < 1e-15 && (w[1] - v[1]).abs() < 1e-15);
        // A vector along the course has components [|v|, 0] in B_k.
        let b = rotate_into(PI / 2.0, [0.0, 2.0]);
        assert!((b[0] - 2.0).abs() < 1e-15 && b[1].abs() < 1e-15);
    }

    /// Parallel law by hand: K = -1, neighbours at +90 deg and +30 deg:
    /// nu = (1/3)(1 + 0.5) = 0.5.
    #[test]
    fn parallel_law_by_hand() {
        let sines = [(PI / 2.0).sin(), (PI / 6.0).sin()];
        assert!((parallel_turn_rate(-1.0, &sines) - 0.5).abs() < 1e-15);
        // Alone: nothing to align with.
        assert_eq!(parallel_turn_rate(-1.0, &[]), 0.0);
    }

    /// Circular law by hand: omega0 = 0.5, K = 2, s_k = 1, one neighbour 3 m ahead with
    /// relative course 90 deg: its centre is 3 - 1/0.5 = 1 m ahead of ours along x_k,
    /// P_k c . x_k = -(1/2)(3 - 2) = -0.5, nu = 0.5 (1 + 2 (-0.5)) = 0.
    #[test]
    fn circular_law_by_hand() {
        let terms = [CircularTerm {
            along: 3.0,
            course_sine: 1.0,
        }];
        assert!((centre_offset_along(0.5, &terms) + 0.5).abs() < 1e-15);
        assert!(circular_turn_rate(2.0, 0.5, 1.0, &terms).abs() < 1e-15);
        // Alone, at speed 1.2: turn at s_k omega0.
        assert!((circular_turn_rate(2.0, 0.5, 1.2, &[]) - 0.6).abs() < 1e-15);
    }

    /// The circular term in B_k equals (c_k - mean c) . [cos, sin] computed in the inertial
    /// frame from (2.3).
    #[test]
    fn centre_offset_matches_inertial_centres() {
        let omega0 = 0.25;
        let poses = [
            (1.0, 2.0, 0.3),
            (-3.0, 0.5, 2.5),
            (4.0, -1.0, -1.9),
            (0.0, 0.0, 3.1),
        ];
        let centre = |(x, y, c): (f64, f64, f64)| [x - c.sin() / omega0, y + c.cos() / omega0];
        let n = poses.len() as f64;
        let mean = poses.iter().fold([0.0, 0.0], |m, &p| {
            let c = centre(p);
            [m[0] + c[0] / n, m[1] + c[1] / n]
        });
        for (k, &own) in poses.iter().enumerate() {
            let ck = centre(own);
            let expected = (ck[0] - mean[0]) * own.2.cos() + (ck[1] - mean[1]) * own.2.sin();
            let terms: Vec<CircularTerm> = poses
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, &p)| CircularTerm {
                    along: rotate_into(own.2, [p.0 - own.0, p.1 - own.1])[0],
                    course_sine: (p.2 - own.2).sin(),
                })
                .collect();
            let got = centre_offset_along(omega0, &terms);
            assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
        }
    }

    /// (3.16) by hand. We turn left at 0.5 rad/s at speed 1. A neighbour at rest in B_k 2 m
    /// ahead (x = 2) moves with the frame: atan2(0.5 * 2, 1) = pi/4. One at rest 1 m to the
    /// left (y = 1) rides a concentric circle parallel to us: atan2(0, 1 - 0.5) = 0.
    #[test]
    fn relative_course_by_hand() {
        let d = estimated_relative_course([2.0, 0.0, 0.0, 0.0], 1.0, 0.5);
        assert!((d - PI / 4.0).abs() < 1e-15);
        let d = estimated_relative_course([0.0, 1.0, 0.0, 0.0], 1.0, 0.5);
        assert!(d.abs() < 1e-15);
        // Head-on neighbour: path-frame velocity [-2 s, 0] -> d = pi (atan2 four-quadrant).
        let d = estimated_relative_course([5.0, 0.0, -2.0, 0.0], 1.0, 0.0);
        assert_eq!(d, PI);
        // Own speed enters the denominator: s_k = 2, s_hat = -1, v_hat = 1 -> atan2(1, 1).
        let d = estimated_relative_course([0.0, 0.0, -1.0, 1.0], 2.0, 0.0);
        assert!((d - PI / 4.0).abs() < 1e-15);
    }

    #[test]
    fn sine_form_equals_sine_of_angle() {
        let cases = [
            [1.0, -2.0, 0.3, -0.7],
            [-4.0, 3.0, -1.9, 0.1],
            [0.5, 0.5, -1.0, 0.0],
            [10.0, -10.0, 2.0, 2.0],
        ];
        for est in cases {
            for &(speed, rate) in &[(1.0, 0.0), (1.3, 0.4), (0.7, -0.9)] {
                let angle = estimated_relative_course(est, speed, rate);
                let sine = estimated_relative_course_sine(est, speed, rate);
                assert!((angle.sin() - sine).abs() < 1e-14);
            }
        }
        assert_eq!(
            estimated_relative_course_sine([0.0, 1.0, 0.0, 0.0], 1.0, 1.0),
            0.0
        );
    }

    /// |p| by hand: courses 0, 0, pi/2 (relative to ours: ours 0, neighbours 0, pi/2):
    /// sum = [2, 1], |p| = sqrt(5)/3.
    #[test]
    fn order_parameter_by_hand() {
        let p = order_parameter(&[0.0, PI / 2.0]);
        assert!((p - 5f64.sqrt() / 3.0).abs() < 1e-15);
        assert_eq!(order_parameter(&[]), 1.0);
        assert!(order_parameter(&[PI]).abs() < 1e-15);
        assert!((scheduled_gain(9.99, -10.0, 1.0) + 0.01).abs() < 1e-12);
    }

    #[test]
    fn steering_uses_limited_command() {
        let (nu, u) = steering(3.0, 1.0, 2.0, 0.25);
        assert_eq!(nu, 1.0);
        assert_eq!(u, 2.0 * (1.0 - 0.25));
        let (nu, u) = steering(-0.5, 1.0, 1.0, 0.0);
        assert_eq!((nu, u), (-0.5, -0.5));
    }
}
