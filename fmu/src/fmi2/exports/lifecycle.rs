//! The exported `fmi2*` functions of inquiry, logging and the life cycle (FMI 2.0 §2.1.4–2.1.6).

/// The exported `fmi2*` functions of inquiry, logging and the life cycle (expanded by
/// [`crate::export_fmi2!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_lifecycle {
    ($model:ty) => {
        // --------------------------------------------------- inquiry and logging (2.1.4/2.1.5)

        /// `fmi2GetTypesPlatform`: `"default"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const std::ffi::c_char {
            c"default".as_ptr()
        }

        /// `fmi2GetVersion`: `"2.0"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const std::ffi::c_char {
            c"2.0".as_ptr()
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SetDebugLogging`: switch the categories `logEvents` / `logStatusError` (all
            /// of them when `nCategories` = 0); an unknown category is an error naming it.
            safety: "`categories` holds `nCategories` strings",
            fn fmi2SetDebugLogging(
                c: fmi2Component,
                loggingOn: fmi2Boolean,
                nCategories: usize,
                categories: *const fmi2String,
            ) as SetDebugLogging,
            |inst| {
                // SAFETY: `categories` holds `nCategories` strings, each NULL or
                // NUL-terminated (caller's contract).
                let names = unsafe { optional_strings(categories, nCategories, "categories") }?;
                inst.set_debug_logging(loggingOn != fmi2False, &names)?;
                Ok(fmi2OK)
            }
        }

        // ------------------------------------------------------------------ life cycle (2.1.6)

        /// `fmi2Instantiate`: a new Co-Simulation instance, or NULL (with a logged message when
        /// a logger is available) for NULL callbacks/logger, a NULL or empty name, fmuType ≠
        /// fmi2CoSimulation, a GUID that is not the model's, or a model that cannot be made (its
        /// message). `visible` is ignored; the memory callbacks are never used
        /// (`canNotUseMemoryManagementFunctions="true"`).
        ///
        /// # Safety
        /// Strings NULL or NUL-terminated; `functions` NULL or a valid `fmi2CallbackFunctions`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: fmi2String,
            fmuType: fmi2Type,
            fmuGUID: fmi2String,
            fmuResourceLocation: fmi2String,
            functions: *const fmi2CallbackFunctions,
            visible: fmi2Boolean,
            loggingOn: fmi2Boolean,
        ) -> fmi2Component {
            let _ = visible;
            // SAFETY: the arguments satisfy fmi2Instantiate's contract (forwarded).
            unsafe {
                $crate::fmi2::exports::instantiate::<$model>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    loggingOn,
                )
            }
        }

        /// `fmi2FreeInstance`: release the instance and every FMU state it handed out. NULL is
        /// ignored.
        ///
        /// # Safety
        /// See `fopid_fmu::fmi2::exports`; `c` must not be used afterwards.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
            // SAFETY: forwarded under the same FMI contract.
            unsafe { $crate::fmi2::exports::free_instance::<$model>(c) }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2SetupExperiment`: start time (samples at startTime + k·Ts) and optional stop
            /// time; the tolerance is ignored (the controller is a discrete-time system).
            fn fmi2SetupExperiment(
                c: fmi2Component,
                toleranceDefined: fmi2Boolean,
                tolerance: fmi2Real,
                startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean,
                stopTime: fmi2Real,
            ) as SetupExperiment,
            |inst| {
                let _ = (toleranceDefined, tolerance);
                let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
                inst.model.setup_experiment(startTime, stop)?;
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2EnterInitializationMode`.
            fn fmi2EnterInitializationMode(c: fmi2Component) as EnterInitializationMode,
            |inst| {
                inst.state = ModelState::InitializationMode;
                inst.log_event("fmi2EnterInitializationMode");
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2ExitInitializationMode`: the model builds what runs; invalid parameters (e.g.
            /// a controller's λ ∉ (0, 2)) are reported here with a message naming the parameter.
            fn fmi2ExitInitializationMode(c: fmi2Component) as ExitInitializationMode,
            |inst| {
                inst.model.exit_initialization()?;
                inst.state = ModelState::StepComplete;
                inst.log_event(&format!(
                    "fmi2ExitInitializationMode: {}",
                    inst.model.initialization_summary()
                ));
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2Terminate`.
            fn fmi2Terminate(c: fmi2Component) as Terminate,
            |inst| {
                inst.state = ModelState::Terminated;
                inst.log_event(&format!("fmi2Terminate at t = {}", inst.model.time()));
                Ok(fmi2OK)
            }
        }

        $crate::__fmi2_function! { $model;
            /// `fmi2Reset`: back to Instantiated with every start value.
            fn fmi2Reset(c: fmi2Component) as Reset,
            |inst| {
                inst.reset()?;
                inst.log_event("fmi2Reset");
                Ok(fmi2OK)
            }
        }
    };
}
