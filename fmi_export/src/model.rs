//! The contract between a model and the frame (the Reference FMUs' `model.h`): a model holds
//! its values, reads and writes them by its own slot type, steps, and turns its state into
//! bytes and back. It sees plain Rust types only; the frame owns every FMI concern (value
//! references, the state machine, callbacks, the archive).
use crate::variables::VariableTable;
use std::ffi::CStr;
use std::path::Path;

/// The scalar types a model's variables have, named by what they hold. The FMI 2.0 layer
/// calls them Real, Integer, Boolean and String; FMI 3.0 Float64, Int32, Boolean and String.
///
/// String values do not travel as [`Value`]s: a model hands out its text by
/// [`Model::get_string`] and takes new text by [`Model::set_string`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    /// A double (FMI 2.0 Real, FMI 3.0 Float64).
    Float64,
    /// A 32-bit integer (FMI 2.0 Integer, FMI 3.0 Int32).
    Int32,
    /// A Boolean.
    Boolean,
    /// Text.
    String,
}

impl VarType {
    /// The FMI 2.0 name (`Real`, `Integer`, `Boolean`): the XML element and the
    /// `fmi2Get*`/`fmi2Set*` suffix.
    pub fn fmi2_name(self) -> &'static str {
        match self {
            Self::Float64 => "Real",
            Self::Int32 => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }

    /// The FMI 3.0 name (`Float64`, `Int32`, `Boolean`, `String`): the XML element and the
    /// `fmi3Get*`/`fmi3Set*` suffix.
    pub fn fmi3_name(self) -> &'static str {
        match self {
            Self::Float64 => "Float64",
            Self::Int32 => "Int32",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }
}

/// A value of one of the numeric [`VarType`]s (and Boolean).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A double.
    Float64(f64),
    /// A 32-bit integer.
    Int32(i32),
    /// A Boolean.
    Boolean(bool),
}

impl Value {
    /// The value's type.
    pub fn ty(self) -> VarType {
        match self {
            Self::Float64(_) => VarType::Float64,
            Self::Int32(_) => VarType::Int32,
            Self::Boolean(_) => VarType::Boolean,
        }
    }

    /// The start attribute as written in the XML: integers as integer literals, reals in
    /// Rust's shortest round-trip form, booleans as `true`/`false`.
    pub fn xml_literal(self) -> String {
        match self {
            Self::Float64(x) => format!("{x:?}"),
            Self::Int32(i) => i.to_string(),
            Self::Boolean(b) => b.to_string(),
        }
    }

    /// The value as a float (`NaN` for another type; the frame checks types first).
    pub fn as_f64(self) -> f64 {
        match self {
            Self::Float64(x) => x,
            _ => f64::NAN,
        }
    }

    /// The integer (0 for another type).
    pub fn as_i32(self) -> i32 {
        match self {
            Self::Int32(i) => i,
            _ => 0,
        }
    }

    /// The Boolean (false for another type).
    pub fn as_bool(self) -> bool {
        matches!(self, Self::Boolean(true))
    }
}

/// What a successful call reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// The call did what was asked.
    Ok,
    /// The call succeeded; the model logged why it doubts the result.
    Warning,
}

/// Why a model call did not succeed, and what that means for the instance.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The arguments or values were refused and nothing changed; the instance stays usable.
    Refused(String),
    /// The step was not done and cannot be (FMI: fmi2Discard, state stepFailed);
    /// `terminate` asks the master to stop (fmi2Terminated status true).
    Discard {
        /// Why.
        message: String,
        /// Whether the master should stop (fmi2Terminated).
        terminate: bool,
    },
    /// The instance cannot go on (FMI: fmi2Error, state error).
    Error(String),
    /// Nothing can go on (FMI: fmi2Fatal, state fatal).
    Fatal(String),
}

impl From<String> for Failure {
    /// A plain message is a refusal.
    fn from(message: String) -> Self {
        Failure::Refused(message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Self {
        Failure::Refused(message.to_string())
    }
}

/// The instance's log as the model sees it. Errors are the frame's (it logs every
/// [`Failure`] with the call's name).
pub trait Log {
    /// A legal but doubtful situation; always reported.
    fn warning(&self, message: &str);
    /// What the model did (debug logging); shown only when debug logging is on.
    fn event(&self, message: &str);
    /// Whether [`Log::event`] shows anything: format a costly message only when it does.
    fn events_enabled(&self) -> bool;
}

/// The values of one set call, already checked by the frame (known variable, right type,
/// settable now, finite Real), in the caller's order. Used for checks across values (a
/// parameter set whose combination is refused) without allocating.
pub struct SetBatch<'a, S> {
    pub(crate) table: &'a VariableTable<S>,
    pub(crate) vrs: &'a [u32],
    pub(crate) values: &'a dyn Fn(usize) -> Value,
}

impl<S: Copy> SetBatch<'_, S> {
    /// The number of values.
    pub fn len(&self) -> usize {
        self.vrs.len()
    }

    /// Whether the batch holds no value.
    pub fn is_empty(&self) -> bool {
        self.vrs.is_empty()
    }

    /// The slot and the value of entry `i` (`None` past the end; every value reference of a
    /// batch was resolved before the batch was made).
    pub fn get(&self, i: usize) -> Option<(S, Value)> {
        let v = self.table.get(*self.vrs.get(i)?)?;
        Some((v.slot, (self.values)(i)))
    }

    /// Every entry's slot and value, in the caller's order.
    pub fn iter(&self) -> impl Iterator<Item = (S, Value)> + '_ {
        (0..self.len()).filter_map(|i| self.get(i))
    }
}

