//! The controller's parameters: the thesis's defaults, range checks and warnings.
use super::{Formation, ObserverIntegrator, ObserverKind, ParamError, Params};

impl Default for Params {
    /// The thesis's values: K = -1 (parallel), Kp = 1, omega0 = 0.25, K1 = 10, K2 = 100
    /// (chapters 2 and 3), the gain schedule K = 9.99 |p_theta_hat| - 10 of section 4.3.2
    /// (off), thrust 0.1, and a turn-rate limit of 10 rad/s that never acts on the
    /// thesis's particle cases.
    ///
    /// The depth PI (the thesis gives no gains, section 4.2), values at the reference speed
    /// 1.28 m/s of the speed schedule in `depth.rs`: `depth_kp` = 0.2 per metre,
    /// `depth_ki` = 0.02 per metre second, `elevator_limit` = 0.5 (22.5 degrees of the
    /// 45-degree full deflection of (4.1)), `depth_setpoint` = 2 m. Derived from the linearised
    /// (4.1) in docs/depth_control.md and checked on the plant at u_t = 0.05 to 1.
    ///
    /// The Kalman kind's noise model (ours): `ekf_position_noise` = 1 cm per axis, a
    /// motion-capture tracker in a tank; `ekf_accel_noise` = 0.25 m^2/s^3, the spectral
    /// density of manoeuvres of about 0.5 m/s^2 lasting about a second (2 a^2 tau for an
    /// acceleration of standard deviation a and correlation time tau), as the particles and
    /// the submarines turn.
    fn default() -> Self {
        Self {
            formation: Formation::Parallel,
            use_observer: false,
            observer_integrator: ObserverIntegrator::Exact,
            observer_kind: ObserverKind::Thesis,
            k: -1.0,
            kp: 1.0,
            omega0: 0.25,
            k1: 10.0,
            k2: 100.0,
            ekf_position_noise: 0.01,
            ekf_accel_noise: 0.25,
            gain_schedule: false,
            schedule_slope: 9.99,
            schedule_offset: -10.0,
            depth_setpoint: 2.0,
            depth_kp: 0.2,
            depth_ki: 0.02,
            elevator_limit: 0.5,
            thrust: 0.1,
            turn_rate_limit: 10.0,
        }
    }
}

fn finite(name: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            name,
            message: format!("{name} must be a finite number, got {value:?}"),
        })
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), ParamError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            name,
            message: format!("{name} must be > 0, got {value:?}"),
        })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<(), ParamError> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            name,
            message: format!("{name} must be >= 0, got {value:?}"),
        })
    }
}

impl Params {
    /// The estimator these parameters fly, for messages: the observer kind and, for the
    /// kinds built on (3.9), the integrator in use, with what is known to make it diverge.
    pub fn observer_in_use(&self) -> String {
        if !self.use_observer {
            return "no observer (use_observer = false)".into();
        }
        let integrator = match self.observer_integrator {
            ObserverIntegrator::Euler => {
                "forward Euler (observer_integrator = 1), unstable for large K2 h"
            }
            ObserverIntegrator::Exact => {
                "the exact discretisation (observer_integrator = 2), stable for all K1, K2 > 0"
            }
        };
        match self.observer_kind {
            ObserverKind::Thesis => format!("the observer (3.9) integrated by {integrator}"),
            ObserverKind::OwnTurnFeedForward => {
                format!("the own-turn feed-forward observer integrated by {integrator}")
            }
            ObserverKind::Ekf => {
                "the Kalman filter (observer_kind = 3, discretised exactly)".into()
            }
        }
    }

    /// Refuse values out of range, naming the parameter by its FMU name.
    ///
    /// Every real must be finite; `Kp`, `K1`, `K2` (Theorems 1 to 5 need them positive),
    /// `ekf_position_noise` and `ekf_accel_noise` (the Kalman filter needs a positive
    /// measurement noise and process noise) and `turn_rate_limit` must be > 0; `omega0` != 0 (the circle radius is 1/|omega0|);
    /// `depth_kp`, `depth_ki` >= 0 (the sign convention lives in the controller);
    /// 0 < `elevator_limit` <= 1 (the command is normalised); 0 <= `thrust` <= 1.
    /// `K`, `schedule_slope`, `schedule_offset` and `depth_setpoint` may take any sign.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("K", self.k)?;
        positive("Kp", self.kp)?;
        finite("omega0", self.omega0)?;
        if self.omega0 == 0.0 {
            return Err(ParamError {
                name: "omega0",
                message: "omega0 must be non-zero (the circle radius is 1/|omega0|)".into(),
            });
        }
        positive("K1", self.k1)?;
        positive("K2", self.k2)?;
        positive("ekf_position_noise", self.ekf_position_noise)?;
        positive("ekf_accel_noise", self.ekf_accel_noise)?;
        finite("schedule_slope", self.schedule_slope)?;
        finite("schedule_offset", self.schedule_offset)?;
        finite("depth_setpoint", self.depth_setpoint)?;
        non_negative("depth_kp", self.depth_kp)?;
        non_negative("depth_ki", self.depth_ki)?;
        positive("elevator_limit", self.elevator_limit)?;
        if self.elevator_limit > 1.0 {
            return Err(ParamError {
                name: "elevator_limit",
                message: format!(
                    "elevator_limit must be <= 1 (normalised command), got {:?}",
                    self.elevator_limit
                ),
            });
        }
        non_negative("thrust", self.thrust)?;
        if self.thrust > 1.0 {
            return Err(ParamError {
                name: "thrust",
                message: format!("thrust must be <= 1, got {:?}", self.thrust),
            });
        }
        positive("turn_rate_limit", self.turn_rate_limit)?;
        Ok(())
    }

    /// Legal but doubtful combinations, one message each (the FMI layer logs them).
    ///
    /// - the circular formation with K <= 0: Theorem 2 needs K > 0;
    /// - the gain schedule with the circular formation: the schedule acts in the parallel
    ///   law only, so it is ignored.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.formation == Formation::Circular {
            if self.k <= 0.0 {
                warnings.push(format!(
                    "circular formation with K = {} <= 0: Theorem 2 needs K > 0, \
                     the circles will not be stabilised",
                    self.k
                ));
            }
            if self.gain_schedule {
                warnings.push(
                    "gain_schedule is on but acts in the parallel formation only; \
                     the circular law uses K as given"
                        .into(),
                );
            }
        }
        warnings
    }
}
