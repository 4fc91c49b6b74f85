//! One FMU instance of a model `M` ([`Fmi2Model`]): its identity (name, resource location), the
//! master's logger, the state machine state, the model and the FMU states it handed out.

use std::ffi::{CStr, CString};

use super::description::LOG_CATEGORIES;
use super::shell::{Fmi2Model, ShellError};
use super::state::ModelState;
use super::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use crate::fmu_states::{FmuStates, StateNames};

/// Tag at the start of every live [`Instance`], checked on each call to catch a pointer that
/// is not an instance (e.g. an FMU state passed as component). Cleared on free.
pub const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"FOPIDins");

/// The master's logger with its componentEnvironment.
#[derive(Debug, Clone, Copy)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
}

// SAFETY: the environment pointer is never dereferenced by the FMU, only handed back to the
// master's logger, and FMI 2.0 allows an instance (with its callbacks) to be called from any
// thread as long as calls do not overlap; the master guarantees the latter.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger calling `callback` with `environment` as its first argument.
    pub fn new(callback: fmi2CallbackLogger, environment: fmi2ComponentEnvironment) -> Self {
        Logger {
            callback,
            environment,
        }
    }

    /// Call the master's logger. The message is passed as the argument of a `"%s"` format, so
    /// user text is never interpreted as a printf format.
    pub fn log(&self, instance_name: &CStr, status: fmi2Status, category: &str, message: &str) {
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        // SAFETY: `callback` is the master's non-NULL logger from fmi2CallbackFunctions,
        // called with the standard's argument types: NUL-terminated strings that live for the
        // duration of the call, the master's own environment pointer, and a "%s" format whose
        // single variadic argument is a NUL-terminated string.
        unsafe {
            (self.callback)(
                self.environment,
                instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// Which of [`LOG_CATEGORIES`] the `categories` argument of fmi2/fmi3SetDebugLogging lists:
/// (`logEvents`, `logStatusError`). A NULL entry or an unknown name is an error naming its
/// index (and the known names).
pub fn listed_log_categories(categories: &[Option<&CStr>]) -> Result<(bool, bool), ShellError> {
    let mut listed = (false, false);
    for (i, category) in categories.iter().enumerate() {
        let Some(category) = category else {
            return Err(ShellError::NullPointer {
                argument: "categories",
                detail: format!(" at index {i}"),
            });
        };
        match category.to_bytes() {
            b"logEvents" => listed.0 = true,
            b"logStatusError" => listed.1 = true,
            other => {
                let names: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                return Err(ShellError::BadArgument(format!(
                    "unknown log category \"{}\" at index {i} (known: {})",
                    String::from_utf8_lossy(other),
                    names.join(", ")
                )));
            }
        }
    }
    Ok(listed)
}

/// An in-memory FMU state (`fmi2FMUstate` points at one of these, owned by the instance).
pub type SavedState<M> = crate::fmu_states::SavedState<ModelState, M>;

/// FMI 2.0's spelling of the FMU-state names in messages.
static STATE_NAMES: StateNames = StateNames {
    handle: "FMUstate",
    get: "fmi2GetFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
};

/// An FMU instance; `fmi2Component` is a `Box<Instance<M>>` turned into a raw pointer.
#[derive(Debug)]
pub struct Instance<M> {
    /// [`INSTANCE_MAGIC`] while alive.
    pub magic: u64,
    /// Copy of the instance name given to fmi2Instantiate.
    pub name: CString,
    /// Copy of fmuResourceLocation (given to [`Fmi2Model::instantiate`], also on reset).
    pub resource_location: Option<String>,
    /// The master's logger.
    pub logger: Logger,
    /// Category `logEvents` enabled.
    pub log_events: bool,
    /// Category `logStatusError` enabled.
    pub log_errors: bool,
    /// State machine state.
    pub state: ModelState,
    /// The model.
    pub model: M,
    /// FMU states handed out by this instance, by address (the `fmi2FMUstate` value).
    pub fmu_states: FmuStates<ModelState, M>,
    /// The strings of the last fmi2GetString (valid until the next call, FMI 2.0 §2.1.7).
    pub strings: Vec<CString>,
}

impl<M: Fmi2Model> Instance<M> {
    /// A fresh instance in state Instantiated (the model's error if it cannot be made, e.g.
    /// from a missing resource).
    pub fn new(
        name: CString,
        resource_location: Option<String>,
        logger: Logger,
        logging_on: bool,
    ) -> Result<Self, ShellError> {
        let model = M::instantiate(resource_location.as_deref())?;
        Ok(Instance {
            magic: INSTANCE_MAGIC,
            name,
            resource_location,
            logger,
            log_events: logging_on,
            log_errors: true,
            state: ModelState::Instantiated,
            model,
            fmu_states: FmuStates::new(&STATE_NAMES),
            strings: Vec::new(),
        })
    }

    /// Log under category `logEvents` (if enabled).
    pub fn log_event(&self, message: &str) {
        if self.log_events {
            self.logger
                .log(&self.name, super::types::fmi2OK, "logEvents", message);
        }
    }

    /// Log an error under `logStatusError` (if enabled).
    pub fn log_error(&self, message: &str) {
        if self.log_errors {
            self.logger.log(
                &self.name,
                super::types::fmi2Error,
                "logStatusError",
                message,
            );
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, `logging_on` applies to all of them.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[Option<&CStr>],
    ) -> Result<(), ShellError> {
        let (events, errors) = if categories.is_empty() {
            (true, true)
        } else {
            listed_log_categories(categories)?
        };
        if events {
            self.log_events = logging_on;
        }
        if errors {
            self.log_errors = logging_on;
        }
        Ok(())
    }

    /// `fmi2Reset`: back to Instantiated with all start values (FMU states stay valid).
    pub fn reset(&mut self) -> Result<(), ShellError> {
        self.model = M::instantiate(self.resource_location.as_deref())?;
        self.state = ModelState::Instantiated;
        Ok(())
    }

    /// Store a snapshot; reuse `existing` (a live state of this instance) if given.
    pub fn save_state(&mut self, existing: usize) -> Result<usize, ShellError> {
        let saved = SavedState {
            state: self.state,
            model: self.model.clone(),
        };
        self.fmu_states
            .save(existing, saved)
            .map_err(ShellError::BadFmuState)
    }

    /// A live FMU state of this instance.
    pub fn saved_state(&self, handle: usize) -> Result<&SavedState<M>, ShellError> {
        self.fmu_states.get(handle).map_err(ShellError::BadFmuState)
    }

    /// `fmi2SetFMUstate`'s body: state and model become those of the live state `handle`.
    pub fn restore_state(&mut self, handle: usize) -> Result<(), ShellError> {
        let saved = self
            .fmu_states
            .get(handle)
            .map_err(ShellError::BadFmuState)?;
        saved.restore_into(&mut self.state, &mut self.model);
        Ok(())
    }
}