/// One FMU's model. The frame makes one per instance from the configuration read at
/// instantiation ([`Model::configure`]), resolves value references through the table of
/// [`Model::table`], and calls the rest in the order the standard allows.
pub trait Model: Sized + 'static {
    /// Where a variable's value lives in the model (an enum of the model's own).
    type Slot: Copy + std::fmt::Debug + 'static;
    /// What the FMU's resources configure (a group size, a parameter file, injected faults).
    type Config: 'static;
    /// Why the model refused a configuration, a value or a saved state; the frame logs its
    /// text (after the variable's name for a refused value).
    type Error: std::fmt::Display;

    /// The model identifier: the name of the shared library and of the `.fmu`.
    const IDENTIFIER: &'static str;
    /// Eight bytes that open every serialized FMU state of this model.
    const STATE_MAGIC: [u8; 8];

    /// The configuration from the FMU's `resources/` directory (`None`: no resource location
    /// was given). An error refuses the instantiation with the message.
    fn configure(resources: Option<&Path>) -> Result<Self::Config, Self::Error>;
    /// The configuration in words, for the log and for a GUID mismatch.
    fn describe(config: &Self::Config) -> String;
    /// The variable table for this configuration.
    fn table(config: &Self::Config) -> Result<VariableTable<Self::Slot>, Self::Error>;
    /// A model with every variable at its start value.
    fn new(config: &Self::Config, table: &VariableTable<Self::Slot>) -> Self;

    /// The current value in `slot` (of the slot's type).
    fn get(&self, slot: Self::Slot) -> Value;
    /// Whether `value` (of the slot's type, finite when a float) may go into `slot`; nothing
    /// changes. Called for every value of a set before any is written.
    fn check(&self, _slot: Self::Slot, _value: Value) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Whether the values of one set call may go in together (parameter combinations); called
    /// after [`Model::check`] accepted each, only when the batch sets a parameter.
    fn check_parameters(&self, _batch: &SetBatch<'_, Self::Slot>) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Store a value that [`Model::check`] and [`Model::check_parameters`] accepted.
    fn set(&mut self, slot: Self::Slot, value: Value);

    /// The fast path of Float64 get and set (optional). `Some(i)`: the value in `slot` is
    /// the plain `f64` `real_cells()[i]`, which [`Model::get`] reads and [`Model::set`] only
    /// writes, and which takes any finite value ([`Model::check`] accepts every one); the
    /// frame then reads and writes the cell itself, without either call ([`Model::values_set`]
    /// still follows a set). A slot's index must be the same for every model of one
    /// configuration and over a model's life (the frame looks it up once per instance).
    fn real_cell(&self, _slot: Self::Slot) -> Option<u32> {
        None
    }
    /// The cells of [`Model::real_cell`].
    fn real_cells(&self) -> &[f64] {
        &[]
    }
    /// The cells of [`Model::real_cell`], to write.
    fn real_cells_mut(&mut self) -> &mut [f64] {
        &mut []
    }

    /// Whether `slot`, an Int32 or Boolean input, takes every value of its type in every
    /// state that allows a set ([`Model::check`] accepts them all) (optional: false). The
    /// frame then sets such inputs on a fast path: it checks the references, the type and the
    /// causality, and calls [`Model::set`] without [`Model::check`]. A slot's answer must be
    /// the same for every model of one configuration and over a model's life (the frame asks
    /// once per instance).
    fn accepts_any(&self, _slot: Self::Slot) -> bool {
        false
    }

    /// The text in a String slot. The importer reads it through the returned pointer until
    /// its next call on the instance (FMI 2.0, 2.1.7; FMI 3.0, 2.2.6.1), so the text lives in
    /// the model. A model whose table has String variables implements this, and
    /// [`Model::set_string`] for those that can be set (and saves them in [`Model::save`]).
    fn get_string(&self, _slot: Self::Slot) -> &CStr {
        c""
    }
    /// Whether `value` may go into the String slot `slot`; nothing changes. Called for every
    /// value of a set before any is written.
    fn check_string(&self, _slot: Self::Slot, _value: &str) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Store text that [`Model::check_string`] accepted (copied: the importer's string is
    /// valid only during the call).
    fn set_string(&mut self, _slot: Self::Slot, _value: &str) {}
    /// Called after a set call wrote its values; `initializing` is true between entering
    /// and leaving initialization mode (where outputs may follow inputs at once).
    fn values_set(&mut self, _initializing: bool) {}

    /// Entering initialization mode at `start_time`.
    fn enter_initialization(
        &mut self,
        _start_time: f64,
        _log: &dyn Log,
    ) -> Result<Status, Failure> {
        Ok(Status::Ok)
    }
    /// Leaving initialization mode: the fixed parameters are final.
    fn exit_initialization(&mut self, start_time: f64, log: &dyn Log) -> Result<Status, Failure>;
    /// One communication step from `t` over `h`. The frame has checked that `h` is positive
    /// and finite, `t + h` finite and `t` the current communication point.
    fn do_step(&mut self, t: f64, h: f64, log: &dyn Log) -> Result<Status, Failure>;

    /// Everything a future step depends on, appended to `out` (the frame adds the machine
    /// state, the times, the GUID and a checksum around it).
    fn save(&self, out: &mut Vec<u8>);
    /// The model from bytes written by [`Model::save`] of a model with the same table, into
    /// `self` (a model fresh from [`Model::new`]). `stepping`: the state was saved between
    /// steps (after initialization, before termination). Garbage is refused with a message.
    fn restore(&mut self, bytes: &[u8], stepping: bool) -> Result<(), Self::Error>;
}
