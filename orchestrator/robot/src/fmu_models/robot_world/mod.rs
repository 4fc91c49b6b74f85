//! `RobotWorld.fmu`: the rapier world of a scenario (the `rapier-world` crate: robot with
//! motor-driven wheels, eq. 9–11, arena, obstacles, range sensors) as an FMI 2.0
//! Co-Simulation model of the generic shell.
//!
//! - **Inputs**: the two loop outputs `u_v`, `u_phi`, mixed inside by eq. 16–17
//!   (u_r = u_v + u_φ, u_l = u_v − u_φ), or, with the parameter `wheel_inputs = true`, the raw
//!   wheel inputs `u_r`, `u_l`. The other pair is ignored.
//! - **Outputs** (states: no direct feedthrough; they change only in `fmi2DoStep`): the pose
//!   `x`, `y`, `theta` (continuous, not wrapped), forward speed `v`, yaw rate `omega` (eq. 5,
//!   14); one output `range_i` per ray of the scenario's sensors (the last scan, held between
//!   scans) with the pose it was cast from (`scan_x`, `scan_y`, `scan_theta`) and its index
//!   `scan_index`; the number of collisions begun so far, the smallest clearance so far and
//!   the distance from the goal; in a world with moving obstacles (`[[world.obstacles]]` with
//!   a `motion` table), `<name>.x` and `<name>.y` of each mover's centre (its name as in
//!   events: the given name, else `obstacle[i]`; movers do not rotate, so no `.theta`).
//! - **Parameters**: the robot of `[robot]` (`M`, `Iv`, `Iw`, `l`, `r`, `c`, `k`), the start
//!   pose `x0`, `y0`, `theta0` (`[initial]`), the goal `goal_x`, `goal_y`, `wheel_inputs`,
//!   with moving obstacles the Boolean `obstacle_motion` (default true; false: the movers stand
//!   at their start, [`rapier_world::World::set_obstacle_motion`]), and the String `scenario`: the scenario file whose `[world]` (arena, obstacles, sensors,
//!   ground contact) is simulated, by default `scenario.toml` in the FMU's `resources/`
//!   (chosen when the FMU is packaged). Every parameter's start value is the loaded
//!   scenario's; a parameter set explicitly keeps its value when another scenario is loaded.
//!
//! The number of range outputs and the moving obstacles' outputs are fixed by the packaged
//! scenario (the modelDescription lists them); a scenario with another ray count or other
//! moving obstacles is refused with a message saying how to package one for it. A scenario
//! without moving obstacles has exactly the static world's variables. The GUID is derived from the variable table ([`table_guid`]).
//!
//! One `fmi2DoStep(t, h)` is one world step of h with the inputs held: the same call the
//! co-simulation master's rapier plant ([`RapierRobot`]) makes, so a loop of FMUs reproduces
//! the native run.
use std::sync::Arc;

use fopid_fmu::fmi2::description::{
    Causality, OutputDependencies, Unit, Value, Variable, table_guid,
};
use fopid_fmu::fmi2::shell::{Fmi2Model, ShellError};
use fopid_fmu::fmi2::state::ModelState;
use serde::{Deserialize, Serialize};

use super::experiment::{
    Experiment, check_fixed_parameter, finite_input, initialized, output_not_settable,
};
use super::scenario_parameter::{
    ScenarioModel, ScenarioParameter, ScenarioSnapshot, scenario_parameter_functions,
};
use super::signals::{WorldSignal, find_variable};
use crate::plant::{Plant, RapierRobot, wheel_inputs};
use crate::scenario::Scenario;

mod variables;

use fopid_fmu::fmi2::description::Causality::{Input, Output, Parameter};
pub use variables::{
    FIRST_MOVER_VR, FIRST_RANGE_ROW, MAX_MOVERS, RobotParameter, RobotVar, UNITS, variable_table,
};

/// The model identifier (binary `binaries/linux64/RobotWorld.so`).
pub const MODEL_IDENTIFIER: &str = "RobotWorld";

