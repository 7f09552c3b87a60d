//! The reference model of the FMU for the call-sequence fuzzer (robust_fuzz.rs): what every
//! fmi2 call must return and what it must change, written from the FMI 2.0 standard's
//! co-simulation state machine (section 4.2.4) and the FMU's documented behaviour
//! (controller_fmu/src/fmi2/mod.rs), independently of the export layer's own tables.
//!
//! The value-reference layout is rebuilt here from the documentation of variables.rs and the
//! names of the README's "The controller FMU", not read from the FMU's variable table (a test checks the two agree). The
//! controller inside is the plain [`Controller`] of the control crate, driven with the inputs
//! and parameters the model has accepted: the fuzzer compares the FMU's outputs with its
//! outputs bit for bit.
#![allow(dead_code)]
mod calls;
mod layout;

pub use calls::{Call, St};
pub use layout::*;

use controller_fmu::control::{Controller, NeighbourInputs, Outputs, OwnInputs, Params};
use std::collections::HashMap;

/// What the model expects of a call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expect {
    /// fmi2OK and no warning or error in the log.
    Ok,
    /// fmi2Warning, a warning line naming the call for each of `Params::warnings` that is
    /// new, and no error (a doubtful parameter combination, FMI 2.0: the call succeeded).
    Warning,
    /// fmi2Error and "<call>: illegal call sequence" in the log.
    Illegal,
    /// fmi2Error and an error line "<call>: ..." in the log, not the illegal-sequence one.
    Refused,
}

/// Everything a future call depends on: what an FMU state holds.
#[derive(Clone, Debug)]
pub struct Snap {
    pub st: St,
    pub start_time: f64,
    pub time: f64,
    pub params: Params,
    pub own: OwnInputs,
    pub nbrs: Vec<NeighbourInputs>,
    pub outputs: Option<Outputs>,
    pub controller: Option<Controller>,
}

impl Snap {
    /// The state after fmi2Instantiate and after fmi2Reset.
    pub fn start() -> Self {
        Snap {
            st: St::Instantiated,
            start_time: 0.0,
            time: 0.0,
            params: Params::default(),
            own: OwnInputs {
                speed: 1.0,
                ..OwnInputs::default()
            },
            nbrs: vec![NeighbourInputs::default(); M],
            outputs: None,
            controller: None,
        }
    }

    pub fn get(&self, v: Var) -> Val {
        let out = self.outputs.as_ref();
        match v {
            Var::Param(p) => param_get(&self.params, p),
            Var::Own(o) => {
                let i = &self.own;
                Val::Real([i.x, i.y, i.course, i.speed, i.turn_rate, i.depth][o])
            }
            Var::NbrIn(j, 3) => Val::Boolean(self.nbrs[j].valid),
            Var::NbrIn(j, f) => {
                let n = &self.nbrs[j];
                Val::Real([n.x, n.y, n.course][f])
            }
            // Before the first step: zeros, and the thrust parameter (documented).
            Var::Out(o) => Val::Real(match out {
                None if o == 3 => self.params.thrust,
                None => 0.0,
                Some(out) => flatten(out)[o],
            }),
            Var::NbrOut(j, f) => Val::Real(out.map_or(0.0, |out| flatten(out)[6 + 5 * j + f - 4])),
        }
    }

    /// Store one value the way fmi2Set* must: Err when the call has to be refused.
    fn set(&mut self, vr: u32, value: Val) -> Result<bool, ()> {
        let v = var(vr).ok_or(())?;
        if ty(v) != value.ty() {
            return Err(());
        }
        if let Val::Real(x) = value {
            if !x.is_finite() {
                return Err(());
            }
        }
        match (v, value) {
            (Var::Out(_) | Var::NbrOut(..), _) => return Err(()),
            (Var::Param(p), _) if fixed(p) && self.st == St::Step => return Err(()),
            (Var::Param(p), value) => {
                param_set(&mut self.params, p, value)?;
                return Ok(true);
            }
            (Var::Own(o), Val::Real(x)) => {
                let i = &mut self.own;
                *[
                    &mut i.x,
                    &mut i.y,
                    &mut i.course,
                    &mut i.speed,
                    &mut i.turn_rate,
                    &mut i.depth,
                ][o] = x
            }
            (Var::NbrIn(j, 3), Val::Boolean(b)) => self.nbrs[j].valid = b,
            (Var::NbrIn(j, f), Val::Real(x)) => {
                let n = &mut self.nbrs[j];
                *[&mut n.x, &mut n.y, &mut n.course][f] = x
            }
            _ => unreachable!("types checked above"),
        }
        Ok(false)
    }
}

/// One instance as the model sees it.
pub struct Model {
    pub s: Snap,
    /// The FMU states handed out and not freed, by address, in the order they were made.
    pub states: Vec<(usize, Snap)>,
    pub debug_logging: bool,
    pub events: bool,
}

impl Model {
    pub fn new(logging_on: bool) -> Self {
        Model {
            s: Snap::start(),
            states: Vec::new(),
            debug_logging: logging_on,
            events: true,
        }
    }

