//! The property of the `robot_world_state` fuzz target, shared with its regression replay
//! (`tests/tests/fuzz_regressions/`): what `fmi2DeSerializeFMUstate` of `RobotWorld.fmu` reads
//! (the shell's framing around a [`RobotWorldModel`] snapshot, whose world is the plant's
//! postcard record around the rapier world's MessagePack), at each of its three layers.
//!
//! The first input byte selects: bits 0–1 the layer and the bytes, 0: the rest as an FMU
//! state as is, 1: a real FMU state mutated by the rest ([`mutate`]), 2: a real plant
//! snapshot ([`RapierRobot::restore`]) mutated, 3: a real world snapshot ([`World::restore`])
//! mutated; bit 2 the scenario the real state comes from (`square_obstacles`, or the example
//! `moving_obstacles.toml` with its three movers). The real states are of a world driven for
//! 150 steps of 10 ms (the robot moving, the sensors scanning, the movers on their way).
//!
//! Property: the bytes are refused with the layer's typed error and a message (what the shell
//! logs with fmi2Error), or they decode into a world that steps ten times more, each step
//! either refused with a typed error or ending at a finite pose, whose every variable can be
//! read and which serialises again into bytes that decode. Never a panic.
use std::sync::OnceLock;

use fopid_fmu::fmi2::description::{Value, VarType, Variable};
use fopid_fmu::fmi2::shell::{Fmi2Model, ShellError, deserialize_state, serialize_state};
use fopid_fmu::fmi2::state::{Function, ModelState};
use fopid_robot::fmu_models::robot_world::RobotWorldModel;
use fopid_robot::fmu_models::scenario_parameter::ScenarioModel;
use fopid_robot::plant::{Plant, PlantError, RapierRobot};
use fopid_robot::scenario::{Scenario, builtin};
use rapier_world::{World, WorldError};

#[path = "mutate.rs"]
mod mutate_bytes;
pub use mutate_bytes::mutate;

/// The example scenario with moving obstacles of every kind.
pub const MOVING_OBSTACLES: &str =
    include_str!("../../../orchestrator/scenarios/examples/moving_obstacles.toml");

/// The two scenarios the real states come from (see the module docs).
pub fn scenario(which: usize) -> Scenario {
    let (text, origin) = if which == 0 {
        (
            builtin("square_obstacles").expect("built-in").toml,
            "square_obstacles",
        )
    } else {
        (MOVING_OBSTACLES, "moving_obstacles.toml")
    };
    Scenario::from_toml(text, origin).expect("the scenario parses")
}

/// The three layers of one real state.
pub struct Base {
    /// The GUID of the model (its variable table).
    pub guid: String,
    /// `serialize_state` of the model after the steps.
    pub fmu_state: Vec<u8>,
    /// [`RapierRobot::snapshot`] of a plant after the same steps.
    pub plant: Vec<u8>,
    /// [`World::snapshot`] of that plant's world.
    pub world: Vec<u8>,
}

/// Sets the Real variable `name` of `model` (in instance state `state`) to `x`.
fn set_real(
    model: &mut RobotWorldModel,
    name: &str,
    x: f64,
    state: ModelState,
) -> Result<(), ShellError> {
    let var = *model
        .variables()
        .iter()
        .find(|v| v.name == name)
        .expect("variable");
    model.set(&var, Value::Real(x), state)
}

fn base(which: usize) -> Base {
    let mut model =
        RobotWorldModel::from_scenario(scenario(which), "scenario.toml", None).expect("model");
    model.setup_experiment(0.0, None).expect("setup");
    model.exit_initialization().expect("initialisation");
    set_real(&mut model, "u_v", 4.0, ModelState::StepComplete).expect("input");
    set_real(&mut model, "u_phi", 1.0, ModelState::StepComplete).expect("input");
    let mut plant = RapierRobot::new(&scenario(which).world_description()).expect("plant");
    for _ in 0..150 {
        model.do_step(model.time(), 0.01).expect("step");
        plant.advance(5.0, 3.0, 0.01).expect("plant step");
    }
    Base {
        guid: model.guid(),
        fmu_state: serialize_state(ModelState::StepComplete, &model).expect("state"),
        plant: plant.snapshot().expect("plant snapshot"),
        world: plant.world().snapshot().expect("world snapshot"),
    }
}

/// The real states of the two scenarios, made once per process.
pub fn bases() -> &'static [Base; 2] {
    static BASES: OnceLock<[Base; 2]> = OnceLock::new();
    BASES.get_or_init(|| [base(0), base(1)])
}

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Refused with the layer's typed error.
    Refused,
    /// Decoded and checked.
    Accepted,
}

/// Checks the property for one fuzz input (see the module docs); panics when it fails.
pub fn check(data: &[u8]) -> Outcome {
    let Some((&mode, rest)) = data.split_first() else {
        return Outcome::Refused;
    };
    let base = &bases()[usize::from(mode >> 2 & 1)];
    match mode & 3 {
        0 => fmu_state(rest, &base.guid),
        1 => fmu_state(&mutate(&base.fmu_state, rest), &base.guid),
        2 => plant(&mutate(&base.plant, rest)),
        _ => world(&mutate(&base.world, rest)),
    }
}

