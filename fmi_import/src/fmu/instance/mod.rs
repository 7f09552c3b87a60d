//! The safe typed API over one FMU instance. Every call checks the status: anything above
//! fmi2Warning becomes an [`FmuError::Call`] carrying what the FMU logged during that call.
//!
//! One API for both versions: an instance of an FMI 3.0 FMU makes the fmi3 calls
//! (`set_real` is `fmi3SetFloat64`, `set_integer` `fmi3SetInt32`, `setup_experiment` only
//! keeps the tolerance, start and stop time for `fmi3EnterInitializationMode`, which FMI 3.0
//! takes them with). It is instantiated with `fmi3InstantiateCoSimulation`, event mode and
//! early return not used, no intermediate update callback.

use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use fmi::fmi3::*;
use fmi::*;

mod by_name;
mod numbers3;
mod state;
mod status;

pub use state::FmuState;

use super::library::{Functions, Functions3};
use super::logger::{receive3, LogEcho, LogMessage, LogSink, Mark};
use super::model_description::ModelDescription;
use super::{FmuError, Shared};
use crate::crash::CallSite;

/// The instance handle and everything it needs alive: its log sink, the callbacks struct
/// and the library. Freed (fmi2FreeInstance) when the last of the [`Instance`] and its
/// [`FmuState`]s is dropped.
pub(super) struct Component {
    pub(super) raw: fmi2Component,
    /// Serializes the calls into the FMU (an [`FmuState`] may be dropped on another thread).
    lock: Mutex<()>,
    pub(super) name: String,
    /// For the crash handler: `<fmu>: instance "<name>"`.
    pub(super) site: CallSite,
    /// The simulated time as far as the importer knows it (f64 bits; NaN before
    /// fmi2SetupExperiment), for the crash handler's message.
    time: AtomicU64,
    /// An instance of an FMI 3.0 FMU.
    pub(super) fmi3: bool,
    /// FMI 3.0: what `setup_experiment` was given, for `fmi3EnterInitializationMode`.
    experiment: Mutex<(Option<f64>, f64, Option<f64>)>,
    pub(super) sink: Box<LogSink>,
    _callbacks: Box<fmi2CallbackFunctions>,
    pub(super) shared: Arc<Shared>,
}

// SAFETY: the component pointer is used only under `lock`, so calls into the FMU never overlap;
// FMI 2.0 lets an instance be called from any thread as long as calls do not overlap.
unsafe impl Send for Component {}
// SAFETY: as above: all access to `raw` goes through `lock`.
unsafe impl Sync for Component {}

impl Component {
    pub(super) fn guard(&self) -> MutexGuard<'_, ()> {
        self.lock
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Make one fmi2 call under the lock, marked for the crash handler, and check its status.
    pub(super) fn call(
        &self,
        name: &'static str,
        f: impl FnOnce(&Functions, fmi2Component) -> fmi2Status,
    ) -> Result<fmi2Status, FmuError> {
        let _guard = self.guard();
        let mark = self.sink.mark();
        let status = {
            let _in_call = self.site.enter(name, self.time());
            f(self.shared.library.functions(), self.raw)
        };
        self.check(name, status, mark)
    }

    /// [`Self::call`] for an fmi3 function; the status is kept with FMI 2.0's numbers.
    pub(super) fn call3(
        &self,
        name: &'static str,
        f: impl FnOnce(&Functions3, fmi3Instance) -> fmi3Status,
    ) -> Result<fmi2Status, FmuError> {
        let _guard = self.guard();
        let mark = self.sink.mark();
        let status = {
            let _in_call = self.site.enter(name, self.time());
            f(self.shared.library.functions3(), self.raw)
        };
        self.check(name, fmi2Status(status.0), mark)
    }

    /// The simulated time the importer last gave the FMU (NaN before the experiment is set up).
    pub(super) fn time(&self) -> f64 {
        f64::from_bits(self.time.load(Ordering::Relaxed))
    }

    pub(super) fn set_time(&self, time: f64) {
        self.time.store(time.to_bits(), Ordering::Relaxed);
    }

    pub(super) fn check(
        &self,
        call: &'static str,
        status: fmi2Status,
        mark: Mark,
    ) -> Result<fmi2Status, FmuError> {
        if status == fmi2Status::OK || status == fmi2Status::Warning {
            Ok(status)
        } else {
            Err(FmuError::Call {
                call,
                instance: self.name.clone(),
                status,
                log: self.sink.since(mark),
            })
        }
    }
}

