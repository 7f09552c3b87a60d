//! One vehicle's controller: the sampled-data loop around the laws, the observers and the
//! depth PI.
use super::depth::{DepthGains, DepthPi};
use super::kalman::{self, Covariance, KalmanConfig};
use super::laws::{self, CircularTerm};
use super::lti::TransitionCache;
use super::observer::{self, Estimate, ObserverConfig, OwnFrames, StepEnds};
use super::state::{Reader, Writer};
use super::{
    Formation, Inputs, NeighbourInputs, NeighbourOutputs, ObserverKind, Outputs, OwnInputs, Params,
};

/// A parameter value that the controller refuses, naming the parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter {name}: {message}")]
pub struct ParamError {
    /// The parameter's FMU name (`K`, `omega0`, `depth_kp`, ...).
    pub name: &'static str,
    /// Why the value is refused (its range, or the parameter it contradicts).
    pub message: String,
}

/// A serialized state that cannot be restored: why, in [`StateError::0`](StateError).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct StateError(pub StateFault);

/// What is wrong with a serialized controller state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StateFault {
    /// The bytes end before a field does.
    #[error(
        "controller state truncated: {field} needs {needed} bytes at offset {offset}, {left} left"
    )]
    Truncated {
        /// The field being read.
        field: String,
        /// Its size in bytes.
        needed: usize,
        /// Where it starts.
        offset: usize,
        /// The bytes left from there.
        left: usize,
    },
    /// A flag that is neither 0 nor 1.
    #[error("controller state: {field} must be 0 or 1, got {got}")]
    NotBool {
        /// The flag.
        field: String,
        /// Its byte.
        got: u8,
    },
    /// A number that is NaN or infinite (the controller never holds one).
    #[error("controller state: {field} is not finite ({value})")]
    NotFinite {
        /// The field.
        field: String,
        /// Its value.
        value: f64,
    },
    /// The bytes do not start with the state's magic.
    #[error("not a controller state (bad magic)")]
    BadMagic,
    /// A layout version this build does not read.
    #[error("controller state version {0} not supported (expected {STATE_VERSION})")]
    Version(u16),
    /// A state of a controller with another number of neighbour slots.
    #[error("controller state is for {found} neighbours, this controller has {capacity}")]
    Capacity {
        /// The state's number of neighbours.
        found: usize,
        /// This controller's.
        capacity: usize,
    },
    /// A neighbour with an estimate but no valid previous sample to integrate from.
    #[error("controller state: neighbour {0} tracked without a valid previous sample")]
    TrackedWithoutSample(usize),
    /// A neighbour's estimate covariance that is not positive definite.
    #[error("controller state: neighbour {0} covariance is not positive definite")]
    NotPositiveDefinite(usize),
}

/// The inputs of the previous sample, which the next step integrates from.
#[derive(Clone, Debug)]
struct Sample {
    time: f64,
    own: OwnInputs,
    /// The first slots: at least every one valid at this sample (the slots after them were
    /// invalid).
    neighbours: Vec<NeighbourInputs>,
}

impl Sample {
    /// Whether neighbour slot `j` was valid at this sample.
    fn was_valid(&self, j: usize) -> bool {
        self.neighbours.get(j).is_some_and(|n| n.valid)
    }

    /// Slot `j`'s inputs at this sample (invalid zeros past the slots kept).
    fn neighbour(&self, j: usize) -> NeighbourInputs {
        self.neighbours.get(j).copied().unwrap_or_default()
    }
}

/// One tracked neighbour: the estimate at the previous sample and, for the Kalman kind, its
/// covariance (the other kinds keep the initial covariance untouched).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tracked {
    estimate: Estimate,
    covariance: Covariance,
}

