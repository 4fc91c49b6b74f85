//! The navigator's last safety check against the newest scan: the swept footprint ahead (or
//! behind), the slow-down for the free distance ahead, and a box's predicted motion.
use super::admissible::sweep_meets;
use super::{BACKOFF_SPEED, Command, MIN_TURN_RATE, Navigator};
use crate::signals::PlantOutputs;
use rapier_world::Chassis;

/// How far ahead the box robot's motion is predicted in the safety check, s.
const PREDICTION_HORIZON: f64 = 0.4;
/// Braking deceleration of the safety check's stopping distance, m/s².
const BRAKING_DECELERATION: f64 = 0.5;
/// How far past its set point a turn in place is predicted to swing, rad.
const TURN_OVERSHOOT: f64 = 0.05;

impl Navigator {
    /// The newest scan's hit points in the robot's frame: (ahead, left).
    fn local_hits<'a>(&'a self, o: &PlantOutputs) -> impl Iterator<Item = [f64; 2]> + 'a {
        let (s, c) = o.theta.sin_cos();
        let (x, y) = (o.x, o.y);
        self.hits.iter().map(move |h| {
            let (dx, dy) = (h[0] - x, h[1] - y);
            [dx * c + dy * s, -dx * s + dy * c]
        })
    }

    /// Whether a hit point lies in the footprint (grown by the safety margin) swept back by
    /// the back-off's stopping distance.
    pub(super) fn behind_blocked(&self, o: &PlantOutputs) -> bool {
        if !self.spec.safety_check {
            return false;
        }
        let grow = self.safety.safety_margin;
        let (hl, hw) = (self.footprint.half_length(), self.footprint.half_width());
        let reach = BACKOFF_SPEED * BACKOFF_SPEED / (2.0 * BRAKING_DECELERATION) + 0.05;
        self.local_hits(o)
            .any(|[f, l]| f < 0.0 && -f < hl + grow + reach && l.abs() < hw + grow)
    }

    /// The last safety check against the newest scan, and the slow-down for the free distance
    /// ahead (see the module docs).
    pub(super) fn safe(&mut self, mut command: Command, o: &PlantOutputs) -> Command {
        if !self.spec.safety_check {
            return command;
        }
        let v = command.sample.v_d;
        if v < 0.0 && self.behind_blocked(o) {
            command.sample.v_d = 0.0;
            return command;
        }
        if v.is_nan() || v <= 0.0 {
            return command;
        }
        let grow = self.safety.safety_margin;
        let (hl, hw) = (self.footprint.half_length(), self.footprint.half_width());
        let stopping = v * v / (2.0 * BRAKING_DECELERATION) + 0.05;
        let disc = matches!(self.footprint, Chassis::Disc { .. });
        let r = self.footprint.bounding_radius() + grow;
        let mut free_ahead = f64::INFINITY;
        for [f, l] in self.local_hits(o) {
            let inside = if disc {
                // The disc swept ahead: a capsule from the centre to `stopping` ahead.
                let along = f.clamp(0.0, stopping);
                (f - along).hypot(l) < r
            } else {
                f > -hl - grow && f < hl + grow + stopping && l.abs() < hw + grow
            };
            if inside {
                command.sample.v_d = 0.0;
                command.steering = true;
                return command;
            }
            if f > 0.0 && l.abs() < hw + self.margin {
                free_ahead = free_ahead.min(f - hl);
            }
        }
        let p = &self.safety;
        let slow = ((free_ahead - p.safety_margin) / (p.slow_distance - p.safety_margin))
            .clamp(p.min_speed, 1.0);
        if slow < 1.0 {
            command.sample.v_d = v * slow;
            command.steering = true;
        }
        // A box sweeps its corners sideways while it turns: the motion predicted from the
        // commanded speed and the measured yaw rate must not close in on a hit point.
        if !disc && self.motion_hits(o, command.sample.v_d, o.omega) {
            command.sample.v_d = 0.0;
            command.steering = true;
            if self.motion_hits(o, 0.0, o.omega) {
                self.stopping = true;
                command.sample.theta_d = *self.hold.get_or_insert(o.theta);
            }
        }
        command
    }

    /// Whether the footprint (grown by the safety margin), moved for up to
    /// [`PREDICTION_HORIZON`] at forward speed `v` and yaw rate `omega` from the current pose,
    /// comes closer than that growth to a hit point of the newest scan that it is now farther
    /// from (points it already touches do not freeze it).
    pub(super) fn motion_hits(&self, o: &PlantOutputs, v: f64, omega: f64) -> bool {
        self.predicted_motion_hits(o, v, omega, f64::INFINITY)
    }

    /// [`Navigator::motion_hits`] for a turn in place by `turn` (rad): the heading sweeps
    /// to the set point plus [`TURN_OVERSHOOT`], not beyond (the azimuth loop stops there).
    pub(super) fn turn_hits(&self, o: &PlantOutputs, turn: f64) -> bool {
        let rate = turn.signum() * o.omega.abs().max(MIN_TURN_RATE);
        self.predicted_motion_hits(o, 0.0, rate, turn.abs() + TURN_OVERSHOOT)
    }

    /// The prediction of [`Navigator::motion_hits`], the heading change capped at
    /// `max_turn` (rad).
    fn predicted_motion_hits(&self, o: &PlantOutputs, v: f64, omega: f64, max_turn: f64) -> bool {
        if !self.spec.safety_check {
            return false;
        }
        let grow = self.safety.safety_margin;
        // The predicted poses at PREDICTION_HORIZON·k/n: five, or one per 2° of the turn.
        let turned = (omega.abs() * PREDICTION_HORIZON).min(max_turn);
        let steps = ((turned / 2f64.to_radians()).ceil() as usize).max(5);
        let poses: Vec<[f64; 4]> = (1..=steps)
            .map(|j| {
                let t = PREDICTION_HORIZON * j as f64 / steps as f64;
                let dtheta = (omega * t).clamp(-max_turn, max_turn);
                let theta = o.theta + dtheta;
                let mid = o.theta + 0.5 * dtheta;
                let (x, y) = (o.x + v * t * mid.cos(), o.y + v * t * mid.sin());
                let (s, c) = theta.sin_cos();
                [x, y, s, c]
            })
            .collect();
        // A point farther than R + grow + |v|·T from the centre now (R the circumscribed
        // radius) is farther than `grow` from the footprint at every predicted pose, whose
        // centre moves by at most |v|·T: such points are skipped (the slack covers rounding).
        let reach = (self.footprint.bounding_radius() + grow + v.abs() * PREDICTION_HORIZON)
            * (1.0 + 1e-9)
            + 1e-9;
        sweep_meets(
            &self.footprint,
            o,
            &poses,
            grow,
            reach,
            self.hits.iter().copied(),
        )
    }
}
