//! Tests of one FMI 3.0 instance of the controller without FFI (the generic shell's instance,
//! [`crate::fmi3::Instance`]).
use super::model::Model;
use super::variables::{self, GUID};
use crate::fmi3::instance::*;
use crate::fmi3::types::*;
use crate::fmi3::{Fmi3State, Function};
use std::sync::{Arc, Mutex};

type Records = Arc<Mutex<Vec<(fmi3Status, String, String)>>>;

struct Recorder(Records);

impl LogSink for Recorder {
    fn log(&self, status: fmi3Status, category: &str, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category.to_string(), message.to_string()));
    }
}

fn args(token: &str) -> CoSimulationArgs<'_> {
    CoSimulationArgs {
        instance_name: Some("unit"),
        instantiation_token: Some(token),
        resource_path: None,
        logging_on: true,
        event_mode_used: false,
        early_return_allowed: false,
        required_intermediate_variables: &[],
    }
}

fn instance() -> (Instance<Model>, Records) {
    let records = Records::default();
    let inst = Instance::<Model>::instantiate_co_simulation(
        args(GUID),
        Box::new(Recorder(records.clone())),
    )
    .unwrap();
    (inst, records)
}

fn vr(name: &str) -> u32 {
    variables::by_name(name).unwrap().value_reference
}

#[test]
fn a_foreign_token_or_event_mode_is_refused_with_a_message() {
    let records = Records::default();
    let refused = Instance::<Model>::instantiate_co_simulation(
        args("{not-this-fmu}"),
        Box::new(Recorder(records.clone())),
    );
    assert!(refused.is_none());
    let event_mode = CoSimulationArgs {
        event_mode_used: true,
        ..args(GUID)
    };
    assert!(
        Instance::<Model>::instantiate_co_simulation(
            event_mode,
            Box::new(Recorder(records.clone()))
        )
        .is_none()
    );
    let messages: Vec<_> = records
        .lock()
        .unwrap()
        .iter()
        .map(|r| r.2.clone())
        .collect();
    assert!(messages[0].contains("{not-this-fmu}"), "{messages:?}");
    assert!(messages[1].contains("hasEventMode"), "{messages:?}");
}

#[test]
fn an_error_terminates_the_instance_and_is_logged_once() {
    let (mut inst, records) = instance();
    let status = inst.run(Function::DoStep, |i| i.do_step(0.0, 1e-3).map(|_| ()));
    assert_eq!(status, fmi3Error);
    assert_eq!(inst.state(), Fmi3State::Terminated);
    let errors: Vec<_> = records
        .lock()
        .unwrap()
        .iter()
        .filter(|r| r.0 == fmi3Error)
        .map(|r| r.2.clone())
        .collect();
    assert_eq!(
        errors,
        ["Illegal call sequence: fmi3DoStep is not allowed in state Instantiated"]
    );
    // Reading is still possible in Terminated; Reset goes back to Instantiated.
    let mut x = [0.0];
    assert_eq!(
        inst.run(Function::GetFloat64, |i| i.get_float64(&[vr("Kp")], &mut x)),
        fmi3OK
    );
    assert_eq!(x[0], 1.0);
    assert_eq!(inst.run(Function::Reset, Instance::reset), fmi3OK);
    assert_eq!(inst.state(), Fmi3State::Instantiated);
}

#[test]
fn fixed_parameters_are_frozen_after_initialisation_with_an_fmi3_message() {
    let (mut inst, _) = instance();
    inst.enter_initialization_mode(None, 0.0, None).unwrap();
    inst.exit_initialization_mode().unwrap();
    let e = inst
        .set_float64(&[vr("lambda")], &[0.5])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fmi3ExitInitializationMode") && e.contains("lambda"),
        "{e}"
    );
    inst.set_float64(&[vr("Kp")], &[2.0]).unwrap();
}

#[test]
fn mismatched_counts_and_foreign_types_name_the_problem() {
    let (mut inst, _) = instance();
    let e = inst.set_float64(&[vr("Kp")], &[]).unwrap_err().to_string();
    assert!(e.contains("nValues = 0"), "{e}");
    let e = inst
        .no_variables_of_type("Float32", &[vr("u")])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("value reference 2 is the Float64 variable u"),
        "{e}"
    );
    let e = inst.set_int32(&[77], &[1]).unwrap_err().to_string();
    assert!(e.contains("unknown value reference 77"), "{e}");
    let e = inst
        .get_float64(&[vr("u")], &mut [0.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("before fmi3EnterInitializationMode"), "{e}");
}

#[test]
fn stop_time_is_enforced_with_the_fmi3_function_name() {
    let (mut inst, _) = instance();
    inst.enter_initialization_mode(None, 0.0, Some(0.002))
        .unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.do_step(0.0, 0.001).unwrap(), 0.001);
    let e = inst.do_step(0.001, 0.01).unwrap_err().to_string();
    assert!(e.contains("set by fmi3EnterInitializationMode"), "{e}");
}
