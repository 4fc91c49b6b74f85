//! The table of `FopidController` FMU variables: THE single source of truth.
//!
//! The FMI 2.0 shell ([`crate::fmi2`]) resolves value references through [`VARIABLES`] for every
//! `fmi2Get*`/`fmi2Set*`, and [`crate::controller::model_description`] generates `modelDescription.xml` from
//! the same table. Start values come from [`Parameters::default`] (the controller core's
//! defaults), never from a second copy.
//!
//! The controller is paper eq. 22–23, u = Kp·e + Ki·D^-λ e + Kd·D^μ e with e = setpoint −
//! measurement; the variable names are the FMU's user-facing contract (masters, scenario files
//! and the documentation refer to them by name).

use crate::core::{MAX_MEMORY_LENGTH, MAX_OUSTALOUP_ORDER, Method, ParameterError, Parameters};

/// The model identifier (FMI 2.0 `CoSimulation/@modelIdentifier`, binary name
/// `binaries/linux64/FopidController.so`).
pub const MODEL_IDENTIFIER: &str = "FopidController";

/// The FMU's GUID (FMI 2.0 `fmiModelDescription/@guid`), checked by `fmi2Instantiate`.
///
/// Change it whenever the variable table changes incompatibly (value references, types).
pub const GUID: &str = "{c8f0cf43-41d3-4dd7-beb0-9ebd52b701de}";

pub use crate::fmi2::description::{
    Causality, Initial, LOG_CATEGORIES, Unit, Value, VarType, Variability,
};

/// Which quantity a variable is (used by the shell to read and write it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarId {
    /// Input `setpoint` (reference r).
    Setpoint,
    /// Input `measurement` (plant output y).
    Measurement,
    /// Output `u`: control signal after saturation (eq. 22).
    U,
    /// Output `error`: e = setpoint − measurement, possibly wrapped.
    Error,
    /// Output `p_term`: Kp·e.
    PTerm,
    /// Output `i_term`: Ki·D^-λ e.
    ITerm,
    /// Output `d_term`: Kd·D^μ e.
    DTerm,
    /// Output `saturated`: the unsaturated sum was outside [u_min, u_max].
    Saturated,
    /// Parameter `Kp`.
    Kp,
    /// Parameter `Ki`.
    Ki,
    /// Parameter `Kd`.
    Kd,
    /// Parameter `lambda` (λ).
    Lambda,
    /// Parameter `mu` (μ).
    Mu,
    /// Parameter `Ts`.
    Ts,
    /// Parameter `omega_low` (ωb).
    OmegaLow,
    /// Parameter `omega_high` (ωh).
    OmegaHigh,
    /// Parameter `u_min`.
    UMin,
    /// Parameter `u_max`.
    UMax,
    /// Parameter `derivative_filter`.
    DerivativeFilter,
    /// Parameter `method`.
    Method,
    /// Parameter `memory_length`.
    MemoryLength,
    /// Parameter `oustaloup_order`.
    OustaloupOrder,
    /// Parameter `wrap_error`.
    WrapError,
    /// Parameter `fast_tolerance` (method 4).
    FastTolerance,
    /// Parameter `fast_horizon` (method 4).
    FastHorizon,
}

/// One row of the variable table (one `<ScalarVariable>`).
pub type Variable = crate::fmi2::description::Variable<VarId>;

impl Variable {
    /// The start value (from [`Parameters::default`] for parameters, 0 for inputs), or None
    /// for outputs (`initial="calculated"` must not have a start value).
    pub fn start(&self) -> Option<Value> {
        match self.causality {
            Causality::Output => None,
            Causality::Input => Some(Value::Real(0.0)),
            Causality::Parameter => parameter_value(&Parameters::default(), self.id),
        }
    }
}

/// The `<UnitDefinitions>` of the FMU.
pub const UNITS: [Unit; 3] = [
    Unit::named("1"),
    Unit {
        s: -1,
        rad: 1,
        ..Unit::named("rad/s")
    },
    Unit {
        s: 1,
        ..Unit::named("s")
    },
];

const fn real(
    id: VarId,
    name: &'static str,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    unit: Option<&'static str>,
    description: &'static str,
) -> Variable {
    Variable::new(
        id,
        name,
        value_reference,
        causality,
        variability,
        VarType::Real,
        unit,
        description,
    )
}

const fn integer(
    id: VarId,
    name: &'static str,
    value_reference: u32,
    min: i32,
    max: Option<i32>,
    description: &'static str,
) -> Variable {
    Variable {
        min: Some(min),
        max,
        ..Variable::new(
            id,
            name,
            value_reference,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Integer,
            None,
            description,
        )
    }
}

use Causality::{Input, Output, Parameter};
use Variability::{Continuous, Fixed, Tunable};

