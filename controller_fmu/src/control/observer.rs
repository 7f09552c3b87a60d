//! The relative-velocity observer of section 3.2, one per neighbour, in the path frame B_k.
//!
//! The state is [x_hat, y_hat, s_hat, v_hat]: the estimated position of neighbour j relative
//! to vehicle k and its estimated path-frame velocity (the time derivative seen in B_k), both
//! in components of B_k, as in (3.9). A new or reacquired neighbour starts at its measured
//! relative position with zero relative velocity ([`initial_estimate`]).
//!
//! Two observers ([`ObserverKind`]) and two integrators ([`ObserverIntegrator`]) here; the
//! third kind, the Kalman filter, is [`super::kalman`] and reuses this module's frozen-frame
//! conversions (`to_frozen_frame`, `from_frozen_frame`):
//!
//! **Thesis** (3.9): x_hat' = -K1 (x_hat - x) + s_hat, s_hat' = -K2 (x_hat - x), likewise
//! for y, v. Its error obeys (3.8), driven by the path-frame acceleration of j relative to k.
//! When k turns, that acceleration contains the rotating-frame terms (centrifugal, Coriolis,
//! Euler) of every neighbour, which grow with its distance: the estimate of a distant
//! neighbour lags (docs/design.md, "The observer's lag"; section 4.3.2). Euler: forward Euler with the sample at the
//! previous time (section 4.3.2). Exact: the closed-form first-order hold of [`super::lti`],
//! per axis in B_k, exact whenever the relative position moves on a straight line in B_k.
//!
//! **OwnTurnFeedForward** (ours, not the thesis's). Vehicle k knows its own motion: omega_k,
//! its rate, s_k and its rate. Write r = r_{j/k} and v = its path-frame derivative in B_k
//! components, J r = z_k x r = [-y, x], and w = R(-theta_k)(v_j - v_k) the inertial relative
//! velocity in B_k. The transport equation (3.3), in components as (3.5), is r' = w - omega J r.
//! Differentiating w (the frame turns at omega, so the components of a fixed vector change
//! by -omega J), w' = -omega J w + a_j - a_k with k's own acceleration in B_k,
//! a_k = [s_k', s_k omega_k] (tangential, normal), and a_j the neighbour's own acceleration.
//! Substituting w = v + omega J r and J^2 = -I:
//!
//! ```text
//!     v' = -2 omega J v + omega^2 r - omega' J r - [s_k', s_k omega_k] + a_j.
//! ```
//!
//! Every term but a_j is known to k. The observer feeds them forward into the
//! velocity-estimate equation (with the Delta = r_hat - r injection rotated into the turning
//! frame, the extra K1 omega J Delta below):
//!
//! ```text
//!     r_hat' = -K1 Delta + v_hat
//!     v_hat' = -K2 Delta + K1 omega J Delta - 2 omega J v_hat + omega^2 r_hat
//!              - omega' J r_hat - [s_k', s_k omega_k].
//! ```
//!
//! With e_r = r_hat - r, e_v = v_hat - v, the inertial-frame errors E_r = R(theta_k) e_r,
//! E_w = R(theta_k)(e_v + omega J e_r) obey E_r' = -K1 E_r + E_w, E_w' = -K2 E_r - a_j:
//! the thesis's error system (3.8) with the neighbour's own acceleration as the only
//! perturbation, whatever vehicle k does. The distance-dependent lag is gone, and a spread-out
//! parallel formation that oscillates with the thesis observer converges
//! (tests/control_closed_loop.rs).
//!
//! The price: in a circular formation every neighbour accelerates (s_j^2 omega0 toward the
//! centre), so the feed-forward observer keeps a steady velocity-estimate error of about
//! K1 s_j^2 omega0 / K2 (0.025 m/s at the thesis's gains, circle centres spread by about
//! 0.1 m), whereas the thesis observer's perturbation vanishes there (section 3.3: the
//! vehicles do not move in B_k). Prefer the thesis observer for circles.
//!
//! The same observer, written in a frame that does not turn, is the thesis observer applied to
//! the neighbour's inertial motion: estimate q = R(-theta_k(t0))(r_j - r_k(t0)) and the
//! neighbour's own velocity u = R(-theta_k(t0)) v_j in the frame F0 frozen at the previous
//! sample (origin r_k(t0), axes of B_k(t0)); then q_hat' = -K1 (q_hat - q) + u_hat,
//! u_hat' = -K2 (q_hat - q). Both integrators use this form (instead of a 4x4 matrix
//! exponential of the B_k form with omega held over the step): convert the estimate at t0 to
//! F0 (u = v + omega J r + [s_k, 0]), take one step per axis of F0, and convert back to
//! B_k(t1) with the own position, course, speed and turn rate sampled at t1. The own motion
//! between the samples thus enters through the samples themselves (the course change is the
//! integral of omega_k, the displacement that of the velocity), and nothing is assumed about
//! omega_k in between. Exact: the closed-form first-order-hold step of [`super::lti`], exact
//! for a neighbour moving on a straight line however vehicle k turns or accelerates. Euler:
//! forward Euler with the sample at the previous time, as for the thesis kind, which in
//! steady state is also exact for a straight-line neighbour. (Forward Euler of the B_k form
//! itself, with omega' and s_k' from differences of the own samples, was tried first: its
//! discretisation error of the rotating-frame terms grows with distance, a quarter of the
//! thesis observer's lag at 25 m, which would partly bring back what the feed-forward
//! removes.)
use super::laws::{perp, rotate_into, Turn, Vec2};
use super::lti::{first_order_hold_step, TransitionCache};
use super::{ObserverIntegrator, ObserverKind, OwnInputs};

