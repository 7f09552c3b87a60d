//! The actuator model: commands clamped to [-1, 1], fins limited in deflection, then a
//! first-order lag and a rate limit per actuator (see [`crate::vehicle::ActuatorDynamics`]).

use crate::forces::ActuatorCommand;
use crate::vehicle::{ActuatorDynamics, VehicleParams};

/// Advances one actuator position by `dt` toward `target`: the exact first-order lag
/// `p' = (target - p) / tau` over the step, then at most `rate_limit * dt` of change.
pub fn advance(position: f64, target: f64, dynamics: &ActuatorDynamics, dt: f64) -> f64 {
    let mut step = if dynamics.time_constant > 0.0 {
        (target - position) * (1.0 - (-dt / dynamics.time_constant).exp())
    } else {
        target - position
    };
    if let Some(rate) = dynamics.rate_limit {
        let max = rate * dt;
        step = step.clamp(-max, max);
    }
    position + step
}

/// The three actuators of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    positions: ActuatorCommand,
}

impl Actuators {
    /// Actuators starting at the given positions (already within their limits).
    pub fn new(initial: ActuatorCommand) -> Self {
        Actuators { positions: initial }
    }

    /// The current positions.
    pub fn positions(&self) -> ActuatorCommand {
        self.positions
    }

    /// The target a command asks for: each input clamped to [-1, 1], the fins further to the
    /// deflection limit. Non-finite inputs are the caller's to reject.
    pub fn target(params: &VehicleParams, command: &ActuatorCommand) -> ActuatorCommand {
        let fin = params.fin_input_limit();
        ActuatorCommand {
            thrust: command.thrust.clamp(-1.0, 1.0),
            rudder: command.rudder.clamp(-fin, fin),
            elevator: command.elevator.clamp(-fin, fin),
        }
    }

    /// Moves the actuators for `dt` toward what `command` asks for.
    pub fn step(&mut self, params: &VehicleParams, command: &ActuatorCommand, dt: f64) {
        let target = Self::target(params, command);
        let a = &params.actuators;
        let p = &mut self.positions;
        p.thrust = advance(p.thrust, target.thrust, &a.thrust, dt);
        p.rudder = advance(p.rudder, target.rudder, &a.rudder, dt);
        p.elevator = advance(p.elevator, target.elevator, &a.elevator, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_and_rate_limit() {
        let lag = ActuatorDynamics {
            rate_limit: None,
            time_constant: 0.2,
        };
        // Exact first-order step response: 1 - exp(-t / tau).
        let mut p = 0.0;
        for _ in 0..40 {
            p = advance(p, 1.0, &lag, 0.005);
        }
        assert!((p - (1.0 - (-1.0_f64).exp())).abs() < 1e-12);
        let rate = ActuatorDynamics {
            rate_limit: Some(6.7),
            time_constant: 0.0,
        };
        assert!((advance(0.0, 1.0, &rate, 0.01) - 0.067).abs() < 1e-15);
        assert_eq!(advance(0.0, 0.01, &rate, 0.01), 0.01);
        let mut params = VehicleParams::albacore();
        params.actuators.fin_deflection_limit = 30f64.to_radians();
        let t = Actuators::target(
            &params,
            &ActuatorCommand {
                thrust: 3.0,
                rudder: -1.0,
                elevator: 0.5,
            },
        );
        assert_eq!(t.thrust, 1.0);
        assert!((t.rudder + 30.0 / 45.0).abs() < 1e-12);
        assert_eq!(t.elevator, 0.5);
    }
}
