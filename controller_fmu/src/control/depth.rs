//! The depth controller of section 4.2: a PI on the depth error whose gains and output limit
//! are scheduled on the measured speed, so that it holds depth over the whole thrust range
//! (u_t = 0.02 to 1, about 0.6 to 4 m/s on the Albacore). The derivation, the loop transfer
//! and the margins are in `docs/depth_control.md`.
//!
//! e = depth - depth_setpoint (positive when too deep; depth is positive down). The dive
//! planes' pitch moment grows with the dynamic pressure q1 ~ s^2 and the climb rate per radian
//! of pitch with s, so the loop gain of a fixed PI grows about as s^3 (linearised (4.1)). With
//! r = s_ref / max(s, s_min):
//!
//! elevator_cmd = clamp(r^3 (depth_kp e + depth_ki integral(e dt)), +- elevator_limit min(1, r^2))
//!
//! `depth_kp`, `depth_ki` and `elevator_limit` are therefore the values at the reference
//! speed s_ref = [`REFERENCE_SPEED`] (the Albacore's steady speed at u_t = 0.1, where the thesis
//! flies); the limit shrinks as r^2 above it so that the largest fin moment (and so the largest
//! trimmed pitch) stays that of s_ref, and is `elevator_limit` below it. Below
//! [`MIN_SCHEDULE_SPEED`] (a boat that stopped, e.g. in the radio failsafe of section 5.1, or
//! one that is still speeding up) the schedule holds its value at that speed.
//!
//! The integral is kept as its contribution to the command (normalised elevator units): it
//! grows by r^3 depth_ki e h per sample, so a change of speed does not jump the command.
//! Anti-windup by conditional integration: it does not grow while the output is saturated in
//! the direction the error pushes it, nor farther than [`INTEGRATION_BAND`] from the
//! setpoint while the boat is closing on it (the error shrank since the previous sample), and
//! it stays within the (scheduled) limit. A boat held off the setpoint (afloat at the
//! surface, where the waterplane's pitch stiffness leaves the P term's dive planes too weak
//! to pull it under) therefore winds the integral up until it gets away. A positive
//! command pitches the nose up (the signs of (4.1) in docs/design.md), so a boat that is too deep rises.

/// The speed (m/s) at which `depth_kp`, `depth_ki` and `elevator_limit` apply unscaled: the
/// Albacore's steady speed sqrt(2 * 35 * 0.1 / (998 * 0.0214 * 0.2)) = 1.28 m/s at u_t = 0.1.
pub const REFERENCE_SPEED: f64 = 1.28;

/// Below this measured speed (m/s) the schedule is held: r is at most 1.28 / 0.5 = 2.56, the
/// gains at most 16.8 times their reference values.
pub const MIN_SCHEDULE_SPEED: f64 = 0.5;

/// Farther than this (m) from the setpoint the integral grows only while the boat is not
/// closing on it: a setpoint step of a metre does not wind it up on the way down (the
/// overshoot it would cause), a boat stuck afloat at the surface does wind it up, and the offset the P term alone leaves against the buoyancy (about 0.27 m on the
/// Albacore with the default gains, at every speed: the trim elevator and the scheduled gain
/// both scale with the fin effectiveness) stays inside, so the integral always finds the trim.
/// A vehicle with much more buoyancy, or a much smaller `depth_kp`, needs this checked.
pub const INTEGRATION_BAND: f64 = 0.4;

/// The schedule at measured speed `speed` (m/s): (gain factor r^3, limit factor min(1, r^2)),
/// r = REFERENCE_SPEED / max(|speed|, MIN_SCHEDULE_SPEED). A non-finite speed gives NaN.
pub fn schedule(speed: f64) -> (f64, f64) {
    let s = if speed.is_nan() {
        f64::NAN
    } else {
        speed.abs().max(MIN_SCHEDULE_SPEED)
    };
    let r = REFERENCE_SPEED / s;
    (r * r * r, (r * r).min(1.0))
}

/// Inside [`INTEGRATION_BAND`] what a boat held off the setpoint built up
/// ([`DepthPi::held`]) decays with this time constant (s).
pub const RELEASE_TIME: f64 = 0.5;

