//! The navigator's path following: pure pursuit on the smoothed path, stopping and turning
//! in place at its sharp vertices, slowing down before them.
use super::{BACKOFF_SPEED, Command, Navigator, bearing, distance};
use crate::planner::PlannedPath;
use crate::signals::{PlantOutputs, ReferenceSample, wrap_angle};

/// Deceleration used to slow down before a sharp vertex, m/s².
const APPROACH_DECELERATION: f64 = 0.3;
/// A vertex counts as reached within this distance, m.
const VERTEX_REACHED: f64 = 0.05;
/// The pursuit's lookahead on a segment where the safety check refused the robot's drive
/// toward the usual pursuit point, m: the path's own line, which was planned clear of the
/// obstacles with the margin, instead of the chord that cuts its corners.
const TIGHT_LOOKAHEAD: f64 = 0.1;
/// The shortest time to the pursuit point, lookahead / speed, s, at which the loops follow it
/// without overshooting into a swing: 0.4 s (0.1 m at 0.25 m/s) crossed every navbench world
/// without contact, 0.2 s (0.1 m at 0.5 m/s) swung the box's heading by ±0.4 rad and touched.
/// On a tight segment the speed is at most [`TIGHT_LOOKAHEAD`] / this.
const LOOKAHEAD_TIME: f64 = 0.4;
/// How far along its segment the robot keeps to the tight pursuit once it began it, m (the
/// usual lookahead's length, past which the chord that was refused lies behind).
const TIGHT_HOLD: f64 = 0.5;

/// The path being followed.
#[derive(Debug, Clone)]
pub(super) struct ActivePath {
    /// The vertices, the robot's position first.
    pub(super) points: Vec<[f64; 2]>,
    /// Whether vertex i turns by more than the turn-in-place angle (or changes between
    /// driving forward and backward).
    pub(super) sharp: Vec<bool>,
    /// Whether segment i is driven backward (box paths out of a dead end).
    pub(super) reverse: Vec<bool>,
    /// Index of the segment being followed (points[k] → points[k+1]).
    pub(super) segment: usize,
    /// The occupancy the path was planned on.
    pub(super) planned_on: Vec<bool>,
    /// The segment on which the pursuit keeps to [`TIGHT_LOOKAHEAD`], once the safety check
    /// refused the drive toward the usual pursuit point there, and how far along it (m) it
    /// keeps to it: [`TIGHT_HOLD`] past where it began.
    pub(super) tight_segment: Option<(usize, f64)>,
}

impl ActivePath {
    /// The path to follow from a plan made on the occupancy `planned_on`: a vertex is sharp
    /// when the heading turns there by more than `turn_limit` (rad) or the drive changes
    /// between forward and backward.
    pub(super) fn new(path: PlannedPath, turn_limit: f64, planned_on: Vec<bool>) -> Self {
        let n = path.points.len();
        // Per segment: whether it is driven backward (a box path's heading points
        // against the segment), and the heading the robot faces on it.
        let facing: Vec<f64> = (0..n.saturating_sub(1))
            .map(|i| {
                let travel = bearing(path.points[i], path.points[i + 1]);
                path.headings.get(i).copied().unwrap_or(travel)
            })
            .collect();
        let reverse: Vec<bool> = (0..n.saturating_sub(1))
            .map(|i| {
                let travel = bearing(path.points[i], path.points[i + 1]);
                wrap_angle(travel - facing[i]).abs() > std::f64::consts::FRAC_PI_2
            })
            .collect();
        let sharp = (0..n)
            .map(|i| {
                i > 0
                    && i + 1 < n
                    && (wrap_angle(facing[i] - facing[i - 1]).abs() > turn_limit
                        || reverse[i] != reverse[i - 1])
            })
            .collect();
        ActivePath {
            points: path.points,
            sharp,
            reverse,
            segment: 0,
            planned_on,
            tight_segment: None,
        }
    }
}

impl Navigator {
    /// Remaining length to the target along the path (or straight when direct).
    pub(super) fn remaining(&self, here: [f64; 2], target: [f64; 2]) -> f64 {
        match &self.path {
            Some(p) if !self.direct => {
                let k = p.segment;
                distance(here, p.points[k + 1])
                    + p.points[k + 1..]
                        .windows(2)
                        .map(|w| distance(w[0], w[1]))
                        .sum::<f64>()
            }
            _ => distance(here, target),
        }
    }

