//! The FMI 3.0 Co-Simulation state machine (FMI 3.0 §2.3 common states, §4.2 Step Mode): which
//! call is legal in which state. One table, [`Function::allowed_states`], checked before every
//! exported call that takes an instance.
//!
//! The shell's FMUs declare `hasEventMode="false"` and have no structural parameters, clocks or
//! continuous states, so Event Mode, Configuration Mode, Reconfiguration Mode, Intermediate
//! Update Mode and the Model Exchange / Scheduled Execution states are never entered: the
//! functions that need them are legal in no state, and [`Function::never_reason`] says why.
//!
//! Error handling (§2.3.1, super state *FMU State Setable*): a call that returns fmi3Error puts
//! the instance into [`Fmi3State::Terminated`]; from there values can still be read (for
//! diagnosis), and fmi3Reset, fmi3SetFMUState and fmi3FreeInstance continue.

use std::fmt;

use crate::fmi2::shell::ShellError;
use crate::fmi2::state::ModelState;

/// Defines [`Fmi3State`] with its `Display` (the variant's name) and [`ANY`].
macro_rules! fmi3_states {
    ($(#[$enum_meta:meta])* pub enum Fmi3State { $($(#[$meta:meta])* $variant:ident,)+ }) => {
        $(#[$enum_meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Fmi3State {
            $($(#[$meta])* $variant,)+
        }

        impl fmt::Display for Fmi3State {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(match self {
                    $(Fmi3State::$variant => stringify!($variant),)+
                })
            }
        }

        /// Every state in which an instance exists (the super state *FMU State Setable*).
        pub const ANY: &[Fmi3State] = &[$(Fmi3State::$variant),+];
    };
}

fmi3_states! {
    /// The state of an FMI 3.0 Co-Simulation instance of this FMU.
    pub enum Fmi3State {
        /// After fmi3InstantiateCoSimulation / fmi3Reset: parameters and inputs may be set.
        Instantiated,
        /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
        InitializationMode,
        /// Ready for fmi3DoStep (entered by fmi3ExitInitializationMode, as eventModeUsed is
        /// always false for this FMU).
        StepMode,
        /// After fmi3Terminate, or after any call that returned fmi3Error.
        Terminated,
    }
}

impl Fmi3State {
    /// The FMI 2.0 state stored in the shared FMU-state payload
    /// ([`crate::fmi2::shell::serialize_state`]): the same payload serves both FMUs.
    pub fn to_payload(self) -> ModelState {
        match self {
            Fmi3State::Instantiated => ModelState::Instantiated,
            Fmi3State::InitializationMode => ModelState::InitializationMode,
            Fmi3State::StepMode => ModelState::StepComplete,
            Fmi3State::Terminated => ModelState::Terminated,
        }
    }

    /// The FMI 3.0 state of a payload state. FMI 2.0's Error becomes Terminated (the FMI 3.0
    /// state after an error); StepFailed and StepCanceled have no FMI 3.0 counterpart.
    pub fn from_payload(state: ModelState) -> Result<Self, ShellError> {
        Ok(match state {
            ModelState::Instantiated => Fmi3State::Instantiated,
            ModelState::InitializationMode => Fmi3State::InitializationMode,
            ModelState::StepComplete => Fmi3State::StepMode,
            ModelState::Terminated | ModelState::Error => Fmi3State::Terminated,
            ModelState::StepFailed | ModelState::StepCanceled => {
                return Err(ShellError::BadFmuState(format!(
                    "the serialized state is in the FMI 2.0 state {state}, which an FMI 3.0 \
                     Co-Simulation instance cannot enter"
                )));
            }
        })
    }

    /// True once fmi3ExitInitializationMode has succeeded (fixed parameters are frozen).
    pub fn initialized(self) -> bool {
        matches!(self, Fmi3State::StepMode | Fmi3State::Terminated)
    }
}

/// Defines [`Function`] with [`Function::name`] (`fmi3` + the variant) and [`Function::ALL`].
macro_rules! functions {
    ($($variant:ident,)+) => {
        /// The exported functions that take an instance (the state machine's transitions).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)] // the variants are the FMI function names without `fmi3`
        pub enum Function {
            $($variant,)+
        }

        impl Function {
            /// Every function that takes an instance, in header order.
            pub const ALL: &[Function] = &[$(Function::$variant),+];

            /// The C name of the function, e.g. `fmi3DoStep`.
            pub fn name(self) -> &'static str {
                match self {
                    $(Function::$variant => concat!("fmi3", stringify!($variant)),)+
                }
            }
        }
    };
}

functions! {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat32,
    GetFloat64,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetInt32,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBoolean,
    GetString,
    GetBinary,
    GetClock,
    SetFloat32,
    SetFloat64,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetInt32,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBoolean,
    SetString,
    SetBinary,
    SetClock,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

use Fmi3State::{InitializationMode, Instantiated, StepMode, Terminated};

/// States in which values can be read: start values in Instantiated (§2.3.2), computed values
/// in Initialization Mode and Step Mode, final (or, after an error, diagnostic) values in
/// Terminated.
const READABLE: &[Fmi3State] = &[Instantiated, InitializationMode, StepMode, Terminated];
/// States in which values can be written (Terminated allows reads only, §2.3.7).
const WRITABLE: &[Fmi3State] = &[Instantiated, InitializationMode, StepMode];
/// States in which derivative inquiries are legal (§2.3.3, §4.2.1, §2.3.7); this FMU then
/// reports that it provides none.
const DERIVATIVES: &[Fmi3State] = &[InitializationMode, StepMode, Terminated];

impl Function {
    /// The states in which the function may be called.
    pub fn allowed_states(self) -> &'static [Fmi3State] {
        use Function::*;
        match self {
            SetDebugLogging
            | FreeInstance
            | Reset
            | GetFMUState
            | SetFMUState
            | FreeFMUState
            | SerializedFMUStateSize
            | SerializeFMUState
            | DeserializeFMUState
            | GetNumberOfVariableDependencies
            | GetVariableDependencies => ANY,
            EnterInitializationMode => &[Instantiated],
            ExitInitializationMode => &[InitializationMode],
            Terminate | DoStep => &[StepMode],
            GetFloat32 | GetFloat64 | GetInt8 | GetUInt8 | GetInt16 | GetUInt16 | GetInt32
            | GetUInt32 | GetInt64 | GetUInt64 | GetBoolean | GetString | GetBinary | GetClock
            | GetIntervalDecimal | GetIntervalFraction | GetShiftDecimal | GetShiftFraction => {
                READABLE
            }
            SetFloat32 | SetFloat64 | SetInt8 | SetUInt8 | SetInt16 | SetUInt16 | SetInt32
            | SetUInt32 | SetInt64 | SetUInt64 | SetBoolean | SetString | SetBinary | SetClock
            | SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => {
                WRITABLE
            }
            GetDirectionalDerivative | GetAdjointDerivative => DERIVATIVES,
            GetOutputDerivatives => &[StepMode, Terminated],
            // The functions of the modes and interfaces the shell never enters: legal in no
            // state, each with the reason of `never_reason` (a test checks both agree).
            _ => &[],
        }
    }

    /// True if the function may be called in `state`.
    pub fn allowed_in(self, state: Fmi3State) -> bool {
        self.allowed_states().contains(&state)
    }

    /// Why a function is legal in no state of this FMU (None for the others).
    pub fn never_reason(self) -> Option<&'static str> {
        use Function::*;
        Some(match self {
            EnterEventMode | EvaluateDiscreteStates | UpdateDiscreteStates => {
                "the FMU has no Event Mode (hasEventMode=\"false\", so eventModeUsed is always \
                 false)"
            }
            EnterStepMode => {
                "Step Mode is entered by fmi3ExitInitializationMode; fmi3EnterStepMode leaves \
                 Event Mode, which this FMU never enters (hasEventMode=\"false\")"
            }
            EnterConfigurationMode | ExitConfigurationMode => {
                "the FMU has no structural parameters"
            }
            EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates
            | GetNumberOfEventIndicators
            | GetNumberOfContinuousStates => {
                "it is a Model Exchange function and this is a Co-Simulation FMU"
            }
            ActivateModelPartition => {
                "it is a Scheduled Execution function and this is a Co-Simulation FMU"
            }
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_follows_the_standard_on_key_transitions() {
        // FMI 3.0 §2.3 and §4.2.1, spot checks of each row kind.
        assert!(Function::DoStep.allowed_in(StepMode));
        assert!(!Function::DoStep.allowed_in(Instantiated));
        assert!(!Function::DoStep.allowed_in(InitializationMode));
        assert!(!Function::DoStep.allowed_in(Terminated));
        assert!(Function::EnterInitializationMode.allowed_in(Instantiated));
        assert!(!Function::EnterInitializationMode.allowed_in(StepMode));
        assert!(Function::SetFloat64.allowed_in(Instantiated));
        assert!(!Function::SetFloat64.allowed_in(Terminated));
        assert!(Function::GetFloat64.allowed_in(Terminated));
        assert!(!Function::Terminate.allowed_in(Instantiated));
        assert!(Function::Reset.allowed_in(Terminated));
        assert!(Function::SetFMUState.allowed_in(Terminated));
        assert!(!Function::GetDirectionalDerivative.allowed_in(Instantiated));
    }

    #[test]
    fn functions_legal_nowhere_say_why_and_all_others_are_legal_somewhere() {
        for &f in Function::ALL {
            assert_eq!(
                f.allowed_states().is_empty(),
                f.never_reason().is_some(),
                "{}",
                f.name()
            );
        }
        // 75 functions in fmi3FunctionTypes.h; fmi3GetVersion and the three instantiation
        // functions take no instance.
        assert_eq!(Function::ALL.len(), 75 - 4);
    }

    #[test]
    fn payload_states_round_trip_and_foreign_ones_are_refused() {
        for &s in ANY {
            assert_eq!(Fmi3State::from_payload(s.to_payload()).unwrap(), s);
        }
        assert_eq!(
            Fmi3State::from_payload(ModelState::Error).unwrap(),
            Terminated
        );
        assert!(Fmi3State::from_payload(ModelState::StepFailed).is_err());
    }
}
