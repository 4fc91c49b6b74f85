//! The checked C arguments of the exported functions: the instance behind a component
//! pointer here, the arrays, single values, strings and FMU-state handles in [`crate::fmi2::c_args`]
//! (shared with the FMI 3.0 shell).

use super::super::instance::{INSTANCE_MAGIC, Instance};
use super::super::shell::Fmi2Model;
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

pub(super) use crate::fmi2::c_args::{
    handle_of, input_array, optional_string, output_array, output_value, state_of,
};
