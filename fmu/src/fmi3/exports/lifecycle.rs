//! The exported `fmi3*` functions of version, logging, instantiation, initialisation and the modes

/// The exported `fmi3*` functions of version, logging, instantiation, initialisation and the modes (expanded by [`crate::export_fmi3!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_lifecycle {
    ($model:ty) => {
        // ------------------------------------------------------------------ version and logging

        /// `fmi3GetVersion`: `"3.0"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3GetVersion() -> *const std::ffi::c_char {
            c"3.0".as_ptr()
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SetDebugLogging`: categories `logEvents` / `logStatusError` (all of them when
            /// `nCategories` = 0); an unknown category is an error naming it.
            fn fmi3SetDebugLogging(
                instance,
                loggingOn: fmi3Boolean,
                nCategories: usize,
                categories: *const fmi3String,
            ) as SetDebugLogging,
            |inst| {
                // SAFETY: `categories` holds `nCategories` strings, each NULL or
                // NUL-terminated (caller's contract).
                let names = unsafe { optional_strings(categories, nCategories, "categories") }?;
                inst.set_debug_logging(loggingOn, &names)
            }
        }

        // ------------------------------------------------------------------------- instantiation

        /// `fmi3InstantiateCoSimulation`: a new instance in state Instantiated, or NULL with the
        /// reason logged (NULL or blank name, NULL or foreign instantiation token, `eventModeUsed`,
        /// required intermediate variables, a model that cannot be instantiated). `visible` is
        /// ignored, `intermediateUpdate` is never called (`providesIntermediateUpdate="false"`);
        /// `logMessage` may be NULL (no messages).
        ///
        /// # Safety
        /// Strings NULL or NUL-terminated; `requiredIntermediateVariables` holds
        /// `nRequiredIntermediateVariables` elements; `logMessage` NULL or a valid callback.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instanceName: fmi3String,
            instantiationToken: fmi3String,
            resourcePath: fmi3String,
            visible: fmi3Boolean,
            loggingOn: fmi3Boolean,
            eventModeUsed: fmi3Boolean,
            earlyReturnAllowed: fmi3Boolean,
            requiredIntermediateVariables: *const fmi3ValueReference,
            nRequiredIntermediateVariables: usize,
            instanceEnvironment: fmi3InstanceEnvironment,
            logMessage: Option<fmi3LogMessageCallback>,
            intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
        ) -> fmi3Instance {
            let _ = (visible, intermediateUpdate);
            let raw = $crate::fmi3::exports::RawCoSimulationArgs {
                instance_name: instanceName,
                instantiation_token: instantiationToken,
                resource_path: resourcePath,
                logging_on: loggingOn,
                event_mode_used: eventModeUsed,
                early_return_allowed: earlyReturnAllowed,
                required_intermediate_variables: requiredIntermediateVariables,
                n_required_intermediate_variables: nRequiredIntermediateVariables,
            };
            let logger = $crate::fmi3::exports::CLogger::new(logMessage, instanceEnvironment);
            // SAFETY: the arguments satisfy fmi3InstantiateCoSimulation's contract (forwarded).
            unsafe { $crate::fmi3::exports::instantiate::<$model>(raw, logger) }
        }

        $crate::__fmi3_refused_interface! { $model;
            /// `fmi3InstantiateModelExchange`: NULL, with a logged message: Co-Simulation only.
            fn fmi3InstantiateModelExchange() as "ModelExchange";
            /// `fmi3InstantiateScheduledExecution`: NULL, with a logged message: Co-Simulation
            /// only.
            fn fmi3InstantiateScheduledExecution(
                clockUpdate: Option<fmi3ClockUpdateCallback>,
                lockPreemption: Option<fmi3LockPreemptionCallback>,
                unlockPreemption: Option<fmi3UnlockPreemptionCallback>
            ) as "ScheduledExecution";
        }

        /// `fmi3FreeInstance`: release the instance and every FMU state it handed out. NULL (or a
        /// pointer that is not an instance) is ignored.
        ///
        /// # Safety
        /// See `fopid_fmu::fmi3::exports`; `instance` must not be used afterwards.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
            // SAFETY: forwarded under the same FMI contract.
            unsafe { $crate::fmi3::exports::free_instance::<$model>(instance) }
        }

        // ------------------------------------------------------------ initialization and modes

        $crate::__fmi3_function! { $model;
            /// `fmi3EnterInitializationMode`: start time (samples at startTime + k·Ts) and optional
            /// stop time; the tolerance is ignored (the controller is a discrete-time system).
            fn fmi3EnterInitializationMode(
                instance,
                toleranceDefined: fmi3Boolean,
                tolerance: fmi3Float64,
                startTime: fmi3Float64,
                stopTimeDefined: fmi3Boolean,
                stopTime: fmi3Float64,
            ) as EnterInitializationMode,
            |inst| inst.enter_initialization_mode(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3ExitInitializationMode`: builds the controller (invalid parameters are reported
            /// with the core's message naming the parameter) and enters Step Mode.
            fn fmi3ExitInitializationMode(instance) as ExitInitializationMode,
            |inst| inst.exit_initialization_mode()
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3Terminate`.
            fn fmi3Terminate(instance) as Terminate,
            |inst| inst.terminate()
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3Reset`: back to Instantiated with every start value.
            fn fmi3Reset(instance) as Reset,
            |inst| inst.reset()
        }

        $crate::__fmi3_never_legal! { $model;
            /// `fmi3EnterEventMode`: never legal (`hasEventMode="false"`).
            fn fmi3EnterEventMode() as EnterEventMode;
            /// `fmi3EnterStepMode`: never legal (Step Mode is entered by fmi3ExitInitializationMode).
            fn fmi3EnterStepMode() as EnterStepMode;
            /// `fmi3EnterConfigurationMode`: never legal (no structural parameters).
            fn fmi3EnterConfigurationMode() as EnterConfigurationMode;
            /// `fmi3ExitConfigurationMode`: never legal (no structural parameters).
            fn fmi3ExitConfigurationMode() as ExitConfigurationMode;
            /// `fmi3EvaluateDiscreteStates`: never legal (no Event Mode).
            fn fmi3EvaluateDiscreteStates() as EvaluateDiscreteStates;
            /// `fmi3UpdateDiscreteStates`: never legal (no Event Mode).
            fn fmi3UpdateDiscreteStates(
                discreteStatesNeedUpdate: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
                valuesOfContinuousStatesChanged: *mut fmi3Boolean,
                nextEventTimeDefined: *mut fmi3Boolean,
                nextEventTime: *mut fmi3Float64
            ) as UpdateDiscreteStates;
            /// `fmi3EnterContinuousTimeMode`: Model Exchange only.
            fn fmi3EnterContinuousTimeMode() as EnterContinuousTimeMode;
            /// `fmi3CompletedIntegratorStep`: Model Exchange only.
            fn fmi3CompletedIntegratorStep(
                noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                enterEventMode: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean
            ) as CompletedIntegratorStep;
            /// `fmi3SetTime`: Model Exchange only.
            fn fmi3SetTime(time: fmi3Float64) as SetTime;
            /// `fmi3SetContinuousStates`: Model Exchange only.
            fn fmi3SetContinuousStates(
                continuousStates: *const fmi3Float64,
                nContinuousStates: usize
            ) as SetContinuousStates;
            /// `fmi3GetContinuousStateDerivatives`: Model Exchange only.
            fn fmi3GetContinuousStateDerivatives(
                derivatives: *mut fmi3Float64,
                nContinuousStates: usize
            ) as GetContinuousStateDerivatives;
            /// `fmi3GetEventIndicators`: Model Exchange only.
            fn fmi3GetEventIndicators(
                eventIndicators: *mut fmi3Float64,
                nEventIndicators: usize
            ) as GetEventIndicators;
            /// `fmi3GetContinuousStates`: Model Exchange only.
            fn fmi3GetContinuousStates(
                continuousStates: *mut fmi3Float64,
                nContinuousStates: usize
            ) as GetContinuousStates;
            /// `fmi3GetNominalsOfContinuousStates`: Model Exchange only.
            fn fmi3GetNominalsOfContinuousStates(
                nominals: *mut fmi3Float64,
                nContinuousStates: usize
            ) as GetNominalsOfContinuousStates;
            /// `fmi3GetNumberOfEventIndicators`: Model Exchange only.
            fn fmi3GetNumberOfEventIndicators(nEventIndicators: *mut usize) as GetNumberOfEventIndicators;
            /// `fmi3GetNumberOfContinuousStates`: Model Exchange only.
            fn fmi3GetNumberOfContinuousStates(nContinuousStates: *mut usize) as GetNumberOfContinuousStates;
            /// `fmi3ActivateModelPartition`: Scheduled Execution only.
            fn fmi3ActivateModelPartition(
                clockReference: fmi3ValueReference,
                activationTime: fmi3Float64
            ) as ActivateModelPartition;
        }
    };
}

/// Defines the exported instantiation functions of the interfaces the shell's FMUs do not
/// implement (Model Exchange, Scheduled Execution): the seven arguments both start with, then
/// the interface's own callbacks; each returns NULL with a logged message naming the interface.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused_interface {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $interface:literal;)+) => {
        $(
            $(#[$doc])*
            ///
            /// # Safety
            /// `logMessage` NULL or a valid callback.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: Option<fmi3LogMessageCallback>
                $(, $arg: $argty)*
            ) -> fmi3Instance {
                let _ = (instanceName, instantiationToken, resourcePath, visible, loggingOn);
                $(let _ = $arg;)*
                $crate::fmi3::exports::refuse_other_interface::<$model>(
                    $crate::fmi3::exports::CLogger::new(logMessage, instanceEnvironment),
                    stringify!($name),
                    $interface,
                )
            }
        )+
    };
}
