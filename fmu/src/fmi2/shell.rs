//! The contract between the generic FMI 2.0 shell and one model (the split of the Modelica
//! Reference FMUs: one generic layer, a small part per model).
//!
//! The shell ([`super::instance`], [`super::exports`]) owns the state machine
//! ([`super::state`]), logging, the checks of every C argument, value-reference lookup in the
//! model's table, the FMU states and their serialised framing. A model brings its variable
//! table ([`Fmi2Model::variables`]), its start values, and what happens on get, set,
//! initialisation and `fmi2DoStep`. Models implement [`Fmi2Model`] without any FFI; a cdylib
//! turns one into an FMU binary with [`crate::export_fmi2!`].

use std::path::PathBuf;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::description::{
    Causality, DefaultExperiment, OutputDependencies, Unit, Value, VarType, Variability, Variable,
};
use super::state::ModelState;

/// An error of an FMI call, shown to the master through the logger. The messages name the
/// offending variable, value reference or argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShellError {
    /// The call is not allowed in the current state (FMI 2.0 calling sequence).
    #[error("Illegal call sequence: {function} is not allowed in state {state}")]
    IllegalCallSequence {
        /// C name of the function.
        function: &'static str,
        /// The instance's state.
        state: ModelState,
    },
    /// A NULL pointer where the standard requires a valid one.
    #[error("argument {argument} is NULL{detail}")]
    NullPointer {
        /// Argument name as in the standard.
        argument: &'static str,
        /// Context (e.g. the array length).
        detail: String,
    },
    /// A pointer that is not aligned for its type.
    #[error("argument {argument} is not aligned for its type")]
    Misaligned {
        /// Argument name as in the standard.
        argument: &'static str,
    },
    /// No variable of the requested type has this value reference.
    #[error("unknown value reference {vr}{hint}")]
    UnknownValueReference {
        /// The value reference.
        vr: u32,
        /// What was expected / what it actually is.
        hint: String,
    },
    /// A variable that cannot be set now (output, fixed parameter after initialisation).
    #[error("{name} (value reference {vr}) cannot be set: {reason}")]
    NotSettable {
        /// Variable name.
        name: &'static str,
        /// Value reference.
        vr: u32,
        /// Why.
        reason: String,
    },
    /// A NaN or infinite input.
    #[error("input {name} = {value} is not a finite number")]
    NotFiniteInput {
        /// Variable name.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A model's own error (its message names what was wrong).
    #[error("{0}")]
    Model(String),
    /// An argument outside its valid range.
    #[error("{0}")]
    BadArgument(String),
    /// An FMU state that cannot be used (garbage bytes, other FMU, version).
    #[error("FMU state rejected: {0}")]
    BadFmuState(String),
    /// A feature this FMU does not provide.
    #[error("not supported by {model}: {what}")]
    Unsupported {
        /// The model identifier.
        model: &'static str,
        /// What is not provided.
        what: &'static str,
    },
    /// A panic inside the FMU (a bug); the instance is put in state Error.
    #[error("internal error (caught panic): {0}")]
    Panic(String),
}

