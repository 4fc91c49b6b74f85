//! [`crate::export_fmi2!`]: the `#[no_mangle]` C symbols of one model's FMU binary, each a
//! forwarder to the generic function of the same name in [`super`].

/// Exports the 34 `fmi2*` functions for one model from the invoking crate (a cdylib): each is a
/// `#[unsafe(no_mangle)] pub unsafe extern "C"` function that forwards to the generic function
/// of the same name in [`crate::fmi2::exports`] for `$model` ([`crate::fmi2::shell::Fmi2Model`]).
///
/// Invoke it once, at the root of the cdylib crate of one FMU, and in no crate that another
/// FMU's crate depends on (the symbols of two models would clash at link time).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(unused_imports)]
        use $crate::fmi2::types::*;

        /// `fmi2FreeInstance` of this FMU's model (see `fopid_fmu::fmi2::exports`).
        ///
        /// # Safety
        /// The FMI 2.0 contract of the function (see `fopid_fmu::fmi2::exports`).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
            // SAFETY: the argument is forwarded unchanged under the same FMI contract.
            unsafe { $crate::fmi2::exports::fmi2FreeInstance::<$model>(c) }
        }

        $crate::export_fmi2!(@forward $model;
            fmi2SetDebugLogging(
                c: fmi2Component,
                loggingOn: fmi2Boolean,
                nCategories: usize,
                categories: *const fmi2String,
            ) -> fmi2Status;
            fmi2Instantiate(
                instanceName: fmi2String,
                fmuType: fmi2Type,
                fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                loggingOn: fmi2Boolean,
            ) -> fmi2Component;
            fmi2SetupExperiment(
                c: fmi2Component,
                toleranceDefined: fmi2Boolean,
                tolerance: fmi2Real,
                startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean,
                stopTime: fmi2Real,
            ) -> fmi2Status;
            fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
            fmi2Terminate(c: fmi2Component) -> fmi2Status;
            fmi2Reset(c: fmi2Component) -> fmi2Status;
            fmi2GetReal(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real,
            ) -> fmi2Status;
            fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status;
            fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status;
            fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status;
            fmi2SetReal(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real,
            ) -> fmi2Status;
            fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status;
            fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status;
            fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status;
            fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize(
                c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize,
            ) -> fmi2Status;
            fmi2SerializeFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                serializedState: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status;
            fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serializedState: *const fmi2Byte,
                size: usize,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status;
            fmi2GetDirectionalDerivative(
                c: fmi2Component,
                vUnknown_ref: *const fmi2ValueReference,
                nUnknown: usize,
                vKnown_ref: *const fmi2ValueReference,
                nKnown: usize,
                dvKnown: *const fmi2Real,
                dvUnknown: *mut fmi2Real,
            ) -> fmi2Status;
            fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real,
            ) -> fmi2Status;
            fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real,
            ) -> fmi2Status;
            fmi2DoStep(
                c: fmi2Component,
                currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            ) -> fmi2Status;
            fmi2CancelStep(c: fmi2Component) -> fmi2Status;
            fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer,
            ) -> fmi2Status;
            fmi2GetBooleanStatus(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean,
            ) -> fmi2Status;
            fmi2GetStringStatus(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String,
            ) -> fmi2Status;
        );

        /// `fmi2GetTypesPlatform`: `"default"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::fmi2::exports::fmi2GetTypesPlatform()
        }

        /// `fmi2GetVersion`: `"2.0"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::fmi2::exports::fmi2GetVersion()
        }
    };
    (@forward $model:ty; $($name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty;)+) => {
        $(
            #[doc = concat!("`", stringify!($name), "` of this FMU's model (see `fopid_fmu::fmi2::exports`).")]
            ///
            /// # Safety
            /// The FMI 2.0 contract of the function (see `fopid_fmu::fmi2::exports`).
            #[unsafe(no_mangle)]
            #[allow(non_snake_case)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                // SAFETY: the arguments are forwarded unchanged under the same FMI contract.
                unsafe { $crate::fmi2::exports::$name::<$model>($($arg),*) }
            }
        )+
    };
}
