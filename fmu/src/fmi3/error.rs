//! The error of an FMI 3.0 call ([`Fmi3Error`]), shown to the importer through the logger.

use super::state::Fmi3State;
use super::types::fmi3ValueReference;
use crate::fmi2::shell::ShellError;

/// An error of an FMI 3.0 call, shown to the importer through the logger. The messages name
/// the offending variable, value reference or argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Fmi3Error {
    /// The call is not allowed in the current state.
    #[error("Illegal call sequence: {function} is not allowed in state {state}{}", .reason.map(|r| format!(" ({r})")).unwrap_or_default())]
    IllegalCallSequence {
        /// C name of the function.
        function: &'static str,
        /// The instance's state.
        state: Fmi3State,
        /// Why the function is never legal for this FMU, if it is not.
        reason: Option<&'static str>,
    },
    /// A NULL pointer where the standard requires a valid one.
    #[error("argument {argument} is NULL{detail}")]
    NullPointer {
        /// Argument name as in the standard.
        argument: &'static str,
        /// Context (e.g. the array length).
        detail: String,
    },
    /// No variable of the requested type has this value reference.
    #[error("unknown value reference {vr}{hint}")]
    UnknownValueReference {
        /// The value reference.
        vr: fmi3ValueReference,
        /// What it actually is, or that nothing has it.
        hint: String,
    },
    /// A variable that cannot be set now.
    #[error("{name} (value reference {vr}) cannot be set: {reason}")]
    NotSettable {
        /// Variable name.
        name: &'static str,
        /// Value reference.
        vr: fmi3ValueReference,
        /// Why.
        reason: String,
    },
    /// An error of the model or of a C argument, shared with the FMI 2.0 shell (parameters,
    /// inputs, timing, bad arguments, FMU-state bytes and handles, unsupported features, NULL
    /// or misaligned pointers).
    #[error(transparent)]
    Model(#[from] ShellError),
    /// A panic inside the FMU (a bug); the instance is put in state Terminated.
    #[error("internal error (caught panic): {0}")]
    Panic(String),
}
