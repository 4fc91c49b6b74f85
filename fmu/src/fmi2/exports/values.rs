//! The bodies of fmi2Get*/fmi2Set*: value references looked up in the variable table, values
//! converted between the C types and [`Value`].

use super::super::instance::Instance;
use super::super::model::ShellError;
use super::super::types::*;
use super::args::{input_array, output_array};
use crate::variables::{self, MODEL_IDENTIFIER, Value, VarType, Variable};

/// The variable of type `ty` with value reference `vr`.
fn lookup(vr: fmi2ValueReference, ty: &'static str) -> Result<&'static Variable, ShellError> {
    match variables::by_value_reference(vr) {
        Some(v) if v.var_type.as_str() == ty => Ok(v),
        Some(v) => Err(ShellError::UnknownValueReference {
            vr,
            hint: format!(
                ": it is not of type {ty} (value reference {vr} is the {} variable {})",
                v.var_type.as_str(),
                v.name
            ),
        }),
        None => Err(ShellError::UnknownValueReference {
            vr,
            hint: format!(": {MODEL_IDENTIFIER} has no {ty} variable with this value reference"),
        }),
    }
}

/// [`lookup`] for a base type, the hot path of fmi2Get/Set: an enum comparison instead of a
/// string comparison; any mismatch goes through [`lookup`] for its error message.
fn lookup_typed(vr: fmi2ValueReference, ty: VarType) -> Result<&'static Variable, ShellError> {
    match variables::by_value_reference(vr) {
        Some(v) if v.var_type == ty => Ok(v),
        _ => lookup(vr, ty.as_str()),
    }
}

/// Common body of fmi2GetReal/Integer/Boolean.
///
/// # Safety
/// The array contracts of [`input_array`] (`vr`) and [`output_array`] (`value`), `nvr`
/// elements each.
pub(super) unsafe fn get_values<T>(
    inst: &mut Instance,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    convert: fn(Value) -> T,
) -> Result<fmi2Status, ShellError> {
    // SAFETY: `vr` holds `nvr` value references (caller's contract).
    let vrs = unsafe { input_array(vr, nvr, "vr") }?;
    // SAFETY: `value` has room for `nvr` values (caller's contract).
    let values = unsafe { output_array(value, nvr, "value") }?;
    for (&r, slot) in vrs.iter().zip(values) {
        let var = lookup_typed(r, ty)?;
        *slot = convert(inst.model.get(var)?);
    }
    Ok(fmi2OK)
}

/// Common body of fmi2SetReal/Integer/Boolean.
///
/// # Safety
/// The array contract of [`input_array`] for `vr` and `value`, `nvr` elements each.
pub(super) unsafe fn set_values<T: Copy>(
    inst: &mut Instance,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    convert: fn(T) -> Value,
) -> Result<fmi2Status, ShellError> {
    // SAFETY: `vr` holds `nvr` value references (caller's contract).
    let vrs = unsafe { input_array(vr, nvr, "vr") }?;
    // SAFETY: `value` holds `nvr` values (caller's contract).
    let values = unsafe { input_array(value, nvr, "value") }?;
    for (&r, &x) in vrs.iter().zip(values) {
        let var = lookup_typed(r, ty)?;
        inst.model.set(var, convert(x), inst.state)?;
    }
    Ok(fmi2OK)
}

/// The end of fmi2GetString/SetString once the arrays are checked: the FMU has no String
/// variables, so the first value reference (if any) is unknown.
pub(super) fn no_string_variables(vrs: &[fmi2ValueReference]) -> Result<fmi2Status, ShellError> {
    match vrs.first() {
        Some(&r) => Err(lookup(r, "String").expect_err("FopidController has no String variables")),
        None => Ok(fmi2OK),
    }
}

/// The fmi2Real of a Real variable's value.
pub(super) fn real_of(value: Value) -> fmi2Real {
    match value {
        Value::Real(x) => x,
        other => unreachable!("a Real variable gave {other:?}"),
    }
}

/// The fmi2Integer of an Integer variable's value.
pub(super) fn integer_of(value: Value) -> fmi2Integer {
    match value {
        Value::Integer(n) => n,
        other => unreachable!("an Integer variable gave {other:?}"),
    }
}

/// The fmi2Boolean of a Boolean variable's value.
pub(super) fn boolean_of(value: Value) -> fmi2Boolean {
    match value {
        Value::Boolean(b) => {
            if b {
                fmi2True
            } else {
                fmi2False
            }
        }
        other => unreachable!("a Boolean variable gave {other:?}"),
    }
}