/// Every variable of the FMU, in `<ModelVariables>` order (index = position + 1).
pub const VARIABLES: [Variable; 25] = [
    real(
        VarId::Setpoint,
        "setpoint",
        0,
        Input,
        Continuous,
        None,
        "Reference r of the loop",
    ),
    real(
        VarId::Measurement,
        "measurement",
        1,
        Input,
        Continuous,
        None,
        "Measured plant output y",
    ),
    real(
        VarId::U,
        "u",
        2,
        Output,
        Continuous,
        None,
        "Control signal u = Kp*e + Ki*D^-lambda e + Kd*D^mu e (eq. 22), limited to [u_min, u_max]; direct feedthrough at the current sample, held between samples",
    ),
    real(
        VarId::Error,
        "error",
        3,
        Output,
        Continuous,
        None,
        "Control error e = setpoint - measurement (wrapped to (-pi, pi] if wrap_error)",
    ),
    real(
        VarId::PTerm,
        "p_term",
        4,
        Output,
        Continuous,
        None,
        "Proportional term Kp*e",
    ),
    real(
        VarId::ITerm,
        "i_term",
        5,
        Output,
        Continuous,
        None,
        "Fractional integral term Ki*D^-lambda e",
    ),
    real(
        VarId::DTerm,
        "d_term",
        6,
        Output,
        Continuous,
        None,
        "Fractional derivative term Kd*D^mu e (filtered if derivative_filter > 0)",
    ),
    Variable {
        id: VarId::Saturated,
        name: "saturated",
        value_reference: 7,
        causality: Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        var_type: VarType::Boolean,
        unit: None,
        min: None,
        max: None,
        description: "True when the unlimited control was outside [u_min, u_max], i.e. u is limited",
    },
    real(
        VarId::Kp,
        "Kp",
        10,
        Parameter,
        Tunable,
        None,
        "Proportional gain",
    ),
    real(
        VarId::Ki,
        "Ki",
        11,
        Parameter,
        Tunable,
        None,
        "Integral gain",
    ),
    real(
        VarId::Kd,
        "Kd",
        12,
        Parameter,
        Tunable,
        None,
        "Derivative gain",
    ),
    real(
        VarId::Lambda,
        "lambda",
        13,
        Parameter,
        Fixed,
        Some("1"),
        "Integral order lambda in (0, 2)",
    ),
    real(
        VarId::Mu,
        "mu",
        14,
        Parameter,
        Fixed,
        Some("1"),
        "Derivative order mu in (0, 2)",
    ),
    real(
        VarId::Ts,
        "Ts",
        15,
        Parameter,
        Fixed,
        Some("s"),
        "Controller sample period; samples at startTime + k*Ts",
    ),
    real(
        VarId::OmegaLow,
        "omega_low",
        16,
        Parameter,
        Fixed,
        Some("rad/s"),
        "Lower edge of the Oustaloup band (method 2, 3)",
    ),
    real(
        VarId::OmegaHigh,
        "omega_high",
        17,
        Parameter,
        Fixed,
        Some("rad/s"),
        "Upper edge of the Oustaloup band (method 2, 3), clipped to 2/Ts",
    ),
    real(
        VarId::UMin,
        "u_min",
        18,
        Parameter,
        Fixed,
        None,
        "Lower limit of u (anti-windup freezes the integrator while limited)",
    ),
    real(
        VarId::UMax,
        "u_max",
        19,
        Parameter,
        Fixed,
        None,
        "Upper limit of u (anti-windup freezes the integrator while limited)",
    ),
    real(
        VarId::DerivativeFilter,
        "derivative_filter",
        20,
        Parameter,
        Fixed,
        Some("s"),
        "Time constant of the first-order filter on the derivative term; 0 = no filter",
    ),
    integer(
        VarId::Method,
        "method",
        21,
        1,
        Some(4),
        "Discretisation: 1 = Gruenwald-Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast full-memory Gruenwald-Letnikov (kernel compression)",
    ),
    integer(
        VarId::MemoryLength,
        "memory_length",
        22,
        0,
        Some(MAX_MEMORY_LENGTH as i32),
        "Gruenwald-Letnikov history in samples; 0 = full memory (exact GL). A window L > 0 neglects a tail of about max|e|*(L*Ts)^-alpha/Gamma(1-alpha)",
    ),
    integer(
        VarId::OustaloupOrder,
        "oustaloup_order",
        23,
        1,
        Some(MAX_OUSTALOUP_ORDER as i32),
        "Oustaloup order N: 2N+1 zero/pole pairs",
    ),
    Variable {
        id: VarId::WrapError,
        name: "wrap_error",
        value_reference: 24,
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        var_type: VarType::Boolean,
        unit: None,
        min: None,
        max: None,
        description: "Wrap the error to (-pi, pi] (heading loops)",
    },
    real(
        VarId::FastTolerance,
        "fast_tolerance",
        25,
        Parameter,
        Fixed,
        Some("1"),
        "Method 4: largest relative error of the compressed GL weights over the horizon, in [1e-10, 1e-2]",
    ),
    real(
        VarId::FastHorizon,
        "fast_horizon",
        26,
        Parameter,
        Fixed,
        Some("s"),
        "Method 4: run length over which fast_tolerance holds; 0 = stopTime - startTime if defined, else 3600 s",
    ),
];

