//! Controller parameters by FMU variable name: the `[velocity]` / `[azimuth]` tables of
//! scenarios and gains files, and the paper's Table 2 gains.
//!
//! A table sets any subset of the FMU's parameters (`Kp`, `Ki`, `Kd`, `lambda`, `mu`, `Ts`,
//! `method`, `memory_length`, `oustaloup_order`, `omega_low`, `omega_high`, `u_min`,
//! `u_max`, `derivative_filter`, `wrap_error`, `fast_tolerance`, `fast_horizon`); the rest keep the FMU's start values
//! ([`fopid_fmu::core::Parameters::default`]), except `wrap_error`, which defaults to on for
//! the azimuth loop and off for the velocity loop. A gains file (`fopid simulate --gains`)
//! has the same two tables and is laid over the scenario's: only the keys it names change.
use std::path::Path;

use fopid_fmu::core::{Method, Parameters};
use serde::{Deserialize, Serialize};

/// One loop's parameters by FMU variable name; `None` = not set here.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct ControllerVariables {
    /// Proportional gain (eq. 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub Kp: Option<f64>,
    /// Integral gain (eq. 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub Ki: Option<f64>,
    /// Derivative gain (eq. 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub Kd: Option<f64>,
    /// Integral order λ (eq. 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda: Option<f64>,
    /// Derivative order μ (eq. 22).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Controller sample period, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub Ts: Option<f64>,
    /// 1 = Grünwald–Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast GL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<i32>,
    /// GL history length in samples (0 = full memory).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memory_length: Option<u32>,
    /// Oustaloup order N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oustaloup_order: Option<u32>,
    /// Lower Oustaloup band edge, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega_low: Option<f64>,
    /// Upper Oustaloup band edge, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega_high: Option<f64>,
    /// Lower output limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_min: Option<f64>,
    /// Upper output limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_max: Option<f64>,
    /// Derivative filter time constant, s (0 = off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derivative_filter: Option<f64>,
    /// Wrap the error to (−π, π].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wrap_error: Option<bool>,
    /// `method` = 4 (fast GL): relative tolerance of the compressed kernel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fast_tolerance: Option<f64>,
    /// `method` = 4 (fast GL): run length in s over which the tolerance holds (0 = default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fast_horizon: Option<f64>,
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
    /// `other`'s values where it sets them, ours elsewhere.
    pub fn overlay(&self, other: &ControllerVariables) -> ControllerVariables {
        macro_rules! pick {
            ($($f:ident),*) => { ControllerVariables { $($f: other.$f.or(self.$f)),* } };
        }
        pick!(
            Kp,
            Ki,
            Kd,
            lambda,
            mu,
            Ts,
            method,
            memory_length,
            oustaloup_order,
            omega_low,
            omega_high,
            u_min,
            u_max,
            derivative_filter,
            wrap_error,
            fast_tolerance,
            fast_horizon
        )
    }

    /// The full parameter set: the FMU's start values overridden by what is set here;
    /// `wrap_default` is used when `wrap_error` is not set. Checked by the core's
    /// [`Parameters::validate`]; `table` names the loop in errors.
    pub fn to_parameters(
        &self,
        table: &'static str,
        wrap_default: bool,
    ) -> Result<Parameters, GainsError> {
        let d = Parameters::default();
        let method = match self.method {
            Some(code) => {
                Method::from_code(code).map_err(|source| GainsError::Parameter { table, source })?
            }
            None => d.method,
        };
        let p = Parameters {
            kp: self.Kp.unwrap_or(d.kp),
            ki: self.Ki.unwrap_or(d.ki),
            kd: self.Kd.unwrap_or(d.kd),
            lambda: self.lambda.unwrap_or(d.lambda),
            mu: self.mu.unwrap_or(d.mu),
            ts: self.Ts.unwrap_or(d.ts),
            method,
            memory_length: self.memory_length.unwrap_or(d.memory_length),
            oustaloup_order: self.oustaloup_order.unwrap_or(d.oustaloup_order),
            omega_low: self.omega_low.unwrap_or(d.omega_low),
            omega_high: self.omega_high.unwrap_or(d.omega_high),
            u_min: self.u_min.unwrap_or(d.u_min),
            u_max: self.u_max.unwrap_or(d.u_max),
            derivative_filter: self.derivative_filter.unwrap_or(d.derivative_filter),
            wrap_error: self.wrap_error.unwrap_or(wrap_default),
            fast_tolerance: self.fast_tolerance.unwrap_or(d.fast_tolerance),
            fast_horizon: self.fast_horizon.unwrap_or(d.fast_horizon),
        };
        p.validate()
            .map_err(|source| GainsError::Parameter { table, source })?;
        Ok(p)
    }
}

