//! One FMU instance: the state machine's current state, the times, the model, the FMU states
//! it handed out. Safe Rust: the exports turn C arguments into slices and call these
//! methods; every refusal is an `Err` with a message naming the variable or argument, which
//! the export logs with the call's name.
use crate::error::Error;
use crate::logger::Logger;
use crate::machine::MachineState;
use crate::model::{Failure, Model, SetBatch, Status, Value, VarType};
use crate::variables::{Causality, Variability, Variable, VariableTable};
use fmi::{fmi2Status, fmi2StatusKind};
use std::collections::HashSet;
use std::ffi::c_char;

/// What a call returns when it does not fail: fmi2OK or fmi2Warning (or, for a failure the
/// instance survives in a new state, the failure's status).
pub type CallResult<T = fmi2Status> = Result<T, Failure>;

/// Relative tolerance of the check that fmi2DoStep's `currentCommunicationPoint` is the end
/// of the previous step: absorbs the rounding between `t + h` and a master's
/// `start + (n + 1) * interval`, refuses a skipped or repeated step.
const TIME_TOLERANCE: f64 = 1e-9;

/// The FMI status of a model's success.
pub fn status(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status::OK,
        Status::Warning => fmi2Status::Warning,
    }
}

/// The FMI version an instance was made by: its messages name that version's types and
/// calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl Version {
    /// The type's name in this version (`Real` or `Float64`).
    pub fn type_name(self, ty: VarType) -> &'static str {
        match self {
            Self::Fmi2 => ty.fmi2_name(),
            Self::Fmi3 => ty.fmi3_name(),
        }
    }

    /// The prefix of this version's functions (`fmi2`, `fmi3`).
    pub fn prefix(self) -> &'static str {
        match self {
            Self::Fmi2 => "fmi2",
            Self::Fmi3 => "fmi3",
        }
    }
}

/// What a get or set needs of one variable, in a dense array indexed by value reference
/// minus the first one (built once per instance from the table).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Access<S> {
    slot: S,
    ty: VarType,
    causality: Causality,
    /// A fixed parameter: settable only before initialization ends.
    fixed: bool,
    /// The index of a Float64 value in the model's cells ([`Model::real_cell`]), or
    /// [`NO_CELL`].
    cell: u32,
    /// An Int32 or Boolean input that takes any value ([`Model::accepts_any`]).
    unchecked: bool,
}

/// [`Access::cell`] of a variable the model's `get` and `set` handle.
const NO_CELL: u32 = u32::MAX;

impl<S: Copy> Access<S> {
    fn of<M: Model<Slot = S>>(v: &Variable<S>, model: &M) -> Self {
        let cells = model.real_cells().len();
        let cell = (v.ty() == VarType::Float64)
            .then(|| model.real_cell(v.slot))
            .flatten()
            .filter(|&i| (i as usize) < cells && i != NO_CELL);
        Self {
            slot: v.slot,
            ty: v.ty(),
            causality: v.causality(),
            fixed: v.variability() == Variability::Fixed,
            cell: cell.unwrap_or(NO_CELL),
            unchecked: matches!(v.ty(), VarType::Int32 | VarType::Boolean)
                && v.causality() == Causality::Input
                && model.accepts_any(v.slot),
        }
    }
}

/// One FMU instance of model `M`, either version's: what every exported call works on.
pub struct Instance<M: Model> {
    pub(crate) version: Version,
    pub(crate) log: Logger,
    pub(crate) config: M::Config,
    pub(crate) table: VariableTable<M::Slot>,
    /// The table's value reference of `access[0]`.
    first_vr: u32,
    /// Every variable of the table, by value reference minus `first_vr`.
    access: Box<[Access<M::Slot>]>,
    /// By value reference minus `first_vr`: the cell of a Float64 variable that has one,
    /// else [`NO_CELL`] (the get fast path).
    read_cells: Box<[u32]>,
    /// The same for the Float64 inputs only (the set fast path: an input takes any finite
    /// value in any state that allows a set).
    input_cells: Box<[u32]>,
    pub(crate) state: MachineState,
    /// fmi2SetupExperiment's start time (0 until it is called).
    pub(crate) start_time: f64,
    /// The current communication point: the start time, then the end of the last step.
    pub(crate) time: f64,
    /// Set by a step discarded for good: the fmi2Terminated status.
    pub(crate) terminated: bool,
    pub(crate) model: M,
    /// Addresses of the FMU states handed out and not yet freed.
    pub(crate) snapshots: HashSet<usize>,
}