/// Parameter values set explicitly (they survive loading another scenario).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Overrides {
    /// In [`rapier_world::RobotParameters::FIELDS`] order.
    robot: [Option<f64>; rapier_world::RobotParameters::FIELDS.len()],
    x0: Option<f64>,
    y0: Option<f64>,
    theta0: Option<f64>,
    goal_x: Option<f64>,
    goal_y: Option<f64>,
    wheel_inputs: Option<bool>,
    obstacle_motion: Option<bool>,
}

/// The RobotWorld model behind the shell.
#[derive(Debug, Clone)]
pub struct RobotWorldModel {
    table: Arc<Vec<Variable<RobotVar>>>,
    scenario_parameter: ScenarioParameter,
    overrides: Overrides,
    /// u_v, u_phi, u_r, u_l.
    inputs: [f64; 4],
    experiment: Experiment,
    /// Built from the parameters when first needed; dropped when one changes before
    /// initialisation.
    plant: Option<RapierRobot>,
}

/// The serialised form of a [`RobotWorldModel`] (inside the shell's FMU-state framing).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotWorldSnapshot {
    scenario: ScenarioSnapshot,
    overrides: Overrides,
    inputs: [f64; 4],
    experiment: Experiment,
    /// [`RapierRobot::snapshot`].
    plant: Option<Vec<u8>>,
}

impl RobotWorldModel {
    /// The number of range outputs.
    pub fn rays(&self) -> usize {
        self.table
            .iter()
            .filter(|v| matches!(v.id, RobotVar::Range(_)))
            .count()
    }

    /// The loaded scenario.
    fn scenario(&self) -> &Scenario {
        self.scenario_parameter.scenario()
    }

    fn robot(&self) -> rapier_world::RobotParameters {
        let mut robot = self.scenario().robot;
        for (field, value) in rapier_world::RobotParameters::FIELDS
            .iter()
            .zip(self.overrides.robot)
        {
            if let Some(x) = value {
                *(field.slot)(&mut robot) = x;
            }
        }
        robot
    }

    fn goal(&self) -> [f64; 2] {
        let default = self.scenario().goal_point().map_or([0.0, 0.0], |(p, _)| p);
        [
            self.overrides.goal_x.unwrap_or(default[0]),
            self.overrides.goal_y.unwrap_or(default[1]),
        ]
    }

    fn wheel_inputs(&self) -> bool {
        self.overrides.wheel_inputs.unwrap_or(false)
    }

    fn obstacle_motion(&self) -> bool {
        self.overrides.obstacle_motion.unwrap_or(true)
    }

    /// The number of moving-obstacle outputs' movers.
    fn movers(&self) -> usize {
        self.table
            .iter()
            .filter(|v| matches!(v.id, RobotVar::MoverX(_)))
            .count()
    }

    fn parameter(&self, id: RobotVar) -> Option<Value> {
        let initial = &self.scenario().initial;
        Some(match id {
            RobotVar::Robot(p) => Value::Real((p.field().get)(&self.robot())),
            RobotVar::X0 => Value::Real(self.overrides.x0.unwrap_or(initial.x)),
            RobotVar::Y0 => Value::Real(self.overrides.y0.unwrap_or(initial.y)),
            RobotVar::Theta0 => Value::Real(self.overrides.theta0.unwrap_or(initial.theta)),
            RobotVar::GoalX => Value::Real(self.goal()[0]),
            RobotVar::GoalY => Value::Real(self.goal()[1]),
            RobotVar::WheelInputs => Value::Boolean(self.wheel_inputs()),
            RobotVar::ObstacleMotion => Value::Boolean(self.obstacle_motion()),
            _ => return None,
        })
    }

    /// The world of the loaded scenario with the parameters' robot and start pose.
    fn world_description(&self) -> rapier_world::WorldDescription {
        let mut desc = self.scenario().world_description();
        desc.robot = self.robot();
        let real = |id| match self.parameter(id) {
            Some(Value::Real(x)) => x,
            _ => 0.0,
        };
        desc.start.x = real(RobotVar::X0);
        desc.start.y = real(RobotVar::Y0);
        desc.start.theta = real(RobotVar::Theta0);
        desc
    }

