//! The variable table of `RobotWorld.fmu`: inputs, outputs (the signals Navigator.fmu reads,
//! [`WorldSignal`], then the collision count, clearance, goal distance, one range per ray and,
//! in a world with moving obstacles, `<name>.x`, `<name>.y` per mover) and parameters (with
//! `obstacle_motion` when there are movers).
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock, PoisonError};

use fopid_fmu::fmi2::description::{Causality, Unit, VarType, Variability, Variable};
use fopid_fmu::fmi2::shell::ShellError;
use rapier_world::{RobotField, RobotParameters};

use super::MODEL_IDENTIFIER;
use crate::fmu_models::scenario_parameter::ScenarioParameter;
use crate::fmu_models::signals::{WorldSignal, range_variables};
use crate::fmu_models::units::{
    DIMENSIONLESS, KILOGRAM, KILOGRAM_METRE2, KILOGRAM_METRE2_PER_SECOND, METRE, METRE_PER_SECOND,
    NEWTON_METRE, RADIAN, RADIAN_PER_SECOND,
};

/// Which quantity a RobotWorld variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotVar {
    /// Input u_v, the velocity loop's output (eq. 16–17).
    UV,
    /// Input u_φ, the azimuth loop's output (eq. 16–17).
    UPhi,
    /// Input u_r, the right wheel's input (with `wheel_inputs`).
    UR,
    /// Input u_l, the left wheel's input (with `wheel_inputs`).
    UL,
    /// An output read by Navigator.fmu (value references 10–18).
    Signal(WorldSignal),
    /// Output: collisions begun so far.
    Collisions,
    /// Output: the smallest chassis–obstacle clearance so far, m.
    MinClearance,
    /// Output: distance from the goal (goal_x, goal_y), m.
    GoalDistance,
    /// Output: range reading of ray i, m.
    Range(u16),
    /// Output: x of the centre of the k-th moving obstacle (in description order), m.
    MoverX(u16),
    /// Output: y of the centre of the k-th moving obstacle, m.
    MoverY(u16),
    /// A robot parameter of `[robot]` (eq. 9–11).
    Robot(RobotParameter),
    /// Parameter x0, m.
    X0,
    /// Parameter y0, m.
    Y0,
    /// Parameter θ0, rad.
    Theta0,
    /// Parameter goal_x, m.
    GoalX,
    /// Parameter goal_y, m.
    GoalY,
    /// Parameter wheel_inputs.
    WheelInputs,
    /// Parameter obstacle_motion (only with moving obstacles).
    ObstacleMotion,
    /// Parameter scenario (String).
    ScenarioFile,
}

/// One of the seven robot parameters of eq. 9–11: its place in [`RobotParameters::FIELDS`]
/// (the `[robot]` table's order M, Iv, Iw, l, r, c, k), whose name is the variable's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RobotParameter(usize);

impl RobotParameter {
    /// Its name, value and slot in a parameter set.
    pub fn field(self) -> &'static RobotField {
        &RobotParameters::FIELDS[self.0]
    }

    /// Its position in [`RobotParameters::FIELDS`].
    pub(super) fn index(self) -> usize {
        self.0
    }
}

/// Value reference of the first robot parameter (M); the others follow in
/// [`RobotParameters::FIELDS`] order.
const FIRST_ROBOT_VR: u32 = 100;

/// The row of the robot parameter at `index` in [`RobotParameters::FIELDS`], named as there,
/// in `unit`.
const fn robot_row(index: usize, unit: Unit, description: &'static str) -> Variable<RobotVar> {
    Variable::new(
        RobotVar::Robot(RobotParameter(index)),
        RobotParameters::FIELDS[index].name,
        FIRST_ROBOT_VR + index as u32,
        Parameter,
        Fixed,
        Real,
        Some(unit.name),
        description,
    )
}

/// The `<UnitDefinitions>`.
pub const UNITS: [Unit; 9] = [
    DIMENSIONLESS,
    METRE,
    RADIAN,
    METRE_PER_SECOND,
    RADIAN_PER_SECOND,
    KILOGRAM,
    KILOGRAM_METRE2,
    KILOGRAM_METRE2_PER_SECOND,
    NEWTON_METRE,
];

use Causality::{Input, Output, Parameter};
use VarType::{Boolean, Integer, Real};
use Variability::{Continuous, Discrete, Fixed};

/// Position of `range_0` in the table: after the inputs and the other outputs.
pub const FIRST_RANGE_ROW: usize = 16;