/// The variable with this value reference, whatever its type.
///
/// O(1) on the hot path of fmi2Get/Set: the row at index `value_reference` is checked first
/// (it matches for the inputs, the output and the first parameters, value references 0–7);
/// otherwise the table is scanned, so the answer never depends on the numbering.
pub fn by_value_reference(value_reference: u32) -> Option<&'static Variable> {
    match VARIABLES.get(value_reference as usize) {
        Some(v) if v.value_reference == value_reference => Some(v),
        _ => VARIABLES
            .iter()
            .find(|v| v.value_reference == value_reference),
    }
}

/// The variable with this name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The variable for an id (every [`VarId`] has exactly one row).
pub fn by_id(id: VarId) -> &'static Variable {
    VARIABLES
        .iter()
        .find(|v| v.id == id)
        .expect("every VarId has a row in VARIABLES")
}

/// The value of a parameter variable in `params`; None for inputs and outputs.
pub fn parameter_value(params: &Parameters, id: VarId) -> Option<Value> {
    let saturating = |n: u32| Value::Integer(i32::try_from(n).unwrap_or(i32::MAX));
    Some(match id {
        VarId::Kp => Value::Real(params.kp),
        VarId::Ki => Value::Real(params.ki),
        VarId::Kd => Value::Real(params.kd),
        VarId::Lambda => Value::Real(params.lambda),
        VarId::Mu => Value::Real(params.mu),
        VarId::Ts => Value::Real(params.ts),
        VarId::OmegaLow => Value::Real(params.omega_low),
        VarId::OmegaHigh => Value::Real(params.omega_high),
        VarId::UMin => Value::Real(params.u_min),
        VarId::UMax => Value::Real(params.u_max),
        VarId::DerivativeFilter => Value::Real(params.derivative_filter),
        VarId::Method => Value::Integer(params.method.code()),
        VarId::MemoryLength => saturating(params.memory_length),
        VarId::OustaloupOrder => saturating(params.oustaloup_order),
        VarId::WrapError => Value::Boolean(params.wrap_error),
        VarId::FastTolerance => Value::Real(params.fast_tolerance),
        VarId::FastHorizon => Value::Real(params.fast_horizon),
        VarId::Setpoint
        | VarId::Measurement
        | VarId::U
        | VarId::Error
        | VarId::PTerm
        | VarId::ITerm
        | VarId::DTerm
        | VarId::Saturated => return None,
    })
}

/// Why a value cannot be stored into a parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetParameterError {
    /// A Real that is NaN or infinite.
    #[error("{name} = {value} is not a finite number")]
    NotFinite {
        /// Variable name.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A negative count.
    #[error("{name} = {value} is out of range: must be >= 0")]
    Negative {
        /// Variable name.
        name: &'static str,
        /// The rejected value.
        value: i32,
    },
    /// A value the core rejects outright (e.g. an unknown method code).
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The value's type is not the variable's type, or the variable is not a parameter.
    #[error("{name} is not a {expected} parameter")]
    WrongKind {
        /// Variable name.
        name: &'static str,
        /// The attempted type.
        expected: &'static str,
    },
}