    /// The plant, built from the parameters if needed (its error names the bad value).
    fn plant(&mut self) -> Result<&mut RapierRobot, ShellError> {
        if self.plant.is_none() {
            let mut plant = RapierRobot::new(&self.world_description())
                .map_err(|e| ShellError::Model(format!("the world cannot be built: {e}")))?;
            plant.set_obstacle_motion(self.obstacle_motion());
            self.plant = Some(plant);
        }
        Ok(self.plant.as_mut().expect("plant was just built"))
    }

    fn check_initial_values(&self) -> Result<(), ShellError> {
        let initial = &self.scenario().initial;
        for (name, value) in [("v", initial.v), ("omega", initial.omega)] {
            if value != 0.0 {
                return Err(ShellError::Model(format!(
                    "scenario \"{}\": initial {name} = {value}: the robot world starts at \
                     rest (use 0)",
                    self.scenario_parameter.file()
                )));
            }
        }
        Ok(())
    }
}

impl Fmi2Model for RobotWorldModel {
    type Id = RobotVar;
    type Snapshot = RobotWorldSnapshot;
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const DESCRIPTION: &'static str = "Physics world of a wheeled mobile robot (rapier2d): \
        differential drive with motor-driven wheels (eq. 9-11), arena, obstacles and range \
        sensors, driven by the two FOPID loop outputs (eq. 16-17)";
    const STATE_MAGIC: [u8; 8] = *b"RWORLDFM";
    /// 2: the `obstacle_motion` parameter and the world's moving obstacles.
    const STATE_FORMAT_VERSION: u32 = 2;

    fn guid(&self) -> String {
        table_guid("52b0e1d0", &self.table)
    }

    fn variables(&self) -> &[Variable<RobotVar>] {
        &self.table
    }

    fn by_value_reference(&self, vr: u32) -> Option<&Variable<RobotVar>> {
        find_variable(&self.table, FIRST_RANGE_ROW, vr)
    }

    fn units(&self) -> &[Unit] {
        &UNITS
    }

    scenario_parameter_functions!();

    fn start(&self, var: &Variable<RobotVar>) -> Option<Value> {
        match var.causality {
            Input => Some(Value::Real(0.0)),
            Output => None,
            Parameter => self.parameter(var.id),
        }
    }

    /// The outputs are states of the world: no direct feedthrough.
    fn output_dependencies(&self, _: &Variable<RobotVar>) -> OutputDependencies {
        OutputDependencies::NoInputs
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        self.experiment.setup(start, stop)
    }

    fn exit_initialization(&mut self) -> Result<(), ShellError> {
        self.check_initial_values()?;
        self.plant()?;
        self.experiment.restart();
        Ok(())
    }

    fn initialization_summary(&self) -> String {
        let desc = self.world_description();
        format!(
            "scenario {} ({} obstacles{}, {} range rays), start ({}, {}, {}) at t = {} s, {}",
            self.scenario_parameter.file(),
            desc.obstacles.len(),
            match self.movers() {
                0 => String::new(),
                n if self.obstacle_motion() => format!(", {n} moving"),
                n => format!(", {n} moving but standing (obstacle_motion = false)"),
            },
            self.rays(),
            desc.start.x,
            desc.start.y,
            desc.start.theta,
            self.experiment.time,
            if self.wheel_inputs() {
                "wheel inputs u_r, u_l"
            } else {
                "inputs u_v, u_phi (eq. 16-17)"
            }
        )
    }

