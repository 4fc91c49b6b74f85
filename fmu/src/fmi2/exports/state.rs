//! The exported `fmi2*` functions of FMU states (FMI 2.0 §2.1.8), the derivatives the shell
//! does not provide, the step and the status queries (§4.2).

/// The exported `fmi2*` functions of FMU states, derivatives, the step and the status queries
/// (expanded by [`crate::export_fmi2!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_state_and_step {
    ($model:ty) => {
        // --------------------------------------------------------------------- FMU state (2.1.8)

        $crate::__fmi2_function! { $model;
            /// `fmi2GetFMUstate`: snapshot of the whole instance (a NULL `*FMUstate` gets a new state; a
            /// live state of this instance is overwritten in place).
            safety: "`FMUstate` points to a NULL or live `fmi2FMUstate`",
            fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) as GetFMUstate,
            |inst| {
                // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
                let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
                let handle = inst.save_state(handle_of(*slot))?;
                *slot = state_of(handle);
                inst.log_event(&format!("fmi2GetFMUstate at t = {}", inst.model.time()));
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SetFMUstate`: restore a state handed out by this instance.
            fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) as SetFMUstate,
            |inst| {
                inst.restore_state(handle_of(FMUstate))?;
                inst.log_event(&format!(
                    "fmi2SetFMUstate: state {} at t = {}",
                    inst.state,
                    inst.model.time()
                ));
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2FreeFMUstate`: release a state and set `*FMUstate` to NULL (a NULL state is ignored).
            fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) as FreeFMUstate,
            |inst| {
                // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
                let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
                if slot.is_null() {
                    return Ok(fmi2OK);
                }
                let handle = handle_of(*slot);
                inst.saved_state(handle)?;
                inst.fmu_states.remove(handle);
                *slot = std::ptr::null_mut();
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SerializedFMUstateSize`: bytes needed by [`fmi2SerializeFMUstate`].
            fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                size: *mut usize,
            ) as SerializedFMUstateSize,
            |inst| {
                // SAFETY: `size` points to a writable size_t (caller's contract).
                let size = unsafe { output_value(size, "size") }?;
                let saved = inst.saved_state(handle_of(FMUstate))?;
                *size = $crate::fmi2::shell::serialize_state(saved.state, &saved.model)?.len();
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SerializeFMUstate`: the versioned postcard format of `fopid_fmu::fmi2::shell::serialize_state`;
            /// a larger buffer is zero-padded.
            safety: "`serializedState` has room for `size` bytes",
            fn fmi2SerializeFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                serializedState: *mut fmi2Byte,
                size: usize,
            ) as SerializeFMUstate,
            |inst| {
                let saved = inst.saved_state(handle_of(FMUstate))?;
                let bytes = $crate::fmi2::shell::serialize_state(saved.state, &saved.model)?;
                if size < bytes.len() {
                    return Err(ShellError::BadArgument(format!(
                        "size = {size} is too small: the serialized FMU state has {} bytes (see \
                         fmi2SerializedFMUstateSize)",
                        bytes.len()
                    )));
                }
                // SAFETY: `serializedState` has room for `size` bytes (caller's contract); u8 and
                // c_char have the same size and alignment.
                let out = unsafe { output_array(serializedState.cast::<u8>(), size, "serializedState") }?;
                out[..bytes.len()].copy_from_slice(&bytes);
                out[bytes.len()..].fill(0);
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2DeSerializeFMUstate`: parse and check a serialized state (magic, format version,
            /// GUID, every value; garbage → fmi2Error with the reason) into a new FMU state.
            safety: "`serializedState` holds `size` bytes",
            fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serializedState: *const fmi2Byte,
                size: usize,
                FMUstate: *mut fmi2FMUstate,
            ) as DeSerializeFMUstate,
            |inst| {
                // SAFETY: `serializedState` holds `size` bytes (caller's contract); u8 and c_char
                // have the same size and alignment.
                let bytes = unsafe { input_array(serializedState.cast::<u8>(), size, "serializedState") }?;
                // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
                let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
                let (state, model) = $crate::fmi2::shell::deserialize_state::<$model>(bytes, &inst.model.guid())?;
                let saved = $crate::fmi2::instance::SavedState { state, model };
                let handle = inst.fmu_states.overwrite_or_register(handle_of(*slot), saved);
                *slot = state_of(handle);
                Ok(fmi2OK)
            }
        }

        // ------------------------------------------------------------ not provided by this FMU

        $crate::__fmi2_unsupported! { $model;
            /// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
            fn fmi2GetDirectionalDerivative(
                vUnknown_ref: *const fmi2ValueReference,
                nUnknown: usize,
                vKnown_ref: *const fmi2ValueReference,
                nKnown: usize,
                dvKnown: *const fmi2Real,
                dvUnknown: *mut fmi2Real
            ) as GetDirectionalDerivative,
                "directional derivatives (providesDirectionalDerivative=\"false\")";
            /// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs="false"`).
            fn fmi2SetRealInputDerivatives(
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real
            ) as SetRealInputDerivatives,
                "input derivatives (canInterpolateInputs=\"false\"): inputs are held over a step";
            /// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`).
            fn fmi2GetRealOutputDerivatives(
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real
            ) as GetRealOutputDerivatives, "output derivatives (maxOutputDerivativeOrder=\"0\")";
        }

        // ---------------------------------------------------------------- Co-Simulation (4.2)

        $crate::__fmi2_function! { $model;
            /// `fmi2DoStep`: commit every controller sample in [t, t + h) with the inputs held. Checks
            /// that t is the end of the previous step, h > 0, and t + h ≤ the stop time if defined.
            fn fmi2DoStep(
                c: fmi2Component,
                currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            ) as DoStep,
            |inst| {
                let _ = noSetFMUStatePriorToCurrentPoint;
                inst.model
                    .do_step(currentCommunicationPoint, communicationStepSize)?;
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2CancelStep`: steps are synchronous, so there is never a step to cancel (fmi2Error,
            /// illegal call sequence).
            fn fmi2CancelStep(c: fmi2Component) as CancelStep,
            |_| Ok(fmi2OK)
        }

        $crate::__fmi2_no_status! { $model;
            /// `fmi2GetStatus`: no kind is available (there are no asynchronous steps):
            /// fmi2Discard.
            fn fmi2GetStatus(value: *mut fmi2Status) as GetStatus, SYNCHRONOUS;
            /// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status kind: fmi2Discard.
            fn fmi2GetIntegerStatus(value: *mut fmi2Integer) as GetIntegerStatus,
                "FMI 2.0 defines no Integer status";
            /// `fmi2GetStringStatus`: `fmi2PendingStatus` is never available (no pending step):
            /// fmi2Discard.
            fn fmi2GetStringStatus(value: *mut fmi2String) as GetStringStatus, SYNCHRONOUS;
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` = end of the last step.
            fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) as GetRealStatus,
            |inst| {
                // SAFETY: `value` points to a writable fmi2Real (caller's contract).
                let value = unsafe { output_value(value, "value") }?;
                let why = "only fmi2LastSuccessfulTime is a Real status";
                let time = inst.model.time();
                Ok(one_kind(inst, Function::GetRealStatus, s, (fmi2LastSuccessfulTime, time), value, why))
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the FMU never asks to stop).
            fn fmi2GetBooleanStatus(
                c: fmi2Component,
                s: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) as GetBooleanStatus,
            |inst| {
                // SAFETY: `value` points to a writable fmi2Boolean (caller's contract).
                let value = unsafe { output_value(value, "value") }?;
                let why = "only fmi2Terminated is a Boolean status";
                Ok(one_kind(inst, Function::GetBooleanStatus, s, (fmi2Terminated, fmi2False), value, why))
            }
        }
    };
}

