//! The exported `fmi3*` functions that get and set values and give variable dependencies

/// The exported `fmi3*` functions that get and set values and give variable dependencies (expanded by [`crate::export_fmi3!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($model:ty) => {
        // ------------------------------------------------------------- getting and setting values

        $crate::__fmi3_numbers! { $model;
            /// `fmi3GetFloat64`: outputs are computed for the current sample from the current
            /// inputs (direct feedthrough, as the FMI 2.0 FMU); `time` is the current
            /// communication point.
            fn fmi3GetFloat64(values: *mut fmi3Float64) as GetFloat64, output_array, get_float64;
            /// `fmi3GetInt32`.
            fn fmi3GetInt32(values: *mut fmi3Int32) as GetInt32, output_array, get_int32;
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3GetBoolean` (written as C `bool` bytes 0/1).
            fn fmi3GetBoolean(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Boolean,
                nValues: usize,
            ) as GetBoolean,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports); the output is written as bytes.
                let out = unsafe { output_array(values.cast::<u8>(), nValues, "values") }?;
                let mut booleans = vec![false; out.len()];
                inst.get_boolean(vrs, &mut booleans)?;
                for (slot, b) in out.iter_mut().zip(booleans) {
                    *slot = u8::from(b);
                }
                Ok(())
            }
        }

        $crate::__fmi3_numbers! { $model;
            /// `fmi3SetFloat64`: inputs (finite values only), parameters before initialisation,
            /// the tunable gains `Kp`, `Ki`, `Kd` also in Step Mode.
            fn fmi3SetFloat64(values: *const fmi3Float64) as SetFloat64, input_array, set_float64;
            /// `fmi3SetInt32`.
            fn fmi3SetInt32(values: *const fmi3Int32) as SetInt32, input_array, set_int32;
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SetBoolean` (any non-zero byte is true).
            fn fmi3SetBoolean(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Boolean,
                nValues: usize,
            ) as SetBoolean,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports).
                let values = unsafe { input_booleans(values, nValues, "values") }?;
                inst.set_boolean(vrs, &values)
            }
        }

        $crate::__fmi3_no_such_type_pair! { $model;
            "Float32": fmi3GetFloat32 as GetFloat32, fmi3SetFloat32 as SetFloat32, fmi3Float32;
            "Int8": fmi3GetInt8 as GetInt8, fmi3SetInt8 as SetInt8, fmi3Int8;
            "UInt8": fmi3GetUInt8 as GetUInt8, fmi3SetUInt8 as SetUInt8, fmi3UInt8;
            "Int16": fmi3GetInt16 as GetInt16, fmi3SetInt16 as SetInt16, fmi3Int16;
            "UInt16": fmi3GetUInt16 as GetUInt16, fmi3SetUInt16 as SetUInt16, fmi3UInt16;
            "UInt32": fmi3GetUInt32 as GetUInt32, fmi3SetUInt32 as SetUInt32, fmi3UInt32;
            "Int64": fmi3GetInt64 as GetInt64, fmi3SetInt64 as SetInt64, fmi3Int64;
            "UInt64": fmi3GetUInt64 as GetUInt64, fmi3SetUInt64 as SetUInt64, fmi3UInt64;
            "String": fmi3GetString as GetString, fmi3SetString as SetString, fmi3String;
        }

        $crate::__fmi3_no_such_type! { $model;
            /// `fmi3GetBinary`: no Binary variables.
            fn fmi3GetBinary(valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize)
                as GetBinary, "Binary";
            /// `fmi3GetClock`: no Clock variables.
            fn fmi3GetClock(values: *mut fmi3Clock) as GetClock, "Clock";
            /// `fmi3SetBinary`: no Binary variables.
            fn fmi3SetBinary(valueSizes: *const usize, values: *const fmi3Binary, nValues: usize)
                as SetBinary, "Binary";
            /// `fmi3SetClock`: no Clock variables.
            fn fmi3SetClock(values: *const fmi3Clock) as SetClock, "Clock";
            /// `fmi3GetIntervalDecimal`: no Clock variables.
            fn fmi3GetIntervalDecimal(intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier)
                as GetIntervalDecimal, "Clock";
            /// `fmi3GetIntervalFraction`: no Clock variables.
            fn fmi3GetIntervalFraction(
                counters: *mut fmi3UInt64,
                resolutions: *mut fmi3UInt64,
                qualifiers: *mut fmi3IntervalQualifier
            ) as GetIntervalFraction, "Clock";
            /// `fmi3GetShiftDecimal`: no Clock variables.
            fn fmi3GetShiftDecimal(shifts: *mut fmi3Float64) as GetShiftDecimal, "Clock";
            /// `fmi3GetShiftFraction`: no Clock variables.
            fn fmi3GetShiftFraction(counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64)
                as GetShiftFraction, "Clock";
            /// `fmi3SetIntervalDecimal`: no Clock variables.
            fn fmi3SetIntervalDecimal(intervals: *const fmi3Float64) as SetIntervalDecimal, "Clock";
            /// `fmi3SetIntervalFraction`: no Clock variables.
            fn fmi3SetIntervalFraction(counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
                as SetIntervalFraction, "Clock";
            /// `fmi3SetShiftDecimal`: no Clock variables.
            fn fmi3SetShiftDecimal(shifts: *const fmi3Float64) as SetShiftDecimal, "Clock";
            /// `fmi3SetShiftFraction`: no Clock variables.
            fn fmi3SetShiftFraction(counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
                as SetShiftFraction, "Clock";
        }

        // ------------------------------------------------------------------ variable dependencies

        $crate::__fmi3_function! { $model;
            /// `fmi3GetNumberOfVariableDependencies` of an output: 2 (setpoint and measurement).
            fn fmi3GetNumberOfVariableDependencies(
                instance,
                valueReference: fmi3ValueReference,
                nDependencies: *mut usize,
            ) as GetNumberOfVariableDependencies,
            |inst| {
                // SAFETY: `nDependencies` points to a writable size_t (caller's contract).
                let out = unsafe { output_value(nDependencies, "nDependencies") }?;
                *out = inst.number_of_variable_dependencies(valueReference)?;
                Ok(())
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3GetVariableDependencies` of an output: both inputs, kind fmi3Dependent, element
            /// indices 0 (every variable is a scalar).
            fn fmi3GetVariableDependencies(
                instance,
                dependent: fmi3ValueReference,
                elementIndicesOfDependent: *mut usize,
                independents: *mut fmi3ValueReference,
                elementIndicesOfIndependents: *mut usize,
                dependencyKinds: *mut fmi3DependencyKind,
                nDependencies: usize,
            ) as GetVariableDependencies,
            |inst| {
                let n = nDependencies;
                // SAFETY: each array has room for `nDependencies` elements (caller's contract).
                let (a, b, c, d) = unsafe {
                    (
                        output_array(elementIndicesOfDependent, n, "elementIndicesOfDependent")?,
                        output_array(independents, n, "independents")?,
                        output_array(elementIndicesOfIndependents, n, "elementIndicesOfIndependents")?,
                        output_array(dependencyKinds, n, "dependencyKinds")?,
                    )
                };
                inst.variable_dependencies(dependent, a, b, c, d)
            }
        }
    };
}

/// Defines exported fmi3Get/fmi3Set functions of a numeric type the models have: after the
/// array checks (`output_array` for a get, `input_array` for a set), the instance's method of
/// that type; only the doc, the element type, the array check and the method differ.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_numbers {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident(values: *$pointer:ident $ty:ty) as $function:ident,
        $array:ident, $method:ident;)+) => {
        $(
            $crate::__fmi3_function! { $model;
                $(#[$doc])*
                fn $name(
                    instance,
                    valueReferences: *const fmi3ValueReference,
                    nValueReferences: usize,
                    values: *$pointer $ty,
                    nValues: usize,
                ) as $function,
                |inst| {
                    // SAFETY: FMI array contracts (module docs of the exports).
                    let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                    // SAFETY: FMI array contracts (module docs of the exports).
                    let values = unsafe { $array(values, nValues, "values") }?;
                    inst.$method(vrs, values)
                }
            }
        )+
    };
}

/// Defines the exported getter and setter (`values`, `nValues`) of each type the shell's
/// models have no variables of, through [`__fmi3_no_such_type`](crate::__fmi3_no_such_type).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_such_type_pair {
    ($model:ty; $($ty:literal: $get:ident as $get_function:ident, $set:ident as $set_function:ident,
        $c_type:ty;)+) => {
        $crate::__fmi3_no_such_type! { $model;
            $(
                #[doc = concat!("`", stringify!($get), "`: no ", $ty, " variables.")]
                fn $get(values: *mut $c_type, nValues: usize) as $get_function, $ty;
                #[doc = concat!("`", stringify!($set), "`: no ", $ty, " variables.")]
                fn $set(values: *const $c_type, nValues: usize) as $set_function, $ty;
            )+
        }
    };
}
