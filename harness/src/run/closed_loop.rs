//! The scheduler: one integer tick counter at the physics rate; every other rate is a whole
//! number of ticks, and the time of tick i is i / physics_hz (never a running sum).
//!
//! Order inside tick i (time t = i / physics_hz):
//! 1. **measure**: on a motion-capture tick, the plant's sensor measures every vehicle;
//!    controllers always see the latest measurement;
//! 2. **controllers**: on a control tick, vehicle k's inputs are its own measured x, y,
//!    course, speed, turn rate and depth, and for its neighbour slots j = 1..M the other
//!    controlled vehicles' measured x, y, course and valid flag in index order, then the
//!    virtual vehicles' exact states, then empty slots (valid = false). Every controller is
//!    stepped from t over the control period h (FMI: set inputs, `fmi2DoStep(t, h)`, get
//!    outputs), so its commands are computed from the samples at t;
//! 3. **actuators**: the commands computed `latency` control periods ago (neutral ones
//!    before that: zero turn rate and elevator, the vehicle's `thrust` parameter) are handed
//!    to the plant and held; on an autopilot tick the onboard yaw-rate loops update their
//!    rudders from the held turn-rate commands and the gyros;
//! 4. **log**: on a log tick (and on a tick of the neighbour log, [`Schedule::neighbour_log_hz`]),
//!    a [`Sample`] of the true states, measurements, commands in force (the ones the vehicle
//!    acts on: [`VehicleExtras::acting`](super::backend::VehicleExtras::acting)), actuators, estimates and true relative quantities
//!    (for the vehicles [`Schedule::neighbour_rows`] names, all of them on a neighbour-log tick);
//! 5. **plant**: one physics step over [t, t + 1/physics_hz).
//!
//! The last tick (t = duration) measures and logs but neither steps the controllers nor the
//! plant. With zero latency the plant flies over [t, t + h) the command computed from the
//! samples at t: zero-delay sampled-data control, the default (`sequential`) coupling.
//!
//! Jacobi coupling (`[coupling] mode = "jacobi"`) is this loop with one more period of
//! delay: a fixed-step Jacobi master steps the controllers and the plant from t in parallel
//! on the values exchanged at t and transfers outputs only after every one returned, so the
//! plant's step over [t, t + h) uses the controller outputs of the step before (before the
//! first step: the outputs after initialisation, which are the neutral commands), and the
//! command computed from the samples at t is flown over [t + h, t + 2h). That is exactly
//! `latency = 1` of the sequential loop, so [`Schedule::latency`] carries both.

use std::collections::VecDeque;

use controller_fmu::control::{Inputs, NeighbourInputs, Outputs, OwnInputs};

use super::backend::{ControlCommand, ControllerBank, Plant, StepError};
use super::record::{Commands, Measurement, NeighbourRow, Relative, Sample, TrueState, VehicleRow};
use crate::metrics::relative_truth_with;
use crate::scenario::{Rates, VirtualSpec};

/// A failure that stopped the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopError {
    /// Simulated time of the failure, s.
    pub time: f64,
    /// What failed: the plant's, bank's or logger's message.
    pub message: String,
}

/// The schedule of one run.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// The scenario's rates (physics, autopilot, control, mocap, log), Hz.
    pub rates: Rates,
    /// Ticks in the run: the last tick is at t = duration.
    pub total_ticks: u64,
    /// Command delay in whole control periods: the scenario's `latency`, plus one under
    /// Jacobi coupling.
    pub latency: u32,
    /// Per vehicle, the command in force until the first delayed one arrives.
    pub neutral: Vec<ControlCommand>,
    /// The scenario's `[[virtual]]` vehicles, moved by their scripts at every tick.
    pub virtual_vehicles: Vec<VirtualSpec>,
    /// The rate of the per-neighbour log (`neighbours.csv`), Hz; `None`: not written. Its
    /// ticks are sampled too ([`Sample::neighbour_log`]), besides the log rate's.
    pub neighbour_log_hz: Option<u32>,
    /// Per controlled vehicle, whether every logged sample carries its neighbour rows (the
    /// metrics' estimate errors need them where the vehicle observes); missing: yes. On a
    /// tick of the neighbour log every vehicle's are there. Leaving them out where nothing
    /// reads them saves O(N^2) work per log tick.
    pub neighbour_rows: Vec<bool>,
}