/// Defines exported functions this FMU does not provide (derivatives): each checks the
/// instance and its state like every other function, then fails with a message naming the
/// capability flag of the model description.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_unsupported {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $function:ident,
        $what:literal;)+) => {
        $(
            $crate::__fmi2_function! { $model;
                $(#[$doc])*
                fn $name(c: fmi2Component $(, $arg: $argty)*) as $function,
                |_| {
                    $(let _ = $arg;)*
                    Err(ShellError::Unsupported {
                        model: <$model as Fmi2Model>::MODEL_IDENTIFIER,
                        what: $what,
                    })
                }
            }
        )+
    };
}

/// Defines exported status queries of which no kind is available: after the check of the
/// output pointer, fmi2Discard ([`discard`](crate::fmi2::exports::discard)) with the reason.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_no_status {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident(value: *mut $ty:ty) as $function:ident,
        $why:expr;)+) => {
        $(
            $crate::__fmi2_function! { $model;
                $(#[$doc])*
                fn $name(c: fmi2Component, s: fmi2StatusKind, value: *mut $ty) as $function,
                |inst| {
                    // SAFETY: `value` points to a writable value of its type (caller's
                    // contract).
                    let _ = unsafe { output_value(value, "value") }?;
                    Ok(discard(inst, Function::$function, s, $why))
                }
            }
        )+
    };
}
