//! Going back the way it came: when the map leaves no plan from where the robot stands, a
//! plan from a pose it has already driven through is as good a way out, since the trail
//! between there and here was free when it drove it.
//!
//! The navigator keeps a trail of the robot's poses, one every [`TRAIL_SPACING`] of travel.
//! Before it reports a goal unreachable, it plans from trail poses, newest first (every
//! [`RETRACE_STRIDE`]-th, at most [`RETRACE_TRIES`], and always the first pose, the start).
//! The first that has a path gives the new one: back along the trail to that pose (a box robot
//! reverses along it, facing as it drove; a disc drives it forward), then the plan. Only when
//! no pose the robot has been at has a path does "the map so far leaves no path" stand: the
//! map then closes off every place the robot has reached, not just its current corner.
use super::{Navigator, distance};
use crate::planner::PlannedPath;
use crate::signals::PlantOutputs;
use rapier_world::{Chassis, Pose};

/// Spacing of the trail's poses, m.
pub const TRAIL_SPACING: f64 = 0.1;
/// Trail poses between two tried plan starts.
pub const RETRACE_STRIDE: usize = 4;
/// Most trail poses tried as plan starts (besides the start).
pub const RETRACE_TRIES: usize = 24;

impl Navigator {
    /// Add the robot's pose to the trail when it has moved [`TRAIL_SPACING`] from the last.
    pub(super) fn extend_trail(&mut self, o: &PlantOutputs) {
        let far = self
            .trail
            .last()
            .is_none_or(|p| distance([p.x, p.y], [o.x, o.y]) >= TRAIL_SPACING);
        if far {
            self.trail.push(Pose {
                x: o.x,
                y: o.y,
                theta: o.theta,
            });
        }
    }

    /// A path back along the trail to a pose with a plan to `target`, then that plan (see
    /// the module docs); `None` when no tried pose has one.
    pub(super) fn retrace_plan(&self, o: &PlantOutputs, target: [f64; 2]) -> Option<PlannedPath> {
        let n = self.trail.len();
        let grid = self.map.occupancy().clone();
        let newest = (1..=RETRACE_TRIES)
            .map(|t| n.checked_sub(1 + t * RETRACE_STRIDE))
            .take_while(Option::is_some)
            .flatten();
        let candidates = newest.chain((n > 0).then_some(0));
        let mut tried = Vec::new();
        for k in candidates {
            if tried.contains(&k) {
                continue;
            }
            tried.push(k);
            let p = self.trail[k];
            let at = PlantOutputs {
                x: p.x,
                y: p.y,
                theta: p.theta,
                v: 0.0,
                omega: 0.0,
            };
            let Ok(plan) = self.plan_on(&grid, &at, target) else {
                continue;
            };
            let boxed = matches!(self.footprint, Chassis::Box { .. });
            let mut points = vec![[o.x, o.y]];
            let mut headings = vec![o.theta];
            for q in self.trail[k..].iter().rev() {
                points.push([q.x, q.y]);
                headings.push(q.theta);
            }
            // Segment i faces headings[i]: here → trail[n−1] the current heading, then each
            // trail pose's own, so the box reverses along the trail; then the plan's.
            headings.pop();
            headings.extend(plan.headings.iter().copied());
            points.extend(plan.points.iter().skip(1).copied());
            let length = points.windows(2).map(|w| distance(w[0], w[1])).sum();
            return Some(PlannedPath {
                length,
                cost: plan.cost,
                headings: if boxed { headings } else { Vec::new() },
                points,
            });
        }
        None
    }
}
