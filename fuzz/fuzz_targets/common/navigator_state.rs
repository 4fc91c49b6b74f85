//! The property of the `navigator_state` fuzz target, shared with its regression replay
//! (`tests/tests/fuzz_regressions/`): what `fmi2DeSerializeFMUstate` of `Navigator.fmu` reads
//! (the shell's framing around a [`NavigatorModel`] snapshot: the scenario, the parameters,
//! the inputs and the replay log of every committed communication point, run through the
//! reference layer again on decoding).
//!
//! The first input byte selects: bit 0 the bytes, 0: the rest as an FMU state as is, 1: a real
//! FMU state mutated by the rest ([`mutate`]); bit 1 the scenario the real state comes from
//! (`square_obstacles`, or the example `moving_obstacles.toml`). The real states are of a
//! navigator in a closed loop with a [`RobotWorldModel`] of the same scenario for 100 steps of
//! 10 ms (so the log holds plant samples and new scans).
//!
//! Property: the bytes are refused with `ShellError::BadFmuState` and a message (what the shell
//! logs with fmi2Error), or they decode into a navigator whose every variable can be read,
//! which serialises again into bytes that decode, and which steps ten times more, each input
//! and step accepted or refused with a typed error. Never a panic.
use std::sync::OnceLock;

use fopid_fmu::fmi2::description::{Causality, Value, Variable};
use fopid_fmu::fmi2::shell::{Fmi2Model, serialize_state};
use fopid_fmu::fmi2::state::{Function, ModelState};
use fopid_robot::fmu_models::navigator::{NavVar, NavigatorModel};
use fopid_robot::fmu_models::robot_world::RobotWorldModel;
use fopid_robot::fmu_models::scenario_parameter::ScenarioModel;

/// The world's state property and the scenarios (this target uses a part of it).
#[allow(dead_code)]
#[path = "world_state.rs"]
pub mod world_state;
pub use world_state::{Outcome, mutate, scenario};
use world_state::{read_all, step_error as typed};

/// One real navigator state.
pub struct Base {
    /// The GUID of the model.
    pub guid: String,
    /// `serialize_state` of the navigator after the steps.
    pub fmu_state: Vec<u8>,
}

fn value<M: Fmi2Model>(model: &mut M, name: &str) -> Value {
    let var = *model
        .variables()
        .iter()
        .find(|v| v.name == name)
        .expect(name);
    model.get(&var).expect("readable")
}

/// The navigator's input variables.
fn inputs_of(nav: &NavigatorModel) -> Vec<Variable<NavVar>> {
    nav.variables()
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .copied()
        .collect()
}

fn base(which: usize) -> Base {
    let mut world =
        RobotWorldModel::from_scenario(scenario(which), "scenario.toml", None).expect("world");
    let mut nav =
        NavigatorModel::from_scenario(scenario(which), "scenario.toml", None).expect("navigator");
    for m in [&mut world as &mut dyn Setup, &mut nav] {
        m.start();
    }
    let inputs = inputs_of(&nav);
    for _ in 0..100 {
        for var in &inputs {
            let x = value(&mut world, var.name);
            nav.set(var, x, ModelState::StepComplete)
                .expect("navigator input");
        }
        let (Value::Real(v_d), Value::Real(theta_d)) =
            (value(&mut nav, "v_d"), value(&mut nav, "theta_d"))
        else {
            panic!("Real setpoints")
        };
        let (Value::Real(v), Value::Real(theta)) =
            (value(&mut world, "v"), value(&mut world, "theta"))
        else {
            panic!("Real outputs")
        };
        for (name, u) in [("u_v", 8.0 * (v_d - v)), ("u_phi", 2.0 * (theta_d - theta))] {
            let var = *world
                .variables()
                .iter()
                .find(|w| w.name == name)
                .expect(name);
            world
                .set(&var, Value::Real(u), ModelState::StepComplete)
                .expect("world input");
        }
        let t = nav.time();
        nav.do_step(t, 0.01).expect("navigator step");
        world.do_step(t, 0.01).expect("world step");
    }
    Base {
        guid: nav.guid(),
        fmu_state: serialize_state(ModelState::StepComplete, &nav).expect("state"),
    }
}

/// Setup and initialisation of both models.
trait Setup {
    fn start(&mut self);
}

impl<M: Fmi2Model> Setup for M {
    fn start(&mut self) {
        self.setup_experiment(0.0, None).expect("setup");
        self.exit_initialization().expect("initialisation");
    }
}

/// The real states of the two scenarios, made once per process.
pub fn bases() -> &'static [Base; 2] {
    static BASES: OnceLock<[Base; 2]> = OnceLock::new();
    BASES.get_or_init(|| [base(0), base(1)])
}

/// Checks the property for one fuzz input (see the module docs); panics when it fails.
pub fn check(data: &[u8]) -> Outcome {
    let Some((&mode, rest)) = data.split_first() else {
        return Outcome::Refused;
    };
    let base = &bases()[usize::from(mode >> 1 & 1)];
    let mutated;
    let bytes = if mode & 1 == 0 {
        rest
    } else {
        mutated = mutate(&base.fmu_state, rest);
        &mutated[..]
    };
    let Some((state, mut model)) = world_state::decoded::<NavigatorModel>(bytes, &base.guid) else {
        return Outcome::Refused;
    };
    if Function::DoStep.allowed_in(state) {
        let inputs = inputs_of(&model);
        for k in 0..10 {
            for var in &inputs {
                let held = model.get(var).expect("an input reads back");
                let moved = match held {
                    Value::Real(x) if var.name == "x" => Value::Real(x + 0.01 * f64::from(k)),
                    Value::Integer(n) => Value::Integer(n.saturating_add(k / 3)),
                    other => other,
                };
                if let Err(e) = model.set(var, moved, state) {
                    typed(&e);
                }
            }
            read_all(&mut model, state);
            if let Err(e) = model.do_step(model.time(), 0.01) {
                typed(&e);
                break;
            }
        }
    }
    read_all(&mut model, state);
    Outcome::Accepted
}
