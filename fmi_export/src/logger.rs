//! Logging through the importer's `fmi2CallbackLogger` (or, for an FMI 3.0 instance, its
//! `fmi3LogMessageCallback`, which takes the message formatted).
//!
//! Errors and warnings always reach the logger; `logEvents` messages (what each call did)
//! only when debug logging is on (`loggingOn` at fmi2Instantiate or fmi2SetDebugLogging) and
//! the category is enabled. The logger is always called with `"%s"` as the format and the
//! message as its one argument, so a `%` in a message or an instance name is harmless.
use fmi::fmi3::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status};
use fmi::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use std::ffi::CString;

/// The log categories declared in modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// What each call did (debug logging).
    Events,
    /// Warnings: legal but doubtful parameter combinations.
    Warning,
    /// Errors: illegal calls, bad arguments, refused values.
    Error,
}

impl Category {
    /// Every category, in the order of the model description.
    pub const ALL: [Category; 3] = [Self::Events, Self::Warning, Self::Error];

    /// The category's name in the model description and the log.
    pub fn name(self) -> &'static str {
        match self {
            Self::Events => "logEvents",
            Self::Warning => "logStatusWarning",
            Self::Error => "logStatusError",
        }
    }

    /// What the category reports, for the model description.
    pub fn description(self) -> &'static str {
        match self {
            Self::Events => "what each call did (debug logging)",
            Self::Warning => "legal but doubtful settings; always reported",
            Self::Error => "illegal calls, bad arguments and refused values; always reported",
        }
    }

    /// The category called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The importer's logging function, of either version.
#[derive(Clone, Copy, Debug)]
enum Sink {
    Fmi2(fmi2CallbackLogger, fmi2ComponentEnvironment),
    Fmi3(fmi3LogMessageCallback, fmi3InstanceEnvironment),
}

/// A copy of the importer's callbacks (the struct pointer is only valid during
/// fmi2Instantiate) and the instance's logging settings.
#[derive(Clone, Debug)]
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    debug_logging: bool,
    events_enabled: bool,
}

/// Text as a C string, with interior NULs replaced (they would cut the message short).
fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{fffd}")).unwrap_or_default()
}

impl Logger {
    /// The FMI 2.0 logger of an instance (`logger` from fmi2CallbackFunctions).
    pub fn new(
        callbacks: &fmi2CallbackFunctions,
        instance_name: &str,
        debug_logging: bool,
    ) -> Self {
        Self {
            sink: Sink::Fmi2(callbacks.logger, callbacks.componentEnvironment),
            instance_name: c_text(instance_name),
            debug_logging,
            events_enabled: true,
        }
    }

    /// The logger of an FMI 3.0 instance (`logMessage` and `instanceEnvironment` of
    /// fmi3InstantiateCoSimulation; both stay valid for the instance's lifetime).
    pub fn fmi3(
        log_message: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        instance_name: &str,
        debug_logging: bool,
    ) -> Self {
        Self {
            sink: Sink::Fmi3(log_message, environment),
            instance_name: c_text(instance_name),
            debug_logging,
            events_enabled: true,
        }
    }

    /// The instance's name, as the importer gave it.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// fmi2SetDebugLogging (fmi3SetDebugLogging): `categories` empty means all categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> crate::Result<()> {
        let mut events = categories.is_empty();
        for name in categories {
            match Category::from_name(name) {
                Some(Category::Events) => events = true,
                Some(_) => {}
                None => {
                    let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                    return Err(crate::Error::UnknownCategory {
                        name: name.clone(),
                        known: known.join(", "),
                    });
                }
            }
        }
        self.debug_logging = on;
        self.events_enabled = events;
        Ok(())
    }

    /// An error, always reported.
    pub fn error(&self, message: &str) {
        self.emit(fmi2Status::Error, Category::Error, message);
    }

    /// A warning, always reported.
    pub fn warning(&self, message: &str) {
        self.emit(fmi2Status::Warning, Category::Warning, message);
    }

    /// A discarded step, logged with the status the call returns.
    pub fn discard(&self, message: &str) {
        self.emit(fmi2Status::Discard, Category::Error, message);
    }

    /// A fatal failure, logged with the status the call returns.
    pub fn fatal(&self, message: &str) {
        self.emit(fmi2Status::Fatal, Category::Error, message);
    }

    /// Whether [`Logger::event`] shows anything.
    pub fn events_enabled(&self) -> bool {
        self.debug_logging && self.events_enabled
    }

    /// An event of the Events category, shown only when debug logging is on for it.
    pub fn event(&self, message: &str) {
        if self.events_enabled() {
            self.emit(fmi2Status::OK, Category::Events, message);
        }
    }

    fn emit(&self, status: fmi2Status, category: Category, message: &str) {
        let category = c_text(category.name());
        let message = c_text(message);
        match self.sink {
            Sink::Fmi2(Some(logger), environment) => {
                // SAFETY: the logger is the importer's function from the callbacks struct it
                // passed to fmi2Instantiate, valid for the instance's lifetime (FMI 2.0,
                // 2.1.5); every string argument is NUL-terminated and outlives the call; the
                // format "%s" consumes exactly the one variadic argument, a `const char*`.
                unsafe {
                    logger(
                        environment,
                        self.instance_name.as_ptr(),
                        status,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Sink::Fmi3(Some(log_message), environment) => {
                // SAFETY: the importer's logMessage from fmi3InstantiateCoSimulation, valid
                // for the instance's lifetime; both strings are NUL-terminated and outlive
                // the call. fmi3Status numbers the statuses as fmi2Status does.
                unsafe {
                    log_message(
                        environment,
                        fmi3Status(status.0),
                        category.as_ptr(),
                        message.as_ptr(),
                    )
                };
            }
            Sink::Fmi2(None, _) | Sink::Fmi3(None, _) => {}
        }
    }
}

impl crate::model::Log for Logger {
    fn warning(&self, message: &str) {
        Logger::warning(self, message);
    }

    fn event(&self, message: &str) {
        Logger::event(self, message);
    }

    fn events_enabled(&self) -> bool {
        Logger::events_enabled(self)
    }
}