/// Every variable except the range outputs, in `<ModelVariables>` order.
const FIXED_ROWS: [Variable<RobotVar>; 30] = [
    Variable::new(
        RobotVar::UV,
        "u_v",
        0,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Velocity loop output u_v: u_r = u_v + u_phi, u_l = u_v - u_phi (eq. 16-17)",
    ),
    Variable::new(
        RobotVar::UPhi,
        "u_phi",
        1,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Azimuth loop output u_phi (eq. 16-17)",
    ),
    Variable::new(
        RobotVar::UR,
        "u_r",
        2,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Right wheel input u_r (used when wheel_inputs = true)",
    ),
    Variable::new(
        RobotVar::UL,
        "u_l",
        3,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Left wheel input u_l (used when wheel_inputs = true)",
    ),
    WorldSignal::X.variable(
        RobotVar::Signal(WorldSignal::X),
        Output,
        "x of the chassis centre (eq. 5)",
    ),
    WorldSignal::Y.variable(
        RobotVar::Signal(WorldSignal::Y),
        Output,
        "y of the chassis centre (eq. 5)",
    ),
    WorldSignal::Theta.variable(
        RobotVar::Signal(WorldSignal::Theta),
        Output,
        "Heading (azimuth) theta, continuous (not wrapped)",
    ),
    WorldSignal::V.variable(
        RobotVar::Signal(WorldSignal::V),
        Output,
        "Forward speed along the heading (eq. 14)",
    ),
    WorldSignal::Omega.variable(
        RobotVar::Signal(WorldSignal::Omega),
        Output,
        "Yaw rate (eq. 14)",
    ),
    WorldSignal::ScanX.variable(
        RobotVar::Signal(WorldSignal::ScanX),
        Output,
        "x of the pose the last scan was cast from",
    ),
    WorldSignal::ScanY.variable(
        RobotVar::Signal(WorldSignal::ScanY),
        Output,
        "y of the pose the last scan was cast from",
    ),
    WorldSignal::ScanTheta.variable(
        RobotVar::Signal(WorldSignal::ScanTheta),
        Output,
        "Heading of the pose the last scan was cast from",
    ),
    WorldSignal::ScanIndex.variable(
        RobotVar::Signal(WorldSignal::ScanIndex),
        Output,
        "Index of the last scan (0: cast when the world was built)",
    ),
    Variable::new(
        RobotVar::Collisions,
        "collisions",
        19,
        Output,
        Discrete,
        Integer,
        None,
        "Collisions of the chassis begun so far",
    ),
    Variable::new(
        RobotVar::MinClearance,
        "min_clearance",
        20,
        Output,
        Continuous,
        Real,
        Some("m"),
        "Smallest chassis-obstacle distance so far",
    ),
    Variable::new(
        RobotVar::GoalDistance,
        "goal_distance",
        21,
        Output,
        Continuous,
        Real,
        Some("m"),
        "Distance of the chassis centre from (goal_x, goal_y)",
    ),
    robot_row(0, KILOGRAM, "Robot mass M (eq. 10)"),
    robot_row(1, KILOGRAM_METRE2, "Yaw moment of inertia Iv (eq. 9)"),
    robot_row(2, KILOGRAM_METRE2, "Wheel moment of inertia Iw (eq. 11)"),
    robot_row(
        3,
        METRE,
        "Half-track l: each wheel at distance l from the centre (eq. 9)",
    ),
    robot_row(4, METRE, "Wheel radius r (eq. 11)"),
    robot_row(
        5,
        KILOGRAM_METRE2_PER_SECOND,
        "Viscous friction factor c of a wheel (eq. 11)",
    ),
    robot_row(
        6,
        NEWTON_METRE,
        "Driving gain k: wheel torque per unit input (eq. 11)",
    ),
    Variable::new(
        RobotVar::X0,
        "x0",
        110,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Start x (at rest)",
    ),
    Variable::new(
        RobotVar::Y0,
        "y0",
        111,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Start y (at rest)",
    ),
    Variable::new(
        RobotVar::Theta0,
        "theta0",
        112,
        Parameter,
        Fixed,
        Real,
        Some("rad"),
        "Start heading",
    ),
    Variable::new(
        RobotVar::GoalX,
        "goal_x",
        113,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Goal x (default: the scenario's goal, else 0)",
    ),
    Variable::new(
        RobotVar::GoalY,
        "goal_y",
        114,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Goal y (default: the scenario's goal, else 0)",
    ),
    Variable::new(
        RobotVar::WheelInputs,
        "wheel_inputs",
        120,
        Parameter,
        Fixed,
        Boolean,
        None,
        "false: inputs u_v, u_phi mixed by eq. 16-17; true: raw wheel inputs u_r, u_l",
    ),
    ScenarioParameter::variable(
        RobotVar::ScenarioFile,
        "Scenario file whose [world] is simulated: a path relative to resources/, an absolute path or a built-in name",
    ),
];

/// Value reference of `<name>.x` of the first moving obstacle; mover k has `x` at
/// `FIRST_MOVER_VR + 2k` and `y` after it (below the range signals' 1000).
pub const FIRST_MOVER_VR: u32 = 200;

/// The most moving obstacles a RobotWorld FMU outputs (their value references stay below the
/// range signals').
pub const MAX_MOVERS: usize = 400;

/// The `obstacle_motion` parameter (listed only in a world with moving obstacles).
const OBSTACLE_MOTION: Variable<RobotVar> = Variable::new(
    RobotVar::ObstacleMotion,
    "obstacle_motion",
    121,
    Parameter,
    Fixed,
    Boolean,
    None,
    "true: the moving obstacles move ([[world.obstacles]] motion); false: they stand at their start",
);

/// `<name>.x` and `<name>.y` of the moving obstacle `name`. The table holds `&'static str`
/// names (as the range names of [`crate::fmu_models::signals::range_name`]): each distinct
/// name is made once per process and kept (an append-only table of strings, shared by every
/// instance; no instance's behaviour depends on it).
fn mover_names(name: &str) -> (&'static str, &'static str) {
    type Names = HashMap<String, (&'static str, &'static str)>;
    static NAMES: OnceLock<Mutex<Names>> = OnceLock::new();
    let mut names = NAMES
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    *names.entry(name.to_owned()).or_insert_with(|| {
        let leak = |axis: &str| &*Box::leak(format!("{name}.{axis}").into_boxed_str());
        (leak("x"), leak("y"))
    })
}

/// The rows of the moving obstacles named `movers` (in description order): `<name>.x`,
/// `<name>.y` each. The error names a repeated name or too many movers.
fn mover_variables(movers: &[String]) -> Result<Vec<Variable<RobotVar>>, ShellError> {
    if movers.len() > MAX_MOVERS {
        return Err(ShellError::Model(format!(
            "the scenario has {} moving obstacles; {MODEL_IDENTIFIER}.fmu outputs at most \
             {MAX_MOVERS}",
            movers.len()
        )));
    }
    let mut rows = Vec::with_capacity(2 * movers.len());
    for (k, name) in movers.iter().enumerate() {
        if movers[..k].contains(name) {
            return Err(ShellError::Model(format!(
                "two moving obstacles are named \"{name}\": {MODEL_IDENTIFIER}.fmu outputs \
                 <name>.x and <name>.y for each, so give them different names \
                 ([[world.obstacles]] name)"
            )));
        }
        let (x, y) = mover_names(name);
        let vr = FIRST_MOVER_VR + 2 * k as u32;
        let row = |id, name, vr, description| {
            Variable::new(
                id,
                name,
                vr,
                Output,
                Continuous,
                Real,
                Some("m"),
                description,
            )
        };
        rows.push(row(
            RobotVar::MoverX(k as u16),
            x,
            vr,
            "x of a moving obstacle's centre (a polygon's vertex mean)",
        ));
        rows.push(row(
            RobotVar::MoverY(k as u16),
            y,
            vr + 1,
            "y of a moving obstacle's centre (a polygon's vertex mean)",
        ));
    }
    Ok(rows)
}

/// The variable table of a RobotWorld with `rays` range rays and the moving obstacles named
/// `movers`: [`FIXED_ROWS`] with the range outputs and then the movers' outputs after the
/// other outputs, and `obstacle_motion` last when there are movers (without movers the table
/// is exactly the static world's).
pub fn variable_table(
    rays: usize,
    movers: &[String],
) -> Result<Vec<Variable<RobotVar>>, ShellError> {
    let ranges = range_variables(
        MODEL_IDENTIFIER,
        rays,
        Output,
        RobotVar::Range,
        "Range reading of one ray of the last scan (held between scans), clamped to the sensors' max_range",
    )?;
    let mut table = FIXED_ROWS[..FIRST_RANGE_ROW].to_vec();
    table.extend(ranges);
    table.extend(mover_variables(movers)?);
    table.extend_from_slice(&FIXED_ROWS[FIRST_RANGE_ROW..]);
    if !movers.is_empty() {
        table.push(OBSTACLE_MOTION);
    }
    Ok(table)
}
