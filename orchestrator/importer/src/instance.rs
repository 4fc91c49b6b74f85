//! One FMU instance ([`Instance`]) and its log sink.

use std::collections::VecDeque;
use std::ffi::{CString, c_int, c_void};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use super::Fmu;
use super::error::{FmiError, LogRecord, Status};
use super::ffi::{self, fmi2CallbackFunctions, fmi2CoSimulation, fmi2False, fmi2Status, fmi2True};

/// How many log records an instance keeps before dropping the oldest.
const LOG_CAPACITY: usize = 4096;

/// Where the logger callback puts the messages of one instance (its `componentEnvironment`).
#[derive(Debug)]
pub(crate) struct LogSink {
    /// Sequence number the next record will get.
    next_sequence: AtomicU64,
    records: Mutex<VecDeque<(u64, LogRecord)>>,
}

impl LogSink {
    fn new() -> Self {
        LogSink {
            next_sequence: AtomicU64::new(0),
            records: Mutex::new(VecDeque::new()),
        }
    }

    fn lock(&self) -> MutexGuard<'_, VecDeque<(u64, LogRecord)>> {
        // A poisoned lock only means a panic elsewhere while pushing; the queue is still valid.
        self.records.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Sends a record to the `log` crate: target `fmu`, level `debug` (the CLI's `-vv`). Errors
    /// are also returned to the caller inside [`FmiError`], so they are not logged louder here.
    pub(crate) fn forward_to_log(record: &LogRecord) {
        log::debug!(target: "fmu", "{record}");
    }

    /// Stores a record (dropping the oldest beyond [`LOG_CAPACITY`]) and forwards it to `log`.
    pub(crate) fn push(&self, record: LogRecord) {
        Self::forward_to_log(&record);
        let mut records = self.lock();
        let sequence = self.next_sequence.fetch_add(1, Ordering::SeqCst);
        records.push_back((sequence, record));
        while records.len() > LOG_CAPACITY {
            records.pop_front();
        }
    }

    /// The sequence number the next record will get (a mark taken before a call).
    fn mark(&self) -> u64 {
        self.next_sequence.load(Ordering::SeqCst)
    }

    /// Copies of the records logged since `mark`.
    fn since(&self, mark: u64) -> Vec<LogRecord> {
        if self.mark() == mark {
            return Vec::new();
        }
        self.lock()
            .iter()
            .filter(|(sequence, _)| *sequence >= mark)
            .map(|(_, record)| record.clone())
            .collect()
    }

    fn take_all(&self) -> Vec<LogRecord> {
        self.lock().drain(..).map(|(_, record)| record).collect()
    }
}

/// Where an instance is in the FMI 2.0 co-simulation state machine (FMI 2.0 section 4.2.4), as
/// far as the importer needs to know: to terminate before freeing, and to stop after fmi2Fatal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lifecycle {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

/// One FMU instance. Holds an `Arc<Fmu>`, so the shared library and the unpacked directory
/// outlive it. `Send` (it may move to another thread, e.g. a PSO worker) but not `Sync`: FMI
/// 2.0 allows one call at a time per instance, from any thread, and `&mut self` on every call
/// enforces the "one at a time". Dropping it calls `fmi2Terminate` (when the instance is
/// initialised) and `fmi2FreeInstance`.
pub struct Instance {
    component: NonNull<c_void>,
    state: Lifecycle,
    name: String,
    fmu: Arc<Fmu>,
    // The FMU may keep pointers to these until fmi2FreeInstance: they are boxed (stable
    // addresses) and dropped only after it (see Drop).
    _callbacks: Box<fmi2CallbackFunctions>,
    sink: Box<LogSink>,
    _name_c: CString,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("model", &self.fmu.model_description().model_name)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

// SAFETY: an FMI 2.0 component is not tied to the thread that created it: the standard lets a
// master call an instance from any thread as long as calls on one instance do not overlap
// (section 2.1.5 "thread safety"). Every call here takes `&mut self`, so overlapping calls on
// one Instance are impossible without a `Sync` wrapper, and `Instance` is not `Sync`. The
// callbacks struct and the log sink it points at are heap allocations owned by the instance;
// the sink is `Sync` (a Mutex), so the FMU may log from any thread.
unsafe impl Send for Instance {}

/// Converts `&str` to a C string, naming the argument if it contains a NUL byte.
fn c_string(function: &'static str, what: &str, value: &str) -> Result<CString, FmiError> {
    CString::new(value).map_err(|_| FmiError::NulInString {
        function,
        what: what.to_string(),
        value: value.to_string(),
    })
}

fn check_lengths(
    function: &'static str,
    value_references: usize,
    values: usize,
) -> Result<(), FmiError> {
    if value_references == values {
        Ok(())
    } else {
        Err(FmiError::LengthMismatch {
            function,
            value_references,
            values,
        })
    }
}

impl Instance {
    pub(super) fn new(
        fmu: &Arc<Fmu>,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Self, FmiError> {
        const F: &str = "fmi2Instantiate";
        let md = fmu.model_description();
        let name_c = c_string(F, "instanceName", instance_name)?;
        let guid = c_string(F, "guid", &md.guid)?;
        let resource_location = c_string(F, "fmuResourceLocation", fmu.resource_location())?;
        let once_only = fmu
            .co_simulation()
            .can_be_instantiated_only_once_per_process;
        if once_only
            && fmu
                .live_instances
                .compare_exchange(0, 1, Ordering::SeqCst, Ordering::SeqCst)
                .is_err()
        {
            return Err(FmiError::OnlyOncePerProcess {
                model: md.model_name.clone(),
            });
        } else if !once_only {
            fmu.live_instances.fetch_add(1, Ordering::SeqCst);
        }
        ffi::install_receiver();
        let sink = Box::new(LogSink::new());
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(ffi::fopid_importer_logger),
            allocateMemory: Some(ffi::calloc),
            freeMemory: Some(ffi::free),
            stepFinished: None,
            componentEnvironment: (&*sink as *const LogSink).cast_mut().cast(),
        });
        // SAFETY: every pointer argument is a NUL-terminated string or the callbacks struct,
        // all owned by this function and then by the Instance, so they stay valid for as long
        // as the FMU may use them (until fmi2FreeInstance). The callbacks follow the FMI 2.0
        // signatures (the logger is the C shim, memory functions are libc's calloc/free).
        let component = unsafe {
            (fmu.functions.instantiate)(
                name_c.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resource_location.as_ptr(),
                &*callbacks,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        let Some(component) = NonNull::new(component) else {
            fmu.live_instances.fetch_sub(1, Ordering::SeqCst);
            return Err(FmiError::InstantiateFailed {
                instance: instance_name.to_string(),
                model: md.model_name.clone(),
                messages: sink.take_all(),
            });
        };
        Ok(Instance {
            component,
            state: Lifecycle::Instantiated,
            name: instance_name.to_string(),
            fmu: Arc::clone(fmu),
            _callbacks: callbacks,
            sink,
            _name_c: name_c,
        })
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Arc<Fmu> {
        &self.fmu
    }

    /// The value reference of the variable named `name` (error naming it if there is none).
    pub fn value_reference(&self, name: &str) -> Result<u32, FmiError> {
        self.fmu.value_reference(name)
    }

    /// The messages the FMU logged so far (drained: each is returned once). They are also
    /// forwarded to the `log` crate (target `fmu`, level `debug`) as they arrive. At most the
    /// last 4096 are kept.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.sink.take_all()
    }

    /// Refuses any call once the FMU said fmi2Fatal (FMI 2.0 forbids further calls).
    fn usable(&self, function: &'static str) -> Result<(), FmiError> {
        if self.state == Lifecycle::Fatal {
            Err(FmiError::AfterFatal {
                function,
                instance: self.name.clone(),
            })
        } else {
            Ok(())
        }
    }

    /// Maps a returned status: OK → Ok; Warning → Ok plus a warning on the `log` crate;
    /// anything else → [`FmiError::Status`] with the messages logged since `mark`.
    fn check(
        &mut self,
        function: &'static str,
        mark: u64,
        raw: fmi2Status,
    ) -> Result<(), FmiError> {
        let status = Status::from_raw(raw);
        match status {
            Status::Ok => return Ok(()),
            Status::Warning => {
                let messages = self.sink.since(mark);
                let text: Vec<&str> = messages.iter().map(|r| r.message.as_str()).collect();
                log::warn!(
                    "{function} returned fmi2Warning for instance '{}': {}",
                    self.name,
                    if text.is_empty() {
                        "(no message)".to_string()
                    } else {
                        text.join(" | ")
                    }
                );
                return Ok(());
            }
            Status::Discard => {}
            Status::Fatal => self.state = Lifecycle::Fatal,
            Status::Error | Status::Pending | Status::Unknown(_) => self.state = Lifecycle::Error,
        }
        Err(FmiError::Status {
            function,
            status,
            instance: self.name.clone(),
            messages: self.sink.since(mark),
        })
    }

    /// Runs one FMI call: refuses after fatal, marks the log, maps the status, and moves the
    /// lifecycle to `next` on success.
    fn call(
        &mut self,
        function: &'static str,
        next: Option<Lifecycle>,
        f: impl FnOnce(&ffi::Functions, ffi::fmi2Component) -> fmi2Status,
    ) -> Result<(), FmiError> {
        self.usable(function)?;
        let mark = self.sink.mark();
        let raw = f(&self.fmu.functions, self.component.as_ptr());
        self.check(function, mark, raw)?;
        if let Some(next) = next {
            self.state = next;
        }
        Ok(())
    }

    /// Runs one FMI call that takes only the component (`pick` chooses it from the table):
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`,
    /// `fmi2Reset`, `fmi2CancelStep`.
    fn call_component_fn(
        &mut self,
        function: &'static str,
        next: Option<Lifecycle>,
        pick: impl FnOnce(&ffi::Functions) -> ffi::ComponentFn,
    ) -> Result<(), FmiError> {
        self.call(function, next, |f, c| {
            // SAFETY: `c` is this instance's live component, the only argument.
            unsafe { pick(f)(c) }
        })
    }

    /// `fmi2SetDebugLogging`: turns logging on/off for the given categories (all when empty).
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2SetDebugLogging";
        let owned = categories
            .iter()
            .map(|c| c_string(F, "category", c))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<ffi::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call(F, None, |f, c| {
            // SAFETY: `pointers` holds `pointers.len()` valid C strings owned by `owned`,
            // alive for the duration of the call.
            unsafe {
                (f.set_debug_logging)(
                    c,
                    if logging_on { fmi2True } else { fmi2False },
                    pointers.len(),
                    pointers.as_ptr(),
                )
            }
        })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
        self.call("fmi2SetupExperiment", None, |f, c| {
            // SAFETY: plain values only; `c` is this instance's live component.
            unsafe {
                (f.setup_experiment)(
                    c,
                    tolerance.is_some() as c_int,
                    tolerance.unwrap_or(0.0),
                    start_time,
                    stop_time.is_some() as c_int,
                    stop_time.unwrap_or(0.0),
                )
            }
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.call_component_fn(
            "fmi2EnterInitializationMode",
            Some(Lifecycle::InitializationMode),
            |f| f.enter_initialization_mode,
        )
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.call_component_fn(
            "fmi2ExitInitializationMode",
            Some(Lifecycle::StepComplete),
            |f| f.exit_initialization_mode,
        )
    }

    /// Calls one `fmi2Set<Type>` (`pick` chooses it from the table) after checking that
    /// `vr.len()` equals `values.len()` (else an error and no call).
    fn set_values<T>(
        &mut self,
        function: &'static str,
        pick: impl FnOnce(&ffi::Functions) -> ffi::SetValuesFn<T>,
        vr: &[u32],
        values: &[T],
    ) -> Result<(), FmiError> {
        check_lengths(function, vr.len(), values.len())?;
        self.call(function, None, |f, c| {
            // SAFETY: both slices have vr.len() elements (checked) and outlive the call; `pick`
            // returns the setter of `T`'s FMI type.
            unsafe { pick(f)(c, vr.as_ptr(), vr.len(), values.as_ptr()) }
        })
    }

    /// Calls one `fmi2Get<Type>` (`pick` chooses it from the table) after checking that
    /// `vr.len()` equals `values.len()` (else an error and no call).
    fn get_values<T>(
        &mut self,
        function: &'static str,
        pick: impl FnOnce(&ffi::Functions) -> ffi::GetValuesFn<T>,
        vr: &[u32],
        values: &mut [T],
    ) -> Result<(), FmiError> {
        check_lengths(function, vr.len(), values.len())?;
        self.call(function, None, |f, c| {
            // SAFETY: `values` has room for vr.len() elements (checked); both outlive the call;
            // `pick` returns the getter of `T`'s FMI type.
            unsafe { pick(f)(c, vr.as_ptr(), vr.len(), values.as_mut_ptr()) }
        })
    }

    /// `fmi2SetReal`; `vr.len()` must equal `values.len()` (else an error and no call).
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.set_values("fmi2SetReal", |f| f.set_real, vr, values)
    }

    /// `fmi2GetReal`; `vr.len()` must equal `values.len()` (else an error and no call).
    pub fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.get_values("fmi2GetReal", |f| f.get_real, vr, values)
    }

    /// `fmi2SetInteger` (also for Enumeration variables).
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.set_values("fmi2SetInteger", |f| f.set_integer, vr, values)
    }

    /// `fmi2GetInteger` (also for Enumeration variables).
    pub fn get_integer(&mut self, vr: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.get_values("fmi2GetInteger", |f| f.get_integer, vr, values)
    }

    /// `fmi2SetBoolean` (`true` → `fmi2True`).
    pub fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<(), FmiError> {
        let raw: Vec<ffi::fmi2Boolean> = values
            .iter()
            .map(|&b| if b { fmi2True } else { fmi2False })
            .collect();
        self.set_values("fmi2SetBoolean", |f| f.set_boolean, vr, &raw)
    }

    /// `fmi2GetBoolean` (any non-zero `fmi2Boolean` → `true`).
    pub fn get_boolean(&mut self, vr: &[u32], values: &mut [bool]) -> Result<(), FmiError> {
        let mut raw: Vec<ffi::fmi2Boolean> = vec![fmi2False; values.len()];
        self.get_values("fmi2GetBoolean", |f| f.get_boolean, vr, &mut raw)?;
        for (value, raw) in values.iter_mut().zip(raw) {
            *value = raw != fmi2False;
        }
        Ok(())
    }

    /// `fmi2SetString`; a string with a NUL byte is an error (no call made).
    pub fn set_string(&mut self, vr: &[u32], values: &[&str]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetString";
        check_lengths(F, vr.len(), values.len())?;
        let owned = values
            .iter()
            .zip(vr)
            .map(|(v, r)| c_string(F, &format!("the value for value reference {r}"), v))
            .collect::<Result<Vec<_>, _>>()?;
        // The pointers are those of `owned`, valid C strings alive during the call.
        let pointers: Vec<ffi::fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        self.set_values(F, |f| f.set_string, vr, &pointers)
    }

    /// `fmi2GetString`: the strings are copied at once (the FMU's buffers are only valid until
    /// its next call).
    pub fn get_string(&mut self, vr: &[u32], values: &mut [String]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetString";
        let mut pointers: Vec<ffi::fmi2String> = vec![std::ptr::null(); values.len()];
        self.get_values(F, |f| f.get_string, vr, &mut pointers)?;
        for ((value, &pointer), &r) in values.iter_mut().zip(&pointers).zip(vr) {
            if pointer.is_null() {
                return Err(FmiError::NullString {
                    function: F,
                    value_reference: r,
                });
            }
            // SAFETY: non-NULL, NUL-terminated (FMI 2.0), valid until the FMU's next call,
            // and copied before any other call.
            *value = unsafe { ffi::string_from_c(pointer) };
        }
        Ok(())
    }

    /// `fmi2DoStep` from `current_communication_point` over `communication_step`.
    /// fmi2Discard (the FMU could not complete the step) is an error whose
    /// [`FmiError::is_discard`] is true; the instance is then in "step failed" and may still be
    /// read, terminated or reset.
    pub fn do_step(
        &mut self,
        current_communication_point: f64,
        communication_step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2DoStep";
        let result = self.call(F, Some(Lifecycle::StepComplete), |f, c| {
            // SAFETY: plain values only; `c` is this instance's live component.
            unsafe {
                (f.do_step)(
                    c,
                    current_communication_point,
                    communication_step,
                    if no_set_fmu_state_prior {
                        fmi2True
                    } else {
                        fmi2False
                    },
                )
            }
        });
        if let Err(error) = &result
            && error.is_discard()
        {
            self.state = Lifecycle::StepFailed;
        }
        result
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: after a discarded step, the time up to
    /// which the FMU did integrate.
    pub fn last_successful_time(&mut self) -> Result<f64, FmiError> {
        let mut time = f64::NAN;
        self.call("fmi2GetRealStatus", None, |f, c| {
            // SAFETY: `time` is a valid f64 out-pointer for the call; kind 2 is
            // fmi2LastSuccessfulTime.
            unsafe { (f.get_real_status)(c, 2, &mut time) }
        })?;
        Ok(time)
    }

    /// `fmi2CancelStep` (only meaningful for asynchronous steps, which this importer never
    /// starts; provided for completeness).
    pub fn cancel_step(&mut self) -> Result<(), FmiError> {
        self.call_component_fn("fmi2CancelStep", None, |f| f.cancel_step)
    }

    /// Calls `fmi2SetRealInputDerivatives` or `fmi2GetRealOutputDerivatives` (`pick` chooses
    /// it from the table) after checking that `order` and the `values_len` values behind
    /// `values` have `vr.len()` elements each (else an error and no call).
    fn call_real_derivatives<P>(
        &mut self,
        function: &'static str,
        pick: impl FnOnce(&ffi::Functions) -> ffi::RealDerivativesFn<P>,
        vr: &[u32],
        order: &[i32],
        values_len: usize,
        values: P,
    ) -> Result<(), FmiError> {
        check_lengths(function, vr.len(), order.len())?;
        check_lengths(function, vr.len(), values_len)?;
        self.call(function, None, |f, c| {
            // SAFETY: `vr` and `order` have vr.len() elements and `values` points at the first
            // of the caller's values_len == vr.len() values (checked); all outlive the call.
            unsafe { pick(f)(c, vr.as_ptr(), vr.len(), order.as_ptr(), values) }
        })
    }

    /// `fmi2SetRealInputDerivatives`: `order[i]`-th time derivative `values[i]` of input
    /// `vr[i]`; the three slices must have one length.
    pub fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> Result<(), FmiError> {
        self.call_real_derivatives(
            "fmi2SetRealInputDerivatives",
            |f| f.set_real_input_derivatives,
            vr,
            order,
            values.len(),
            values.as_ptr(),
        )
    }

    /// `fmi2GetRealOutputDerivatives`; the three slices must have one length.
    pub fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        values: &mut [f64],
    ) -> Result<(), FmiError> {
        self.call_real_derivatives(
            "fmi2GetRealOutputDerivatives",
            |f| f.get_real_output_derivatives,
            vr,
            order,
            values.len(),
            values.as_mut_ptr(),
        )
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J · dv_known` for the unknowns `v_unknown`
    /// and knowns `v_known`; lengths are checked pairwise.
    pub fn get_directional_derivative(
        &mut self,
        v_unknown: &[u32],
        v_known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        check_lengths(F, v_known.len(), dv_known.len())?;
        check_lengths(F, v_unknown.len(), dv_unknown.len())?;
        if !self.fmu.co_simulation().provides_directional_derivative {
            return Err(FmiError::NotSupported {
                function: F,
                capability: "providesDirectionalDerivative",
                model: self.fmu.model_description().model_name.clone(),
            });
        }
        self.call(F, None, |f, c| {
            // SAFETY: each slice pair has matching lengths (checked) and outlives the call.
            unsafe {
                (f.get_directional_derivative)(
                    c,
                    v_unknown.as_ptr(),
                    v_unknown.len(),
                    v_known.as_ptr(),
                    v_known.len(),
                    dv_known.as_ptr(),
                    dv_unknown.as_mut_ptr(),
                )
            }
        })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.call_component_fn("fmi2Terminate", Some(Lifecycle::Terminated), |f| {
            f.terminate
        })
    }

    /// `fmi2Reset`: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.call_component_fn("fmi2Reset", Some(Lifecycle::Instantiated), |f| f.reset)
    }