/// One model behind the generic FMI 2.0 Co-Simulation shell.
///
/// The shell calls these only in states where the standard allows the call, and only with
/// variables of the right type from [`Fmi2Model::variables`].
pub trait Fmi2Model: Clone + Send + Sized + 'static {
    /// The model's name for its quantities (the `id` of its table rows).
    type Id: Copy + Eq + std::fmt::Debug + Send + Sync + 'static;
    /// The serialised form of the model (inside the shell's versioned FMU-state framing).
    type Snapshot: Serialize + DeserializeOwned;

    /// `CoSimulation/@modelIdentifier`: also the binary's and the model's name.
    const MODEL_IDENTIFIER: &'static str;
    /// `fmiModelDescription/@description`.
    const DESCRIPTION: &'static str;
    /// First bytes of every serialised FMU state of this model.
    const STATE_MAGIC: [u8; 8];
    /// Version of the serialised FMU-state body written by this build.
    const STATE_FORMAT_VERSION: u32;

    /// Every variable, in `<ModelVariables>` order (index = position + 1). A model's table
    /// may depend on its configuration (e.g. one output per range ray of the world it loaded),
    /// but never changes after [`Fmi2Model::instantiate`].
    fn variables(&self) -> &[Variable<Self::Id>];
    /// `fmiModelDescription/@guid`, checked by `fmi2Instantiate` and in FMU states. It
    /// identifies the variable table, so a model whose table depends on its configuration
    /// derives it from the table ([`crate::fmi2::description::table_guid`]).
    fn guid(&self) -> String;
    /// The variable with value reference `vr`, whatever its type.
    fn by_value_reference(&self, vr: u32) -> Option<&Variable<Self::Id>> {
        self.variables().iter().find(|v| v.value_reference == vr)
    }
    /// The `<UnitDefinitions>`.
    fn units(&self) -> &[Unit];
    /// `DefaultExperiment`: start time, stop time if any, step size.
    fn default_experiment(&self) -> DefaultExperiment;
    /// The start value of a Real, Integer or Boolean variable (None for calculated outputs).
    fn start(&self, var: &Variable<Self::Id>) -> Option<Value>;
    /// The start value of a String variable.
    fn string_start(&self, var: &Variable<Self::Id>) -> Option<String> {
        let _ = var;
        None
    }
    /// What an output depends on directly within a step.
    fn output_dependencies(&self, var: &Variable<Self::Id>) -> OutputDependencies;

    /// A model with every start value, for an instance whose `fmuResourceLocation` is
    /// `resources` (a `file://` URI, or None). Also what `fmi2Reset` returns to.
    fn instantiate(resources: Option<&str>) -> Result<Self, ShellError>;
    /// `fmi2SetupExperiment`: start time and optional stop time.
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError>;
    /// `fmi2ExitInitializationMode`: check the parameters and build what runs.
    fn exit_initialization(&mut self) -> Result<(), ShellError>;
    /// What the `logEvents` line of a successful `fmi2ExitInitializationMode` says.
    fn initialization_summary(&self) -> String;
    /// Read a Real, Integer or Boolean variable.
    fn get(&mut self, var: &Variable<Self::Id>) -> Result<Value, ShellError>;
    /// Write a Real, Integer or Boolean variable, in instance state `state`.
    fn set(
        &mut self,
        var: &Variable<Self::Id>,
        value: Value,
        state: ModelState,
    ) -> Result<(), ShellError>;
    /// Read a String variable.
    fn get_string(&self, var: &Variable<Self::Id>) -> Result<String, ShellError> {
        Err(ShellError::Model(format!(
            "{} has no String variable {}",
            Self::MODEL_IDENTIFIER,
            var.name
        )))
    }
    /// Write a String variable, in instance state `state`.
    fn set_string(
        &mut self,
        var: &Variable<Self::Id>,
        value: &str,
        state: ModelState,
    ) -> Result<(), ShellError> {
        let _ = (value, state);
        Err(ShellError::Model(format!(
            "{} has no String variable {}",
            Self::MODEL_IDENTIFIER,
            var.name
        )))
    }
    /// `fmi2DoStep(t, h)`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError>;
    /// Messages the model wants logged under `logEvents` (taken by the shell after every
    /// successful call; e.g. a verdict reached while computing outputs). None by default.
    fn take_events(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// The current communication point.
    fn time(&self) -> f64;
    /// The model as its serialisable snapshot.
    fn snapshot(&self) -> Self::Snapshot;
    /// The model from a snapshot read back in instance state `state` (checked: a snapshot that
    /// could not have been written by [`Fmi2Model::snapshot`] in that state is refused).
    fn from_snapshot(snapshot: Self::Snapshot, state: ModelState) -> Result<Self, ShellError>;
}