/// One vehicle's controller: parameters, the per-neighbour observers, the depth integrator.
///
/// Every neighbour's observer runs whether or not `use_observer` is set, so the `est_*`
/// outputs can be watched, and switching `use_observer` between steps needs no restart.
#[derive(Clone, Debug)]
pub struct Controller {
    params: Params,
    capacity: usize,
    /// The previous sample; None before the first step.
    previous: Option<Sample>,
    /// Per neighbour: the estimate at the previous sample, None while not tracked.
    estimates: Vec<Option<Tracked>>,
    /// No neighbour slot from this one on was valid in the previous sample, so none is
    /// tracked there either (not part of the state: derived from it). A step visits only the
    /// slots below this bound and the current inputs' in use: a group smaller than the FMU's
    /// slots costs what its size does.
    previous_in_use: usize,
    depth: DepthPi,
    /// e^{Ah} for the last step size (not part of the state: a function of K1, K2, h).
    transitions: TransitionCache,
    /// Buffers reused by every step (not part of the state), so a step allocates nothing
    /// but its outputs.
    scratch: Scratch,
}

/// What a step does to the neighbour outputs of the slots it does not visit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Unvisited {
    /// Zeroed.
    Cleared,
    /// Left as they were.
    Left,
}

/// The per-step buffers of [`Controller::step`].
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// The next sample's neighbour inputs (the previous sample's buffer, recycled).
    neighbours: Vec<NeighbourInputs>,
    courses: Vec<f64>,
    sines: Vec<f64>,
    circular_terms: Vec<CircularTerm>,
}

/// First bytes of a serialized state, and the format version.
const STATE_MAGIC: &[u8; 4] = b"FCst";
const STATE_VERSION: u16 = 3;

