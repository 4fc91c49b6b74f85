//! Controller parameters by FMU variable name: the `[velocity]` / `[azimuth]` tables of
//! scenarios and gains files, the paper's Table 2 gains, and the layout of the ten tuned gains.
//!
//! A table sets any subset of the FMU's parameters (the `Parameter` rows of
//! [`fopid_fmu::variables::VARIABLES`], by their names); the rest keep the FMU's start values
//! ([`fopid_fmu::core::Parameters::default`]), except `wrap_error`, which defaults to on for
//! the azimuth loop and off for the velocity loop. A gains file (`fopid simulate --gains`)
//! has the same two tables and is laid over the scenario's: only the keys it names change.
use std::path::Path;

use fopid_fmu::core::Parameters;
use fopid_fmu::variables::{
    Causality, SetParameterError, VARIABLES, Value, VarId, Variable, parameter_value, set_parameter,
};
use serde::{Deserialize, Serialize};

/// A Rust type a [`ControllerVariables`] field holds, and its FMU [`Value`].
trait FieldValue: Copy {
    fn into_value(self) -> Value;
    fn from_value(v: Value) -> Option<Self>;
}

/// `FieldValue` for a type stored as one [`Value`] variant (`$to` makes the variant's payload).
macro_rules! field_value {
    ($t:ty, $variant:ident, $to:expr, $from:expr) => {
        impl FieldValue for $t {
            fn into_value(self) -> Value {
                Value::$variant($to(self))
            }
            fn from_value(v: Value) -> Option<Self> {
                match v {
                    Value::$variant(x) => $from(x),
                    _ => None,
                }
            }
        }
    };
}

field_value!(f64, Real, |x| x, Some);
field_value!(i32, Integer, |n| n, Some);
field_value!(
    u32,
    Integer,
    |n| i32::try_from(n).unwrap_or(i32::MAX),
    |n| u32::try_from(n).ok()
);
field_value!(bool, Boolean, |b| b, Some);

/// Declares [`ControllerVariables`]: one optional field per FMU parameter, named as the FMU
/// variable, with its [`VarId`] in the FMU's table. Everything else (overlay, conversion to and
/// from [`Parameters`]) goes through the table's [`parameter_value`] / [`set_parameter`], and a
/// test checks that the fields are exactly the table's parameters.
macro_rules! controller_variables {
    ($( $(#[$doc:meta])* $field:ident: $ty:ty => $id:ident, )*) => {
        /// One loop's parameters by FMU variable name (the `[velocity]` / `[azimuth]` tables);
        /// `None` = not set here. Field order is the order of a written gains file.
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        pub struct ControllerVariables {
            $(
                $(#[$doc])*
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
        }

        impl ControllerVariables {
            /// The FMU variable of each field, in field order.
            pub const FIELDS: &'static [VarId] = &[$(VarId::$id),*];

            /// `other`'s values where it sets them, ours elsewhere.
            pub fn overlay(&self, other: &ControllerVariables) -> ControllerVariables {
                ControllerVariables { $($field: other.$field.or(self.$field)),* }
            }

            /// The values that are set, with their FMU variables, in field order.
            fn assignments(&self) -> Vec<(VarId, Value)> {
                let mut out = Vec::new();
                $(
                    if let Some(v) = self.$field {
                        out.push((VarId::$id, v.into_value()));
                    }
                )*
                out
            }

            /// Every parameter of `p`, all set (what a tuner writes into `gains.toml`).
            pub fn from_parameters(p: &Parameters) -> ControllerVariables {
                ControllerVariables {
                    $($field: parameter_value(p, VarId::$id).and_then(<$ty>::from_value),)*
                }
            }
        }
    };
}

controller_variables! {
    /// Proportional gain (eq. 22).
    Kp: f64 => Kp,
    /// Integral gain (eq. 22).
    Ki: f64 => Ki,
    /// Derivative gain (eq. 22).
    Kd: f64 => Kd,
    /// Integral order λ (eq. 22).
    lambda: f64 => Lambda,
    /// Derivative order μ (eq. 22).
    mu: f64 => Mu,
    /// Controller sample period, s.
    Ts: f64 => Ts,
    /// 1 = Grünwald–Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast GL.
    method: i32 => Method,
    /// GL history length in samples (0 = full memory).
    memory_length: u32 => MemoryLength,
    /// Oustaloup order N.
    oustaloup_order: u32 => OustaloupOrder,
    /// Lower Oustaloup band edge, rad/s.
    omega_low: f64 => OmegaLow,
    /// Upper Oustaloup band edge, rad/s.
    omega_high: f64 => OmegaHigh,
    /// Lower output limit.
    u_min: f64 => UMin,
    /// Upper output limit.
    u_max: f64 => UMax,
    /// Derivative filter time constant, s (0 = off).
    derivative_filter: f64 => DerivativeFilter,
    /// Wrap the error to (−π, π].
    wrap_error: bool => WrapError,
    /// `method` = 4 (fast GL): relative tolerance of the compressed kernel.
    fast_tolerance: f64 => FastTolerance,
    /// `method` = 4 (fast GL): run length in s over which the tolerance holds (0 = default).
    fast_horizon: f64 => FastHorizon,
}

/// A value a controller table cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainsError {
    /// The controller core rejects a parameter.
    #[error("[{table}] {source}")]
    Parameter {
        /// `velocity` or `azimuth`.
        table: &'static str,
        /// What the core says.
        #[source]
        source: fopid_fmu::core::ParameterError,
    },
    /// A value cannot be stored into its FMU parameter (NaN, unknown method code, …).
    #[error("[{table}] {source}")]
    Set {
        /// `velocity` or `azimuth`.
        table: &'static str,
        /// What the FMU's variable table says.
        #[source]
        source: SetParameterError,
    },
    /// With `[robot.motor]`, an output limit past the motor's supply.
    #[error(
        "[{table}] {name} = {value} lies beyond the motor supply ±{v_max} V: with \
         [robot.motor] the loop outputs are voltages (leave {name} unset for ±v_max)"
    )]
    BeyondSupply {
        /// `velocity` or `azimuth`.
        table: &'static str,
        /// `u_min` or `u_max`.
        name: &'static str,
        /// The rejected limit.
        value: f64,
        /// The motor's `v_max`, V.
        v_max: f64,
    },
    /// A gains file could not be read.
    #[error("cannot read gains file {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// A gains file is not valid TOML for this schema (the message has the line and key).
    #[error("gains file {path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// Line, column, key path and what is wrong ([`crate::toml_input::TomlError`]).
        message: String,
    },
}

