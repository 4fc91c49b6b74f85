//! The checked C arguments shared by the FMI 2.0 and FMI 3.0 shells: arrays, single output
//! values, strings and FMU-state handles (both standards pass FMU states as `void*`).
//!
//! Every check fails with a [`ShellError`] naming the argument (FMI 3.0 shows it through
//! `Fmi3Error::Model`, with the same text).

use std::ffi::{CStr, c_char, c_void};

use super::shell::ShellError;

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

/// A slice over a C input array of `n` elements (empty for n = 0, whatever the pointer).
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` initialised elements that stay
/// valid and unmodified for `'a`.
pub unsafe fn input_array<'a, T>(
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

/// A mutable slice over a C output array of `n` elements (empty for n = 0).
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` writable, initialised elements
/// (any bit pattern of `T` is valid for the types used here), not aliased by any other
/// argument, valid for `'a`.
pub unsafe fn output_array<'a, T>(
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
pub unsafe fn output_value<'a, T>(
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
pub unsafe fn optional_string(s: *const c_char) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// A C array of `n` optional strings (`categories` of fmi2/fmi3SetDebugLogging): each entry
/// NULL (`None`) or borrowed as a `CStr`.
///
/// # Safety
/// As [`input_array`] for `n` pointers, each NULL or a NUL-terminated string valid for `'a`.
pub unsafe fn optional_strings<'a>(
    ptr: *const *const c_char,
    n: usize,
    argument: &'static str,
) -> Result<Vec<Option<&'a CStr>>, ShellError> {
    // SAFETY: `ptr` holds `n` pointers (caller's contract).
    let raw = unsafe { input_array(ptr, n, argument) }?;
    Ok(raw
        .iter()
        .map(|&p| {
            // SAFETY: each entry is NULL or a NUL-terminated string (caller's contract).
            (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
        })
        .collect())
}

/// The live `T` behind a C instance pointer (`fmi2Component`, `fmi3Instance`): `None` for
/// NULL, a misaligned pointer or one whose tag (`tag_of`) is not `magic` (not an instance,
/// or freed).
///
/// # Safety
/// `ptr` must be NULL or point to a `T` made by `Box::into_raw` that has not been dropped,
/// and no other reference to it may be live during `'a` (FMI: one call at a time per
/// instance).
pub unsafe fn tagged_mut<'a, T>(
    ptr: *mut c_void,
    magic: u64,
    tag_of: fn(&T) -> u64,
) -> Option<&'a mut T> {
    let p = ptr.cast::<T>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; by the caller's contract it points to a live T with no
    // other reference in use.
    let value = unsafe { &mut *p };
    (tag_of(value) == magic).then_some(value)
}

/// The handle of an FMU state pointer (`fmi2FMUstate`, `fmi3FMUState`): the instance's key
/// for it, 0 for NULL.
pub fn handle_of(state: *mut c_void) -> usize {
    state as usize
}

/// The FMU state pointer of a handle.
pub fn state_of(handle: usize) -> *mut c_void {
    handle as *mut c_void
}
