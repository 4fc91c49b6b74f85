//! Contact bookkeeping after a step: the contact forces on the chassis, the collision events
//! and the clearance, computed over a near-target set ([`NearTargets`]) gathered from the
//! broad phase. The near set is of the fixed targets: its invariant needs targets that stay
//! where they are, so the moving obstacles (if any) are measured apart every step
//! ([`World::mover_clearance`]).
use rapier2d_f64::parry;
use rapier2d_f64::prelude::*;

use super::{Contact, ENCOUNTER_GAP, PASSIVE_SPEED, TOUCH_TOLERANCE, World, WorldEvent};

/// Margin of the near-target set, m: the targets within the current clearance plus this margin
/// of the chassis are gathered from the broad phase's BVH, and the set serves every step until
/// the robot has moved far enough that a target outside it could be the nearest (see
/// [`World::clearance`]). Larger margins gather less often and test more targets per step.
const NEAR_MARGIN: f64 = 0.25;

/// The targets that can be nearest to the chassis or touch it, so that a step computes the
/// clearance from a few exact distances instead of one per obstacle.
///
/// Invariant: every target outside `members` lies (its broad-phase AABB does) outside the
/// square of half-side `reach` about `centre`, hence farther than `reach` from `centre`, and
/// farther than `reach − |c − centre| − R` from a chassis centred at `c` with circumscribed
/// radius R. A step whose clearance over the members is below that bound (and whose bound
/// exceeds [`TOUCH_TOLERANCE`]) has the exact clearance; otherwise the set is gathered again.
#[derive(Debug, Clone, Default)]
pub(super) struct NearTargets {
    /// Whether `members` and `reach` hold (false before the first update and after a restore).
    valid: bool,
    /// Chassis centre when the set was gathered.
    centre: Vector,
    /// Half-side of the gathering square, m.
    reach: f64,
    /// (target index, the collider's AABB), ordered by index.
    members: Vec<(usize, Aabb)>,
    /// Position in `members` of the nearest target at the last update (tested first, so that
    /// the others are skipped by their AABB's lower bound).
    nearest: Option<usize>,
}

/// Distance from `p` to the box `b` (0 inside): a lower bound of the distance to any shape
/// inside it.
fn point_aabb_distance(p: Vector, b: &Aabb) -> f64 {
    let dx = (b.mins.x - p.x).max(p.x - b.maxs.x).max(0.0);
    let dy = (b.mins.y - p.y).max(p.y - b.maxs.y).max(0.0);
    dx.hypot(dy)
}

impl World {
    /// Contact forces, collision events and the clearance after a step of `dt`.
    ///
    /// The clearance is the exact minimum over every target of the chassis–target distance,
    /// computed over the [`NearTargets`] only (see its invariant), so a step costs a few
    /// distance queries whatever the number of obstacles. Events and contacts are those of
    /// the targets that touch now or touched before, in target order.
    pub(super) fn update_clearance_and_events(&mut self, dt: f64) {
        self.contacts.clear();
        let mut forces = std::mem::take(&mut self.scratch_forces);
        forces.clear();
        for pair in self
            .physics
            .narrow_phase
            .contact_pairs_with(self.chassis_collider)
        {
            let other = if pair.collider1 == self.chassis_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            if let Some(&i) = self.target_of.get(&other) {
                let force = pair.total_impulse().length() / dt;
                match forces.iter_mut().find(|(j, _)| *j == i) {
                    Some((_, f)) => *f += force,
                    None => forces.push((i, force)),
                }
            }
        }
        let chassis_pose = *self.physics.bodies[self.chassis].position();
        let centre = chassis_pose.translation;
        let mut visit = std::mem::take(&mut self.scratch_visit);
        visit.clear();
        let mut clearance = self.near_clearance(&chassis_pose, &mut visit);
        // The invariant's bound on the distance to every target outside the near set.
        let radius = self.chassis_description.bounding_radius();
        let b = self.near.reach - (centre - self.near.centre).length() - radius;
        if !self.near.valid || clearance > b || b <= TOUCH_TOLERANCE || b.is_nan() {
            self.gather_near(centre, clearance);
            visit.clear();
            clearance = self.near_clearance(&chassis_pose, &mut visit);
        }
        if !self.movers.is_empty() {
            // The near set holds the fixed targets only; the movers are measured every step.
            clearance = self.mover_clearance(&chassis_pose, clearance, &mut visit);
        }
        visit.extend(forces.iter().map(|&(i, _)| i));
        visit.extend_from_slice(&self.touching);
        visit.sort_unstable();
        visit.dedup();
        // A passive contact lasts, or ended within ENCOUNTER_GAP (never without movers).
        let in_encounter = !self.movers.is_empty()
            && (self.touching.iter().any(|&i| self.targets[i].passive_now)
                || self
                    .passive_ended
                    .is_some_and(|ended| self.time - ended <= ENCOUNTER_GAP));
        self.touching.clear();
        for &i in &visit {
            let force = forces
                .iter()
                .find(|(j, _)| *j == i)
                .map_or(0.0, |&(_, f)| f);
            if force > 0.0 {
                self.contacts.push(Contact {
                    obstacle: self.targets[i].obstacle,
                    force,
                });
            }
            // The same rule for every target; those not visited are farther than the touch
            // tolerance (the invariant), had no contact force and were not touching.
            let touching = force > 0.0 || self.distance_to(&chassis_pose, i) <= TOUCH_TOLERANCE;
            let target = &mut self.targets[i];
            if touching {
                target.peak_force = target.peak_force.max(force);
                self.touching.push(i);
            }
            if touching && !target.touching {
                // Passive: a mover touched the robot standing still, or the contact belongs
                // to a passive encounter (the mover's push, ENCOUNTER_GAP).
                let passive = (target.moving && self.start_speed < PASSIVE_SPEED) || in_encounter;
                target.passive_now = passive;
                self.passive_collisions += u64::from(passive);
                self.events.push(WorldEvent::CollisionStarted {
                    time: self.time,
                    obstacle: target.obstacle,
                    name: target.name.clone(),
                    force,
                    passive,
                });
            } else if !touching && target.touching {
                if target.passive_now {
                    self.passive_ended = Some(self.time);
                }
                self.events.push(WorldEvent::CollisionStopped {
                    time: self.time,
                    obstacle: target.obstacle,
                    name: target.name.clone(),
                    peak_force: target.peak_force,
                });
                target.peak_force = 0.0;
            }
            target.touching = touching;
        }
        self.scratch_forces = forces;
        self.scratch_visit = visit;
        self.clearance = clearance;
        self.min_clearance = self.min_clearance.min(clearance);
    }

