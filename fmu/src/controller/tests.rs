//! Tests of the controller's model through the shell's calls, across the core's methods.

/// Through the FMU shell's model: with `method` = 4 and `fast_horizon` = 0 the kernels are
/// designed over fmi2SetupExperiment's stopTime − startTime (60 s → 60 000 samples), else over
/// 3600 s; an explicit `fast_horizon` wins; a serialised FMU state restores the same kernels
/// and continues bit-identically.
#[test]
fn fmu_shell_takes_the_horizon_from_the_experiment() {
    use super::model::{Model, deserialize_state, serialize_state};
    use super::variables::{Value, by_name};
    use crate::fmi2::state::ModelState;
    let build = |stop: Option<f64>, horizon: Option<f64>| {
        let mut m = Model::new();
        let set = |m: &mut Model, name: &str, v: Value| {
            m.set(by_name(name).unwrap(), v, ModelState::Instantiated)
                .unwrap()
        };
        set(&mut m, "method", Value::Integer(4));
        set(&mut m, "lambda", Value::Real(0.5));
        set(&mut m, "mu", Value::Real(0.5));
        set(&mut m, "Ki", Value::Real(1.0));
        if let Some(h) = horizon {
            set(&mut m, "fast_horizon", Value::Real(h));
        }
        m.setup_experiment(2.0, stop).unwrap();
        m.exit_initialization().unwrap();
        m
    };
    let horizon_of = |m: &mut Model| m.controller().unwrap().fast_kernels().0.unwrap().horizon();
    assert_eq!(horizon_of(&mut build(Some(62.0), None)), 60_000);
    assert_eq!(horizon_of(&mut build(None, None)), 3_600_000);
    assert_eq!(horizon_of(&mut build(Some(62.0), Some(5.0))), 5_000);
    // State round trip keeps the kernels (same K) and the outputs.
    let mut a = build(Some(62.0), None);
    let sp = by_name("setpoint").unwrap();
    let u = by_name("u").unwrap();
    // Sample k: a sine setpoint, one 1 ms step from t.
    let step = |m: &mut Model, k: usize, t: f64| {
        m.set(
            sp,
            Value::Real((k as f64 * 0.05).sin()),
            ModelState::StepComplete,
        )
        .unwrap();
        m.do_step(t, 1e-3).unwrap();
    };
    let mut t = 2.0;
    for k in 0..300 {
        step(&mut a, k, t);
        t = 2.0 + (k + 1) as f64 * 1e-3;
    }
    let bytes = serialize_state(ModelState::StepComplete, &a).unwrap();
    let (_, mut b) = deserialize_state(&bytes).unwrap();
    assert_eq!(horizon_of(&mut b), 60_000);
    for k in 300..600 {
        step(&mut a, k, t);
        step(&mut b, k, t);
        assert_eq!(a.get(u).unwrap(), b.get(u).unwrap(), "k={k}");
        t = 2.0 + (k + 1) as f64 * 1e-3;
    }
}
