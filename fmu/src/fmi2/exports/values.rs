//! The exported fmi2Get*/fmi2Set* functions (FMI 2.0 §2.1.7) and their bodies: value
//! references looked up in the model's variable table, values converted between the C types
//! and [`Value`].

use std::ffi::{CStr, CString};

use super::super::description::{Value, VarType, Variable};
use super::super::instance::Instance;
use super::super::shell::{Fmi2Model, ShellError, variable_of_type};
use super::super::types::*;
use super::{input_array, output_array};

/// The variable of type `ty` with value reference `vr`.
fn lookup<M: Fmi2Model>(
    model: &M,
    vr: fmi2ValueReference,
    ty: &'static str,
) -> Result<Variable<M::Id>, ShellError> {
    variable_of_type(model, vr, ty, VarType::as_str)
        .map_err(|hint| ShellError::UnknownValueReference { vr, hint })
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
pub unsafe fn get_values<M: Fmi2Model, T>(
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
pub unsafe fn set_values<M: Fmi2Model, T: Copy>(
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
pub fn get_strings<M: Fmi2Model>(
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
pub unsafe fn set_strings<M: Fmi2Model>(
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
pub fn real_of(value: Value) -> fmi2Real {
    match value {
        Value::Real(x) => x,
        other => unreachable!("a Real variable gave {other:?}"),
    }
}

/// The fmi2Integer of an Integer variable's value.
pub fn integer_of(value: Value) -> fmi2Integer {
    match value {
        Value::Integer(n) => n,
        other => unreachable!("an Integer variable gave {other:?}"),
    }
}

/// The fmi2Boolean of a Boolean variable's value.
pub fn boolean_of(value: Value) -> fmi2Boolean {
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

/// The exported fmi2Get*/fmi2Set* functions (expanded by [`crate::export_fmi2!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_values {
    ($model:ty) => {
        $crate::__fmi2_numbers! { $model;
            /// `fmi2GetReal`: outputs are computed for the current sample from the current
            /// inputs.
            fn fmi2GetReal(value: *mut fmi2Real) as GetReal, get_values(Real, real_of);
            /// `fmi2GetInteger`.
            fn fmi2GetInteger(value: *mut fmi2Integer) as GetInteger, get_values(Integer, integer_of);
            /// `fmi2GetBoolean`.
            fn fmi2GetBoolean(value: *mut fmi2Boolean) as GetBoolean, get_values(Boolean, boolean_of);
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2GetString`: the strings stay valid until the next fmi2GetString of the
            /// instance.
            fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) as GetString,
            |inst| {
                // SAFETY: `vr` holds `nvr` value references (caller's contract).
                let vrs = unsafe { input_array(vr, nvr, "vr") }?;
                // SAFETY: `value` has room for `nvr` strings (caller's contract).
                let values = unsafe { output_array(value, nvr, "value") }?;
                get_strings(inst, vrs, values)
            }
        }

        $crate::__fmi2_numbers! { $model;
            /// `fmi2SetReal`: inputs (finite values only), parameters before initialisation,
            /// tunable gains `Kp`, `Ki`, `Kd` also in StepComplete.
            fn fmi2SetReal(value: *const fmi2Real) as SetReal, set_values(Real, Value::Real);
            /// `fmi2SetInteger`.
            fn fmi2SetInteger(value: *const fmi2Integer) as SetInteger, set_values(Integer, Value::Integer);
            /// `fmi2SetBoolean` (any non-zero value is true).
            fn fmi2SetBoolean(value: *const fmi2Boolean) as SetBoolean,
                set_values(Boolean, |b| Value::Boolean(b != fmi2False));
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SetString`: String parameters (a NULL string is an error naming the
            /// variable).
            safety: "every entry of `value` is NULL or a NUL-terminated string",
            fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) as SetString,
            |inst| {
                // SAFETY: `vr` holds `nvr` value references (caller's contract).
                let vrs = unsafe { input_array(vr, nvr, "vr") }?;
                // SAFETY: `value` holds `nvr` strings (caller's contract).
                let values = unsafe { input_array(value, nvr, "value") }?;
                // SAFETY: each entry is NULL or NUL-terminated (caller's contract).
                unsafe { set_strings(inst, vrs, values) }
            }
        }
    };
}

/// Defines exported fmi2Get/fmi2Set functions of a numeric base type: [`get_values`] or
/// [`set_values`] for the variables of that type, with the conversion between the C type and
/// [`Value`]; only the doc, the type of `value`, the body and the conversion differ.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_numbers {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident(value: *$pointer:ident $ty:ty) as $function:ident,
        $body:ident($var_type:ident, $convert:expr);)+) => {
        $(
            $crate::__fmi2_function! { $model;
                $(#[$doc])*
                fn $name(
                    c: fmi2Component,
                    vr: *const fmi2ValueReference,
                    nvr: usize,
                    value: *$pointer $ty,
                ) as $function,
                // SAFETY: FMI array contracts (module docs of the exports).
                |inst| unsafe { $body(inst, VarType::$var_type, vr, nvr, value, $convert) }
            }
        )+
    };
}