    /// Whether `call` is legal now; the Expect for an illegal one.
    pub fn gate(&self, call: Call) -> Result<(), Expect> {
        if call.legal(self.s.st) {
            Ok(())
        } else {
            Err(Expect::Illegal)
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Expect {
        const KNOWN: [&str; 3] = ["logEvents", "logStatusWarning", "logStatusError"];
        if categories.iter().any(|c| !KNOWN.contains(c)) {
            return Expect::Refused;
        }
        self.debug_logging = on;
        self.events = categories.is_empty() || categories.contains(&"logEvents");
        Expect::Ok
    }

    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Expect {
        if let Err(e) = self.gate(Call::SetupExperiment) {
            return e;
        }
        let stop_ok = stop.is_none_or(|stop| !stop.is_nan() && stop >= start);
        if !start.is_finite() || !stop_ok {
            return Expect::Refused;
        }
        self.s.start_time = start;
        self.s.time = start;
        Expect::Ok
    }

    /// fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset.
    pub fn transition(&mut self, call: Call) -> Expect {
        if let Err(e) = self.gate(call) {
            return e;
        }
        match call {
            Call::EnterInit => self.s.st = St::Init,
            Call::ExitInit => {
                let c = Controller::new(self.s.params.clone(), M)
                    .expect("the model only ever accepts valid parameters");
                self.s.controller = Some(c);
                self.s.time = self.s.start_time;
                self.s.st = St::Step;
                if !self.s.params.warnings().is_empty() {
                    return Expect::Warning;
                }
            }
            Call::Terminate => self.s.st = St::Terminated,
            Call::Reset => self.s = Snap::start(),
            _ => unreachable!("not a transition: {call:?}"),
        }
        Expect::Ok
    }

    /// fmi2Set*: all or nothing.
    pub fn set(&mut self, call: Call, items: &[(u32, Val)]) -> Expect {
        if let Err(e) = self.gate(call) {
            return e;
        }
        let mut candidate = self.s.clone();
        let mut params_touched = false;
        for &(vr, value) in items {
            match candidate.set(vr, value) {
                Ok(touched) => params_touched |= touched,
                Err(()) => return Expect::Refused,
            }
        }
        if params_touched && candidate.params.validate().is_err() {
            return Expect::Refused;
        }
        self.s = candidate;
        Expect::Ok
    }

    /// fmi2Get*: the values, or the refusal.
    pub fn get(&self, call: Call, vrs: &[u32], want: Ty) -> Result<Vec<Val>, Expect> {
        self.gate(call)?;
        vrs.iter()
            .map(|&vr| match var(vr) {
                Some(v) if ty(v) == want => Ok(self.s.get(v)),
                _ => Err(Expect::Refused),
            })
            .collect()
    }

    /// fmi2DoStep. The FMU's documented rules: h > 0 and finite, t the previous
    /// communication point within a relative 1e-9, and t + h finite; a step whose outputs
    /// are not all finite puts the instance in the error state.
    pub fn do_step(&mut self, t: f64, h: f64) -> Expect {
        if let Err(e) = self.gate(Call::DoStep) {
            return e;
        }
        let s = &mut self.s;
        let tolerance = 1e-9 * s.time.abs().max(1.0);
        let acceptable = h > 0.0
            && h.is_finite()
            && t.is_finite()
            && (t - s.time).abs() <= tolerance
            && (t + h).is_finite();
        if !acceptable {
            return Expect::Refused;
        }
        let controller = s
            .controller
            .as_mut()
            .expect("stepComplete has a controller");
        // A tunable change reaches the controller now; a warning it brings is reported.
        let mut new_warning = false;
        if controller.params() != &s.params {
            let before = controller.params().warnings();
            new_warning = s.params.warnings().iter().any(|w| !before.contains(w));
            controller
                .set_params(s.params.clone())
                .expect("valid params");
        }
        let inputs = controller_fmu::control::Inputs {
            own: s.own,
            neighbours: s.nbrs.clone(),
        };
        let outputs = controller.step(t, &inputs);
        if flatten(&outputs).iter().any(|x| !x.is_finite()) {
            // The FMU drops the diverged observer state (it is never stepped again).
            controller.reset();
            s.st = St::Error;
            return Expect::Refused;
        }
        s.outputs = Some(outputs);
        s.time = t + h;
        if new_warning {
            Expect::Warning
        } else {
            Expect::Ok
        }
    }

    pub fn live(&self, address: usize) -> Option<&Snap> {
        self.states
            .iter()
            .find(|(a, _)| *a == address)
            .map(|(_, s)| s)
    }

    /// Record the FMU state at `address` (new, or overwritten in place) holding `snap`.
    pub fn store(&mut self, address: usize, snap: Snap) {
        match self.states.iter_mut().find(|(a, _)| *a == address) {
            Some(entry) => entry.1 = snap,
            None => self.states.push((address, snap)),
        }
    }

    pub fn free(&mut self, address: usize) {
        self.states.retain(|(a, _)| *a != address);
    }
}

/// Serialized FMU states seen so far, with what they hold.
pub type BlobPool = Vec<(Vec<u8>, Snap)>;

/// Counts printed at the end of a fuzz run.
#[derive(Default, Debug)]
pub struct Stats {
    pub sequences: u64,
    pub calls: u64,
    pub ok: u64,
    pub warnings: u64,
    pub illegal: u64,
    pub refused: u64,
    pub steps_ok: u64,
    pub steps_diverged: u64,
    /// Sequences in which an instance reached the error state.
    pub reached_error: u64,
    pub outputs_compared: u64,
    pub states_restored: u64,
    pub per_call: HashMap<&'static str, u64>,
}