impl Drop for Component {
    fn drop(&mut self) {
        let _guard = self.guard();
        if self.fmi3 {
            let _in_call = self.site.enter("fmi3FreeInstance", self.time());
            // SAFETY: raw came from fmi3InstantiateCoSimulation of this library and is freed
            // exactly once, here, after every Instance and FmuState using it is gone.
            unsafe { (self.shared.library.functions3().free_instance)(self.raw) };
        } else {
            let _in_call = self.site.enter("fmi2FreeInstance", self.time());
            // SAFETY: raw came from fmi2Instantiate of this library and is freed exactly once,
            // here, after every Instance and FmuState using it is gone.
            unsafe { (self.shared.library.functions().free_instance)(self.raw) };
        }
    }
}

/// What `fmi3DoStep` reports besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoStep3 {
    /// The call's status (fmi3's numbers are fmi2's).
    pub status: fmi2Status,
    /// `eventHandlingNeeded`: the FMU wants Event Mode (unused by this importer).
    pub event_handling_needed: bool,
    /// `terminateSimulation`: the FMU asks to end the simulation.
    pub terminate_simulation: bool,
    /// `earlyReturn`: the step ended before `currentCommunicationPoint + communicationStepSize`.
    pub early_return: bool,
    /// `lastSuccessfulTime`: the time the step reached.
    pub last_successful_time: f64,
}

/// One instance of a co-simulation FMU. `Send`: it may move to another thread.
/// Dropping it calls `fmi2FreeInstance` (once no [`FmuState`] of it is left).
pub struct Instance {
    pub(super) component: Arc<Component>,
    /// Booleans converted to `fmi2Boolean` for a call, reused (no allocation per call).
    booleans: Vec<fmi2Boolean>,
}

#[inline(always)]
pub(super) fn same_len(instance: &str, vrs: usize, values: usize) -> Result<(), FmuError> {
    if vrs == values {
        return Ok(());
    }
    length_mismatch(instance, vrs, values)
}

#[cold]
fn length_mismatch(instance: &str, vrs: usize, values: usize) -> Result<(), FmuError> {
    Err(FmuError::Usage {
        instance: instance.to_owned(),
        message: format!("{vrs} value references but {values} values"),
    })
}

impl Instance {
    /// Instantiate (called by [`super::Fmu::instantiate`]).
    pub(crate) fn new(
        shared: Arc<Shared>,
        name: &str,
        logging_on: bool,
    ) -> Result<Instance, FmuError> {
        let c_name = CString::new(name).map_err(|_| FmuError::Usage {
            instance: name.to_owned(),
            message: "an instance name cannot contain NUL".into(),
        })?;
        let echo = if logging_on {
            LogEcho::All
        } else {
            LogEcho::WarningsAndErrors
        };
        let sink = LogSink::new(name, echo);
        let callbacks = Box::new(sink.callbacks());
        let mark = sink.mark();
        let site = CallSite::new(format!("{}: instance {name:?}", shared.path.display()));
        let fmi3 = shared.model_description.version == super::model_description::FmiVersion::Fmi3;
        let call = if fmi3 {
            "fmi3InstantiateCoSimulation"
        } else {
            "fmi2Instantiate"
        };
        let in_call = site.enter(call, f64::NAN);
        let raw = if fmi3 {
            // SAFETY: every string is NUL-terminated and lives across the call; the sink
            // (instanceEnvironment) lives as long as the instance (in Component); no
            // intermediate variables (null, 0), no intermediate update callback.
            unsafe {
                (shared.library.functions3().instantiate_co_simulation)(
                    c_name.as_ptr(),
                    shared.guid.as_ptr(),
                    shared.resource_uri.as_ptr(),
                    fmi3False,
                    if logging_on { fmi3True } else { fmi3False },
                    fmi3False,
                    fmi3False,
                    ptr::null(),
                    0,
                    &*sink as *const LogSink as *mut std::ffi::c_void,
                    Some(receive3),
                    None,
                )
            }
        } else {
            // SAFETY: every string is NUL-terminated and lives across the call; the callbacks
            // struct and the sink it points to live as long as the instance (in Component).
            unsafe {
                (shared.library.functions().instantiate)(
                    c_name.as_ptr(),
                    fmi2Type::CoSimulation,
                    shared.guid.as_ptr(),
                    shared.resource_uri.as_ptr(),
                    &*callbacks,
                    fmi2False,
                    if logging_on { fmi2True } else { fmi2False },
                )
            }
        };
        drop(in_call);
        if raw.is_null() {
            return Err(FmuError::Instantiate {
                path: shared.path.clone(),
                call,
                instance: name.to_owned(),
                log: sink.since(mark),
            });
        }
        Ok(Instance {
            booleans: Vec::new(),
            component: Arc::new(Component {
                raw,
                lock: Mutex::new(()),
                name: name.to_owned(),
                site,
                time: AtomicU64::new(f64::NAN.to_bits()),
                fmi3,
                experiment: Mutex::new((None, 0.0, None)),
                sink,
                _callbacks: callbacks,
                shared,
            }),
        })
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.component.name
    }

