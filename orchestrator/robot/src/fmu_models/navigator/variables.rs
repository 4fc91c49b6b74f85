//! The variable table of `Navigator.fmu`: the signals of RobotWorld.fmu as inputs
//! ([`WorldSignal`], then one range per ray), the setpoints and flags as outputs, and the
//! parameters.
use fopid_fmu::fmi2::description::{Causality, Unit, VarType, Variability, Variable};
use fopid_fmu::fmi2::shell::ShellError;

use super::MODEL_IDENTIFIER;
use crate::fmu_models::scenario_parameter::ScenarioParameter;
use crate::fmu_models::signals::{WorldSignal, range_variables};
use crate::fmu_models::units::{METRE, METRE_PER_SECOND, RADIAN, RADIAN_PER_SECOND};

/// Which quantity a Navigator variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavVar {
    /// An input from RobotWorld.fmu (value references 10–18).
    Signal(WorldSignal),
    /// Input: range reading of ray i, m.
    Range(u16),
    /// Output v_d, m/s (setpoint of the velocity loop, eq. 18).
    VD,
    /// Output θ_d, rad (setpoint of the azimuth loop, eq. 19).
    ThetaD,
    /// Output: the goal is reached.
    Arrived,
    /// Output: the navigator or the avoidance layer changed the reference.
    Steering,
    /// Output: the goal is proved unreachable.
    Unreachable,
    /// Parameter navigation (Boolean).
    Navigation,
    /// Parameter scenario (String).
    ScenarioFile,
}

/// The `<UnitDefinitions>`.
pub const UNITS: [Unit; 4] = [METRE, RADIAN, METRE_PER_SECOND, RADIAN_PER_SECOND];

use Causality::{Input, Output, Parameter};
use VarType::{Boolean, Real};
use Variability::{Continuous, Discrete, Fixed};

/// The inputs before the range inputs, in `<ModelVariables>` order.
pub(super) const INPUT_ROWS: [Variable<NavVar>; 9] = [
    WorldSignal::X.variable(
        NavVar::Signal(WorldSignal::X),
        Input,
        "x of the chassis centre (eq. 5), from RobotWorld",
    ),
    WorldSignal::Y.variable(
        NavVar::Signal(WorldSignal::Y),
        Input,
        "y of the chassis centre (eq. 5), from RobotWorld",
    ),
    WorldSignal::Theta.variable(
        NavVar::Signal(WorldSignal::Theta),
        Input,
        "Heading (azimuth) theta, continuous, from RobotWorld",
    ),
    WorldSignal::V.variable(
        NavVar::Signal(WorldSignal::V),
        Input,
        "Forward speed (eq. 14), from RobotWorld",
    ),
    WorldSignal::Omega.variable(
        NavVar::Signal(WorldSignal::Omega),
        Input,
        "Yaw rate (eq. 14), from RobotWorld",
    ),
    WorldSignal::ScanX.variable(
        NavVar::Signal(WorldSignal::ScanX),
        Input,
        "x of the pose the last scan was cast from",
    ),
    WorldSignal::ScanY.variable(
        NavVar::Signal(WorldSignal::ScanY),
        Input,
        "y of the pose the last scan was cast from",
    ),
    WorldSignal::ScanTheta.variable(
        NavVar::Signal(WorldSignal::ScanTheta),
        Input,
        "Heading of the pose the last scan was cast from",
    ),
    Variable {
        min: Some(0),
        ..WorldSignal::ScanIndex.variable(
            NavVar::Signal(WorldSignal::ScanIndex),
            Input,
            "Index of the last scan: a new scan is integrated into the map when it changes",
        )
    },
];

/// The outputs and parameters, in `<ModelVariables>` order (after the range inputs).
const OTHER_ROWS: [Variable<NavVar>; 7] = [
    Variable::new(
        NavVar::VD,
        "v_d",
        200,
        Output,
        Continuous,
        Real,
        Some("m/s"),
        "Setpoint v_d of the velocity loop (eq. 18)",
    ),
    Variable::new(
        NavVar::ThetaD,
        "theta_d",
        201,
        Output,
        Continuous,
        Real,
        Some("rad"),
        "Setpoint theta_d of the azimuth loop (eq. 19; eq. 20-21 towards a waypoint)",
    ),
    Variable::new(
        NavVar::Arrived,
        "arrived",
        202,
        Output,
        Discrete,
        Boolean,
        None,
        "The position is within the tolerance of the scenario's goal",
    ),
    Variable::new(
        NavVar::Steering,
        "steering",
        203,
        Output,
        Discrete,
        Boolean,
        None,
        "The navigator or the avoidance layer changed the reference",
    ),
    Variable::new(
        NavVar::Unreachable,
        "unreachable",
        204,
        Output,
        Discrete,
        Boolean,
        None,
        "The navigator's map proves the goal unreachable for the robot's footprint (reason logged)",
    ),
    ScenarioParameter::variable(
        NavVar::ScenarioFile,
        "Scenario file whose reference, [avoidance], [navigation] and [world] are used: a path relative to resources/, an absolute path or a built-in name",
    ),
    Variable::new(
        NavVar::Navigation,
        "navigation",
        131,
        Parameter,
        Fixed,
        Boolean,
        None,
        "Navigate (map, planner, path follower, safety check); false: the [avoidance] layer only (default: the scenario's choice)",
    ),
];

/// The variable table of a Navigator with `rays` range inputs.
pub fn variable_table(rays: usize) -> Result<Vec<Variable<NavVar>>, ShellError> {
    let ranges = range_variables(
        MODEL_IDENTIFIER,
        rays,
        Input,
        NavVar::Range,
        "Range reading of one ray of the last scan, from RobotWorld",
    )?;
    let mut table = INPUT_ROWS.to_vec();
    table.extend(ranges);
    table.extend_from_slice(&OTHER_ROWS);
    Ok(table)
}