    fn get(&mut self, var: &Variable<RobotVar>) -> Result<Value, ShellError> {
        if let Some(value) = self.parameter(var.id) {
            return Ok(value);
        }
        let input = |i: usize| Value::Real(self.inputs[i]);
        match var.id {
            RobotVar::UV => return Ok(input(0)),
            RobotVar::UPhi => return Ok(input(1)),
            RobotVar::UR => return Ok(input(2)),
            RobotVar::UL => return Ok(input(3)),
            _ => {}
        }
        let goal = self.goal();
        let plant = self.plant()?;
        let o = plant.outputs();
        let world = plant.world();
        let integer = |n: u64| Value::Integer(i32::try_from(n).unwrap_or(i32::MAX));
        Ok(match var.id {
            RobotVar::Signal(signal) => match signal {
                WorldSignal::X => Value::Real(o.x),
                WorldSignal::Y => Value::Real(o.y),
                WorldSignal::Theta => Value::Real(o.theta),
                WorldSignal::V => Value::Real(o.v),
                WorldSignal::Omega => Value::Real(o.omega),
                WorldSignal::ScanX => Value::Real(world.scan_pose().x),
                WorldSignal::ScanY => Value::Real(world.scan_pose().y),
                WorldSignal::ScanTheta => Value::Real(world.scan_pose().theta),
                WorldSignal::ScanIndex => integer(world.scan_index()),
            },
            RobotVar::Collisions => integer(plant.contacts().map_or(0, |c| c.collisions)),
            RobotVar::MinClearance => Value::Real(world.min_clearance()),
            RobotVar::GoalDistance => Value::Real((o.x - goal[0]).hypot(o.y - goal[1])),
            RobotVar::Range(i) => Value::Real(world.ranges()[usize::from(i)]),
            RobotVar::MoverX(k) | RobotVar::MoverY(k) => {
                let (_, pose, _) =
                    world
                        .moving_obstacles()
                        .nth(usize::from(k))
                        .ok_or_else(|| {
                            ShellError::Model(format!("{}: the world has no such mover", var.name))
                        })?;
                Value::Real(if matches!(var.id, RobotVar::MoverX(_)) {
                    pose.x
                } else {
                    pose.y
                })
            }
            other => unreachable!("{other:?} is an input or a parameter"),
        })
    }

    fn set(
        &mut self,
        var: &Variable<RobotVar>,
        value: Value,
        state: ModelState,
    ) -> Result<(), ShellError> {
        match var.causality {
            Output => Err(output_not_settable(var)),
            Input => {
                let Value::Real(x) = value else {
                    unreachable!("inputs are Real; the shell checked the type")
                };
                let x = finite_input(var, x)?;
                let i = match var.id {
                    RobotVar::UV => 0,
                    RobotVar::UPhi => 1,
                    RobotVar::UR => 2,
                    _ => 3,
                };
                self.inputs[i] = x;
                Ok(())
            }
            Parameter => {
                check_fixed_parameter(var, state)?;
                let o = &mut self.overrides;
                match (var.id, value) {
                    (RobotVar::WheelInputs, Value::Boolean(b)) => o.wheel_inputs = Some(b),
                    (RobotVar::ObstacleMotion, Value::Boolean(b)) => o.obstacle_motion = Some(b),
                    (id, Value::Real(x)) => {
                        if !x.is_finite() {
                            return Err(ShellError::Model(format!(
                                "{} = {x} is not a finite number",
                                var.name
                            )));
                        }
                        let slot = match id {
                            RobotVar::Robot(p) => &mut o.robot[p.index()],
                            RobotVar::X0 => &mut o.x0,
                            RobotVar::Y0 => &mut o.y0,
                            RobotVar::Theta0 => &mut o.theta0,
                            RobotVar::GoalX => &mut o.goal_x,
                            _ => &mut o.goal_y,
                        };
                        *slot = Some(x);
                    }
                    _ => unreachable!("the shell checked the type"),
                }
                self.robot()
                    .validate()
                    .map_err(|e| ShellError::Model(e.to_string()))
                    .inspect_err(|_| {
                        if let RobotVar::Robot(p) = var.id {
                            self.overrides.robot[p.index()] = None;
                        }
                    })?;
                self.plant = None;
                Ok(())
            }
        }
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        let end = self.experiment.check_step(t, h)?;
        let [u_v, u_phi, u_r, u_l] = self.inputs;
        let (u_r, u_l) = if self.wheel_inputs() {
            (u_r, u_l)
        } else {
            wheel_inputs(u_v, u_phi)
        };
        self.plant()?
            .advance(u_r, u_l, h)
            .map_err(|e| ShellError::Model(format!("the world step failed at t = {t}: {e}")))?;
        self.experiment.time = end;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.experiment.time
    }