    fn require_state_serialization(&self, function: &'static str) -> Result<(), FmiError> {
        let cs = self.fmu.co_simulation();
        let missing = if !cs.can_get_and_set_fmu_state {
            Some("canGetAndSetFMUstate")
        } else if !cs.can_serialize_fmu_state {
            Some("canSerializeFMUstate")
        } else {
            None
        };
        match missing {
            Some(capability) => Err(FmiError::NotSupported {
                function,
                capability,
                model: self.fmu.model_description().model_name.clone(),
            }),
            None => Ok(()),
        }
    }

    /// `fmi2GetFMUstate` + `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate` +
    /// `fmi2FreeFMUstate`: the instance's state as bytes (format defined by the FMU).
    pub fn serialize_fmu_state(&mut self) -> Result<Vec<u8>, FmiError> {
        self.require_state_serialization("fmi2SerializeFMUstate")?;
        let mut state: ffi::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2GetFMUstate", None, |f, c| {
            // SAFETY: `state` is NULL, so the FMU allocates a new state and stores it there.
            unsafe { (f.get_fmu_state)(c, &mut state) }
        })?;
        let result = self.serialize_state(state);
        self.free_state_after(state, result)
    }

    /// `fmi2FreeFMUstate` of a state this instance made (unless NULL or the instance is
    /// fatal), after the calls that used it returned `result`: `result` if it is an error,
    /// else the error of freeing, if any.
    fn free_state_after<T>(
        &mut self,
        mut state: ffi::fmi2FMUstate,
        result: Result<T, FmiError>,
    ) -> Result<T, FmiError> {
        if !state.is_null() && self.state != Lifecycle::Fatal {
            let freed = self.call("fmi2FreeFMUstate", None, |f, c| {
                // SAFETY: `state` was made by fmi2GetFMUstate or fmi2DeSerializeFMUstate of
                // this instance and is freed exactly once (here; the callers drop it after).
                unsafe { (f.free_fmu_state)(c, &mut state) }
            });
            if result.is_ok() {
                freed?;
            }
        }
        result
    }