impl<M: Model> Instance<M> {
    /// A new instance in state instantiated, its model at the start values.
    pub fn new(
        version: Version,
        log: Logger,
        config: M::Config,
        table: VariableTable<M::Slot>,
    ) -> Self {
        let model = M::new(&config, &table);
        let first_vr = table.vr_range().0;
        let access = table
            .variables()
            .iter()
            .map(|v| Access::of(v, &model))
            .collect::<Box<[Access<M::Slot>]>>();
        let read_cells = access.iter().map(|a| a.cell).collect();
        let input_cells = access
            .iter()
            .map(|a| match a.causality {
                Causality::Input => a.cell,
                _ => NO_CELL,
            })
            .collect();
        Self {
            version,
            log,
            config,
            table,
            first_vr,
            access,
            read_cells,
            input_cells,
            state: MachineState::Instantiated,
            start_time: 0.0,
            time: 0.0,
            terminated: false,
            model,
            snapshots: HashSet::new(),
        }
    }

    /// The state machine's current state.
    pub fn state(&self) -> MachineState {
        self.state
    }

    /// The variable table.
    pub fn table(&self) -> &VariableTable<M::Slot> {
        &self.table
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    fn variable(&self, vr: u32) -> Result<&Variable<M::Slot>, Error> {
        self.table.get(vr).ok_or_else(|| {
            let (lo, hi) = self.table.vr_range();
            Error::UnknownReference { vr, lo, hi }
        })
    }

    #[inline]
    fn typed_variable(&self, vr: u32, ty: VarType) -> Result<&Variable<M::Slot>, Error> {
        match self.table.get(vr) {
            Some(v) if v.ty() == ty => Ok(v),
            _ => Err(self.type_refusal(vr, ty)),
        }
    }

    /// Why `vr` is not a variable of type `ty`: unknown, or of another type.
    #[cold]
    #[inline(never)]
    fn type_refusal(&self, vr: u32, ty: VarType) -> Error {
        let v = match self.variable(vr) {
            Ok(v) => v,
            Err(e) => return e,
        };
        Error::WrongType {
            none: !self.table.variables().iter().any(|v| v.ty() == ty),
            vr,
            name: v.name.clone(),
            is: self.version.type_name(v.ty()),
            not: self.version.type_name(ty),
            prefix: self.version.prefix(),
        }
    }

    /// fmi2SetupExperiment (FMI 3.0: the times of fmi3EnterInitializationMode).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not a finite number").into());
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("stopTime = {stop} is before startTime = {start}").into());
            }
        }
        self.start_time = start;
        self.time = start;
        if self.log.events_enabled() {
            self.log.event(&format!(
                "{}: start time {start}",
                match self.version {
                    Version::Fmi2 => "fmi2SetupExperiment",
                    Version::Fmi3 => "fmi3EnterInitializationMode",
                }
            ));
        }
        Ok(fmi2Status::OK)
    }

    /// Enter initialization mode: the model's own preparation, then the state.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        let s = self
            .model
            .enter_initialization(self.start_time, &self.log)?;
        self.state = MachineState::InitializationMode;
        Ok(status(s))
    }

    /// Leave initialization mode: the model's own check, then stepComplete at the start time.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let s = self.model.exit_initialization(self.start_time, &self.log)?;
        self.state = MachineState::StepComplete;
        self.time = self.start_time;
        Ok(status(s))
    }

    /// Terminate: no more steps.
    pub fn terminate(&mut self) -> CallResult {
        self.state = MachineState::Terminated;
        Ok(fmi2Status::OK)
    }

    /// Back to the state after fmi2Instantiate: start values.
    pub fn reset(&mut self) -> CallResult {
        self.model = M::new(&self.config, &self.table);
        self.start_time = 0.0;
        self.time = 0.0;
        self.terminated = false;
        self.state = MachineState::Instantiated;
        self.log.event(&format!(
            "{}Reset: back to the start values",
            self.version.prefix()
        ));
        Ok(fmi2Status::OK)
    }

    /// The entry of `vr` if it is a variable of type `ty`: one index into the dense table.
    #[inline(always)]
    fn access(&self, vr: u32, ty: VarType) -> Option<&Access<M::Slot>> {
        self.access
            .get(vr.wrapping_sub(self.first_vr) as usize)
            .filter(|a| a.ty == ty)
    }

    /// Write the values of `vrs`, all of type `ty`, to `out` (checked in full first).
    /// `time_vr`: the value reference that reads the current communication point (FMI 3.0's
    /// independent variable `time`, a Float64, outside the table), if any. Allocates nothing.
    #[inline]
    pub fn get_values<T>(
        &self,
        vrs: &[u32],
        out: &mut [T],
        ty: VarType,
        time_vr: Option<u32>,
        convert: impl Fn(Value) -> T,
    ) -> CallResult {
        if ty == VarType::Float64 && self.get_cells(vrs, out, &convert) {
            return Ok(fmi2Status::OK);
        }
        let time_vr = time_vr.filter(|_| ty == VarType::Float64);
        for &vr in vrs {
            if self.access(vr, ty).is_none() && Some(vr) != time_vr {
                return Err(self.type_refusal(vr, ty).into());
            }
        }
        let cells = self.model.real_cells();
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = match self.access(vr, ty) {
                Some(a) if a.cell != NO_CELL => convert(Value::Float64(cells[a.cell as usize])),
                Some(a) => convert(self.model.get(a.slot)),
                None => convert(Value::Float64(self.time)),
            };
        }
        Ok(fmi2Status::OK)
    }

    /// The fast path of a Float64 get: when every one of `vrs` has a cell, their values
    /// written to `out`, true; else nothing written, false (the general path answers).
    #[inline]
    fn get_cells<T>(&self, vrs: &[u32], out: &mut [T], convert: &impl Fn(Value) -> T) -> bool {
        let first = self.first_vr;
        let map = &self.read_cells[..];
        for &vr in vrs {
            let i = vr.wrapping_sub(first) as usize;
            if i >= map.len() || map[i] == NO_CELL {
                return false;
            }
        }
        // Every cell index is within the cells (checked when the map was made).
        let cells = self.model.real_cells();
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let c = map[vr.wrapping_sub(first) as usize] as usize;
            *slot = convert(Value::Float64(cells[c]));
        }
        true
    }

    /// The fast path of a Float64 set: when every one of `vrs` is an input with a cell and
    /// every value finite, the values written and true; else nothing written, false (the
    /// general path answers, or refuses with the reason).
    #[inline]
    fn set_cells(&mut self, vrs: &[u32], value: &impl Fn(usize) -> Value) -> bool {
        let first = self.first_vr;
        let map = &self.input_cells[..];
        for (i, &vr) in vrs.iter().enumerate() {
            let k = vr.wrapping_sub(first) as usize;
            if k >= map.len() || map[k] == NO_CELL || !value(i).as_f64().is_finite() {
                return false;
            }
        }
        let cells = self.model.real_cells_mut();
        for (i, &vr) in vrs.iter().enumerate() {
            let c = map[vr.wrapping_sub(first) as usize] as usize;
            cells[c] = value(i).as_f64();
        }
        true
    }

    /// The fast path of an Int32 or Boolean set: when every one of `vrs` is an input of type
    /// `ty` that takes any value ([`Model::accepts_any`]), the values set and true; else
    /// nothing set, false (the general path answers, or refuses with the reason).
    #[inline]
    fn set_unchecked(&mut self, vrs: &[u32], ty: VarType, value: &impl Fn(usize) -> Value) -> bool {
        let first = self.first_vr;
        for &vr in vrs {
            match self.access.get(vr.wrapping_sub(first) as usize) {
                Some(a) if a.unchecked && a.ty == ty => {}
                _ => return false,
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let slot = self.access[vr.wrapping_sub(first) as usize].slot;
            self.model.set(slot, value(i));
        }
        true
    }

    /// The texts of the String variables `vrs`, as pointers into the model (valid until the
    /// model next changes, as the standard allows). Checked in full first; allocates nothing.
    pub fn get_strings(&self, vrs: &[u32], out: &mut [*const c_char]) -> CallResult {
        for &vr in vrs {
            self.typed_variable(vr, VarType::String)?;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            if let Some(v) = self.table.get(vr) {
                *slot = self.model.get_string(v.slot).as_ptr();
            }
        }
        Ok(fmi2Status::OK)
    }

    /// Set `text(i)` to the String variable `vrs[i]`, all or nothing: every value is checked
    /// (known reference, type, settable now, readable text, accepted by the model) before any
    /// is written.
    pub fn set_strings<'t>(
        &mut self,
        vrs: &[u32],
        text: &dyn Fn(usize) -> Result<&'t str, Error>,
    ) -> CallResult {
        for (i, &vr) in vrs.iter().enumerate() {
            let v = self.typed_variable(vr, VarType::String)?;
            self.check_settable(v)?;
            let value = text(i)?;
            self.model
                .check_string(v.slot, value)
                .map_err(|e| Error::Refused {
                    name: v.name.clone(),
                    reason: e.to_string(),
                })?;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            if let (Some(v), Ok(value)) = (self.table.get(vr), text(i)) {
                self.model.set_string(v.slot, value);
            }
        }
        self.model
            .values_set(self.state == MachineState::InitializationMode);
        Ok(fmi2Status::OK)
    }

    /// Whether the variable may be set in the current state (FMI 2.0, 4.2.4): inputs and
    /// parameters before the first step; afterwards inputs and tunable parameters; outputs
    /// never.
    fn check_settable(&self, v: &Variable<M::Slot>) -> Result<(), Error> {
        match v.causality() {
            Causality::Output => Err(Error::OutputSet(v.name.clone())),
            Causality::Input => Ok(()),
            Causality::Parameter => {
                if !self.fixed_settable() && v.variability() == Variability::Fixed {
                    Err(Error::FixedParameter(v.name.clone()))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Whether fixed parameters may be set now (before initialization ends).
    #[inline(always)]
    fn fixed_settable(&self) -> bool {
        matches!(
            self.state,
            MachineState::Instantiated | MachineState::InitializationMode
        )
    }

    /// Set `value(i)` to variable `vrs[i]`, all or nothing: every value is checked (known
    /// reference, type, settable now, finite, accepted by the model) in one pass before any
    /// is written. `time_vr`: FMI 3.0's independent variable, which is refused first.
    #[inline]
    pub fn set_values(
        &mut self,
        vrs: &[u32],
        ty: VarType,
        time_vr: Option<u32>,
        value: impl Fn(usize) -> Value,
    ) -> CallResult {
        let fast = match ty {
            VarType::Float64 => self.set_cells(vrs, &value),
            VarType::Int32 | VarType::Boolean => self.set_unchecked(vrs, ty, &value),
            VarType::String => false,
        };
        if fast {
            self.model
                .values_set(self.state == MachineState::InitializationMode);
            return Ok(fmi2Status::OK);
        }
        let fixed_settable = self.fixed_settable();
        let mut parameters = false;
        for (i, &vr) in vrs.iter().enumerate() {
            let Some(a) = self.access(vr, ty) else {
                return Err(self.set_refusal(vrs, i, ty, time_vr, &value));
            };
            match a.causality {
                Causality::Input => {}
                Causality::Output => return Err(self.set_refusal(vrs, i, ty, time_vr, &value)),
                Causality::Parameter => {
                    if a.fixed && !fixed_settable {
                        return Err(self.set_refusal(vrs, i, ty, time_vr, &value));
                    }
                    parameters = true;
                }
            }
            let x = value(i);
            let finite = match x {
                Value::Float64(x) => x.is_finite(),
                _ => true,
            };
            if !finite || (a.cell == NO_CELL && self.model.check(a.slot, x).is_err()) {
                return Err(self.set_refusal(vrs, i, ty, time_vr, &value));
            }
        }
        if parameters {
            let batch = SetBatch {
                table: &self.table,
                vrs,
                values: &value,
            };
            self.model
                .check_parameters(&batch)
                .map_err(|e| Failure::Refused(e.to_string()))?;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            if let Some(&Access { slot, cell, .. }) = self.access(vr, ty) {
                if cell != NO_CELL {
                    self.model.real_cells_mut()[cell as usize] = value(i).as_f64();
                } else {
                    self.model.set(slot, value(i));
                }
            }
        }
        self.model
            .values_set(self.state == MachineState::InitializationMode);
        Ok(fmi2Status::OK)
    }

    /// Why `vrs[i]` was refused, in the words the checks always used: `time` first (FMI 3.0),
    /// then the reference and its type, settable now, finite, the model's own check. Only a
    /// refusal comes here, so the fast path formats nothing.
    #[cold]
    #[inline(never)]
    fn set_refusal(
        &self,
        vrs: &[u32],
        i: usize,
        ty: VarType,
        time_vr: Option<u32>,
        value: &dyn Fn(usize) -> Value,
    ) -> Failure {
        if let Some(vr) = time_vr.filter(|t| vrs.contains(t)) {
            return format!(
                "value reference {vr} is time, the independent variable, and cannot be set"
            )
            .into();
        }
        let vr = vrs[i];
        let v = match self.typed_variable(vr, ty) {
            Ok(v) => v,
            Err(e) => return e.into(),
        };
        if let Err(e) = self.check_settable(v) {
            return e.into();
        }
        let x = value(i);
        if let Value::Float64(x) = x {
            if !x.is_finite() {
                return format!("{} = {x} refused: not a finite number", v.name).into();
            }
        }
        match self.model.check(v.slot, x) {
            Err(e) => Error::Refused {
                name: v.name.clone(),
                reason: e.to_string(),
            }
            .into(),
            Ok(()) => format!("{} refused (internal error: no reason found)", v.name).into(),
        }
    }

    /// One communication step: the frame's checks of the times, then the model's step.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!(
                "communicationStepSize = {h} refused: must be positive and finite"
            )
            .into());
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tolerance {
            return Err(format!(
                "currentCommunicationPoint = {t} refused: the previous communication point is \
                 {} (steps must follow each other; restore an FMU state to repeat one)",
                self.time
            )
            .into());
        }
        // The end of the step becomes the next communication point: it must be finite, or
        // the tolerance above turns infinite and accepts any later point.
        if !(t + h).is_finite() {
            return Err(format!(
                "communicationStepSize = {h} refused: the step would end at t + h = {}, \
                 beyond the range of a double",
                t + h
            )
            .into());
        }
        let s = self.model.do_step(t, h, &self.log)?;
        self.time = t + h;
        Ok(status(s))
    }

    /// fmi2GetRealStatus: only fmi2LastSuccessfulTime is defined.
    pub fn real_status(&self, kind: fmi2StatusKind) -> CallResult<f64> {
        if kind == fmi2StatusKind::LastSuccessfulTime {
            Ok(self.time)
        } else {
            Err(format!(
                "status kind {} is not defined for fmi2GetRealStatus (only fmi2LastSuccessfulTime)",
                kind.0
            )
            .into())
        }
    }

    /// fmi2GetBooleanStatus: only fmi2Terminated is defined.
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> CallResult<bool> {
        if kind == fmi2StatusKind::Terminated {
            Ok(self.terminated)
        } else {
            Err(format!(
                "status kind {} is not defined for fmi2GetBooleanStatus (only fmi2Terminated)",
                kind.0
            )
            .into())
        }
    }
}

