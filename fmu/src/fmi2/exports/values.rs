//! The bodies of fmi2Get*/fmi2Set*: value references looked up in the model's variable table,
//! values converted between the C types and [`Value`].

use std::ffi::{CStr, CString};

use super::super::description::{Value, VarType, Variable};
use super::super::instance::Instance;
use super::super::shell::{Fmi2Model, ShellError};
use super::super::types::*;
use super::args::{input_array, output_array};

/// The variable of type `ty` with value reference `vr`.
fn lookup<M: Fmi2Model>(
    model: &M,
    vr: fmi2ValueReference,
    ty: &'static str,
) -> Result<Variable<M::Id>, ShellError> {
    match model.by_value_reference(vr) {
        Some(v) if v.var_type.as_str() == ty => Ok(*v),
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
            hint: format!(
                ": {} has no {ty} variable with this value reference",
                M::MODEL_IDENTIFIER
            ),
        }),
    }
}

/// [`lookup`] for a base type, the hot path of fmi2Get/Set: an enum comparison instead of a
/// string comparison; any mismatch goes through [`lookup`] for its error message.
fn lookup_typed<M: Fmi2Model>(
    model: &M,
    vr: fmi2ValueReference,
    ty: VarType,
) -> Result<Variable<M::Id>, ShellError> {
    match model.by_value_reference(vr) {
        Some(v) if v.var_type == ty => Ok(*v),
        _ => lookup(model, vr, ty.as_str()),
    }
}

/// Common body of fmi2GetReal/Integer/Boolean.
///
/// # Safety
/// The array contracts of [`input_array`] (`vr`) and [`output_array`] (`value`), `nvr`
/// elements each.
pub(super) unsafe fn get_values<M: Fmi2Model, T>(
    inst: &mut Instance<M>,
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
        let var = lookup_typed(&inst.model, r, ty)?;
        *slot = convert(inst.model.get(&var)?);
    }
    Ok(fmi2OK)
}

/// Common body of fmi2SetReal/Integer/Boolean.
///
/// # Safety
/// The array contract of [`input_array`] for `vr` and `value`, `nvr` elements each.
pub(super) unsafe fn set_values<M: Fmi2Model, T: Copy>(
    inst: &mut Instance<M>,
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
        let var = lookup_typed(&inst.model, r, ty)?;
        inst.model.set(&var, convert(x), inst.state)?;
    }
    Ok(fmi2OK)
}

/// The body of fmi2GetString once the arrays are checked: each value is copied into a string
/// the instance owns until the next fmi2GetString (FMI 2.0 §2.1.7: valid until the next call).
pub(super) fn get_strings<M: Fmi2Model>(
    inst: &mut Instance<M>,
    vrs: &[fmi2ValueReference],
    values: &mut [fmi2String],
) -> Result<fmi2Status, ShellError> {
    let mut owned = Vec::with_capacity(vrs.len());
    for &r in vrs {
        let var = lookup_typed(&inst.model, r, VarType::String)?;
        let text = inst.model.get_string(&var)?;
        owned.push(CString::new(text.replace('\0', "\\0")).unwrap_or_default());
    }
    inst.strings = owned;
    for (slot, text) in values.iter_mut().zip(&inst.strings) {
        *slot = text.as_ptr();
    }
    Ok(fmi2OK)
}

/// The body of fmi2SetString once the arrays are checked (a NULL string is an error naming the
/// variable).
///
/// # Safety
/// Every non-NULL entry of `values` is a NUL-terminated string (caller's contract).
pub(super) unsafe fn set_strings<M: Fmi2Model>(
    inst: &mut Instance<M>,
    vrs: &[fmi2ValueReference],
    values: &[fmi2String],
) -> Result<fmi2Status, ShellError> {
    for (&r, &p) in vrs.iter().zip(values) {
        let var = lookup_typed(&inst.model, r, VarType::String)?;
        if p.is_null() {
            return Err(ShellError::NullPointer {
                argument: "value",
                detail: format!(" for the String variable {}", var.name),
            });
        }
        // SAFETY: non-NULL and NUL-terminated (caller's contract).
        let text = unsafe { CStr::from_ptr(p) }.to_string_lossy();
        inst.model.set_string(&var, &text, inst.state)?;
    }
    Ok(fmi2OK)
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
