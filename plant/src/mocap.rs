//! The Qualisys motion-capture system of section 5.2: position and pose of every vehicle,
//! polled at 20 Hz (the caller's rate), with optional Gaussian noise and tracking losses.
//! Course, speed and turn rate are not measured; as on the testbed they come from differencing
//! consecutive valid samples, or, for comparison, from the truth.
//!
//! Differencing: from valid samples (t1, p1) and (t2, p2), course = atan2(y2 - y1, x2 - x1) and
//! speed = |p2 - p1| / (t2 - t1), both taken as the values at the mid-time (t1 + t2) / 2; turn
//! rate = wrapped difference of two consecutive course estimates over the difference of their
//! mid-times. After a tracking loss the first sample is differenced with the last one before
//! the gap, across it, as the testbed's code did ("the estimation method is influenced by
//! tracking losses"). Without differencing (`derived = false`) course and speed are the truth's
//! and the turn rate is the truth's Euler yaw rate d psi / dt, which equals the course rate in
//! a steady turn (the course rate itself is not part of the state). A measurement is valid when the vehicle is tracked and, with differencing,
//! once three valid samples exist (two for course and speed, a third for the turn rate).
//!
//! Tracking losses: at every sample a tracked vehicle starts a dropout with probability
//! `dropout_probability`; a dropout lasts an exponentially distributed time of mean
//! `dropout_mean_duration` (at least the one sample). Random numbers come from one ChaCha8
//! stream per vehicle, seeded from the seed, so the same seed gives the same bytes and adding a
//! vehicle does not change the others' noise.

use crate::state::{wrap_angle, VehicleState};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp, Normal};

/// Sensor configuration. `Default` is an ideal tracker with differencing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MocapConfig {
    /// Standard deviation of the noise on x, y and depth (m).
    pub position_noise_std: f64,
    /// Standard deviation of the noise on roll, pitch and yaw (rad).
    pub attitude_noise_std: f64,
    /// Probability per sample that a tracked vehicle is lost.
    pub dropout_probability: f64,
    /// Mean duration of a tracking loss (s).
    pub dropout_mean_duration: f64,
    /// True: course, speed and turn rate by differencing (the testbed); false: from the truth.
    pub derived: bool,
}

impl Default for MocapConfig {
    fn default() -> Self {
        MocapConfig {
            position_noise_std: 0.0,
            attitude_noise_std: 0.0,
            dropout_probability: 0.0,
            dropout_mean_duration: 0.0,
            derived: true,
        }
    }
}

/// One vehicle's measurement. When `valid` is false the other fields hold the last valid
/// values (zero before the first) and must not be used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Tracked, and (with differencing) enough samples for every field.
    pub valid: bool,
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m, down positive.
    pub depth: f64,
    /// rad.
    pub roll: f64,
    /// rad.
    pub pitch: f64,
    /// rad.
    pub yaw: f64,
    /// Direction of the horizontal velocity (rad).
    pub course: f64,
    /// Horizontal speed (m/s).
    pub speed: f64,
    /// Rate of change of the course (rad/s).
    pub turn_rate: f64,
}

/// A configuration that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mocap config: {0}")]
pub struct MocapConfigError(String);

#[derive(Debug, Clone)]
struct Track {
    rng: ChaCha8Rng,
    dropout_until: Option<f64>,
    /// Last valid sample: (t, x, y).
    previous: Option<(f64, f64, f64)>,
    /// Last course estimate: (mid-time, course).
    previous_course: Option<(f64, f64)>,
    last: Measurement,
}

/// The motion-capture system for a fixed number of vehicles.
#[derive(Debug, Clone)]
pub struct MotionCapture {
    config: MocapConfig,
    position_noise: Normal<f64>,
    attitude_noise: Normal<f64>,
    dropout_length: Option<Exp<f64>>,
    tracks: Vec<Track>,
}

impl MotionCapture {
    /// A sensor for `n_vehicles` seeded with `seed`. Panics on a configuration
    /// [`MotionCapture::try_new`] rejects.
    pub fn new(config: MocapConfig, n_vehicles: usize, seed: u64) -> Self {
        Self::try_new(config, n_vehicles, seed).unwrap_or_else(|e| panic!("{e}"))
    }