impl Controller {
    /// A controller for a vehicle with up to `capacity` neighbours.
    pub fn new(params: Params, capacity: usize) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            capacity,
            previous: None,
            estimates: vec![None; capacity],
            previous_in_use: 0,
            depth: DepthPi::default(),
            transitions: TransitionCache::default(),
            scratch: Scratch::default(),
        })
    }
    /// The parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The number of neighbour slots.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// The Kalman filter's covariance of neighbour `j`'s estimate (order x, y, s, v, in B_k
    /// at the last sample), None while it is not tracked. Meaningful for the Kalman kind
    /// only; the other kinds report the filter's initial covariance.
    pub fn estimate_covariance(&self, j: usize) -> Option<Covariance> {
        self.estimates
            .get(j)
            .copied()
            .flatten()
            .map(|t| t.covariance)
    }
    fn kalman_config(&self) -> KalmanConfig {
        KalmanConfig {
            position_noise: self.params.ekf_position_noise,
            accel_noise: self.params.ekf_accel_noise,
        }
    }
    /// Change parameters between steps (tunable gains). The observer and depth states are
    /// kept.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }
    /// Forget all observer and integrator state, as after construction.
    pub fn reset(&mut self) {
        self.previous = None;
        self.estimates = vec![None; self.capacity];
        self.previous_in_use = 0;
        self.depth = DepthPi::default();
    }

    /// No neighbour slot from this one on was valid at the last step, and none of their
    /// outputs is other than zero: a caller that checks the outputs need look only below it.
    pub fn in_use(&self) -> usize {
        self.previous_in_use
    }

    /// One sample: advance the observers to `t`, compute the commands at `t`.
    /// `inputs.neighbours.len()` must equal `capacity()`; missing entries count as invalid
    /// and extra ones are ignored.
    ///
    /// The first call initialises the observers from the inputs and advances nothing. A call
    /// at a time not after the previous one (a repeated call at the same `t`, or `t` going
    /// back) advances nothing either: the observers keep their state, the depth integral
    /// does not grow, and the inputs given become the sample at `t`. Never panics, whatever
    /// the inputs (non-finite values propagate to the outputs; the FMI layer refuses them).
    ///
    /// Two vehicles a metre apart, one heading along x and its neighbour along y: without the
    /// observer the order estimate is |p_theta| = |e^{i0} + e^{i pi/2}| / 2 = sqrt(2) / 2.
    ///
    /// ```
    /// use controller_fmu::control::{Controller, Inputs, NeighbourInputs, OwnInputs, Params};
    ///
    /// let params = Params { use_observer: false, ..Params::default() };
    /// let mut controller = Controller::new(params.clone(), 1)?;
    /// let inputs = Inputs {
    ///     own: OwnInputs { speed: 1.0, depth: 1.0, ..OwnInputs::default() },
    ///     neighbours: vec![NeighbourInputs {
    ///         x: 1.0,
    ///         course: std::f64::consts::FRAC_PI_2,
    ///         valid: true,
    ///         ..NeighbourInputs::default()
    ///     }],
    /// };
    /// let out = controller.step(0.0, &inputs);
    /// assert!((out.order_estimate - 0.5f64.sqrt()).abs() < 1e-12);
    /// assert!(out.turn_rate_cmd.abs() <= params.turn_rate_limit);
    /// assert_eq!(out.neighbours.len(), 1);
    /// # Ok::<(), controller_fmu::control::ParamError>(())
    /// ```
    pub fn step(&mut self, t: f64, inputs: &Inputs) -> Outputs {
        let mut outputs = Outputs::default();
        self.step_into(t, inputs, &mut outputs);
        outputs
    }

    /// [`Controller::step`] writing into `outputs` (its neighbour list is reused, so a caller
    /// that keeps `outputs` from step to step allocates nothing).
    pub fn step_into(&mut self, t: f64, inputs: &Inputs, outputs: &mut Outputs) {
        let given = &inputs.neighbours[..inputs.neighbours.len().min(self.capacity)];
        let in_use = given.iter().rposition(|n| n.valid).map_or(0, |j| j + 1);
        self.step_into_in_use(t, inputs, in_use, outputs);
    }

    /// [`Controller::step_into`] told that no neighbour slot from `in_use` on is valid in
    /// `inputs` (a caller that knows which slots it has ever set valid saves the search for
    /// the last valid one). The step visits only the slots below `in_use` and below the
    /// previous sample's bound: the other slots are invalid now and were then, so no
    /// observer runs there and their outputs are zero, as the full pass over every slot
    /// gives. Slots from `in_use` on count as invalid whatever their flags say.
    pub fn step_into_in_use(
        &mut self,
        t: f64,
        inputs: &Inputs,
        in_use: usize,
        outputs: &mut Outputs,
    ) {
        self.sample(t, inputs, in_use, outputs, Unvisited::Cleared);
    }

    /// [`Controller::step_into_in_use`] that writes the neighbour outputs of the slots it
    /// visits only: the slots below `in_use` and below the previous sample's bound (the
    /// outputs of all the others are zero, but `outputs` is left holding whatever it held
    /// there). For a caller that reads the outputs of the slots in use only, as the FMU
    /// does: a 1000-slot FMU flying a group of 5 spent most of its step clearing the
    /// outputs of 995 slots that nobody reads.
    pub fn step_into_visited(
        &mut self,
        t: f64,
        inputs: &Inputs,
        in_use: usize,
        outputs: &mut Outputs,
    ) {
        self.sample(t, inputs, in_use, outputs, Unvisited::Left);
    }

    fn sample(
        &mut self,
        t: f64,
        inputs: &Inputs,
        in_use: usize,
        outputs: &mut Outputs,
        unvisited: Unvisited,
    ) {
        let own = inputs.own;
        let given = &inputs.neighbours[..inputs.neighbours.len().min(self.capacity)];
        let in_use = in_use.min(given.len());
        let active = in_use.max(self.previous_in_use);
        // The sample keeps the slots below `active` only: the others are invalid now and
        // were at the previous sample, so nothing reads their positions (the state writes
        // them as invalid zeros). Copying every slot cost a 1000-slot FMU flying a group of
        // 5 more than its observers.
        let mut neighbours = std::mem::take(&mut self.scratch.neighbours);
        neighbours.clear();
        neighbours.extend_from_slice(&given[..in_use]);
        neighbours.extend(
            given[in_use..active.min(given.len())]
                .iter()
                .map(|n| NeighbourInputs { valid: false, ..*n }),
        );
        neighbours.resize(
            active,
            NeighbourInputs {
                valid: false,
                ..NeighbourInputs::default()
            },
        );
        let h = match &self.previous {
            Some(previous) if t > previous.time => t - previous.time,
            _ => 0.0,
        };
        self.advance_observers(&own, &neighbours[..active], h);
        let depth_cmd = self.depth.update(
            &DepthGains {
                setpoint: self.params.depth_setpoint,
                kp: self.params.depth_kp,
                ki: self.params.depth_ki,
                limit: self.params.elevator_limit,
                speed: own.speed,
            },
            own.depth,
            self.previous.as_ref().map(|p| p.own.depth),
            h,
        );
        self.commands(&own, &neighbours[..active], depth_cmd, outputs, unvisited);
        let previous = self.previous.replace(Sample {
            time: t,
            own,
            neighbours,
        });
        self.previous_in_use = in_use;
        if let Some(previous) = previous {
            self.scratch.neighbours = previous.neighbours;
        }
    }

    /// Bring every tracked neighbour's estimate from the previous sample to this one;
    /// start the new and reacquired ones, drop the invalid ones. `neighbours`: the first
    /// slots, every one tracked or valid before or now among them.
    fn advance_observers(&mut self, own: &OwnInputs, neighbours: &[NeighbourInputs], h: f64) {
        let config = ObserverConfig {
            kind: self.params.observer_kind,
            integrator: self.params.observer_integrator,
            k1: self.params.k1,
            k2: self.params.k2,
        };
        let kalman_config = self.kalman_config();
        let frames = self
            .previous
            .as_ref()
            .map(|previous| OwnFrames::new(&previous.own, own));
        for (j, nb) in neighbours.iter().enumerate() {
            let position = [nb.x, nb.y];
            let tracked = &mut self.estimates[j];
            if !nb.valid {
                *tracked = None;
                continue;
            }
            // Advanced in place: a tracked estimate (with its covariance) is not copied.
            match (tracked.as_mut(), &self.previous) {
                (Some(track), Some(previous)) if previous.was_valid(j) => {
                    let (true, Some(frames)) = (h > 0.0, frames) else {
                        continue;
                    };
                    let before = previous.neighbour(j);
                    let ends = StepEnds {
                        own0: &previous.own,
                        own1: own,
                        neighbour0: [before.x, before.y],
                        neighbour1: position,
                        h,
                        frames,
                    };
                    match config.kind {
                        ObserverKind::Ekf => {
                            (track.estimate, track.covariance) = kalman::advance(
                                &kalman_config,
                                track.estimate,
                                &track.covariance,
                                &ends,
                            );
                        }
                        ObserverKind::Thesis | ObserverKind::OwnTurnFeedForward => {
                            track.estimate = observer::advance(
                                &config,
                                &mut self.transitions,
                                track.estimate,
                                &ends,
                            );
                        }
                    }
                }
                _ => {
                    *tracked = Some(Tracked {
                        estimate: observer::initial_estimate(own, position),
                        covariance: kalman::initial_covariance(&kalman_config, own),
                    });
                }
            }
        }
    }

    /// The laws at this sample from the estimates (or measured courses) and the inputs of the
    /// first slots, `neighbours` (the others are invalid: their outputs are zero).
    fn commands(
        &mut self,
        own: &OwnInputs,
        neighbours: &[NeighbourInputs],
        elevator_cmd: f64,
        outputs: &mut Outputs,
        unvisited: Unvisited,
    ) {
        let p = &self.params;
        let per_neighbour = &mut outputs.neighbours;
        per_neighbour.resize(self.capacity, NeighbourOutputs::default());
        per_neighbour.truncate(self.capacity);
        if unvisited == Unvisited::Cleared {
            per_neighbour[neighbours.len()..].fill(NeighbourOutputs::default());
        }
        let Scratch {
            courses,
            sines,
            circular_terms,
            ..
        } = &mut self.scratch;
        courses.clear();
        sines.clear();
        circular_terms.clear();
        let frame = laws::Turn::of(own.course);
        for (j, nb) in neighbours.iter().enumerate() {
            let Some(est) = self.estimates[j]
                .as_ref()
                .filter(|_| nb.valid)
                .map(|t| t.estimate)
            else {
                per_neighbour[j] = NeighbourOutputs::default();
                continue;
            };
            let (course, sine) = if p.use_observer {
                (
                    laws::estimated_relative_course(est, own.speed, own.turn_rate),
                    laws::estimated_relative_course_sine(est, own.speed, own.turn_rate),
                )
            } else {
                let d = laws::wrap_angle(nb.course - own.course);
                (d, d.sin())
            };
            // observer::relative_position, with the frame of the own course computed once.
            let along = frame.into_frame([nb.x - own.x, nb.y - own.y])[0];
            per_neighbour[j] = NeighbourOutputs {
                rel_course: course,
                est_x: est[0],
                est_y: est[1],
                est_s: est[2],
                est_v: est[3],
            };
            courses.push(course);
            sines.push(sine);
            circular_terms.push(CircularTerm {
                along,
                course_sine: sine,
            });
        }
        let order_estimate = laws::order_parameter(courses);
        let (turn_rate, k_effective) = match p.formation {
            Formation::Parallel => {
                let k = if p.gain_schedule {
                    laws::scheduled_gain(p.schedule_slope, p.schedule_offset, order_estimate)
                } else {
                    p.k
                };
                (laws::parallel_turn_rate(k, sines), k)
            }
            Formation::Circular => (
                laws::circular_turn_rate(p.k, p.omega0, own.speed, circular_terms),
                p.k,
            ),
        };
        let (turn_rate_cmd, steer_cmd) =
            laws::steering(turn_rate, p.turn_rate_limit, p.kp, own.turn_rate);
        outputs.turn_rate_cmd = turn_rate_cmd;
        outputs.steer_cmd = steer_cmd;
        outputs.elevator_cmd = elevator_cmd;
        outputs.thrust_cmd = p.thrust;
        outputs.order_estimate = order_estimate;
        outputs.k_effective = k_effective;
    }

    /// Append the dynamic state (not the parameters) as bytes.
    ///
    /// Format, little-endian, version 3: magic `FCst`, u16 version, u32 capacity,
    /// u8 has-previous, f64 previous time, 6 f64 previous own inputs (x, y, course, speed,
    /// turn_rate, depth), f64 depth integral term and f64 held-off integral term (their
    /// contributions to the elevator command, normalised), then per neighbour u8 valid, 3 f64
    /// (x, y, course), u8 tracked, 4 f64 estimate, 10 f64 covariance (upper triangle by
    /// rows: xx, xy, xs, xv, yy, ys, yv, ss, sv, vv; zeros when not tracked). Fixed length
    /// for a given capacity. (Version 1 had no covariance, version 2 no held-off term.)
    /// A slot invalid at the previous sample is written with zero position and course (the
    /// next step reads neither), so the state does not depend on which slots a step visited.
    pub fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = Writer(out);
        w.bytes(STATE_MAGIC);
        w.u16(STATE_VERSION);
        w.u32(self.capacity as u32);
        w.bool(self.previous.is_some());
        let empty = Sample {
            time: 0.0,
            own: OwnInputs::default(),
            neighbours: Vec::new(),
        };
        let sample = self.previous.as_ref().unwrap_or(&empty);
        w.f64(sample.time);
        let o = &sample.own;
        for v in [o.x, o.y, o.course, o.speed, o.turn_rate, o.depth] {
            w.f64(v);
        }
        w.f64(self.depth.integral);
        w.f64(self.depth.held);
        for (j, est) in self.estimates.iter().enumerate() {
            let nb = Some(sample.neighbour(j))
                .filter(|nb| nb.valid)
                .unwrap_or_default();
            w.bool(nb.valid);
            for v in [nb.x, nb.y, nb.course] {
                w.f64(v);
            }
            w.bool(est.is_some());
            let (estimate, covariance) =
                est.map(|t| (t.estimate, t.covariance)).unwrap_or_default();
            for v in estimate {
                w.f64(v);
            }
            for (i, row) in covariance.iter().enumerate() {
                for &v in &row[i..] {
                    w.f64(v);
                }
            }
        }
    }

    /// Restore the dynamic state written by [`Controller::serialize_state`] of a controller
    /// with the same capacity; returns the number of bytes read (bytes after them are left
    /// to the caller). On error the controller is unchanged.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<usize, StateError> {
        let mut r = Reader::new(bytes);
        let parsed = self.parse_state(&mut r).map_err(StateError)?;
        let (previous, estimates, depth) = parsed;
        self.previous_in_use = previous.as_ref().map_or(0, |p| {
            p.neighbours
                .iter()
                .rposition(|n| n.valid)
                .map_or(0, |j| j + 1)
        });
        self.previous = previous;
        self.estimates = estimates;
        self.depth = depth;
        Ok(r.position)
    }

    #[allow(clippy::type_complexity)]
    fn parse_state(
        &self,
        r: &mut Reader,
    ) -> Result<(Option<Sample>, Vec<Option<Tracked>>, DepthPi), StateFault> {
        if r.take(4, "magic")? != STATE_MAGIC {
            return Err(StateFault::BadMagic);
        }
        let version = r.u16("version")?;
        if version != STATE_VERSION {
            return Err(StateFault::Version(version));
        }
        let capacity = r.u32("capacity")? as usize;
        if capacity != self.capacity {
            return Err(StateFault::Capacity {
                found: capacity,
                capacity: self.capacity,
            });
        }
        let has_previous = r.bool("has_previous")?;
        let time = r.f64("previous time")?;
        let mut own = [0.0; 6];
        for (i, v) in own.iter_mut().enumerate() {
            *v = r.f64(&format!("own input {i}"))?;
        }
        let depth = DepthPi {
            integral: r.f64("depth integral")?,
            held: r.f64("depth held integral")?,
        };
        let mut neighbours = Vec::with_capacity(capacity);
        let mut estimates = Vec::with_capacity(capacity);
        for j in 0..capacity {
            let valid = r.bool(&format!("neighbour {} valid", j + 1))?;
            let x = r.f64(&format!("neighbour {} x", j + 1))?;
            let y = r.f64(&format!("neighbour {} y", j + 1))?;
            let course = r.f64(&format!("neighbour {} course", j + 1))?;
            neighbours.push(NeighbourInputs {
                x,
                y,
                course,
                valid,
            });
            let tracked = r.bool(&format!("neighbour {} tracked", j + 1))?;
            let mut est = [0.0; 4];
            for (i, v) in est.iter_mut().enumerate() {
                *v = r.f64(&format!("neighbour {} estimate {i}", j + 1))?;
            }
            let mut covariance = [[0.0; 4]; 4];
            for (i, k) in (0..4).flat_map(|i| (i..4).map(move |k| (i, k))) {
                let v = r.f64(&format!("neighbour {} covariance {i}{k}", j + 1))?;
                covariance[i][k] = v;
                covariance[k][i] = v;
            }
            if tracked && !(has_previous && valid) {
                return Err(StateFault::TrackedWithoutSample(j + 1));
            }
            if tracked && !kalman::is_positive_definite(&covariance) {
                return Err(StateFault::NotPositiveDefinite(j + 1));
            }
            estimates.push(tracked.then_some(Tracked {
                estimate: est,
                covariance,
            }));
        }
        let previous = has_previous.then(|| Sample {
            time,
            own: OwnInputs {
                x: own[0],
                y: own[1],
                course: own[2],
                speed: own[3],
                turn_rate: own[4],
                depth: own[5],
            },
            neighbours,
        });
        Ok((previous, estimates, depth))
    }
}
