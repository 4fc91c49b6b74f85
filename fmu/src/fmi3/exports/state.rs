//! The exported `fmi3*` functions of FMU states, the step and the derivatives the shell does not provide

/// The exported `fmi3*` functions of FMU states, the step and the derivatives the shell does not provide (expanded by [`crate::export_fmi3!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_state_and_step {
    ($model:ty) => {
        // -------------------------------------------------------------------------- FMU state

        $crate::__fmi3_function! { $model;
            /// `fmi3GetFMUState`: snapshot of the whole instance (a NULL `*FMUState` gets a new state;
            /// a live state of this instance is overwritten in place).
            fn fmi3GetFMUState(instance, FMUState: *mut fmi3FMUState) as GetFMUState,
            |inst| {
                // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
                let slot = unsafe { output_value(FMUState, "FMUState") }?;
                *slot = state_of(inst.get_fmu_state(handle_of(*slot))?);
                Ok(())
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SetFMUState`: restore a state handed out by this instance.
            fn fmi3SetFMUState(instance, FMUState: fmi3FMUState) as SetFMUState,
            |inst| inst.set_fmu_state(handle_of(FMUState))
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3FreeFMUState`: release a state and set `*FMUState` to NULL (NULL is ignored).
            fn fmi3FreeFMUState(instance, FMUState: *mut fmi3FMUState) as FreeFMUState,
            |inst| {
                // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
                let slot = unsafe { output_value(FMUState, "FMUState") }?;
                inst.free_fmu_state(handle_of(*slot))?;
                *slot = std::ptr::null_mut();
                Ok(())
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SerializedFMUStateSize`: bytes needed by [`fmi3SerializeFMUState`].
            fn fmi3SerializedFMUStateSize(
                instance,
                FMUState: fmi3FMUState,
                size: *mut usize,
            ) as SerializedFMUStateSize,
            |inst| {
                // SAFETY: `size` points to a writable size_t (caller's contract).
                let size = unsafe { output_value(size, "size") }?;
                *size = inst.serialize_fmu_state(handle_of(FMUState))?.len();
                Ok(())
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SerializeFMUState`: the FMI 2.0 FMU's versioned postcard format; a larger buffer
            /// is zero-padded.
            fn fmi3SerializeFMUState(
                instance,
                FMUState: fmi3FMUState,
                serializedState: *mut fmi3Byte,
                size: usize,
            ) as SerializeFMUState,
            |inst| {
                let bytes = inst.serialize_fmu_state(handle_of(FMUState))?;
                if size < bytes.len() {
                    return Err(Fmi3Error::Model(ShellError::BadArgument(format!(
                        "size = {size} is too small: the serialized FMU state has {} bytes (see \
fmi3SerializedFMUStateSize)",
                        bytes.len()
                    ))));
                }
                // SAFETY: `serializedState` has room for `size` bytes (caller's contract).
                let out = unsafe { output_array(serializedState, size, "serializedState") }?;
                out[..bytes.len()].copy_from_slice(&bytes);
                out[bytes.len()..].fill(0);
                Ok(())
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3DeserializeFMUState`: parse and check a serialized state (signature, format
            /// version, token, every value; garbage → fmi3Error with the reason) into a new FMU state,
            /// or into `*FMUState` if that is a live state of this instance.
            fn fmi3DeserializeFMUState(
                instance,
                serializedState: *const fmi3Byte,
                size: usize,
                FMUState: *mut fmi3FMUState,
            ) as DeserializeFMUState,
            |inst| {
                // SAFETY: `serializedState` holds `size` bytes (caller's contract).
                let bytes = unsafe { input_array(serializedState, size, "serializedState") }?;
                // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
                let slot = unsafe { output_value(FMUState, "FMUState") }?;
                *slot = state_of(inst.deserialize_fmu_state(bytes, handle_of(*slot))?);
                Ok(())
            }
        }

        // ---------------------------------------------------------------------- Co-Simulation

        $crate::__fmi3_function! { $model;
            /// `fmi3DoStep`: commit every controller sample in [t, t + h) with the inputs held. Checks
            /// that t is the end of the previous step, h > 0 and t + h ≤ the stop time if defined.
            /// Out-arguments: no event handling, no termination request, no early return;
            /// `lastSuccessfulTime` = t + h.
            fn fmi3DoStep(
                instance,
                currentCommunicationPoint: fmi3Float64,
                communicationStepSize: fmi3Float64,
                noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                eventHandlingNeeded: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                earlyReturn: *mut fmi3Boolean,
                lastSuccessfulTime: *mut fmi3Float64,
            ) as DoStep,
            |inst| {
                let _ = noSetFMUStatePriorToCurrentPoint;
                // SAFETY: the four out-arguments point to writable values (caller's contract); they
                // are checked before the step so that a bad pointer leaves the instance unchanged.
                let last = unsafe { output_value(lastSuccessfulTime, "lastSuccessfulTime") }?;
                for (pointer, argument) in [
                    (eventHandlingNeeded, "eventHandlingNeeded"),
                    (terminateSimulation, "terminateSimulation"),
                    (earlyReturn, "earlyReturn"),
                ] {
                    // SAFETY: as above.
                    unsafe { write_boolean(pointer, false, argument) }?;
                }
                *last = inst.do_step(currentCommunicationPoint, communicationStepSize)?;
                Ok(())
            }
        }

        // ------------------------------------------------------------------------- derivatives

        $crate::__fmi3_derivative! { $model;
            /// `fmi3GetDirectionalDerivative`: not provided.
            fn fmi3GetDirectionalDerivative as GetDirectionalDerivative,
                "directional derivatives (providesDirectionalDerivatives=\"false\")";
            /// `fmi3GetAdjointDerivative`: not provided.
            fn fmi3GetAdjointDerivative as GetAdjointDerivative,
                "adjoint derivatives (providesAdjointDerivatives=\"false\")";
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3GetOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`).
            fn fmi3GetOutputDerivatives(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                orders: *const fmi3Int32,
                values: *mut fmi3Float64,
                nValues: usize,
            ) as GetOutputDerivatives,
            |_| {
                let _ = (valueReferences, nValueReferences, orders, values, nValues);
                Err(Fmi3Error::Model(ShellError::Unsupported {
                    model: <$model as $crate::fmi2::shell::Fmi2Model>::MODEL_IDENTIFIER,
                    what: "output derivatives (maxOutputDerivativeOrder=\"0\")",
                }))
            }
        }
    };
}

/// Defines the exported derivative functions the shell does not provide (directional and
/// adjoint: the same C signature): each checks the instance and its state like every other
/// function, then fails with a message naming the capability flag of the model description.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_derivative {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident as $function:ident, $what:literal;)+) => {
        $(
            $crate::__fmi3_function! { $model;
                $(#[$doc])*
                fn $name(
                    instance,
                    unknowns: *const fmi3ValueReference,
                    nUnknowns: usize,
                    knowns: *const fmi3ValueReference,
                    nKnowns: usize,
                    seed: *const fmi3Float64,
                    nSeed: usize,
                    sensitivity: *mut fmi3Float64,
                    nSensitivity: usize,
                ) as $function,
                |_| {
                    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity);
                    let _ = nSensitivity;
                    Err(Fmi3Error::Model(ShellError::Unsupported {
                        model: <$model as $crate::fmi2::shell::Fmi2Model>::MODEL_IDENTIFIER,
                        what: $what,
                    }))
                }
            }
        )+
    };
}
