//! The depth PI of section 4.2: a plain P cannot hold depth against buoyancy, the integral
//! finds the dive-plane offset.
//!
//! e = depth - depth_setpoint (positive when too deep; depth is positive down), and
//! elevator_cmd = clamp(depth_kp e + depth_ki integral(e dt), +-elevator_limit). A positive
//! command pitches the nose up (DESIGN.md signs), so a boat that is too deep rises.
//! Anti-windup by conditional integration: the integral does not grow while the output is
//! saturated in the direction the error pushes it, and its contribution is kept within the
//! limit.

/// The PI's dynamic state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthPi {
    /// integral of (depth - setpoint) dt, m s.
    pub integral: f64,
}

/// The PI's gains and limit.
#[derive(Clone, Copy, Debug)]
pub struct DepthGains {
    pub setpoint: f64,
    pub kp: f64,
    pub ki: f64,
    pub limit: f64,
}

impl DepthPi {
    /// Integrate the error at this sample over the sample interval `h` (backward rectangle;
    /// h = 0 on the first sample and on a repeated call leaves the integral alone) and
    /// return the elevator command.
    pub fn update(&mut self, gains: &DepthGains, depth: f64, h: f64) -> f64 {
        let error = depth - gains.setpoint;
        if h > 0.0 {
            let candidate = self.integral + error * h;
            let unsaturated = gains.kp * error + gains.ki * candidate;
            let pushes_further = unsaturated.abs() > gains.limit && unsaturated * error > 0.0;
            if !pushes_further {
                self.integral = candidate;
            }
            if gains.ki > 0.0 {
                let bound = gains.limit / gains.ki;
                self.integral = self.integral.clamp(-bound, bound);
            }
        }
        (gains.kp * error + gains.ki * self.integral).clamp(-gains.limit, gains.limit)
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
    };

    #[test]
    fn proportional_and_integral_by_hand() {
        let mut pi = DepthPi::default();
        // First sample: no integration. 0.2 m too deep -> 0.1, nose up.
        assert!((pi.update(&GAINS, 2.2, 0.0) - 0.1).abs() < 1e-15);
        // Two steps of 0.5 s: integral 0.2, command 0.1 + 0.02.
        pi.update(&GAINS, 2.2, 0.5);
        let u = pi.update(&GAINS, 2.2, 0.5);
        assert!((pi.integral - 0.2).abs() < 1e-15);
        assert!((u - 0.12).abs() < 1e-15);
        // Too shallow: nose down.
        let mut pi = DepthPi::default();
        assert!(pi.update(&GAINS, 1.0, 0.0) < 0.0);
    }

    #[test]
    fn saturates_without_winding_up() {
        let mut pi = DepthPi::default();
        for _ in 0..1000 {
            assert!(pi.update(&GAINS, 5.0, 0.05) <= GAINS.limit);
        }
        // Saturated the whole time by the P term (1.5 > 0.4): nothing integrated.
        assert_eq!(pi.integral, 0.0);
        // Back at the setpoint the command is 0 at once, not a wound-up 0.4.
        assert_eq!(pi.update(&GAINS, 2.0, 0.05), 0.0);
    }

    #[test]
    fn integral_holds_an_offset_against_a_constant_disturbance() {
        // Depth rate = -c * elevator + b (buoyancy pushes up at b < 0): the PI must find
        // elevator = b / c with zero depth error.
        let (c, b) = (0.5, -0.05);
        let mut depth = 2.5;
        let mut pi = DepthPi::default();
        let dt = 0.05;
        let mut u = pi.update(&GAINS, depth, 0.0);
        for _ in 0..20_000 {
            depth += dt * (-c * u + b);
            u = pi.update(&GAINS, depth, dt);
        }
        assert!((depth - GAINS.setpoint).abs() < 1e-6, "depth {depth}");
        assert!((u - b / c).abs() < 1e-6, "u {u}");
    }
}