/// Every parameter of `p` as FMU variables: `(reals, integers, booleans)` by variable name,
/// the order a master sets them in.
pub fn fmu_variables(p: &Parameters) -> FmuVariables {
    FmuVariables {
        reals: [
            ("Kp", p.kp),
            ("Ki", p.ki),
            ("Kd", p.kd),
            ("lambda", p.lambda),
            ("mu", p.mu),
            ("Ts", p.ts),
            ("omega_low", p.omega_low),
            ("omega_high", p.omega_high),
            ("u_min", p.u_min),
            ("u_max", p.u_max),
            ("derivative_filter", p.derivative_filter),
            ("fast_tolerance", p.fast_tolerance),
            ("fast_horizon", p.fast_horizon),
        ],
        integers: [
            ("method", p.method.code()),
            ("memory_length", p.memory_length as i32),
            ("oustaloup_order", p.oustaloup_order as i32),
        ],
        booleans: [("wrap_error", p.wrap_error)],
    }
}

/// A controller's parameters as FMU variable assignments (see [`fmu_variables`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FmuVariables {
    /// Real parameters.
    pub reals: [(&'static str, f64); FmuVariables::REALS],
    /// Integer parameters.
    pub integers: [(&'static str, i32); FmuVariables::INTEGERS],
    /// Boolean parameters.
    pub booleans: [(&'static str, bool); 1],
}

impl FmuVariables {
    /// Number of Real parameters.
    pub const REALS: usize = 13;
    /// Number of Integer parameters.
    pub const INTEGERS: usize = 3;

    /// As a JSON object `{name: value}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for (k, v) in self.reals {
            m.insert(k.into(), v.into());
        }
        for (k, v) in self.integers {
            m.insert(k.into(), v.into());
        }
        for (k, v) in self.booleans {
            m.insert(k.into(), v.into());
        }
        serde_json::Value::Object(m)
    }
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
        let text = std::fs::read_to_string(path).map_err(|e| GainsError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The paper's Table 2 (PSO result): Kp1 = 5789, Ki1 = 150, λ1 = 0.87, Kd1 = 56, μ1 = 0.9
    /// for velocity; Kp2 = 322.3, Ki2 = 583, λ2 = 1.135, Kd2 = 0.0001, μ2 = 0.8 for azimuth.
    pub fn paper_table2() -> Self {
        LoopGains::PAPER_TABLE2.to_gains_file()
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

/// The ten numbers PSO tunes (paper Table 1 "Dimension 10"), in Table 2's order:
/// [Kp1, Ki1, λ1, Kd1, μ1, Kp2, Ki2, λ2, Kd2, μ2] (1 = velocity, 2 = azimuth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopGains {
    /// Loop 1: velocity.
    pub velocity: FopidGains,
    /// Loop 2: azimuth.
    pub azimuth: FopidGains,
}

impl LoopGains {
    /// Paper Table 2.
    pub const PAPER_TABLE2: LoopGains = LoopGains {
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

    /// In Table 2's order.
    pub fn to_array(&self) -> [f64; 10] {
        let (v, a) = (&self.velocity, &self.azimuth);
        [
            v.kp, v.ki, v.lambda, v.kd, v.mu, a.kp, a.ki, a.lambda, a.kd, a.mu,
        ]
    }

    /// From Table 2's order.
    pub fn from_array(x: [f64; 10]) -> Self {
        LoopGains {
            velocity: FopidGains {
                kp: x[0],
                ki: x[1],
                lambda: x[2],
                kd: x[3],
                mu: x[4],
            },
            azimuth: FopidGains {
                kp: x[5],
                ki: x[6],
                lambda: x[7],
                kd: x[8],
                mu: x[9],
            },
        }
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