    fn snapshot(&self) -> RobotWorldSnapshot {
        RobotWorldSnapshot {
            scenario: self.scenario_parameter.snapshot(),
            overrides: self.overrides.clone(),
            inputs: self.inputs,
            experiment: self.experiment,
            plant: self.plant.as_ref().and_then(|p| p.snapshot().ok()),
        }
    }

    fn from_snapshot(s: RobotWorldSnapshot, state: ModelState) -> Result<Self, ShellError> {
        let bad = |m: String| ShellError::BadFmuState(m);
        let mut model = Self::from_scenario_snapshot(s.scenario)?;
        for (name, value) in [
            ("start time", s.experiment.start_time),
            ("time", s.experiment.time),
            ("u_v", s.inputs[0]),
            ("u_phi", s.inputs[1]),
            ("u_r", s.inputs[2]),
            ("u_l", s.inputs[3]),
        ] {
            if !value.is_finite() {
                return Err(bad(format!("{name} = {value} is not finite")));
            }
        }
        model.overrides = s.overrides;
        model.inputs = s.inputs;
        model.experiment = s.experiment;
        model.plant = match s.plant {
            None => None,
            Some(bytes) => Some(
                RapierRobot::restore(&bytes)
                    .map_err(|e| bad(format!("the world cannot be restored: {e}")))?,
            ),
        };
        if initialized(state) && model.plant.is_none() {
            return Err(bad(format!("a state in mode {state} must carry the world")));
        }
        if let Some(p) = &model.plant
            && (p.world().ranges().len() != model.rays()
                || p.world().moving_obstacle_count() != model.movers())
        {
            return Err(bad(
                "the world's rays or moving obstacles do not match the scenario".into(),
            ));
        }
        Ok(model)
    }
}

impl ScenarioModel for RobotWorldModel {
    const READS: &'static str = "its world";
    const CLI_MODEL: &'static str = "robot-world";
    const RANGE_CAUSALITY: Causality = Causality::Output;

    fn from_parameter(scenario: ScenarioParameter) -> Result<Self, ShellError> {
        let rays = scenario.scenario().world_description().sensors.count;
        let movers = mover_names(scenario.scenario());
        Ok(RobotWorldModel {
            table: Arc::new(variable_table(rays, &movers)?),
            scenario_parameter: scenario,
            overrides: Overrides::default(),
            inputs: [0.0; 4],
            experiment: Experiment::default(),
            plant: None,
        })
    }

    fn scenario_parameter(&self) -> &ScenarioParameter {
        &self.scenario_parameter
    }

    /// Another scenario with the same number of rays and the same moving obstacles (names, in
    /// order); the world is rebuilt when next needed.
    fn load_scenario(&mut self, name: &str) -> Result<(), ShellError> {
        let loaded = self.scenario_parameter.load::<Self>(name, self.rays())?;
        let (packaged, movers) = (mover_names(self.scenario()), mover_names(loaded.scenario()));
        if movers != packaged {
            return Err(ShellError::Model(format!(
                "scenario \"{name}\" has the moving obstacles {movers:?}, but this \
                 {MODEL_IDENTIFIER}.fmu was packaged with {packaged:?} (its modelDescription \
                 lists <name>.x and <name>.y of each); package one for it with `fopid fmu \
                 --model {} --scenario {name}`",
                Self::CLI_MODEL
            )));
        }
        self.scenario_parameter = loaded;
        self.plant = None;
        Ok(())
    }
}

/// The names of the moving obstacles of `scenario`'s world, in description order (as in its
/// events: the given name, else `obstacle[i]`).
fn mover_names(scenario: &Scenario) -> Vec<String> {
    let Some(world) = &scenario.world else {
        return Vec::new();
    };
    world
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| o.motion().is_some())
        .map(|(i, o)| o.display_name(i))
        .collect()
}
