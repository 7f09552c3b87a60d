//! The safe typed API over one FMU instance. Every call checks the status: anything above
//! fmi2Warning becomes an [`FmuError::Call`] carrying what the FMU logged during that call.

use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use fmi::*;

mod by_name;
mod state;
mod status;

pub use state::FmuState;

use super::library::Functions;
use super::logger::{LogEcho, LogMessage, LogSink, Mark};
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
            f(&self.shared.library.functions, self.raw)
        };
        self.check(name, status, mark)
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
        let _in_call = self.site.enter("fmi2FreeInstance", self.time());
        // SAFETY: raw came from fmi2Instantiate of this library and is freed exactly once,
        // here, after every Instance and FmuState using it is gone.
        unsafe { (self.shared.library.functions.free_instance)(self.raw) };
    }
}

/// One instance of a co-simulation FMU. `Send`: it may move to another thread.
/// Dropping it calls `fmi2FreeInstance` (once no [`FmuState`] of it is left).
pub struct Instance {
    pub(super) component: Arc<Component>,
    /// Booleans converted to `fmi2Boolean` for a call, reused (no allocation per call).
    booleans: Vec<fmi2Boolean>,
}

pub(super) fn same_len(instance: &str, vrs: usize, values: usize) -> Result<(), FmuError> {
    if vrs == values {
        Ok(())
    } else {
        Err(FmuError::Usage {
            instance: instance.to_owned(),
            message: format!("{vrs} value references but {values} values"),
        })
    }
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
        let in_call = site.enter("fmi2Instantiate", f64::NAN);
        // SAFETY: every string is NUL-terminated and lives across the call; the callbacks
        // struct and the sink it points to live as long as the instance (in Component).
        let raw = unsafe {
            (shared.library.functions.instantiate)(
                c_name.as_ptr(),
                fmi2Type::CoSimulation,
                shared.guid.as_ptr(),
                shared.resource_uri.as_ptr(),
                &*callbacks,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        drop(in_call);
        if raw.is_null() {
            return Err(FmuError::Instantiate {
                path: shared.path.clone(),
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
        self.component.call(name, f)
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

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: no arguments besides the component.
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.enter_initialization_mode)(c)
        })?;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: no arguments besides the component.
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })?;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        // SAFETY: no arguments besides the component.
        self.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })?;
        Ok(())
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<(), FmuError> {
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

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: both arrays have vrs.len() elements.
        self.call("fmi2SetReal", |f, c| unsafe {
            (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: both arrays have vrs.len() elements; values is writable.
        self.call("fmi2GetReal", |f, c| unsafe {
            (f.get_real)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })?;
        Ok(())
    }

    /// `fmi2SetInteger` (also for Enumerations).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: both arrays have vrs.len() elements.
        self.call("fmi2SetInteger", |f, c| unsafe {
            (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2GetInteger` (also for Enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
        // SAFETY: both arrays have vrs.len() elements; values is writable.
        self.call("fmi2GetInteger", |f, c| unsafe {
            (f.get_integer)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })?;
        Ok(())
    }

    /// `fmi2SetBoolean` (converted in a buffer the instance keeps: no allocation per call).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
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

    /// `fmi2GetBoolean` (through the instance's buffer, as [`Self::set_boolean`]).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        same_len(self.name(), vrs.len(), values.len())?;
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
        let in_call = component.site.enter("fmi2GetString", component.time());
        // SAFETY: both arrays have vrs.len() elements; pointers is writable.
        let status = unsafe {
            (component.shared.library.functions.get_string)(
                component.raw,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
            )
        };
        drop(in_call);
        component.check("fmi2GetString", status, mark)?;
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