impl ControllerVariables {
    /// The full parameter set: the FMU's start values ([`Parameters::default`]) with
    /// `wrap_error` = `wrap_default`, overridden by what is set here through the FMU's own
    /// [`set_parameter`]; then checked by the core's [`Parameters::validate`]. `table` names
    /// the loop in errors.
    pub fn to_parameters(
        &self,
        table: &'static str,
        wrap_default: bool,
    ) -> Result<Parameters, GainsError> {
        let mut p = Parameters {
            wrap_error: wrap_default,
            ..Parameters::default()
        };
        for (id, value) in self.assignments() {
            set_parameter(&mut p, id, value).map_err(|source| GainsError::Set { table, source })?;
        }
        p.validate()
            .map_err(|source| GainsError::Parameter { table, source })?;
        Ok(p)
    }
}

/// Every parameter of `p` with its FMU variable, in the FMU's table order (the order a master
/// sets them in): the table's parameters, valued by [`parameter_value`].
pub fn fmu_parameters(p: &Parameters) -> impl Iterator<Item = (&'static Variable, Value)> + '_ {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(move |v| parameter_value(p, v.id).map(|x| (v, x)))
}

/// Every parameter of `p` as a JSON object `{name: value}` (summaries).
pub fn parameters_json(p: &Parameters) -> serde_json::Value {
    let m = fmu_parameters(p)
        .map(|(v, x)| {
            let x = match x {
                Value::Real(r) => serde_json::Value::from(r),
                Value::Integer(n) => serde_json::Value::from(n),
                Value::Boolean(b) => serde_json::Value::from(b),
            };
            (v.name.to_string(), x)
        })
        .collect();
    serde_json::Value::Object(m)
}

/// A gains file: `[velocity]` and `[azimuth]` tables of FMU variables, both optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsFile {
    /// The velocity loop's parameters.
    #[serde(default)]
    pub velocity: ControllerVariables,
    /// The azimuth loop's parameters.
    #[serde(default)]
    pub azimuth: ControllerVariables,
}

