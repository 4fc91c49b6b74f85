//! The exported `fmi3*` functions of features this FMU does not provide (derivatives): each
//! checks the instance and its state like every other function, then fails with a message
//! that names the capability flag of the model description.

use super::*;

export! {
    /// `fmi3GetDirectionalDerivative`: not provided (`providesDirectionalDerivatives="false"`).
    fn fmi3GetDirectionalDerivative(
        instance,
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize,
    ) as GetDirectionalDerivative,
    |_| {
        let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
        Err(Fmi3Error::Unsupported(
            "directional derivatives (providesDirectionalDerivatives=\"false\")",
        ))
    }
}

export! {
    /// `fmi3GetAdjointDerivative`: not provided (`providesAdjointDerivatives="false"`).
    fn fmi3GetAdjointDerivative(
        instance,
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize,
    ) as GetAdjointDerivative,
    |_| {
        let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
        Err(Fmi3Error::Unsupported(
            "adjoint derivatives (providesAdjointDerivatives=\"false\")",
        ))
    }
}

export! {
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
        Err(Fmi3Error::Unsupported(
            "output derivatives (maxOutputDerivativeOrder=\"0\")",
        ))
    }
}
