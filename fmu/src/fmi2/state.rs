//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4, section 4.2.4): which call is legal in
//! which state. One table, [`Function::allowed_in`], checked before every exported call.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Defines [`ModelState`] from its list of variants, with its `Display` (the variant's name)
/// and [`ANY`] (every variant, in order), so the three cannot drift apart.
macro_rules! model_states {
    ($(#[$enum_meta:meta])* pub enum ModelState { $($(#[$meta:meta])* $variant:ident,)+ }) => {
        $(#[$enum_meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        pub enum ModelState {
            $($(#[$meta])* $variant,)+
        }

        impl fmt::Display for ModelState {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let name = match self {
                    $(ModelState::$variant => stringify!($variant),)+
                };
                f.write_str(name)
            }
        }

        /// Every state in which an instance exists.
        const ANY: &[ModelState] = &[$(ModelState::$variant),+];
    };
}

model_states! {
    /// The state of an FMU instance (FMI 2.0 CS states; `StepInProgress` does not exist because
    /// this FMU steps synchronously).
    pub enum ModelState {
        /// After `fmi2Instantiate` / `fmi2Reset`: parameters and start values may be set.
        Instantiated,
        /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
        InitializationMode,
        /// Ready for `fmi2DoStep`.
        StepComplete,
        /// A step failed (not entered by this FMU: a failing step returns fmi2Error).
        StepFailed,
        /// A step was cancelled (not entered: there are no asynchronous steps to cancel).
        StepCanceled,
        /// After `fmi2Terminate`: results may be read.
        Terminated,
        /// After any call returned fmi2Error: only reads, `fmi2Reset`, `fmi2SetFMUstate` and
        /// `fmi2FreeInstance` remain possible.
        Error,
    }
}

/// Defines [`Function`] from its list of variants, with [`Function::name`] (`fmi2` + the
/// variant), so the two cannot drift apart.
macro_rules! functions {
    ($($variant:ident,)+) => {
        /// The exported functions that take an instance (the state machine's transitions).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)] // the variants are the FMI function names without the `fmi2` prefix
        pub enum Function {
            $($variant,)+
        }

        impl Function {
            /// The C name of the function, e.g. `fmi2DoStep`.
            pub fn name(self) -> &'static str {
                match self {
                    $(Function::$variant => concat!("fmi2", stringify!($variant)),)+
                }
            }
        }
    };
}

functions! {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use ModelState::{
    Error, InitializationMode, Instantiated, StepCanceled, StepComplete, StepFailed, Terminated,
};

/// States in which values can be read: every state but `Instantiated` (the first of [`ANY`]).
const READABLE: &[ModelState] = ANY.split_at(1).1;
/// States in which values can be written.
const WRITABLE: &[ModelState] = &[Instantiated, InitializationMode, StepComplete];

impl Function {
    /// The states in which the function may be called (the FMI 2.0 CS calling-sequence table;
    /// the same masks as the modelica Reference-FMUs).
    pub fn allowed_states(self) -> &'static [ModelState] {
        match self {
            Function::SetDebugLogging
            | Function::FreeInstance
            | Function::Reset
            | Function::GetFMUstate
            | Function::SetFMUstate
            | Function::FreeFMUstate
            | Function::SerializedFMUstateSize
            | Function::SerializeFMUstate
            | Function::DeSerializeFMUstate => ANY,
            Function::SetupExperiment | Function::EnterInitializationMode => &[Instantiated],
            Function::ExitInitializationMode => &[InitializationMode],
            Function::Terminate => &[StepComplete, StepFailed],
            Function::GetReal
            | Function::GetInteger
            | Function::GetBoolean
            | Function::GetString
            | Function::GetDirectionalDerivative => READABLE,
            Function::SetReal
            | Function::SetInteger
            | Function::SetBoolean
            | Function::SetString
            | Function::SetRealInputDerivatives => WRITABLE,
            Function::GetRealOutputDerivatives => {
                &[StepComplete, StepFailed, StepCanceled, Terminated, Error]
            }
            Function::DoStep => &[StepComplete],
            // Only legal while an asynchronous step is in progress, which never happens here.
            Function::CancelStep => &[],
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => &[StepComplete, StepFailed, Terminated],
        }
    }

    /// True if the function may be called in `state`.
    pub fn allowed_in(self, state: ModelState) -> bool {
        self.allowed_states().contains(&state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_standard_on_key_transitions() {
        // FMI 2.0.4 table in section 4.2.4 (spot checks of each row kind).
        assert!(Function::DoStep.allowed_in(StepComplete));
        assert!(!Function::DoStep.allowed_in(Instantiated));
        assert!(!Function::DoStep.allowed_in(Terminated));
        assert!(Function::SetReal.allowed_in(Instantiated));
        assert!(!Function::SetReal.allowed_in(Terminated));
        assert!(!Function::GetReal.allowed_in(Instantiated));
        assert!(Function::GetReal.allowed_in(Error));
        assert!(Function::Reset.allowed_in(Error));
        assert!(Function::SetFMUstate.allowed_in(Error));
        assert!(!Function::Terminate.allowed_in(Instantiated));
        assert!(!Function::SetupExperiment.allowed_in(InitializationMode));
        assert!(ANY.iter().all(|s| !Function::CancelStep.allowed_in(*s)));
        // Values can be read in every state but Instantiated.
        assert!(!READABLE.contains(&Instantiated));
        assert_eq!(READABLE.len(), ANY.len() - 1);
    }
}