    /// The model description of the FMU this is an instance of.
    pub fn model_description(&self) -> &ModelDescription {
        &self.component.shared.model_description
    }

    /// Which of the FMU's messages go to stderr too (they are always kept for [`Self::take_log`]).
    pub fn set_log_echo(&mut self, echo: LogEcho) {
        self.component.sink.set_echo(echo);
    }

    /// The messages the FMU logged since the last call of this.
    pub fn take_log(&mut self) -> Vec<LogMessage> {
        self.component.sink.take()
    }

    pub(super) fn call(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&Functions, fmi2Component) -> fmi2Status,
    ) -> Result<fmi2Status, FmuError> {
        if self.is_fmi3() {
            // Every method with an FMI 3.0 counterpart has branched off before.
            return Err(self.not_in_fmi3(name));
        }
        self.component.call(name, f)
    }

    pub(super) fn call3(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&Functions3, fmi3Instance) -> fmi3Status,
    ) -> Result<fmi2Status, FmuError> {
        self.component.call3(name, f)
    }

    /// An instance of an FMI 3.0 FMU.
    pub fn is_fmi3(&self) -> bool {
        self.component.fmi3
    }

    /// The error of an FMI 2.0-only call on an FMI 3.0 instance.
    pub(super) fn not_in_fmi3(&self, call: &str) -> FmuError {
        self.usage(format!(
            "{call} has no FMI 3.0 counterpart; this is an FMI 3.0 instance"
        ))
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<(), FmuError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<_, _>>()
            .map_err(|_| self.usage("a log category cannot contain NUL"))?;
        let pointers: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        if self.is_fmi3() {
            let on = if logging_on { fmi3True } else { fmi3False };
            // SAFETY: pointers holds pointers.len() NUL-terminated strings alive across the call.
            self.call3("fmi3SetDebugLogging", |f, c| unsafe {
                (f.set_debug_logging)(c, on, pointers.len(), pointers.as_ptr())
            })?;
            return Ok(());
        }
        let on = if logging_on { fmi2True } else { fmi2False };
        // SAFETY: pointers holds pointers.len() NUL-terminated strings alive across the call.
        self.call("fmi2SetDebugLogging", |f, c| unsafe {
            (f.set_debug_logging)(c, on, pointers.len(), pointers.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuError> {
        let defined = |x: Option<f64>| if x.is_some() { fmi2True } else { fmi2False };
        self.component.set_time(start);
        if self.is_fmi3() {
            *self
                .component
                .experiment
                .lock()
                .unwrap_or_else(|p| p.into_inner()) = (tolerance, start, stop);
            return Ok(());
        }
        // SAFETY: plain values.
        self.call("fmi2SetupExperiment", |f, c| unsafe {
            (f.setup_experiment)(
                c,
                defined(tolerance),
                tolerance.unwrap_or(0.0),
                start,
                defined(stop),
                stop.unwrap_or(0.0),
            )
        })?;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`; FMI 3.0: `fmi3EnterInitializationMode` with the
    /// tolerance, start and stop time given to [`Self::setup_experiment`].
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            let (tolerance, start, stop) = *self
                .component
                .experiment
                .lock()
                .unwrap_or_else(|p| p.into_inner());
            let defined = |x: Option<f64>| if x.is_some() { fmi3True } else { fmi3False };
            // SAFETY: plain values.
            self.call3("fmi3EnterInitializationMode", |f, c| unsafe {
                (f.enter_initialization_mode)(
                    c,
                    defined(tolerance),
                    tolerance.unwrap_or(0.0),
                    start,
                    defined(stop),
                    stop.unwrap_or(0.0),
                )
            })?;
            return Ok(());
        }
        // SAFETY: no arguments besides the component.
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.enter_initialization_mode)(c)
        })?;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`. (FMI 3.0: `fmi3ExitInitializationMode`)
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            // SAFETY: no arguments besides the instance.
            self.call3("fmi3ExitInitializationMode", |f, c| unsafe {
                (f.exit_initialization_mode)(c)
            })?;
            return Ok(());
        }
        // SAFETY: no arguments besides the component.
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })?;
        Ok(())
    }

    /// `fmi2Terminate`. (FMI 3.0: `fmi3Terminate`)
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            // SAFETY: no arguments besides the instance.
            self.call3("fmi3Terminate", |f, c| unsafe { (f.terminate)(c) })?;
            return Ok(());
        }
        // SAFETY: no arguments besides the component.
        self.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })?;
        Ok(())
    }

    /// `fmi2Reset`. (FMI 3.0: `fmi3Reset`)
    pub fn reset(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            // SAFETY: no arguments besides the instance.
            self.call3("fmi3Reset", |f, c| unsafe { (f.reset)(c) })?;
            return Ok(());
        }
        // SAFETY: no arguments besides the component.
        self.call("fmi2Reset", |f, c| unsafe { (f.reset)(c) })?;
        self.component.set_time(f64::NAN);
        Ok(())
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint)`. Returns the status (OK or
    /// Warning); Discard and worse are errors (see [`FmuError::status`]).
    pub fn do_step(
        &mut self,
        t: f64,
        h: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<fmi2Status, FmuError> {
        if self.is_fmi3() {
            return self
                .do_step3(t, h, no_set_fmu_state_prior)
                .map(|step| step.status);
        }
        let flag = if no_set_fmu_state_prior {
            fmi2True
        } else {
            fmi2False
        };
        self.component.set_time(t);
        // SAFETY: plain values.
        let status = self.call("fmi2DoStep", |f, c| unsafe { (f.do_step)(c, t, h, flag) })?;
        self.component.set_time(t + h);
        Ok(status)
    }

    /// `fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint)` with its four results (an error
    /// on an FMI 2.0 instance).
    pub fn do_step3(
        &mut self,
        t: f64,
        h: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<DoStep3, FmuError> {
        if !self.is_fmi3() {
            return Err(self.usage("fmi3DoStep on an FMI 2.0 instance"));
        }
        let flag = if no_set_fmu_state_prior {
            fmi3True
        } else {
            fmi3False
        };
        let (mut event, mut terminate, mut early) = (fmi3False, fmi3False, fmi3False);
        let mut last = t + h;
        self.component.set_time(t);
        // SAFETY: plain values in, four writable locals out.
        let status = self.call3("fmi3DoStep", |f, c| unsafe {
            (f.do_step)(
                c,
                t,
                h,
                flag,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        })?;
        self.component.set_time(t + h);
        Ok(DoStep3 {
            status,
            event_handling_needed: event != fmi3False,
            terminate_simulation: terminate != fmi3False,
            early_return: early != fmi3False,
            last_successful_time: last,
        })
    }

    /// `fmi2SetReal` (FMI 3.0: `fmi3SetFloat64`).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            // SAFETY: both arrays have vrs.len() elements.
            self.call3("fmi3SetFloat64", |f, c| unsafe {
                (f.set_float64)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            })?;
            return Ok(());
        }
        // SAFETY: both arrays have vrs.len() elements.
        self.call("fmi2SetReal", |f, c| unsafe {
            (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2GetReal` (FMI 3.0: `fmi3GetFloat64`).
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            // SAFETY: both arrays have vrs.len() elements; values is writable.
            self.call3("fmi3GetFloat64", |f, c| unsafe {
                (f.get_float64)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_mut_ptr(),
                    values.len(),
                )
            })?;
            return Ok(());
        }
        // SAFETY: both arrays have vrs.len() elements; values is writable.
        self.call("fmi2GetReal", |f, c| unsafe {
            (f.get_real)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })?;
        Ok(())
    }

    /// `fmi2SetInteger` (also for Enumerations; FMI 3.0: `fmi3SetInt32`).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            // SAFETY: both arrays have vrs.len() elements.
            self.call3("fmi3SetInt32", |f, c| unsafe {
                (f.set_int32)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
            })?;
            return Ok(());
        }
        // SAFETY: both arrays have vrs.len() elements.
        self.call("fmi2SetInteger", |f, c| unsafe {
            (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2GetInteger` (also for Enumerations; FMI 3.0: `fmi3GetInt32`).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            // SAFETY: both arrays have vrs.len() elements; values is writable.
            self.call3("fmi3GetInt32", |f, c| unsafe {
                (f.get_int32)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_mut_ptr(),
                    values.len(),
                )
            })?;
            return Ok(());
        }
        // SAFETY: both arrays have vrs.len() elements; values is writable.
        self.call("fmi2GetInteger", |f, c| unsafe {
            (f.get_integer)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })?;
        Ok(())
    }

    /// `fmi2SetBoolean` (FMI 3.0: `fmi3SetBoolean`, one byte per value).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            let bytes: Vec<fmi3Boolean> = values.iter().map(|&b| b as fmi3Boolean).collect();
            // SAFETY: both arrays have vrs.len() elements.
            self.call3("fmi3SetBoolean", |f, c| unsafe {
                (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), bytes.as_ptr(), bytes.len())
            })?;
            return Ok(());
        }
        let mut ints = std::mem::take(&mut self.booleans);
        ints.clear();
        ints.extend(values.iter().map(|&b| if b { fmi2True } else { fmi2False }));
        // SAFETY: both arrays have vrs.len() elements.
        let outcome = self.call("fmi2SetBoolean", |f, c| unsafe {
            (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), ints.as_ptr())
        });
        self.booleans = ints;
        outcome?;
        Ok(())
    }

    /// `fmi2GetBoolean` (FMI 3.0: `fmi3GetBoolean`; any non-zero byte is true).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        if self.is_fmi3() {
            let mut bytes = vec![fmi3False; vrs.len()];
            // SAFETY: both arrays have vrs.len() elements; bytes is writable.
            self.call3("fmi3GetBoolean", |f, c| unsafe {
                (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), bytes.as_mut_ptr(), bytes.len())
            })?;
            for (v, b) in values.iter_mut().zip(bytes) {
                *v = b != fmi3False;
            }
            return Ok(());
        }
        let mut ints = std::mem::take(&mut self.booleans);
        ints.clear();
        ints.resize(vrs.len(), fmi2False);
        // SAFETY: both arrays have vrs.len() elements; ints is writable.
        let outcome = self.call("fmi2GetBoolean", |f, c| unsafe {
            (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr())
        });
        if outcome.is_ok() {
            for (v, &i) in values.iter_mut().zip(ints.iter()) {
                *v = i != fmi2False;
            }
        }
        self.booleans = ints;
        outcome?;
        Ok(())
    }

    /// `fmi2SetString`.
    pub fn set_string<S: AsRef<str>>(&mut self, vrs: &[u32], values: &[S]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        let owned: Vec<CString> = values
            .iter()
            .map(|s| CString::new(s.as_ref()))
            .collect::<Result<_, _>>()
            .map_err(|_| self.usage("a String value cannot contain NUL"))?;
        let pointers: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        if self.is_fmi3() {
            // SAFETY: both arrays have vrs.len() elements; the strings live across the call.
            self.call3("fmi3SetString", |f, c| unsafe {
                (f.set_string)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    pointers.as_ptr(),
                    pointers.len(),
                )
            })?;
            return Ok(());
        }
        // SAFETY: both arrays have vrs.len() elements; the strings live across the call.
        self.call("fmi2SetString", |f, c| unsafe {
            (f.set_string)(c, vrs.as_ptr(), vrs.len(), pointers.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2GetString`; the texts are copied before the next call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        let mut pointers: Vec<fmi2String> = vec![ptr::null(); vrs.len()];
        let component = Arc::clone(&self.component);
        let _guard = component.guard();
        let mark = component.sink.mark();
        let call = if component.fmi3 {
            "fmi3GetString"
        } else {
            "fmi2GetString"
        };
        let in_call = component.site.enter(call, component.time());
        let status = if component.fmi3 {
            // SAFETY: both arrays have vrs.len() elements; pointers is writable.
            fmi2Status(
                unsafe {
                    (component.shared.library.functions3().get_string)(
                        component.raw,
                        vrs.as_ptr(),
                        vrs.len(),
                        pointers.as_mut_ptr(),
                        pointers.len(),
                    )
                }
                .0,
            )
        } else {
            // SAFETY: both arrays have vrs.len() elements; pointers is writable.
            unsafe {
                (component.shared.library.functions().get_string)(
                    component.raw,
                    vrs.as_ptr(),
                    vrs.len(),
                    pointers.as_mut_ptr(),
                )
            }
        };
        drop(in_call);
        component.check(call, status, mark)?;
        for (v, p) in values.iter_mut().zip(pointers) {
            // SAFETY: the FMU returned NUL-terminated strings (or NULL), valid until its next
            // call, which cannot happen while we hold the lock.
            *v = if p.is_null() {
                String::new()
            } else {
                unsafe { CStr::from_ptr(p as *const c_char) }
                    .to_string_lossy()
                    .into_owned()
            };
        }
        Ok(())
    }

    pub(super) fn usage(&self, message: impl Into<String>) -> FmuError {
        FmuError::Usage {
            instance: self.name().to_owned(),
            message: message.into(),
        }
    }
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.component.name)
            .field("fmu", &self.component.shared.path)
            .finish_non_exhaustive()
    }
}
