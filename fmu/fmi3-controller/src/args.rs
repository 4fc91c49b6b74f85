//! The checked C arguments of the exported functions: the instance behind an `fmi3Instance`,
//! arrays, single output values, strings and FMU-state handles.

use std::ffi::{CStr, c_void};

use fopid_fmu::fmi3::Fmi3Error;
use fopid_fmu::fmi3::types::{fmi3FMUState, fmi3Instance, fmi3String};

use crate::Handle;

/// Tag at the start of every live [`Handle`], checked on each call to catch a pointer that is
/// not an instance of this FMU (e.g. an FMU state passed as instance). Cleared on free.
pub(crate) const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"FOPID3in");

/// The handle behind `instance`, if it is a live instance.
///
/// # Safety
/// `instance` must be NULL or a pointer returned by `fmi3InstantiateCoSimulation` that has not
/// been freed, and no other reference to it may be live (FMI: one call at a time per instance).
pub(crate) unsafe fn handle<'a>(instance: fmi3Instance) -> Option<&'a mut Handle> {
    let p = instance.cast::<Handle>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; by the caller's contract it points to a live Handle made
    // by Box::into_raw in fmi3InstantiateCoSimulation, with no other reference in use.
    let handle = unsafe { &mut *p };
    (handle.magic == INSTANCE_MAGIC).then_some(handle)
}

/// The checks every array argument needs: NULL with n > 0, alignment, total size.
fn check_array<T>(ptr: *const T, n: usize, argument: &'static str) -> Result<(), Fmi3Error> {
    if ptr.is_null() {
        return Err(Fmi3Error::NullPointer {
            argument,
            detail: format!(" but its length is {n}"),
        });
    }
    if !ptr.is_aligned() {
        return Err(Fmi3Error::Misaligned { argument });
    }
    if n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(Fmi3Error::BadArgument(format!(
            "length {n} of {argument} is impossibly large"
        )));
    }
    Ok(())
}

/// A slice over a C input array of `n` elements (empty for n = 0, whatever the pointer).
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` initialised elements that stay
/// valid and unmodified for `'a`.
pub(crate) unsafe fn input_array<'a, T>(
    ptr: *const T,
    n: usize,
    argument: &'static str,
) -> Result<&'a [T], Fmi3Error> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, argument)?;
    // SAFETY: non-NULL, aligned, size within isize::MAX (checked above); validity and
    // lifetime of the n elements are the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A mutable slice over a C output array of `n` elements (empty for n = 0).
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` writable, initialised elements
/// (any bit pattern of `T` is valid for the types used here), not aliased, valid for `'a`.
pub(crate) unsafe fn output_array<'a, T>(
    ptr: *mut T,
    n: usize,
    argument: &'static str,
) -> Result<&'a mut [T], Fmi3Error> {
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
pub(crate) unsafe fn output_value<'a, T>(
    ptr: *mut T,
    argument: &'static str,
) -> Result<&'a mut T, Fmi3Error> {
    // SAFETY: forwarded from the caller.
    let slice = unsafe { output_array(ptr, 1, argument) }?;
    Ok(&mut slice[0])
}

/// Booleans of a C input array (`fmi3Boolean` = C `bool`), read as bytes so that a byte other
/// than 0 or 1 is taken as true instead of becoming an invalid Rust `bool`.
///
/// # Safety
/// As [`input_array`] for `n` bytes.
pub(crate) unsafe fn input_booleans(
    ptr: *const bool,
    n: usize,
    argument: &'static str,
) -> Result<Vec<bool>, Fmi3Error> {
    // SAFETY: forwarded from the caller; a C bool is one byte.
    let bytes = unsafe { input_array(ptr.cast::<u8>(), n, argument) }?;
    Ok(bytes.iter().map(|&b| b != 0).collect())
}

/// Write `value` as a C `bool` (byte 0 or 1) through an output pointer.
///
/// # Safety
/// As [`output_value`] for one byte.
pub(crate) unsafe fn write_boolean(
    ptr: *mut bool,
    value: bool,
    argument: &'static str,
) -> Result<(), Fmi3Error> {
    // SAFETY: forwarded from the caller; a C bool is one byte and any byte may be overwritten.
    *unsafe { output_value(ptr.cast::<u8>(), argument) }? = u8::from(value);
    Ok(())
}

/// An optional C string argument as owned text (lossy UTF-8).
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub(crate) unsafe fn optional_string(s: fmi3String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// The handle of an FMU state pointer (the instance's key for it; 0 = NULL).
pub(crate) fn handle_of(state: fmi3FMUState) -> usize {
    state as usize
}

/// The FMU state pointer of a handle.
pub(crate) fn state_of(handle: usize) -> fmi3FMUState {
    handle as *mut c_void
}
