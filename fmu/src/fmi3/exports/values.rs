//! The exported `fmi3*` functions that get and set values and give variable dependencies

/// The exported `fmi3*` functions that get and set values and give variable dependencies (expanded by [`crate::export_fmi3!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($model:ty) => {
        // ------------------------------------------------------------- getting and setting values

        $crate::__fmi3_function! { $model;
            /// `fmi3GetFloat64`: outputs are computed for the current sample from the current inputs
            /// (direct feedthrough, as the FMI 2.0 FMU); `time` is the current communication point.
            fn fmi3GetFloat64(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Float64,
                nValues: usize,
            ) as GetFloat64,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports).
                let values = unsafe { output_array(values, nValues, "values") }?;
                inst.get_float64(vrs, values)
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3GetInt32`.
            fn fmi3GetInt32(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Int32,
                nValues: usize,
            ) as GetInt32,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports).
                let values = unsafe { output_array(values, nValues, "values") }?;
                inst.get_int32(vrs, values)
            }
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

        $crate::__fmi3_function! { $model;
            /// `fmi3SetFloat64`: inputs (finite values only), parameters before initialisation, the
            /// tunable gains `Kp`, `Ki`, `Kd` also in Step Mode.
            fn fmi3SetFloat64(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Float64,
                nValues: usize,
            ) as SetFloat64,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports).
                let values = unsafe { input_array(values, nValues, "values") }?;
                inst.set_float64(vrs, values)
            }
        }

        $crate::__fmi3_function! { $model;
            /// `fmi3SetInt32`.
            fn fmi3SetInt32(
                instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Int32,
                nValues: usize,
            ) as SetInt32,
            |inst| {
                // SAFETY: FMI array contracts (module docs of the exports).
                let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
                // SAFETY: FMI array contracts (module docs of the exports).
                let values = unsafe { input_array(values, nValues, "values") }?;
                inst.set_int32(vrs, values)
            }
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

        $crate::__fmi3_no_such_type! { $model;
            /// `fmi3GetFloat32`: the FMU has no Float32 variables (error naming the value reference).
            fn fmi3GetFloat32(values: *mut fmi3Float32, nValues: usize) as GetFloat32, "Float32";
            /// `fmi3GetInt8`: no Int8 variables.
            fn fmi3GetInt8(values: *mut fmi3Int8, nValues: usize) as GetInt8, "Int8";
            /// `fmi3GetUInt8`: no UInt8 variables.
            fn fmi3GetUInt8(values: *mut fmi3UInt8, nValues: usize) as GetUInt8, "UInt8";
            /// `fmi3GetInt16`: no Int16 variables.
            fn fmi3GetInt16(values: *mut fmi3Int16, nValues: usize) as GetInt16, "Int16";
            /// `fmi3GetUInt16`: no UInt16 variables.
            fn fmi3GetUInt16(values: *mut fmi3UInt16, nValues: usize) as GetUInt16, "UInt16";
            /// `fmi3GetUInt32`: no UInt32 variables.
            fn fmi3GetUInt32(values: *mut fmi3UInt32, nValues: usize) as GetUInt32, "UInt32";
            /// `fmi3GetInt64`: no Int64 variables.
            fn fmi3GetInt64(values: *mut fmi3Int64, nValues: usize) as GetInt64, "Int64";
            /// `fmi3GetUInt64`: no UInt64 variables.
            fn fmi3GetUInt64(values: *mut fmi3UInt64, nValues: usize) as GetUInt64, "UInt64";
            /// `fmi3GetString`: no String variables.
            fn fmi3GetString(values: *mut fmi3String, nValues: usize) as GetString, "String";
            /// `fmi3GetBinary`: no Binary variables.
            fn fmi3GetBinary(valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize)
                as GetBinary, "Binary";
            /// `fmi3GetClock`: no Clock variables.
            fn fmi3GetClock(values: *mut fmi3Clock) as GetClock, "Clock";
            /// `fmi3SetFloat32`: no Float32 variables.
            fn fmi3SetFloat32(values: *const fmi3Float32, nValues: usize) as SetFloat32, "Float32";
            /// `fmi3SetInt8`: no Int8 variables.
            fn fmi3SetInt8(values: *const fmi3Int8, nValues: usize) as SetInt8, "Int8";
            /// `fmi3SetUInt8`: no UInt8 variables.
            fn fmi3SetUInt8(values: *const fmi3UInt8, nValues: usize) as SetUInt8, "UInt8";
            /// `fmi3SetInt16`: no Int16 variables.
            fn fmi3SetInt16(values: *const fmi3Int16, nValues: usize) as SetInt16, "Int16";
            /// `fmi3SetUInt16`: no UInt16 variables.
            fn fmi3SetUInt16(values: *const fmi3UInt16, nValues: usize) as SetUInt16, "UInt16";
            /// `fmi3SetUInt32`: no UInt32 variables.
            fn fmi3SetUInt32(values: *const fmi3UInt32, nValues: usize) as SetUInt32, "UInt32";
            /// `fmi3SetInt64`: no Int64 variables.
            fn fmi3SetInt64(values: *const fmi3Int64, nValues: usize) as SetInt64, "Int64";
            /// `fmi3SetUInt64`: no UInt64 variables.
            fn fmi3SetUInt64(values: *const fmi3UInt64, nValues: usize) as SetUInt64, "UInt64";
            /// `fmi3SetString`: no String variables.
            fn fmi3SetString(values: *const fmi3String, nValues: usize) as SetString, "String";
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