/// [x_hat, y_hat, s_hat, v_hat] of (3.9): relative position (m) and path-frame relative
/// velocity (m/s) of a neighbour in components of B_k.
pub type Estimate = [f64; 4];

/// The position of a neighbour at `neighbour` (inertial, m) relative to the vehicle, in B_k.
pub fn relative_position(own: &OwnInputs, neighbour: Vec2) -> Vec2 {
    rotate_into(own.course, [neighbour[0] - own.x, neighbour[1] - own.y])
}

/// The observer's start: the measured relative position, zero relative velocity in B_k.
pub fn initial_estimate(own: &OwnInputs, neighbour: Vec2) -> Estimate {
    let r = relative_position(own, neighbour);
    [r[0], r[1], 0.0, 0.0]
}

/// The relative position of `neighbour` as [`relative_position`] computes it, with the
/// rotation by the own course `frame` given.
fn relative_position_in(frame: &Turn, own: &OwnInputs, neighbour: Vec2) -> Vec2 {
    frame.into_frame([neighbour[0] - own.x, neighbour[1] - own.y])
}

/// Both ends of one observer step: own samples and the neighbour's inertial positions at the
/// previous sample (0) and at the current one (1), `h` seconds apart (h > 0).
#[derive(Clone, Copy, Debug)]
pub struct StepEnds<'a> {
    /// The own sample at the previous time.
    pub own0: &'a OwnInputs,
    /// The own sample now.
    pub own1: &'a OwnInputs,
    /// The neighbour's inertial position at the previous time, m.
    pub neighbour0: Vec2,
    /// The neighbour's inertial position now, m.
    pub neighbour1: Vec2,
    /// The time between the two samples, s.
    pub h: f64,
    /// The rotations of the own samples ([`OwnFrames::new`] of `own0`, `own1`).
    pub frames: OwnFrames,
}

/// The rotations one observer step takes from the own samples alone, the same for every
/// neighbour: by the course at the previous sample, at the current one, and by the course
/// change between them. Computed once per step instead of once per neighbour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnFrames {
    at0: Turn,
    at1: Turn,
    change: Turn,
}

impl OwnFrames {
    /// The frames of the own samples `own0` (previous) and `own1` (current).
    pub fn new(own0: &OwnInputs, own1: &OwnInputs) -> Self {
        Self {
            at0: Turn::of(own0.course),
            at1: Turn::of(own1.course),
            change: Turn::of(own1.course - own0.course),
        }
    }
}

/// The observer's configuration.
#[derive(Clone, Copy, Debug)]
pub struct ObserverConfig {
    /// Which estimator.
    pub kind: ObserverKind,
    /// How it is integrated between samples.
    pub integrator: ObserverIntegrator,
    /// K1 of (3.9), 1/s.
    pub k1: f64,
    /// K2 of (3.9), 1/s^2.
    pub k2: f64,
}

/// Advance one neighbour's estimate from the previous sample to the current one.
///
/// The Kalman kind needs its covariance and is advanced by [`super::kalman::advance`]; given
/// [`ObserverKind::Ekf`] here, this runs the deterministic observer with the same own-motion
/// terms, the feed-forward kind.
pub fn advance(
    config: &ObserverConfig,
    transitions: &mut TransitionCache,
    estimate: Estimate,
    ends: &StepEnds,
) -> Estimate {
    match (config.kind, config.integrator) {
        (ObserverKind::Thesis, ObserverIntegrator::Euler) => thesis_euler(config, estimate, ends),
        (ObserverKind::Thesis, ObserverIntegrator::Exact) => {
            thesis_exact(config, transitions, estimate, ends)
        }
        (ObserverKind::OwnTurnFeedForward | ObserverKind::Ekf, integrator) => {
            feed_forward(config, integrator, transitions, estimate, ends)
        }
    }
}