/// Fly the loop to the end or to the first failure. `on_sample` receives every logged
/// sample (an error there stops the run too); `progress` is called with the tick count now
/// and then.
pub fn fly(
    plant: &mut dyn Plant,
    controllers: &mut dyn ControllerBank,
    schedule: &Schedule,
    on_sample: &mut dyn FnMut(&Sample) -> Result<(), StepError>,
    progress: &mut dyn FnMut(u64),
) -> Result<(), LoopError> {
    let rates = schedule.rates;
    let n = plant.vehicles();
    let slots = n - 1 + schedule.virtual_vehicles.len();
    if controllers.capacity() < slots {
        return Err(LoopError {
            time: 0.0,
            message: format!(
                "the controllers have {} neighbour slots but every vehicle has {slots} neighbours \
                 ({n} controlled, {} virtual); repack the FMU with `--max-vehicles {}`",
                controllers.capacity(),
                schedule.virtual_vehicles.len(),
                slots + 1
            ),
        });
    }
    let mocap_every = rates.ticks(rates.mocap_hz);
    let control_every = rates.ticks(rates.control_hz);
    let autopilot_every = rates.ticks(rates.autopilot_hz);
    let log_every = rates.ticks(rates.log_hz);
    let neighbour_every = schedule.neighbour_log_hz.map(|hz| rates.ticks(hz));
    let h = rates.time(control_every);

    let mut measured: Vec<Measurement> = Vec::new();
    let mut latest: Vec<Outputs> = vec![Outputs::default(); n];
    // Filled in place every control period (no allocation per period).
    let mut inputs: Vec<Inputs> = Vec::new();
    let mut queue: VecDeque<Vec<ControlCommand>> = VecDeque::new();
    let mut spare: Vec<Vec<ControlCommand>> = Vec::new();
    let mut in_force: Vec<ControlCommand> = schedule.neutral.clone();
    in_force.resize(n, ControlCommand::default());

    for tick in 0..=schedule.total_ticks {
        let t = rates.time(tick);
        let fail = |error: StepError| LoopError {
            time: t,
            message: error.to_string(),
        };
        if crate::interrupt::requested() {
            // SIGINT or SIGTERM: stop here; every sample before t is already logged.
            return Err(fail(crate::interrupt::message(t).into()));
        }
        let last = tick == schedule.total_ticks;
        if tick % mocap_every == 0 {
            measured = plant.measure(t);
        }
        let virtual_states: Vec<TrueState> = schedule
            .virtual_vehicles
            .iter()
            .map(|v| virtual_truth(v, t))
            .collect();
        if tick % control_every == 0 && !last {
            inputs.resize_with(n, Inputs::default);
            for (k, input) in inputs.iter_mut().enumerate() {
                controller_inputs(input, k, &measured, &virtual_states, controllers.capacity());
            }
            controllers.step(t, h, &inputs, &mut latest).map_err(fail)?;
            let mut commands = spare.pop().unwrap_or_default();
            commands.clear();
            commands.extend(latest.iter().map(ControlCommand::from_outputs));
            queue.push_back(commands);
            if queue.len() > schedule.latency as usize {
                #[expect(clippy::expect_used, reason = "longer than the latency: not empty")]
                let arrived = queue.pop_front().expect("queue is not empty");
                spare.push(std::mem::replace(&mut in_force, arrived));
            }
            for (k, cmd) in in_force.iter().enumerate() {
                plant.command(k, cmd);
            }
        }
        if tick % autopilot_every == 0 && !last {
            plant.autopilot();
        }
        let log = tick % log_every == 0;
        let neighbour_log = neighbour_every.is_some_and(|every| tick % every == 0);
        if log || neighbour_log {
            let mut sample = make_sample(
                tick,
                t,
                plant,
                &measured,
                &inputs,
                &latest,
                &in_force,
                &virtual_states,
                &|k| neighbour_log || schedule.neighbour_rows.get(k).copied().unwrap_or(true),
            );
            sample.log = log;
            sample.neighbour_log = neighbour_log;
            on_sample(&sample).map_err(fail)?;
        }
        if last {
            break;
        }
        plant.step().map_err(fail)?;
        if tick % 256 == 0 {
            progress(tick);
        }
    }
    progress(schedule.total_ticks);
    Ok(())
}

