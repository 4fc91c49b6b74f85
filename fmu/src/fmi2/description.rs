//! The generic half of a model's FMI 2.0 description: the types of one variable-table row
//! (`<ScalarVariable>`), units and the text forms of values. Each model
//! ([`super::shell::Fmi2Model`]) brings its own table; the shell and the XML writer
//! ([`super::xml`]) both read it, so the two cannot disagree.

use std::fmt::Write as _;

/// FMI 2.0 `causality` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`: set by the user before (fixed) or also during (tunable) the simulation.
    Parameter,
    /// `input`: set by the master at every communication point.
    Input,
    /// `output`: computed by the FMU.
    Output,
}

impl Causality {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// FMI 2.0 `variability` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// `fixed`: can only change before `fmi2ExitInitializationMode`.
    Fixed,
    /// `tunable`: may also change between communication steps.
    Tunable,
    /// `discrete`: changes only at (sample) instants; the only choice for Booleans.
    Discrete,
    /// `continuous`: a Real that may change at any time.
    Continuous,
}

impl Variability {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial` attribute (only the values these FMUs use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: the start value is the value (parameters).
    Exact,
    /// `calculated`: computed by the FMU from the inputs and parameters (outputs).
    Calculated,
}

impl Initial {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real` (f64).
    Real,
    /// `fmi2Integer` (i32).
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String` (read and written through [`super::shell::Fmi2Model::get_string`] /
    /// [`super::shell::Fmi2Model::set_string`], not through [`Value`]).
    String,
}

impl VarType {
    /// The element name in modelDescription.xml (`<Real>`, `<Integer>`, `<Boolean>`,
    /// `<String>`).
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// A value of one of the numeric and Boolean base types (Strings go through their own calls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A Real value.
    Real(f64),
    /// An Integer value.
    Integer(i32),
    /// A Boolean value.
    Boolean(bool),
}

/// One row of a model's variable table (one `<ScalarVariable>`); `Id` is the model's own name
/// for the quantity, which its get/set code matches on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable<Id: 'static> {
    /// Which quantity this is.
    pub id: Id,
    /// FMI variable name.
    pub name: &'static str,
    /// FMI value reference (unique over all types in this FMU).
    pub value_reference: u32,
    /// FMI causality.
    pub causality: Causality,
    /// FMI variability.
    pub variability: Variability,
    /// FMI initial (None = no attribute, as required for inputs).
    pub initial: Option<Initial>,
    /// FMI base type.
    pub var_type: VarType,
    /// Unit name (must be one of the model's units), or None for a generic quantity.
    pub unit: Option<&'static str>,
    /// Inclusive minimum (Integer variables only), written as `min`.
    pub min: Option<i32>,
    /// Inclusive maximum (Integer variables only), written as `max`.
    pub max: Option<i32>,
    /// Description, written as `description`.
    pub description: &'static str,
}

impl<Id: 'static> Variable<Id> {
    /// A variable without `min`/`max`, with the `initial` its causality takes in these FMUs
    /// (FMI 2.0 §2.2.7): `exact` for parameters, `calculated` for outputs, none for inputs.
    #[allow(clippy::too_many_arguments)]
    pub const fn new(
        id: Id,
        name: &'static str,
        value_reference: u32,
        causality: Causality,
        variability: Variability,
        var_type: VarType,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        let initial = match causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Output => Some(Initial::Calculated),
            Causality::Input => None,
        };
        Variable {
            id,
            name,
            value_reference,
            causality,
            variability,
            initial,
            var_type,
            unit,
            min: None,
            max: None,
            description,
        }
    }
}

/// A unit definition: name and SI base-unit exponents for `<BaseUnit>` (FMI 2.0 §2.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    /// Unit name as referenced by variables.
    pub name: &'static str,
    /// Exponent of the kilogram.
    pub kg: i32,
    /// Exponent of the metre.
    pub m: i32,
    /// Exponent of the second.
    pub s: i32,
    /// Exponent of the radian.
    pub rad: i32,
}

impl Unit {
    /// A unit with no base-unit exponents yet (set the ones it has with struct update syntax).
    pub const fn named(name: &'static str) -> Unit {
        Unit {
            name,
            kg: 0,
            m: 0,
            s: 0,
            rad: 0,
        }
    }
}

/// The log categories every model of the shell provides (`<LogCategories>`,
/// `fmi2SetDebugLogging`): name and description.
pub const LOG_CATEGORIES: [(&str, &str); 2] = [
    (
        "logEvents",
        "Mode changes: initialization, reset, termination, FMU state get/set",
    ),
    (
        "logStatusError",
        "Every call that returns fmi2Error, with the reason",
    ),
];

/// What an output depends on directly within a step (`<ModelStructure><Outputs>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputDependencies {
    /// Direct feedthrough: the output at a communication point depends on every input set
    /// there (`dependenciesKind="dependent"`).
    AllInputs,
    /// No direct feedthrough: the output is a state, changed only by `fmi2DoStep`
    /// (`dependencies=""`).
    NoInputs,
}

/// `<DefaultExperiment>`: what a master runs when the user gives nothing else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`, s.
    pub start_time: f64,
    /// `stopTime`, s (omitted when None).
    pub stop_time: Option<f64>,
    /// `stepSize`, s.
    pub step_size: f64,
}

/// Escape a string for an XML attribute value (`& < > " '` and control characters).
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "&#{};", c as u32);
            }
            c => out.push(c),
        }
    }
    out
}

/// An `xs:double` literal that reads back to exactly `x` (shortest round-trip form; exponent
/// notation for very large or small magnitudes).
pub fn format_real(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The text of a start value in modelDescription.xml.
pub fn format_value(value: Value) -> String {
    match value {
        Value::Real(x) => format_real(x),
        Value::Integer(n) => n.to_string(),
        Value::Boolean(b) => b.to_string(),
    }
}

/// A GUID that identifies a variable table: `{prefix-…}` with the FNV-1a hash of every row's
/// name, value reference, type, causality and variability, so it changes whenever the table
/// does. `prefix` is 8 hexadecimal digits naming the model.
pub fn table_guid<Id>(prefix: &str, table: &[Variable<Id>]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for &b in bytes {
            hash ^= u64::from(b);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for v in table {
        feed(v.name.as_bytes());
        feed(&v.value_reference.to_le_bytes());
        feed(v.var_type.as_str().as_bytes());
        feed(v.causality.as_str().as_bytes());
        feed(v.variability.as_str().as_bytes());
        feed(&[0xff]);
    }
    let h = format!("{hash:016x}");
    format!(
        "{{{prefix}-{}-{}-{}-{}{:08x}}}",
        &h[0..4],
        &h[4..8],
        &h[8..12],
        &h[12..16],
        table.len()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_through_their_text() {
        for x in [0.0, 1e-3, -1e12, 1e12, 2.5, 1e-300, 123456.789, -0.0] {
            let text = format_real(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
        }
    }

    #[test]
    fn escaping_covers_markup_characters() {
        assert_eq!(
            escape(r#"a<b & "c">'"#),
            "a&lt;b &amp; &quot;c&quot;&gt;&apos;"
        );
    }
}