/// (3.9) by forward Euler, with the sample at the previous time (section 4.3.2).
fn thesis_euler(config: &ObserverConfig, est: Estimate, ends: &StepEnds) -> Estimate {
    let [x, y, s, v] = est;
    let m = relative_position_in(&ends.frames.at0, ends.own0, ends.neighbour0);
    let (dx, dy) = (x - m[0], y - m[1]);
    let h = ends.h;
    [
        x + h * (-config.k1 * dx + s),
        y + h * (-config.k1 * dy + v),
        s + h * (-config.k2 * dx),
        v + h * (-config.k2 * dy),
    ]
}

/// (3.9) exactly, per axis of B_k, with the first-order hold of the measured relative
/// position between the two samples.
fn thesis_exact(
    config: &ObserverConfig,
    transitions: &mut TransitionCache,
    est: Estimate,
    ends: &StepEnds,
) -> Estimate {
    let transition = transitions.get(config.k1, config.k2, ends.h);
    let m0 = relative_position_in(&ends.frames.at0, ends.own0, ends.neighbour0);
    let m1 = relative_position_in(&ends.frames.at1, ends.own1, ends.neighbour1);
    let [x, s] = first_order_hold_step(&transition, [est[0], est[2]], m0[0], m1[0], ends.h);
    let [y, v] = first_order_hold_step(&transition, [est[1], est[3]], m0[1], m1[1], ends.h);
    [x, y, s, v]
}

/// The own-turn feed-forward observer: one step in the frame F0 frozen at the previous
/// sample (module docs), converted back to B_k at the current sample.
fn feed_forward(
    config: &ObserverConfig,
    integrator: ObserverIntegrator,
    transitions: &mut TransitionCache,
    est: Estimate,
    ends: &StepEnds,
) -> Estimate {
    let (own0, own1) = (ends.own0, ends.own1);
    let (r0, u0) = to_frozen_frame(est, own0);
    let frames = &ends.frames;
    let q0 = relative_position_in(&frames.at0, own0, ends.neighbour0);
    let q1 = relative_position_in(&frames.at0, own0, ends.neighbour1);
    let h = ends.h;
    let ([qx, ux], [qy, uy]) = match integrator {
        ObserverIntegrator::Exact => {
            let transition = transitions.get(config.k1, config.k2, h);
            (
                first_order_hold_step(&transition, [r0[0], u0[0]], q0[0], q1[0], h),
                first_order_hold_step(&transition, [r0[1], u0[1]], q0[1], q1[1], h),
            )
        }
        ObserverIntegrator::Euler => {
            let euler = |q_hat: f64, u_hat: f64, q: f64| {
                let delta = q_hat - q;
                [
                    q_hat + h * (-config.k1 * delta + u_hat),
                    u_hat + h * (-config.k2 * delta),
                ]
            };
            (euler(r0[0], u0[0], q0[0]), euler(r0[1], u0[1], q0[1]))
        }
    };
    // Our own displacement, from the measured positions.
    let own_shift = frames.at0.into_frame([own1.x - own0.x, own1.y - own0.y]);
    from_frozen_frame_by(&frames.change, [qx, qy], [ux, uy], own_shift, own1)
}

/// An estimate in B_k at a sample, as (q, u) in the frame F0 frozen there (origin the
/// vehicle's position, axes those of B_k): q = r unchanged, and the neighbour's own velocity
/// u = v + omega_k J r + [s_k, 0] by the transport equation (3.5).
pub(super) fn to_frozen_frame(est: Estimate, own: &OwnInputs) -> (Vec2, Vec2) {
    let r = [est[0], est[1]];
    let j_r = perp(r);
    let u = [
        est[2] + own.turn_rate * j_r[0] + own.speed,
        est[3] + own.turn_rate * j_r[1],
    ];
    (r, u)
}

/// Back from the frame F0 of the previous sample to B_k at the current sample `own1`: subtract
/// the vehicle's own displacement `own_shift` (in F0 axes), turn by the course change `turn`,
/// then v = w - omega_k J r with w = u - [s_k, 0] (3.5).
pub(super) fn from_frozen_frame(
    q: Vec2,
    u: Vec2,
    own_shift: Vec2,
    turn: f64,
    own1: &OwnInputs,
) -> Estimate {
    from_frozen_frame_by(&Turn::of(turn), q, u, own_shift, own1)
}

/// [`from_frozen_frame`] with the rotation by the course change given.
fn from_frozen_frame_by(
    turn: &Turn,
    q: Vec2,
    u: Vec2,
    own_shift: Vec2,
    own1: &OwnInputs,
) -> Estimate {
    let r1 = turn.into_frame([q[0] - own_shift[0], q[1] - own_shift[1]]);
    let u1 = turn.into_frame(u);
    let w1 = [u1[0] - own1.speed, u1[1]];
    let j_r1 = perp(r1);
    [
        r1[0],
        r1[1],
        w1[0] - own1.turn_rate * j_r1[0],
        w1[1] - own1.turn_rate * j_r1[1],
    ]
}