fn virtual_truth(v: &VirtualSpec, t: f64) -> TrueState {
    let s = v.state_at(t);
    TrueState {
        x: s.x,
        y: s.y,
        depth: 0.0,
        roll: 0.0,
        pitch: 0.0,
        yaw: s.course,
        course: s.course,
        speed: s.speed,
        turn_rate: s.turn_rate,
    }
}

/// Vehicle k's controller inputs from the measurements (order documented on the module),
/// written into `inputs` (its neighbour list is reused).
fn controller_inputs(
    inputs: &mut Inputs,
    k: usize,
    measured: &[Measurement],
    virtual_states: &[TrueState],
    capacity: usize,
) {
    let own = &measured[k];
    inputs.own = OwnInputs {
        x: own.x,
        y: own.y,
        course: own.course,
        speed: own.speed,
        turn_rate: own.turn_rate,
        depth: own.depth,
    };
    let neighbours = &mut inputs.neighbours;
    neighbours.clear();
    neighbours.extend(
        measured
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, m)| NeighbourInputs {
                x: m.x,
                y: m.y,
                course: m.course,
                valid: m.valid,
            })
            .chain(virtual_states.iter().map(|v| NeighbourInputs {
                x: v.x,
                y: v.y,
                course: v.course,
                valid: true,
            })),
    );
    neighbours.resize(capacity, NeighbourInputs::default());
}

/// The rows index of vehicle k's neighbour slot j (the inverse of [`controller_inputs`]).
fn neighbour_index(k: usize, slot: usize) -> usize {
    if slot < k {
        slot
    } else {
        slot + 1
    }
}

#[allow(clippy::too_many_arguments)]
fn make_sample(
    tick: u64,
    t: f64,
    plant: &dyn Plant,
    measured: &[Measurement],
    inputs: &[Inputs],
    latest: &[Outputs],
    in_force: &[ControlCommand],
    virtual_states: &[TrueState],
    with_neighbours: &dyn Fn(usize) -> bool,
) -> Sample {
    let n = plant.vehicles();
    let truths: Vec<TrueState> = (0..n)
        .map(|k| plant.truth(k))
        .chain(virtual_states.iter().copied())
        .collect();
    let slots = truths.len() - 1;
    let mut rows = Vec::with_capacity(truths.len());
    for k in 0..n {
        let out = &latest[k];
        let slots = if with_neighbours(k) { slots } else { 0 };
        let frame = truths[k].course.sin_cos();
        let neighbours = (0..slots)
            .map(|j| {
                let index = neighbour_index(k, j);
                let valid = inputs
                    .get(k)
                    .and_then(|i| i.neighbours.get(j))
                    .is_some_and(|nb| nb.valid);
                let estimate = out.neighbours.get(j).filter(|_| valid).map(|e| Relative {
                    x: e.est_x,
                    y: e.est_y,
                    s: e.est_s,
                    v: e.est_v,
                    rel_course: e.rel_course,
                });
                NeighbourRow {
                    vehicle: index,
                    estimate,
                    truth: relative_truth_with(&truths[k], frame, &truths[index]),
                }
            })
            .collect();
        let extras = plant.vehicle_extras(k);
        let cmd = extras.acting.unwrap_or(in_force[k]);
        rows.push(VehicleRow {
            is_virtual: false,
            truth: truths[k],
            measured: measured.get(k).copied(),
            commands: Some(Commands {
                turn_rate_cmd: cmd.turn_rate_cmd,
                steer_cmd: cmd.steer_cmd,
                elevator_cmd: cmd.elevator_cmd,
                thrust_cmd: cmd.thrust_cmd,
                order_estimate: out.order_estimate,
                k_effective: out.k_effective,
            }),
            actuators: extras.actuators,
            neighbours,
        });
    }
    for v in virtual_states {
        rows.push(VehicleRow {
            is_virtual: true,
            truth: *v,
            ..VehicleRow::default()
        });
    }
    Sample {
        tick,
        time: t,
        rows,
        log: true,
        neighbour_log: false,
    }
}
