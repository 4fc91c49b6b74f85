//! Start values other than the table's: a `FopidController.fmu` packaged for one loop's gains
//! (`fopid fmu --gains FILE --loop velocity|azimuth`) carries them twice, from one
//! [`Parameters`]: as the `start` attributes of its `modelDescription.xml` (what a tool shows
//! and what FMI 2.0 §2.2.7 says the FMU has after instantiation) and as
//! `resources/`[`START_VALUES_FILE`], which the binary reads in `fmi2Instantiate` (and again in
//! `fmi2Reset`), so an instance holds those values before any `fmi2Set*`. Without the file the
//! start values are [`Parameters::default`].
//!
//! The file is one `name = value` line per parameter, in the table's order (`#` starts a
//! comment): Reals in the shortest form that reads back to the same bits, Integers, `true` or
//! `false`.
use std::path::Path;

use super::variables::{Causality, VARIABLES, Value, VarType, parameter_value, set_parameter};
use crate::core::Parameters;
use crate::fmi2::description::format_value;
use crate::fmi2::shell::ShellError;

/// The file in the FMU's `resources/` that holds the start values.
pub const START_VALUES_FILE: &str = "start_values.txt";

/// Every parameter of `p` as the text of a [`START_VALUES_FILE`].
pub fn start_values_text(p: &Parameters) -> String {
    let mut s = String::from(
        "# FopidController start values (written by `fopid fmu --gains`; read at instantiation)\n",
    );
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        if let Some(value) = parameter_value(p, v.id) {
            s += &format!("{} = {}\n", v.name, format_value(value));
        }
    }
    s
}

/// The parameters a [`START_VALUES_FILE`] text sets over [`Parameters::default`], checked by
/// the controller core; the error names `origin`, the line and the variable.
pub fn parse_start_values(text: &str, origin: &str) -> Result<Parameters, String> {
    let mut p = Parameters::default();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = |why: String| format!("{origin}, line {}: {why}", i + 1);
        let (name, value) = line
            .split_once('=')
            .map(|(n, v)| (n.trim(), v.trim()))
            .ok_or_else(|| at(format!("`{line}` is not `name = value`")))?;
        let var = VARIABLES
            .iter()
            .find(|v| v.name == name && v.causality == Causality::Parameter)
            .ok_or_else(|| at(format!("{name} is not a parameter of FopidController")))?;
        let bad = || {
            at(format!(
                "{name} = {value} is not a valid {:?}",
                var.var_type
            ))
        };
        let value = match var.var_type {
            VarType::Real => Value::Real(value.parse().map_err(|_| bad())?),
            VarType::Integer => Value::Integer(value.parse().map_err(|_| bad())?),
            VarType::Boolean => Value::Boolean(value.parse().map_err(|_| bad())?),
            VarType::String => return Err(bad()),
        };
        set_parameter(&mut p, var.id, value).map_err(|e| at(e.to_string()))?;
    }
    p.validate().map_err(|e| format!("{origin}: {e}"))?;
    Ok(p)
}

/// The start values of an instance whose `fmuResourceLocation` is `resources`: those of its
/// [`START_VALUES_FILE`] when there is one, else [`Parameters::default`]. A location that is
/// not a `file:` URI has no file to read (the FMU was packaged without one).
pub fn load_start_values(resources: Option<&str>) -> Result<Parameters, ShellError> {
    let Some(dir) = resources.and_then(|uri| crate::fmi2::shell::resource_dir(uri).ok()) else {
        return Ok(Parameters::default());
    };
    let path = dir.join(START_VALUES_FILE);
    if !path.is_file() {
        return Ok(Parameters::default());
    }
    read(&path)
}

fn read(path: &Path) -> Result<Parameters, ShellError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ShellError::Model(format!("cannot read {origin}: {e}")))?;
    parse_start_values(&text, &origin).map_err(ShellError::Model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::Method;

    /// Written and read back, every parameter keeps its bits; a file without a line keeps the
    /// default there.
    #[test]
    fn start_values_round_trip_to_the_bit() {
        let p = Parameters {
            kp: 28.3,
            ki: 133.0,
            lambda: 0.58,
            kd: 0.1 + 0.2,
            mu: 1.03,
            method: Method::Oustaloup,
            oustaloup_order: 7,
            derivative_filter: 0.02,
            wrap_error: true,
            u_max: 6.849212817075758,
            u_min: -6.849212817075758,
            ..Parameters::default()
        };
        assert_eq!(parse_start_values(&start_values_text(&p), "t"), Ok(p));
        assert_eq!(
            parse_start_values("Kp = 2.5 # a comment\n\n", "t").map(|q| q.kp),
            Ok(2.5)
        );
    }

    /// A bad line names the file, the line and the variable.
    #[test]
    fn a_bad_line_is_named() {
        let e = parse_start_values("Kp = 1\nKq = 2\n", "f").unwrap_err();
        assert_eq!(e, "f, line 2: Kq is not a parameter of FopidController");
        let e = parse_start_values("method = x\n", "f").unwrap_err();
        assert!(
            e.starts_with("f, line 1: method = x is not a valid Integer"),
            "{e}"
        );
        let e = parse_start_values("lambda = 2.5\n", "f").unwrap_err();
        assert!(e.contains("lambda"), "{e}");
        let e = parse_start_values("setpoint = 1\n", "f").unwrap_err();
        assert!(e.contains("setpoint is not a parameter"), "{e}");
    }
}