/// The PI's dynamic state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthPi {
    /// The integral term's contribution to the command: the sum of r^3 depth_ki e h over the
    /// samples within [`INTEGRATION_BAND`] (normalised elevator units); it finds the trim.
    pub integral: f64,
    /// The integral a boat builds while held off the setpoint outside the band (afloat at the
    /// surface, say): the sum of r^3 depth_ki e h over the samples outside it at which the
    /// error did not shrink, kept while the boat closes in, and released (decaying with
    /// [`RELEASE_TIME`]) once it is back within the band, so that it does not carry the boat
    /// past the setpoint.
    pub held: f64,
}

/// The PI's gains and limit at the reference speed, and the measured speed.
#[derive(Clone, Copy, Debug)]
pub struct DepthGains {
    /// The depth setpoint, m (positive down).
    pub setpoint: f64,
    /// Proportional gain on (depth - setpoint) at the reference speed, 1/m.
    pub kp: f64,
    /// Integral gain at the reference speed, 1/(m s).
    pub ki: f64,
    /// Limit of |elevator command|.
    pub limit: f64,
    /// Measured speed (m/s) the schedule uses.
    pub speed: f64,
}

impl DepthPi {
    /// Integrate the error at this sample over the sample interval `h` (backward rectangle;
    /// h = 0 on the first sample and on a repeated call leaves the integral alone) and
    /// return the elevator command. `previous` is the depth measured at the previous sample
    /// (None on the first): outside [`INTEGRATION_BAND`] the integral grows only if the
    /// error did not shrink since then.
    pub fn update(&mut self, gains: &DepthGains, depth: f64, previous: Option<f64>, h: f64) -> f64 {
        let (gain, limit_factor) = schedule(gains.speed);
        let (kp, ki, limit) = (gain * gains.kp, gain * gains.ki, limit_factor * gains.limit);
        if limit.is_nan() {
            // A NaN speed (f64::clamp would panic on a NaN bound): NaN out, state kept.
            return f64::NAN;
        }
        let error = depth - gains.setpoint;
        // Closing in: the depth moved toward the setpoint since the previous sample.
        let closing = previous.is_some_and(|p| (depth - p) * error < 0.0);
        let inside = error.abs() < INTEGRATION_BAND;
        if h > 0.0 && (inside || !closing) {
            let step = ki * error * h;
            let (integral, held) = if inside {
                (self.integral + step, self.held)
            } else {
                (self.integral, self.held + step)
            };
            let unsaturated = kp * error + integral + held;
            let pushes_further = unsaturated.abs() > limit && unsaturated * error > 0.0;
            if !pushes_further {
                (self.integral, self.held) = (integral, held);
            }
        }
        if h > 0.0 && inside {
            self.held *= (-h / RELEASE_TIME).exp();
        }
        if gains.ki > 0.0 {
            self.integral = self.integral.clamp(-limit, limit);
            self.held = self
                .held
                .clamp(-limit - self.integral, limit - self.integral);
        } else {
            (self.integral, self.held) = (0.0, 0.0);
        }
        (kp * error + self.integral + self.held).clamp(-limit, limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAINS: DepthGains = DepthGains {
        setpoint: 2.0,
        kp: 0.5,
        ki: 0.1,
        limit: 0.4,
        speed: REFERENCE_SPEED,
    };

    #[test]
    fn proportional_and_integral_by_hand() {
        let mut pi = DepthPi::default();
        // First sample: no integration. 0.2 m too deep -> 0.1, nose up.
        assert!((pi.update(&GAINS, 2.2, None, 0.0) - 0.1).abs() < 1e-15);
        // Two steps of 0.5 s: integral 0.1 * 0.2 = 0.02, command 0.1 + 0.02.
        pi.update(&GAINS, 2.2, None, 0.5);
        let u = pi.update(&GAINS, 2.2, None, 0.5);
        assert!((pi.integral - 0.02).abs() < 1e-15);
        assert!((u - 0.12).abs() < 1e-15);
        // Too shallow: nose down.
        let mut pi = DepthPi::default();
        assert!(pi.update(&GAINS, 1.0, None, 0.0) < 0.0);
    }

    #[test]
    fn the_schedule_by_hand() {
        // Twice the reference speed: gains / 8, limit / 4.
        let fast = DepthGains {
            speed: 2.0 * REFERENCE_SPEED,
            ..GAINS
        };
        let mut pi = DepthPi::default();
        assert!((pi.update(&fast, 2.2, None, 0.0) - 0.1 / 8.0).abs() < 1e-15);
        assert!((pi.update(&fast, 12.0, None, 0.0) - 0.1).abs() < 1e-15);
        // Half the reference speed: gains * 8, the limit stays 0.4.
        let slow = DepthGains {
            speed: 0.64,
            ..GAINS
        };
        assert!((pi.update(&slow, 2.02, None, 0.0) - 0.08).abs() < 1e-14);
        assert_eq!(pi.update(&slow, 3.0, None, 0.0), 0.4);
        // Stopped: held at 0.5 m/s, r = 2.56.
        let stopped = DepthGains {
            speed: 0.0,
            ..GAINS
        };
        let r3 = 2.56_f64.powi(3);
        assert!((pi.update(&stopped, 2.01, None, 0.0) - 0.005 * r3).abs() < 1e-14);
        assert!(pi
            .update(
                &DepthGains {
                    speed: f64::NAN,
                    ..GAINS
                },
                2.1,
                None,
                0.0
            )
            .is_nan());
    }

    #[test]
    fn outside_the_band_integrates_only_while_not_closing_in() {
        let mut pi = DepthPi::default();
        // Coming up from 0.6 m too deep towards the setpoint (outside the 0.4 m band,
        // unsaturated: at most 0.3 < 0.4): nothing integrated on the way.
        let mut previous = Some(2.601);
        for k in 0..100 {
            let depth = 2.6 - 0.001 * k as f64;
            let u = pi.update(&GAINS, depth, previous, 0.05);
            assert!((u - 0.5 * (depth - 2.0)).abs() < 1e-15);
            previous = Some(depth);
        }
        assert_eq!((pi.integral, pi.held), (0.0, 0.0));
        // Held 0.5 m too deep (stuck) or pushed away, it builds the held-off term:
        // 0.1 * 0.5 * 0.05 per sample, the trim integral untouched.
        pi.update(&GAINS, 2.5, Some(2.5), 0.05);
        assert!((pi.held - 0.0025).abs() < 1e-15);
        pi.update(&GAINS, 2.55, Some(2.5), 0.05);
        assert!((pi.held - 0.0025 - 0.1 * 0.55 * 0.05).abs() < 1e-15);
        assert_eq!(pi.integral, 0.0);
        // Closing in outside the band: kept, and in the command.
        let held = pi.held;
        let u = pi.update(&GAINS, 2.45, Some(2.55), 0.05);
        assert_eq!(pi.held, held);
        assert!((u - (0.5 * 0.45 + held)).abs() < 1e-15);
        // Back within the band: the trim integral grows, the held-off term decays.
        pi.update(&GAINS, 2.3, Some(2.45), 0.05);
        assert!((pi.integral - 0.1 * 0.3 * 0.05).abs() < 1e-15);
        assert!((pi.held - held * (-0.05 / RELEASE_TIME).exp()).abs() < 1e-15);
        // Inside the band it integrates while closing in too: 0.1 * 0.3 * 0.05.
        let mut pi = DepthPi::default();
        pi.update(&GAINS, 2.3, Some(2.31), 0.05);
        assert!((pi.integral - 0.0015).abs() < 1e-15);
    }

    #[test]
    fn saturates_without_winding_up() {
        let mut pi = DepthPi::default();
        for _ in 0..1000 {
            assert!(pi.update(&GAINS, 5.0, Some(5.0), 0.05) <= GAINS.limit);
        }
        // Saturated the whole time by the P term (1.5 > 0.4): nothing integrated.
        assert_eq!((pi.integral, pi.held), (0.0, 0.0));
        // Back at the setpoint the command is 0 at once, not a wound-up 0.4.
        assert_eq!(pi.update(&GAINS, 2.0, None, 0.05), 0.0);
    }

    #[test]
    fn integral_holds_an_offset_against_a_constant_disturbance() {
        // Depth rate = -c * elevator + b (buoyancy pushes up at b < 0): the PI must find
        // elevator = b / c with zero depth error.
        let (c, b) = (0.5, -0.05);
        let mut depth = 2.5;
        let mut pi = DepthPi::default();
        let dt = 0.05;
        let mut u = pi.update(&GAINS, depth, None, 0.0);
        for _ in 0..20_000 {
            let previous = depth;
            depth += dt * (-c * u + b);
            u = pi.update(&GAINS, depth, Some(previous), dt);
        }
        assert!((depth - GAINS.setpoint).abs() < 1e-6, "depth {depth}");
        assert!((u - b / c).abs() < 1e-6, "u {u}");
    }
}
