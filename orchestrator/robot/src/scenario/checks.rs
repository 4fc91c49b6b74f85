//! Checks of a scenario that look at more than one table: the targets against the world
//! (errors), the moving obstacles against the world and the start pose (errors), the wheels
//! against the chassis (an error), and values that load but are probably a slip (warnings the
//! commands print).
use fopid_fmu::core::Parameters;
use rapier_world::{Chassis, PointPlacement, WorldError};

use super::Scenario;
use crate::gains::ControllerVariables;
use crate::reference::ReferenceSpec;

/// The wheel radius `[robot] r` of a wheeled mobile robot, m. From 0.01 m (a 2 cm wheel; the
/// e-puck's is 0.0205 m) to 0.5 m (a 1 m wheel of a large field robot); the paper's robot has
/// 0.057 m, the box robot of `pillar_field_box` 0.098 m. A radius typed in millimetres (57) or
/// centimetres (5.7) falls outside, which is the slip this range is for.
pub const PLAUSIBLE_WHEEL_RADIUS: (f64, f64) = (0.01, 0.5);

/// The robot's mass `[robot] M`, kg. From 0.1 kg (the smallest wheeled research robots, the
/// e-puck 0.2 kg) to 1000 kg (an industrial transport robot); the paper's robot has 24 kg. A
/// mass typed in grams (24000) or tonnes (0.024) falls outside.
pub const PLAUSIBLE_MASS: (f64, f64) = (0.1, 1000.0);

impl Scenario {
    /// Every waypoint of `[reference.waypoints]` and the `[goal] position` must lie inside the
    /// arena and outside every fixed obstacle's own shape (not grown by the robot: a target the
    /// robot cannot reach for its size is the planner's verdict, reported at run time; a moving
    /// obstacle's start does not count, it moves away). The same
    /// geometry as the start pose's check ([`rapier_world::WorldDescription::place_point`]).
    /// Only for a scenario with a `[world]` table; the message names the key and the obstacle.
    pub(super) fn check_targets_in_free_space(&self) -> Result<(), String> {
        if self.world.is_none() {
            return Ok(());
        }
        let world = self.world_description();
        let mut targets = Vec::new();
        if let ReferenceSpec::Waypoints { waypoints, .. } = &self.reference {
            let last = waypoints.len().saturating_sub(1);
            for (i, p) in waypoints.iter().enumerate() {
                let what = if i == last && self.goal.and_then(|g| g.position).is_none() {
                    " (the last waypoint: the goal)"
                } else {
                    ""
                };
                targets.push((format!("[reference.waypoints] waypoints[{i}]{what}"), *p));
            }
        }
        if let Some(p) = self.goal.and_then(|g| g.position) {
            targets.push(("[goal] position".to_string(), p));
        }
        for (key, p) in targets {
            match world.place_point(p).map_err(|e| format!("[world] {e}"))? {
                PointPlacement::Free => {}
                PointPlacement::OutsideArena => {
                    let a = world.arena.expect("outside an arena that exists");
                    return Err(format!(
                        "{key} = {p:?} is outside the arena: [world.arena] x_min = {}, x_max = \
                         {}, y_min = {}, y_max = {} (a target must lie strictly inside)",
                        a.x_min, a.x_max, a.y_min, a.y_max
                    ));
                }
                PointPlacement::InsideObstacle(name) => {
                    return Err(format!(
                        "{key} = {p:?} is inside the obstacle {name} ([[world.obstacles]]): the \
                         robot can never reach it"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The moving obstacles of `[[world.obstacles]]` (those with a `motion` table) against the
    /// rest of the world, whatever the plant: each starts inside the arena, clear of the walls,
    /// the other obstacles and the robot's start pose (`[initial]`), and a `waypoints` loop
    /// keeps it inside the arena ([`rapier_world::WorldDescription::check_moving_obstacles`]).
    /// The message names the obstacle and the key.
    pub(super) fn check_moving_obstacles(&self) -> Result<(), String> {
        if self.world.is_none() {
            return Ok(());
        }
        self.world_description()
            .check_moving_obstacles()
            .map_err(|e| match e {
                WorldError::Motion { .. } => format!("[[world.obstacles]] {e}"),
                other => format!("[world] {other}"),
            })
    }

    /// The wheels sit at ∓l across the heading ([`rapier_world`]'s half-track), so with a box
    /// chassis the track 2 l must not be wider than the chassis, 2 `half_width`.
    pub(super) fn check_track_fits_chassis(&self) -> Result<(), String> {
        let Some(Chassis::Box { half_width, .. }) = self.world.as_ref().map(|w| w.chassis) else {
            return Ok(());
        };
        let l = self.robot.l;
        if l > half_width {
            return Err(format!(
                "[robot] l = {l} m (the half-track: the wheels {} m apart) is wider than the box \
                 chassis: [world] chassis half_width = {half_width} m ({} m wide); the wheels must \
                 lie within the chassis (l <= half_width)",
                2.0 * l,
                2.0 * half_width
            ));
        }
        Ok(())
    }

    /// `[robot] r` and `M` outside the plausible ranges [`PLAUSIBLE_WHEEL_RADIUS`] and
    /// [`PLAUSIBLE_MASS`]: probably a unit slip, but a valid robot, so a warning (printed by
    /// `fopid simulate` and `fopid tune`), not an error.
    pub fn robot_warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        for (key, value, (low, high), what, unit) in [
            (
                "r",
                self.robot.r,
                PLAUSIBLE_WHEEL_RADIUS,
                "wheel radius",
                "m",
            ),
            ("M", self.robot.mass, PLAUSIBLE_MASS, "mass", "kg"),
        ] {
            if !(low..=high).contains(&value) {
                warnings.push(format!(
                    "[robot] {key} = {value} {unit} is outside the plausible {what} of a \
                     wheeled mobile robot, {low}–{high} {unit}: check its unit (running with it)"
                ));
            }
        }
        warnings
    }

    /// A loop whose table (after any gains file) sets none of Kp, Ki, Kd runs on the
    /// controller's start values: P-only control with Kp = 1. Said once per loop, naming the
    /// table (printed by `fopid simulate`; a tuner sets the gains itself).
    pub fn default_gains_warnings(&self) -> Vec<String> {
        let start = Parameters::default();
        [("velocity", &self.velocity), ("azimuth", &self.azimuth)]
            .into_iter()
            .filter(|(_, t): &(_, &ControllerVariables)| {
                t.Kp.is_none() && t.Ki.is_none() && t.Kd.is_none()
            })
            .map(|(table, _)| {
                format!(
                    "no gains for the {table} loop: neither [{table}] nor a gains file sets Kp, \
                     Ki or Kd, so it runs on the controller's start values, P-only control with \
                     Kp = {}, Ki = {}, Kd = {} (set them in [{table}] or give --gains FILE)",
                    start.kp, start.ki, start.kd
                )
            })
            .collect()
    }
}
