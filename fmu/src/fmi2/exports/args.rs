//! The checked C arguments of the exported functions: the instance behind a component
//! pointer, arrays, single output values, strings and FMU-state handles.

use std::ffi::CStr;

use super::super::instance::{INSTANCE_MAGIC, Instance};
use super::super::shell::{Fmi2Model, ShellError};
use super::super::types::*;

/// The instance behind `c`, if `c` is a live instance.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`super::fmi2Instantiate`] that has not been freed, and
/// no other reference to the instance may be live (FMI: one call at a time per instance).
pub(super) unsafe fn instance<'a, M: Fmi2Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    let p = c.cast::<Instance<M>>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; by the caller's contract it points to a live Instance
    // created by Box::into_raw in fmi2Instantiate with no other reference in use.
    let inst = unsafe { &mut *p };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// The checks every array argument needs: NULL with n > 0, alignment, total size.
fn check_array<T>(ptr: *const T, n: usize, argument: &'static str) -> Result<(), ShellError> {
    if ptr.is_null() {
        return Err(ShellError::NullPointer {
            argument,
            detail: format!(" but its length is {n}"),
        });
    }
    if !ptr.is_aligned() {
        return Err(ShellError::Misaligned { argument });
    }
    if n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(ShellError::BadArgument(format!(
            "length {n} of {argument} is impossibly large"
        )));
    }
    Ok(())
}

/// A slice over a C input array of `n` elements.
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` initialised elements that stay
/// valid and unmodified for `'a`.
pub(super) unsafe fn input_array<'a, T>(
    ptr: *const T,
    n: usize,
    argument: &'static str,
) -> Result<&'a [T], ShellError> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, argument)?;
    // SAFETY: non-NULL, aligned, size within isize::MAX (checked above); validity and
    // lifetime of the n elements are the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A mutable slice over a C output array of `n` elements.
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` writable elements, not aliased by
/// any other argument, valid for `'a`.
pub(super) unsafe fn output_array<'a, T>(
    ptr: *mut T,
    n: usize,
    argument: &'static str,
) -> Result<&'a mut [T], ShellError> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, argument)?;
    // SAFETY: non-NULL, aligned, size within isize::MAX (checked above); writability,
    // exclusivity and lifetime are the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A reference to a single C output value.
///
/// # Safety
/// If `ptr` is not NULL it must point to a writable `T` not aliased during `'a`.
pub(super) unsafe fn output_value<'a, T>(
    ptr: *mut T,
    argument: &'static str,
) -> Result<&'a mut T, ShellError> {
    // SAFETY: forwarded from the caller.
    let slice = unsafe { output_array(ptr, 1, argument) }?;
    Ok(&mut slice[0])
}

/// An optional C string argument as owned text (lossy UTF-8).
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub(super) unsafe fn optional_string(s: fmi2String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// The handle of an FMU state pointer (the key of [`Instance::fmu_states`]).
pub(super) fn handle_of(state: fmi2FMUstate) -> usize {
    state as usize
}

/// The FMU state pointer of a handle.
pub(super) fn state_of(handle: usize) -> fmi2FMUstate {
    handle as fmi2FMUstate
}