/// Store `value` into the parameter `id` of `params`. Rejects NaN/Inf, negative counts and
/// unknown method codes; range checks of the orders etc. are the core's
/// ([`crate::core::Controller::new`]).
pub fn set_parameter(
    params: &mut Parameters,
    id: VarId,
    value: Value,
) -> Result<(), SetParameterError> {
    let var = by_id(id);
    let name = var.name;
    match value {
        Value::Real(x) => {
            if !x.is_finite() {
                return Err(SetParameterError::NotFinite { name, value: x });
            }
            let slot = match id {
                VarId::Kp => &mut params.kp,
                VarId::Ki => &mut params.ki,
                VarId::Kd => &mut params.kd,
                VarId::Lambda => &mut params.lambda,
                VarId::Mu => &mut params.mu,
                VarId::Ts => &mut params.ts,
                VarId::OmegaLow => &mut params.omega_low,
                VarId::OmegaHigh => &mut params.omega_high,
                VarId::UMin => &mut params.u_min,
                VarId::UMax => &mut params.u_max,
                VarId::DerivativeFilter => &mut params.derivative_filter,
                VarId::FastTolerance => &mut params.fast_tolerance,
                VarId::FastHorizon => &mut params.fast_horizon,
                _ => {
                    return Err(SetParameterError::WrongKind {
                        name,
                        expected: "Real",
                    });
                }
            };
            *slot = x;
        }
        Value::Integer(n) => match id {
            VarId::Method => params.method = Method::from_code(n)?,
            VarId::MemoryLength | VarId::OustaloupOrder => {
                let count =
                    u32::try_from(n).map_err(|_| SetParameterError::Negative { name, value: n })?;
                if id == VarId::MemoryLength {
                    params.memory_length = count;
                } else {
                    params.oustaloup_order = count;
                }
            }
            _ => {
                return Err(SetParameterError::WrongKind {
                    name,
                    expected: "Integer",
                });
            }
        },
        Value::Boolean(b) => match id {
            VarId::WrapError => params.wrap_error = b,
            _ => {
                return Err(SetParameterError::WrongKind {
                    name,
                    expected: "Boolean",
                });
            }
        },
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_and_value_references_are_unique() {
        let names: HashSet<_> = VARIABLES.iter().map(|v| v.name).collect();
        let vrs: HashSet<_> = VARIABLES.iter().map(|v| v.value_reference).collect();
        let ids: HashSet<_> = VARIABLES.iter().map(|v| v.id).collect();
        assert_eq!(names.len(), VARIABLES.len());
        assert_eq!(vrs.len(), VARIABLES.len());
        assert_eq!(ids.len(), VARIABLES.len());
    }

    #[test]
    fn contract_names_exist_with_the_required_kinds() {
        // The user-facing contract: these names, with these causalities, variabilities and
        // types, are what masters and scenario files rely on.
        for (name, causality, variability, ty) in [
            ("setpoint", Input, Continuous, VarType::Real),
            ("measurement", Input, Continuous, VarType::Real),
            ("u", Output, Continuous, VarType::Real),
            ("error", Output, Continuous, VarType::Real),
            ("Kp", Parameter, Tunable, VarType::Real),
            ("Ki", Parameter, Tunable, VarType::Real),
            ("Kd", Parameter, Tunable, VarType::Real),
            ("lambda", Parameter, Fixed, VarType::Real),
            ("mu", Parameter, Fixed, VarType::Real),
            ("Ts", Parameter, Fixed, VarType::Real),
            ("omega_low", Parameter, Fixed, VarType::Real),
            ("omega_high", Parameter, Fixed, VarType::Real),
            ("u_min", Parameter, Fixed, VarType::Real),
            ("u_max", Parameter, Fixed, VarType::Real),
            ("derivative_filter", Parameter, Fixed, VarType::Real),
            ("method", Parameter, Fixed, VarType::Integer),
            ("memory_length", Parameter, Fixed, VarType::Integer),
            ("oustaloup_order", Parameter, Fixed, VarType::Integer),
            ("wrap_error", Parameter, Fixed, VarType::Boolean),
        ] {
            let v = by_name(name).unwrap_or_else(|| panic!("missing variable {name}"));
            assert_eq!(
                (v.causality, v.variability, v.var_type),
                (causality, variability, ty),
                "{name}"
            );
        }
    }

    #[test]
    fn every_parameter_round_trips_through_set_and_get() {
        let mut p = Parameters::default();
        for v in VARIABLES.iter().filter(|v| v.causality == Parameter) {
            let new = match v.start().unwrap() {
                Value::Real(x) => Value::Real(x + 0.25),
                Value::Integer(_) => Value::Integer(if v.id == VarId::Method { 2 } else { 7 }),
                Value::Boolean(b) => Value::Boolean(!b),
            };
            set_parameter(&mut p, v.id, new).unwrap();
            assert_eq!(parameter_value(&p, v.id), Some(new), "{}", v.name);
        }
    }

    #[test]
    fn units_are_defined_and_starts_follow_causality() {
        for v in &VARIABLES {
            if let Some(unit) = v.unit {
                assert!(UNITS.iter().any(|u| u.name == unit), "{}", v.name);
            }
            assert_eq!(v.start().is_some(), v.causality != Output, "{}", v.name);
        }
    }

    #[test]
    fn non_finite_and_negative_values_are_rejected_with_the_name() {
        let mut p = Parameters::default();
        let e = set_parameter(&mut p, VarId::Kp, Value::Real(f64::INFINITY)).unwrap_err();
        assert!(e.to_string().contains("Kp"), "{e}");
        let e = set_parameter(&mut p, VarId::MemoryLength, Value::Integer(-1)).unwrap_err();
        assert!(e.to_string().contains("memory_length"), "{e}");
        let e = set_parameter(&mut p, VarId::Method, Value::Integer(9)).unwrap_err();
        assert!(e.to_string().contains("method = 9"), "{e}");
        assert_eq!(p, Parameters::default());
    }
}