    /// Pure pursuit on the active path (see the module docs).
    pub(super) fn follow(
        &mut self,
        time: f64,
        base: &ReferenceSample,
        o: &PlantOutputs,
    ) -> Command {
        let here = [o.x, o.y];
        let path = self.path.as_mut().expect("following a path");
        let last = path.points.len() - 1;
        // Advance the segment: past a smooth vertex once the projection passes it, past a
        // sharp one once the robot is at it.
        while path.segment + 1 < last {
            let (a, b) = (path.points[path.segment], path.points[path.segment + 1]);
            let len = distance(a, b);
            let along = if len > 0.0 {
                ((here[0] - a[0]) * (b[0] - a[0]) + (here[1] - a[1]) * (b[1] - a[1])) / len
            } else {
                0.0
            };
            let reached = if path.sharp[path.segment + 1] {
                distance(here, b) < VERTEX_REACHED || along >= len
            } else {
                along >= len
            };
            if !reached {
                break;
            }
            path.segment += 1;
        }
        let k = path.segment;
        let (a, b) = (path.points[k], path.points[k + 1]);
        // The pursuit point: `lookahead` ahead of the projection, stopping at a sharp vertex.
        let len = distance(a, b);
        let along = if len > 0.0 {
            (((here[0] - a[0]) * (b[0] - a[0]) + (here[1] - a[1]) * (b[1] - a[1])) / len)
                .clamp(0.0, len)
        } else {
            0.0
        };
        let tight = path
            .tight_segment
            .is_some_and(|(segment, until)| segment == k && along <= until);
        let lookahead = if tight {
            TIGHT_LOOKAHEAD.min(self.spec.lookahead)
        } else {
            self.spec.lookahead
        };
        let mut budget = lookahead;
        let mut seg = k;
        let mut from_along = along;
        let mut covered = 0.0;
        let mut to_sharp = f64::INFINITY;
        let pursuit = loop {
            let (p, q) = (path.points[seg], path.points[seg + 1]);
            let l = distance(p, q);
            let left = (l - from_along).max(0.0);
            let sharp_end = seg + 1 < last && path.sharp[seg + 1];
            if sharp_end {
                to_sharp = covered + left;
            }
            if budget <= left || seg + 1 == last || sharp_end {
                let u = if l > 0.0 {
                    ((from_along + budget.min(left)) / l).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                break [p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])];
            }
            budget -= left;
            covered += left;
            seg += 1;
            from_along = 0.0;
        };
        let backward = path.reverse[k];
        let segment_heading = bearing(a, b);
        let travel_bearing = if distance(here, pursuit) > 0.5 * VERTEX_REACHED {
            bearing(here, pursuit)
        } else {
            segment_heading
        };
        // Backward, the robot faces away from the pursuit point.
        let goal_bearing = if backward {
            travel_bearing + std::f64::consts::PI
        } else {
            travel_bearing
        };
        let turn = wrap_angle(goal_bearing - o.theta);
        if self.needs_turn_in_place(turn) {
            return self.turn_in_place(time, base, o, turn);
        }
        self.turn_refused_since = None;
        let mut v = base.v_d * turn.cos().max(0.0);
        if to_sharp.is_finite() {
            v = v.min((2.0 * APPROACH_DECELERATION * to_sharp).sqrt() + 0.02);
        }
        if backward {
            v = -v.min(BACKOFF_SPEED);
        } else if tight {
            v = v.min(lookahead / LOOKAHEAD_TIME);
        }
        let command = Command {
            sample: ReferenceSample {
                v_d: v,
                theta_d: o.theta + turn,
                ..*base
            },
            steering: true,
        };
        let admitted = self.safe(command, o);
        // A drive forward the check refuses while the robot faces its pursuit point would
        // stand for good (the set point is the heading it already has): pursue along the
        // path's own line on this segment from now on.
        if !tight
            && v > 0.0
            && admitted.sample.v_d == 0.0
            && let Some(path) = self.path.as_mut()
        {
            path.tight_segment = Some((k, along + TIGHT_HOLD));
        }
        admitted
    }
}