impl GainsFile {
    /// Parse gains from TOML text; `origin` names the source in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, GainsError> {
        crate::toml_input::parse(text).map_err(|e| GainsError::Parse {
            path: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// Read and parse a gains file.
    pub fn load(path: &Path) -> Result<Self, GainsError> {
        if let Ok(meta) = std::fs::metadata(path) {
            crate::toml_input::check_size(meta.len()).map_err(|e| GainsError::Parse {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
        let text = std::fs::read_to_string(path).map_err(|e| GainsError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The paper's Table 2 (PSO result): Kp1 = 5789, Ki1 = 150, λ1 = 0.87, Kd1 = 56, μ1 = 0.9
    /// for velocity; Kp2 = 322.3, Ki2 = 583, λ2 = 1.135, Kd2 = 0.0001, μ2 = 0.8 for azimuth.
    pub fn paper_table2() -> Self {
        TwoLoopGains::PAPER_TABLE2.to_gains_file()
    }
}

/// The five tuned numbers of one FOPID loop (eq. 22).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FopidGains {
    /// Kp.
    pub kp: f64,
    /// Ki.
    pub ki: f64,
    /// λ.
    pub lambda: f64,
    /// Kd.
    pub kd: f64,
    /// μ.
    pub mu: f64,
}

/// One of the five numbers of [`FopidGains`] (eq. 22).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    /// Proportional gain Kp.
    Kp,
    /// Integral gain Ki.
    Ki,
    /// Integral order λ.
    Lambda,
    /// Derivative gain Kd.
    Kd,
    /// Derivative order μ.
    Mu,
}

impl Gain {
    /// λ and μ: the orders an integer-order PID fixes at 1.
    pub fn is_order(self) -> bool {
        matches!(self, Gain::Lambda | Gain::Mu)
    }
}

impl FopidGains {
    /// One number.
    pub fn get(&self, g: Gain) -> f64 {
        match g {
            Gain::Kp => self.kp,
            Gain::Ki => self.ki,
            Gain::Lambda => self.lambda,
            Gain::Kd => self.kd,
            Gain::Mu => self.mu,
        }
    }

    /// The slot of one number.
    pub fn get_mut(&mut self, g: Gain) -> &mut f64 {
        match g {
            Gain::Kp => &mut self.kp,
            Gain::Ki => &mut self.ki,
            Gain::Lambda => &mut self.lambda,
            Gain::Kd => &mut self.kd,
            Gain::Mu => &mut self.mu,
        }
    }

    /// The gains of a loop's parameters.
    pub fn of(p: &Parameters) -> Self {
        FopidGains {
            kp: p.kp,
            ki: p.ki,
            lambda: p.lambda,
            kd: p.kd,
            mu: p.mu,
        }
    }

    /// Write these gains into a loop's parameters (everything else unchanged).
    pub fn apply_to(&self, p: &mut Parameters) {
        p.kp = self.kp;
        p.ki = self.ki;
        p.lambda = self.lambda;
        p.kd = self.kd;
        p.mu = self.mu;
    }
}

/// The robot's two control loops (paper Fig. 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlLoop {
    /// Loop 1: the velocity v (setpoint v_d).
    Velocity,
    /// Loop 2: the azimuth θ (setpoint θ_d).
    Azimuth,
}

/// One coordinate of the PSO's position: which loop, which number, and its name (used in
/// `[pso.bounds]`, checkpoints and summaries).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GainCoordinate {
    /// The loop.
    pub control_loop: ControlLoop,
    /// The number.
    pub gain: Gain,
    /// Its name.
    pub name: &'static str,
}

const fn coordinate(control_loop: ControlLoop, gain: Gain, name: &'static str) -> GainCoordinate {
    GainCoordinate {
        control_loop,
        gain,
        name,
    }
}

/// The ten numbers PSO tunes (paper Table 1 "Dimension 10"), in Table 2's order
/// [Kp1, Ki1, λ1, Kd1, μ1, Kp2, Ki2, λ2, Kd2, μ2] (1 = velocity, 2 = azimuth): the one layout
/// of a PSO position.
pub const GAIN_LAYOUT: [GainCoordinate; 10] = {
    use ControlLoop::{Azimuth, Velocity};
    [
        coordinate(Velocity, Gain::Kp, "kp_v"),
        coordinate(Velocity, Gain::Ki, "ki_v"),
        coordinate(Velocity, Gain::Lambda, "lambda_v"),
        coordinate(Velocity, Gain::Kd, "kd_v"),
        coordinate(Velocity, Gain::Mu, "mu_v"),
        coordinate(Azimuth, Gain::Kp, "kp_theta"),
        coordinate(Azimuth, Gain::Ki, "ki_theta"),
        coordinate(Azimuth, Gain::Lambda, "lambda_theta"),
        coordinate(Azimuth, Gain::Kd, "kd_theta"),
        coordinate(Azimuth, Gain::Mu, "mu_theta"),
    ]
};

/// The gains of both loops: the ten numbers PSO tunes, laid out by [`GAIN_LAYOUT`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLoopGains {
    /// Loop 1: velocity.
    pub velocity: FopidGains,
    /// Loop 2: azimuth.
    pub azimuth: FopidGains,
}

impl TwoLoopGains {
    /// Paper Table 2.
    pub const PAPER_TABLE2: TwoLoopGains = TwoLoopGains {
        velocity: FopidGains {
            kp: 5789.0,
            ki: 150.0,
            lambda: 0.87,
            kd: 56.0,
            mu: 0.9,
        },
        azimuth: FopidGains {
            kp: 322.3,
            ki: 583.0,
            lambda: 1.135,
            kd: 0.0001,
            mu: 0.8,
        },
    };

    /// A PSO position (`x.len()` = 10, [`GAIN_LAYOUT`] order) as gains.
    pub fn from_position(x: &[f64]) -> Self {
        let zero = FopidGains {
            kp: 0.0,
            ki: 0.0,
            lambda: 0.0,
            kd: 0.0,
            mu: 0.0,
        };
        let mut g = TwoLoopGains {
            velocity: zero,
            azimuth: zero,
        };
        for (c, &value) in GAIN_LAYOUT.iter().zip(x) {
            let slot = match c.control_loop {
                ControlLoop::Velocity => &mut g.velocity,
                ControlLoop::Azimuth => &mut g.azimuth,
            };
            *slot.get_mut(c.gain) = value;
        }
        g
    }

    /// As a gains file that sets only these ten variables.
    pub fn to_gains_file(&self) -> GainsFile {
        let table = |g: &FopidGains| ControllerVariables {
            Kp: Some(g.kp),
            Ki: Some(g.ki),
            lambda: Some(g.lambda),
            Kd: Some(g.kd),
            mu: Some(g.mu),
            ..ControllerVariables::default()
        };
        GainsFile {
            velocity: table(&self.velocity),
            azimuth: table(&self.azimuth),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gains-file fields are exactly the FMU table's parameters, each named as its
    /// variable, so a table change cannot leave the gains files behind.
    #[test]
    fn fields_are_the_fmu_tables_parameters() {
        let table: Vec<&str> = VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .map(|v| v.name)
            .collect();
        let mut fields: Vec<&str> = ControllerVariables::FIELDS
            .iter()
            .map(|&id| fopid_fmu::variables::by_id(id).name)
            .collect();
        // The serde names of a fully set table are the field names.
        let all = ControllerVariables::from_parameters(&Parameters::default());
        let written = toml::to_string(&all).unwrap();
        let keys: Vec<String> = written
            .lines()
            .map(|l| l.split(" = ").next().unwrap().to_string())
            .collect();
        assert_eq!(keys, fields, "field names are the variables' names");
        fields.sort_unstable();
        let mut table_sorted = table.clone();
        table_sorted.sort_unstable();
        assert_eq!(fields, table_sorted);
    }

    #[test]
    fn parameters_round_trip_through_the_table() {
        let p = Parameters {
            kp: 3.25,
            memory_length: 77,
            wrap_error: true,
            ..Parameters::default()
        };
        let back = ControllerVariables::from_parameters(&p)
            .to_parameters("velocity", false)
            .unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn layout_puts_the_orders_at_table2s_places() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let g = TwoLoopGains::from_position(&x);
        assert_eq!((g.velocity.lambda, g.velocity.mu), (2.0, 4.0));
        assert_eq!(
            (g.azimuth.kp, g.azimuth.lambda, g.azimuth.mu),
            (5.0, 7.0, 9.0)
        );
        let orders: Vec<usize> = (0..10)
            .filter(|&i| GAIN_LAYOUT[i].gain.is_order())
            .collect();
        assert_eq!(orders, [2, 4, 7, 9]);
    }
}