/// The configuration and the variable table of a new instance.
pub type Configured<M> = (<M as Model>::Config, VariableTable<<M as Model>::Slot>);

/// The model's configuration from its resources and its table, if `guid` (the importer's
/// GUID or instantiation token, called `what` in the message) is the table's: the check that
/// the model description, the binary and its resources belong together. `call` names the
/// instantiating function in the log.
pub fn configured<M: Model>(
    log: &Logger,
    call: &str,
    what: &'static str,
    guid: &str,
    resources: Option<&std::path::Path>,
) -> Result<Configured<M>, Error> {
    let config = M::configure(resources).map_err(|e| Error::Model(e.to_string()))?;
    let table = M::table(&config).map_err(|e| Error::Model(e.to_string()))?;
    if guid != table.guid() {
        return Err(Error::GuidMismatch {
            what,
            given: guid.to_string(),
            ours: table.guid().to_string(),
            describe: M::describe(&config),
        });
    }
    if log.events_enabled() {
        log.event(&format!("{call}: {}", M::describe(&config)));
    }
    Ok((config, table))
}

/// Free an instance made by either version's instantiate, and every FMU state it handed out
/// and the importer did not free.
///
/// # Safety
/// `c` is NULL or a live instance of model `M`, not used afterwards.
pub unsafe fn free<M: Model>(c: *mut std::ffi::c_void) {
    if c.is_null() {
        return;
    }
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: a live instance, freed exactly once (the importer's contract).
        let instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
        for address in &instance.snapshots {
            // SAFETY: every address in `snapshots` is a Box<FmuState> handed out and not freed.
            drop(unsafe { Box::from_raw(*address as *mut crate::state::FmuState) });
        }
    }));
}