    fn serialize_state(&mut self, state: ffi::fmi2FMUstate) -> Result<Vec<u8>, FmiError> {
        let mut size = 0usize;
        self.call("fmi2SerializedFMUstateSize", None, |f, c| {
            // SAFETY: `state` came from fmi2GetFMUstate of this instance; `size` is a valid
            // out-pointer.
            unsafe { (f.serialized_fmu_state_size)(c, state, &mut size) }
        })?;
        let mut bytes = vec![0u8; size];
        self.call("fmi2SerializeFMUstate", None, |f, c| {
            // SAFETY: `bytes` has exactly `size` writable bytes, as the FMU asked for.
            unsafe { (f.serialize_fmu_state)(c, state, bytes.as_mut_ptr().cast(), size) }
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` + `fmi2SetFMUstate` + `fmi2FreeFMUstate`: restores a state
    /// made by [`Instance::serialize_fmu_state`] (of an instance of the same FMU).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<(), FmiError> {
        self.require_state_serialization("fmi2DeSerializeFMUstate")?;
        let mut state: ffi::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2DeSerializeFMUstate", None, |f, c| {
            // SAFETY: `bytes` is valid for bytes.len() bytes during the call; `state` is a
            // valid out-pointer, NULL so that the FMU allocates.
            unsafe { (f.de_serialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut state) }
        })?;
        let result = self.call("fmi2SetFMUstate", None, |f, c| {
            // SAFETY: `state` was just made by this instance's fmi2DeSerializeFMUstate.
            unsafe { (f.set_fmu_state)(c, state) }
        });
        self.free_state_after(state, result)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.state == Lifecycle::Fatal {
            // FMI 2.0: after fmi2Fatal no function may be called, not even fmi2FreeInstance;
            // the instance's memory is leaked on purpose.
            log::warn!(
                "instance '{}' is not freed: it returned fmi2Fatal earlier",
                self.name
            );
        } else {
            if matches!(self.state, Lifecycle::StepComplete | Lifecycle::StepFailed)
                && let Err(error) = self.terminate()
            {
                log::warn!("while dropping instance '{}': {error}", self.name);
            }
            if self.state != Lifecycle::Fatal {
                // SAFETY: the component is live (freed only here, once); the callbacks and the
                // log sink it may use are still owned by `self` and dropped after this call.
                unsafe { (self.fmu.functions.free_instance)(self.component.as_ptr()) };
            }
        }
        self.fmu.live_instances.fetch_sub(1, Ordering::SeqCst);
    }
}