    /// As [`MotionCapture::new`], with an error for negative or non-finite settings.
    pub fn try_new(
        config: MocapConfig,
        n_vehicles: usize,
        seed: u64,
    ) -> Result<Self, MocapConfigError> {
        let c = &config;
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        if !ok(c.position_noise_std) || !ok(c.attitude_noise_std) {
            return Err(MocapConfigError(
                "noise standard deviations must be finite and >= 0".into(),
            ));
        }
        if !(0.0..=1.0).contains(&c.dropout_probability) {
            return Err(MocapConfigError(format!(
                "dropout_probability must be in [0, 1], got {}",
                c.dropout_probability
            )));
        }
        if !ok(c.dropout_mean_duration) {
            return Err(MocapConfigError(
                "dropout_mean_duration must be finite and >= 0".into(),
            ));
        }
        let normal = |s: f64| Normal::new(0.0, s).map_err(|e| MocapConfigError(e.to_string()));
        let dropout_length = if c.dropout_mean_duration > 0.0 {
            Some(
                Exp::new(1.0 / c.dropout_mean_duration)
                    .map_err(|e| MocapConfigError(e.to_string()))?,
            )
        } else {
            None
        };
        let tracks = (0..n_vehicles)
            .map(|k| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(k as u64);
                Track {
                    rng,
                    dropout_until: None,
                    previous: None,
                    previous_course: None,
                    last: Measurement::default(),
                }
            })
            .collect();
        Ok(MotionCapture {
            config,
            position_noise: normal(c.position_noise_std)?,
            attitude_noise: normal(c.attitude_noise_std)?,
            dropout_length,
            tracks,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MocapConfig {
        &self.config
    }

    /// Samples every vehicle at time `t` (s). `truth` must have one state per vehicle.
    /// Calls must come in increasing `t`; a repeated `t` returns the previous measurements.
    pub fn measure(&mut self, t: f64, truth: &[VehicleState]) -> Vec<Measurement> {
        assert_eq!(
            truth.len(),
            self.tracks.len(),
            "one truth state per tracked vehicle"
        );
        let config = self.config;
        let (pn, an, dl) = (
            self.position_noise,
            self.attitude_noise,
            self.dropout_length,
        );
        self.tracks
            .iter_mut()
            .zip(truth)
            .map(|(track, s)| track.sample(&config, pn, an, dl, t, s))
            .collect()
    }
}

impl Track {
    fn sample(
        &mut self,
        config: &MocapConfig,
        position_noise: Normal<f64>,
        attitude_noise: Normal<f64>,
        dropout_length: Option<Exp<f64>>,
        t: f64,
        s: &VehicleState,
    ) -> Measurement {
        if let Some((t_prev, _, _)) = self.previous {
            if t <= t_prev {
                return self.last;
            }
        }
        // Tracking loss.
        if let Some(until) = self.dropout_until {
            if t < until {
                return self.invalid();
            }
            self.dropout_until = None;
        }
        if config.dropout_probability > 0.0 && self.rng.random::<f64>() < config.dropout_probability
        {
            let length = dropout_length.map_or(0.0, |d| d.sample(&mut self.rng));
            self.dropout_until = Some(t + length);
            return self.invalid();
        }
        let mut noise = |d: Normal<f64>| d.sample(&mut self.rng);
        let x = s.position[0] + noise(position_noise);
        let y = s.position[1] + noise(position_noise);
        let depth = s.depth + noise(position_noise);
        let roll = wrap_angle(s.roll + noise(attitude_noise));
        let pitch = s.pitch + noise(attitude_noise);
        let yaw = wrap_angle(s.yaw + noise(attitude_noise));
        let mut m = Measurement {
            valid: true,
            x,
            y,
            depth,
            roll,
            pitch,
            yaw,
            course: self.last.course,
            speed: self.last.speed,
            turn_rate: self.last.turn_rate,
        };
        if config.derived {
            m.valid = false;
            if let Some((t1, x1, y1)) = self.previous {
                let (dx, dy, dt) = (x - x1, y - y1, t - t1);
                let course = dy.atan2(dx);
                let mid = 0.5 * (t + t1);
                m.course = course;
                m.speed = dx.hypot(dy) / dt;
                if let Some((mid1, course1)) = self.previous_course {
                    m.turn_rate = wrap_angle(course - course1) / (mid - mid1);
                    m.valid = true;
                }
                self.previous_course = Some((mid, course));
            }
            self.previous = Some((t, x, y));
        } else {
            m.course = s.course;
            m.speed = s.speed;
            m.turn_rate = s.yaw_rate;
            self.previous = Some((t, x, y));
        }
        self.last = m;
        m
    }

    fn invalid(&self) -> Measurement {
        Measurement {
            valid: false,
            ..self.last
        }
    }
}