    /// The clearance over the movers: the smallest of `clearance` (the fixed targets') and the
    /// exact distance to every mover; pushes onto `touch` the movers within
    /// [`TOUCH_TOLERANCE`]. A mover whose box (less the chassis radius) is farther than
    /// both the smallest distance so far and the touch tolerance is skipped.
    pub(super) fn mover_clearance(
        &self,
        chassis_pose: &Pose,
        mut clearance: f64,
        touch: &mut Vec<usize>,
    ) -> f64 {
        let centre = chassis_pose.translation;
        let radius = self.chassis_description.bounding_radius();
        for m in &self.movers {
            let collider = &self.physics.colliders[self.targets[m.target].collider];
            let lower = point_aabb_distance(centre, &collider.compute_aabb()) - radius;
            if lower > clearance && lower > TOUCH_TOLERANCE {
                continue;
            }
            let d = self.distance_to(chassis_pose, m.target);
            clearance = clearance.min(d);
            if d <= TOUCH_TOLERANCE {
                touch.push(m.target);
            }
        }
        clearance
    }

    /// The exact chassis–target distance of target `i` (0 when the query fails).
    pub(super) fn distance_to(&self, chassis_pose: &Pose, i: usize) -> f64 {
        let collider = &self.physics.colliders[self.targets[i].collider];
        parry::query::distance(
            chassis_pose,
            self.chassis_shape.as_ref(),
            collider.position(),
            collider.shape(),
        )
        .map(|d| d.distance)
        .unwrap_or(0.0)
    }

    /// The smallest distance from the chassis to a member of the near set (∞ when empty);
    /// pushes onto `touch` the members within [`TOUCH_TOLERANCE`]. A member whose AABB is
    /// farther (less the chassis radius) than both the smallest distance so far and the touch
    /// tolerance is skipped without a distance query: it can be neither.
    fn near_clearance(&mut self, chassis_pose: &Pose, touch: &mut Vec<usize>) -> f64 {
        let centre = chassis_pose.translation;
        let radius = self.chassis_description.bounding_radius();
        let near = &self.near;
        let mut clearance = f64::INFINITY;
        let mut nearest = None;
        let first = near.nearest.filter(|&k| k < near.members.len());
        let order = first
            .into_iter()
            .chain((0..near.members.len()).filter(|&k| Some(k) != first));
        for k in order {
            let (i, aabb) = &near.members[k];
            let lower = point_aabb_distance(centre, aabb) - radius;
            if lower > clearance && lower > TOUCH_TOLERANCE {
                continue;
            }
            let d = self.distance_to(chassis_pose, *i);
            if d < clearance {
                clearance = d;
                nearest = Some(k);
            }
            if d <= TOUCH_TOLERANCE {
                touch.push(*i);
            }
        }
        self.near.nearest = nearest;
        clearance
    }

    /// Gather the near set about `centre`: the targets within an upper bound of the
    /// clearance (`upper`, or the distance from the centre to the nearest target when
    /// `upper` is not finite) plus [`NEAR_MARGIN`] of the chassis, through the broad phase's
    /// BVH.
    fn gather_near(&mut self, centre: Vector, upper: f64) {
        let filter = if self.movers.is_empty() {
            QueryFilter::default()
        } else {
            // The movers are measured apart (see `mover_clearance`): the set is of the fixed.
            QueryFilter::exclude_kinematic()
        };
        let query = self
            .physics
            .query_pipeline_with_filter(filter.exclude_rigid_body(self.chassis));
        let upper = if upper.is_finite() {
            upper
        } else {
            // The chassis contains its centre: its distance to a shape is at most the
            // centre's.
            query
                .project_point(centre, f64::MAX, true)
                .map_or(f64::INFINITY, |(_, p)| {
                    if p.is_inside {
                        0.0
                    } else {
                        (centre - p.point).length()
                    }
                })
        };
        let reach =
            upper.max(TOUCH_TOLERANCE) + self.chassis_description.bounding_radius() + NEAR_MARGIN;
        let mut members = std::mem::take(&mut self.near.members);
        members.clear();
        if reach.is_finite() {
            let half = Vector::new(reach, reach);
            for (handle, collider) in
                query.intersect_aabb_conservative(Aabb::new(centre - half, centre + half))
            {
                if let Some(&i) = self.target_of.get(&handle) {
                    members.push((i, collider.compute_aabb()));
                }
            }
            members.sort_unstable_by_key(|m| m.0);
        }
        self.near = NearTargets {
            valid: true,
            centre,
            reach,
            members,
            nearest: None,
        };
    }
}
