//! Fuzz target: FMU-state deserialisation. Arbitrary bytes go to
//! `fopid_fmu::controller::model::deserialize_state` (the parser behind fmi2DeSerializeFMUstate);
//! half of the inputs are a real serialised state with the fuzz bytes laid over its end, so
//! the fuzzer reaches deep into the format. Whatever the bytes: an error or a model that can be
//! stepped and serialised again — never a panic, an abort or a huge allocation.
#![no_main]

use fopid_fmu::controller::model::{Model, deserialize_state, serialize_state};
use fopid_fmu::fmi2::state::ModelState;
use libfuzzer_sys::fuzz_target;

fn valid_state() -> Vec<u8> {
    let mut model = Model::new();
    model.setup_experiment(0.0, None).expect("setup");
    model.exit_initialization().expect("init");
    model.do_step(0.0, 0.005).expect("step");
    serialize_state(ModelState::StepComplete, &model).expect("serialise")
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let bytes = if mode & 1 == 1 {
        let mut base = valid_state();
        let keep = (mode as usize >> 1) * base.len() / 128;
        base.truncate(keep.min(base.len()));
        base.extend_from_slice(rest);
        base
    } else {
        rest.to_vec()
    };
    if let Ok((state, mut model)) = deserialize_state(&bytes) {
        // A state that parses must be usable: serialise it again and step from it.
        let again = serialize_state(state, &model).expect("a parsed state serialises again");
        let (_, _) = deserialize_state(&again).expect("a re-serialised state parses");
        if state == ModelState::StepComplete {
            let t = model.time();
            let _ = model.do_step(t, 0.003);
        }
    }
});