/// A call's error must be typed and say what was wrong.
pub fn step_error(e: &ShellError) {
    assert!(!matches!(e, ShellError::Panic(_)), "{e}");
    assert!(!e.to_string().is_empty());
}

/// Reads every variable of `model` (when the shell allows reads in `state`): each read gives
/// a value or a typed error.
pub fn read_all<M: Fmi2Model>(model: &mut M, state: ModelState) {
    if !Function::GetReal.allowed_in(state) {
        return;
    }
    let vars: Vec<Variable<M::Id>> = model.variables().to_vec();
    for var in &vars {
        let read = match var.var_type {
            VarType::String => model.get_string(var).map(|_| ()),
            _ => model.get(var).map(|_| ()),
        };
        if let Err(e) = read {
            step_error(&e);
        }
    }
}

/// The model `bytes` decode into as an FMU state of `guid`, which serialises again into bytes
/// that decode; `None` when they are refused with `ShellError::BadFmuState` and a message.
/// Panics on any other error.
pub fn decoded<M: Fmi2Model>(bytes: &[u8], guid: &str) -> Option<(ModelState, M)> {
    let (state, model) = match deserialize_state::<M>(bytes, guid) {
        Err(ShellError::BadFmuState(m)) => {
            assert!(!m.is_empty(), "a refusal without a reason");
            return None;
        }
        Err(e) => panic!("not the documented BadFmuState: {e:?}"),
        Ok(decoded) => decoded,
    };
    let again = serialize_state(state, &model).expect("a decoded state serialises again");
    deserialize_state::<M>(&again, guid)
        .unwrap_or_else(|e| panic!("a re-serialised state is refused: {e}"));
    Some((state, model))
}

fn fmu_state(bytes: &[u8], guid: &str) -> Outcome {
    let Some((state, mut model)) = decoded::<RobotWorldModel>(bytes, guid) else {
        return Outcome::Refused;
    };
    read_all(&mut model, state);
    if Function::DoStep.allowed_in(state) {
        for k in 0..10 {
            for (name, x) in [("u_v", 3.0), ("u_phi", -1.0 + 0.2 * f64::from(k))] {
                set_real(&mut model, name, x, state).expect("a finite input");
            }
            if let Err(e) = model.do_step(model.time(), 0.01) {
                step_error(&e);
                break;
            }
        }
        read_all(&mut model, state);
    }
    Outcome::Accepted
}

fn finite_pose(world: &World) {
    let p = world.pose();
    assert!(
        p.x.is_finite() && p.y.is_finite() && p.theta.is_finite(),
        "a step of a restored world ended at a non-finite pose {p:?}"
    );
}

/// A snapshot layer below the FMU state: its name in messages, `restore`, one step (commands
/// ω_R, ω_L, step size) and `snapshot`.
struct Layer<T, E> {
    what: &'static str,
    restore: fn(&[u8]) -> Result<T, E>,
    step: fn(&mut T, f64, f64, f64) -> Result<(), E>,
    snapshot: fn(&T) -> Result<Vec<u8>, E>,
}

impl<T, E: std::fmt::Display + std::fmt::Debug> Layer<T, E> {
    /// The property at this layer: it refuses `bytes` with a message, or what it restores
    /// takes ten steps (commands 4 and 2 − 0.4·k, 10 ms; a step refused with a message ends
    /// them, `check` looks at what each other one reaches) and snapshots again into bytes that
    /// it restores.
    fn restored(&self, bytes: &[u8], check: fn(&mut T)) -> Outcome {
        let mut value = match (self.restore)(bytes) {
            Err(e) => {
                assert!(!e.to_string().is_empty());
                return Outcome::Refused;
            }
            Ok(v) => v,
        };
        for k in 0..10 {
            if let Err(e) = (self.step)(&mut value, 4.0, 2.0 - 0.4 * f64::from(k), 0.01) {
                assert!(!e.to_string().is_empty());
                break;
            }
            check(&mut value);
        }
        let again = (self.snapshot)(&value)
            .unwrap_or_else(|e| panic!("a restored {} serialises again: {e:?}", self.what));
        (self.restore)(&again).expect("and restores again");
        Outcome::Accepted
    }
}

/// The plant's layer ([`RapierRobot::snapshot`]).
const PLANT: Layer<RapierRobot, PlantError> = Layer {
    what: "plant",
    restore: RapierRobot::restore,
    step: RapierRobot::advance,
    snapshot: RapierRobot::snapshot,
};

/// The world's layer ([`World::snapshot`]).
const WORLD: Layer<World, WorldError> = Layer {
    what: "world",
    restore: World::restore,
    step: World::step,
    snapshot: World::snapshot,
};

fn plant(bytes: &[u8]) -> Outcome {
    PLANT.restored(bytes, |plant| {
        finite_pose(plant.world());
        let _ = (plant.outputs(), plant.sensing().map(|s| s.ranges.len()));
    })
}

fn world(bytes: &[u8]) -> Outcome {
    WORLD.restored(bytes, |world| {
        finite_pose(world);
        let _ = (
            world.ranges().len(),
            world.contacts().len(),
            world.min_clearance(),
        );
        let _ = world.drain_events();
    })
}