/// The text of a caught panic (both shells log it and return an error status).
pub fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The variable of `model` with value reference `vr` and the type `type_name` calls `ty` (the
/// names of FMI 2.0 or of FMI 3.0), or else the hint of both shells' `UnknownValueReference`:
/// the type of the variable `vr` is, or that `model` has no variable of type `ty` there.
pub fn variable_of_type<M: Fmi2Model>(
    model: &M,
    vr: u32,
    ty: &str,
    type_name: fn(VarType) -> &'static str,
) -> Result<Variable<M::Id>, String> {
    match model.by_value_reference(vr) {
        Some(v) if type_name(v.var_type) == ty => Ok(*v),
        Some(v) => Err(wrong_type_hint(ty, vr, type_name(v.var_type), v.name)),
        None => Err(format!(
            ": {} has no {ty} variable with this value reference",
            M::MODEL_IDENTIFIER
        )),
    }
}

/// The hint of an unknown value reference `vr` (both shells' `UnknownValueReference`) that is
/// the `actual`-typed variable `name` where one of type `ty` was asked for.
pub fn wrong_type_hint(ty: &str, vr: u32, actual: &str, name: &str) -> String {
    format!(": it is not of type {ty} (value reference {vr} is the {actual} variable {name})")
}

/// The `file://` URI (RFC 8089) of an absolute path given as bytes, the form of FMI 2.0's
/// `fmuResourceLocation`: every byte outside RFC 3986's unreserved set and `/` is
/// percent-encoded, so a space is `%20`.
pub fn file_uri(path: &[u8]) -> String {
    let mut uri = String::from("file://");
    for &b in path {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// The directory named by an `fmuResourceLocation` URI (`file:` scheme only; `%XX` escapes
/// decoded). The error names the URI and what is wrong with it.
pub fn resource_dir(uri: &str) -> Result<PathBuf, ShellError> {
    let bad = |why: &str| ShellError::Model(format!("fmuResourceLocation \"{uri}\" {why}"));
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| bad("is not a file: URI"))?;
    // file:///path, file://localhost/path or file:/path
    let path = if let Some(authority) = rest.strip_prefix("//") {
        let slash = authority.find('/').ok_or_else(|| bad("has no path"))?;
        let host = &authority[..slash];
        if !(host.is_empty() || host == "localhost") {
            return Err(bad("names a remote host"));
        }
        &authority[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| bad("has a malformed %-escape"))?;
            decoded.push(hex);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(decoded).map_err(|_| bad("is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(text))
}

/// Relative tolerance of `currentCommunicationPoint` against the end of the previous step
/// (and of the step end against the stop time): 1e-9·max(1, |t|).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// The checks of `fmi2SetupExperiment` every model makes: a finite start time, and a stop time
/// (if defined) that is finite and not before it.
pub fn check_experiment(start: f64, stop: Option<f64>) -> Result<(), ShellError> {
    if !start.is_finite() {
        return Err(ShellError::BadArgument(format!(
            "startTime = {start} is not a finite number"
        )));
    }
    if let Some(stop) = stop
        && !(stop.is_finite() && stop >= start)
    {
        return Err(ShellError::BadArgument(format!(
            "stopTime = {stop} must be a finite number >= startTime = {start}"
        )));
    }
    Ok(())
}

/// The checks of `fmi2DoStep(t, h)` every model makes, for a model whose last step ended at
/// `time` with the stop time `stop`: t finite and equal to `time` (within
/// [`TIME_TOLERANCE`]), h finite and > 0, t + h not past the stop time. Returns t + h.
pub fn check_step(time: f64, stop: Option<f64>, t: f64, h: f64) -> Result<f64, ShellError> {
    use super::description::format_real;
    if !t.is_finite() {
        return Err(ShellError::BadArgument(format!(
            "currentCommunicationPoint = {} is not a finite number",
            format_real(t)
        )));
    }
    if !(h > 0.0 && h.is_finite()) {
        return Err(ShellError::BadArgument(format!(
            "communicationStepSize = {} must be a finite number > 0",
            format_real(h)
        )));
    }
    let tolerance = TIME_TOLERANCE * time.abs().max(1.0);
    if (t - time).abs() > tolerance {
        return Err(ShellError::BadArgument(format!(
            "currentCommunicationPoint = {} does not match the end of the previous step \
             (expected {}, tolerance {tolerance:e})",
            format_real(t),
            format_real(time)
        )));
    }
    let end = t + h;
    check_stop_time(end, stop, "fmi2SetupExperiment")?;
    Ok(end)
}

/// The rule of FMI 2.0 §2.2.7 and FMI 3.0 §2.4.7.4 every model and shell applies: a fixed
/// parameter is settable only before `ExitInitializationMode`. `initialized` says whether the
/// instance has left initialization mode, `state` is shown in the message and
/// `exit_function` names the standard's function (`fmi2ExitInitializationMode`,
/// `fmi3ExitInitializationMode`).
pub fn check_fixed_parameter_settable<Id>(
    var: &Variable<Id>,
    initialized: bool,
    state: impl std::fmt::Display,
    exit_function: &str,
) -> Result<(), ShellError> {
    if initialized && var.causality == Causality::Parameter && var.variability == Variability::Fixed
    {
        return Err(ShellError::NotSettable {
            name: var.name,
            vr: var.value_reference,
            reason: format!(
                "it is a fixed parameter, settable only before {exit_function} (state is {state})"
            ),
        });
    }
    Ok(())
}

/// The stop-time check of a step every shell makes: the step's end `end` may pass the stop time
/// `stop` (set by the function `set_by`) by at most [`TIME_TOLERANCE`]·max(1, |stop|).
pub fn check_stop_time(end: f64, stop: Option<f64>, set_by: &str) -> Result<(), ShellError> {
    use super::description::format_real;
    if let Some(stop) = stop
        && end > stop + TIME_TOLERANCE * stop.abs().max(1.0)
    {
        return Err(ShellError::BadArgument(format!(
            "step to currentCommunicationPoint + communicationStepSize = {} goes past the \
             stop time {} set by {set_by}",
            format_real(end),
            format_real(stop)
        )));
    }
    Ok(())
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Header {
    magic: [u8; 8],
    version: u32,
}

#[derive(serde::Serialize)]
struct BodyOut<'a, S> {
    guid: &'a str,
    state: ModelState,
    model: S,
}

#[derive(serde::Deserialize)]
struct BodyIn<S> {
    guid: String,
    state: ModelState,
    model: S,
}

/// Serialise an FMU state (instance state + model) into the versioned byte format.
///
/// Layout (postcard): [`Fmi2Model::STATE_MAGIC`] (8 raw bytes), the format version (varint
/// u32), then the body: GUID string, instance state, the model's snapshot.
pub fn serialize_state<M: Fmi2Model>(state: ModelState, model: &M) -> Result<Vec<u8>, ShellError> {
    let header = Header {
        magic: M::STATE_MAGIC,
        version: M::STATE_FORMAT_VERSION,
    };
    let body = BodyOut {
        guid: &model.guid(),
        state,
        model: model.snapshot(),
    };
    let mut bytes = postcard::to_stdvec(&header)
        .map_err(|e| ShellError::BadFmuState(format!("cannot serialise: {e}")))?;
    bytes.extend(
        postcard::to_stdvec(&body)
            .map_err(|e| ShellError::BadFmuState(format!("cannot serialise: {e}")))?,
    );
    Ok(bytes)
}

/// Parse bytes written by [`serialize_state`] (of this model with GUID `guid`, this format
/// version). Trailing zero bytes (a master's larger buffer) are accepted; anything else is
/// rejected.
pub fn deserialize_state<M: Fmi2Model>(
    bytes: &[u8],
    guid: &str,
) -> Result<(ModelState, M), ShellError> {
    let bad = |m: String| ShellError::BadFmuState(m);
    let magic = M::STATE_MAGIC;
    if bytes.len() < magic.len() || bytes[..magic.len()] != magic {
        return Err(bad(format!(
            "the {} bytes are not a serialized {} FMU state (missing the \"{}\" signature)",
            bytes.len(),
            M::MODEL_IDENTIFIER,
            String::from_utf8_lossy(&magic)
        )));
    }
    let (header, rest): (Header, _) = postcard::take_from_bytes(bytes)
        .map_err(|e| bad(format!("unreadable header of the serialized state: {e}")))?;
    if header.version != M::STATE_FORMAT_VERSION {
        return Err(bad(format!(
            "serialized state format version {} is not supported (this FMU reads version {})",
            header.version,
            M::STATE_FORMAT_VERSION
        )));
    }
    let (body, rest): (BodyIn<M::Snapshot>, _) = postcard::take_from_bytes(rest).map_err(|e| {
        bad(format!(
            "the serialized state is corrupt or truncated ({} bytes): {e}",
            bytes.len()
        ))
    })?;
    if rest.iter().any(|&b| b != 0) {
        return Err(bad(format!(
            "{} unexpected bytes after the end of the serialized state",
            rest.len()
        )));
    }
    if body.guid != guid {
        return Err(bad(format!(
            "the serialized state belongs to an FMU with GUID {}, not {guid}",
            body.guid
        )));
    }
    let model = M::from_snapshot(body.model, body.state)?;
    // A model configured by its state (a scenario's rays and movers fix its variable table)
    // must still be the model of this FMU's modelDescription.
    if model.guid() != guid {
        return Err(bad(format!(
            "the serialized state describes a model with GUID {}, not this FMU's {guid}",
            model.guid()
        )));
    }
    Ok((body.state, model))
}
