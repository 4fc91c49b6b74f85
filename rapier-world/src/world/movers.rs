//! Moving obstacles in the world: each is a kinematic position-based rigid body whose next
//! position is set before every physics step from its motion model ([`crate::motion`]); the
//! bouncing kinds (constant velocity, random walk) are reflected off the arena walls and the
//! other obstacles at the exact time of contact, found by parry's shape casts.
//!
//! # A step of the movers
//! Over a world step of dt every mover moves on a straight line: a bouncing mover at its
//! velocity (a random walk draws the step's velocity first), a waypoint mover from its pose now
//! to its pose on the loop at t + dt (rapier moves the kinematic body the same way). The
//! earliest contact of a bouncing mover within the step (a shape cast against the fixed
//! colliders its swept box reaches, through the broad phase, and against every other mover
//! along its own line) is a bounce at that time: a bouncing party whose velocity points into
//! the other (v·n > 0, n the contact normal out of it) is mirrored about n,
//! v' = v − 2 (v·n) n; then the next contact is searched from there. Two bouncing movers
//! always separate (the relative normal velocity changes sign). A pair bounces at most once
//! a step, and at most [`MAX_BOUNCES_PER_STEP`] bounces happen in one step.
//!
//! A mover pushes the robot (a kinematic body has infinite mass) and does not bounce off it; a
//! faster waypoint mover catching up with a bouncing one from behind passes through it
//! (kinematic bodies do not push each other).
use rapier2d_f64::parry;
use rapier2d_f64::parry::query::ShapeCastOptions;
use rapier2d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use super::World;
use crate::Motion;
use crate::motion::{RandomWalk, WaypointLoop, reflect};

/// At most this many bounces (all movers together) in one world step; a mover trapped in a
/// gap narrower than itself moves on without more bounces for the rest of the step.
pub const MAX_BOUNCES_PER_STEP: usize = 16;

/// A moving obstacle's state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct Mover {
    /// Its index in [`World`]'s targets.
    pub(super) target: usize,
    /// Its index in the description's obstacles.
    obstacle: usize,
    body: RigidBodyHandle,
    /// Centre now, m.
    position: Vector,
    /// Velocity now, m/s (see [`World::moving_obstacles`]).
    velocity: Vector,
    kind: MoverKind,
    /// Within a step: the centre at step time t is `origin + step_velocity · (leg + t)`.
    #[serde(skip)]
    step: Leg,
}

/// A straight leg of motion: the centre is `origin + velocity · (time + t)` at step time t.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Leg {
    origin: Vector,
    velocity: Vector,
    time: f64,
}

impl Leg {
    fn at(&self, t: f64) -> Vector {
        self.origin + self.velocity * (self.time + t)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
enum MoverKind {
    /// Constant velocity (`walk` none) or random walk: the current leg since the last bounce
    /// (constant velocity) or the last step (random walk).
    Bouncing {
        leg: Leg,
        walk: Option<Box<RandomWalk>>,
    },
    /// A waypoint loop, `elapsed` seconds of motion after its start.
    Path { path: WaypointLoop, elapsed: f64 },
}

/// What a bouncing mover touched.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Other {
    /// A fixed target (wall or obstacle), by target index.
    Fixed(usize),
    /// Another mover, by mover index.
    Mover(usize),
}

/// The first contact in a step: step time, the bouncing mover, what it touched, the contact
/// normal out of the mover (world frame).
struct Hit {
    time: f64,
    mover: usize,
    other: Other,
    normal: Vector,
}

/// A bouncing mover's shape cast from step time `now`: its collider at `pose` moving at
/// `velocity`.
struct Caster<'a> {
    now: f64,
    options: ShapeCastOptions,
    mover: usize,
    collider: &'a Collider,
    pose: Pose,
    velocity: Vector,
}

impl Caster<'_> {
    /// The contact with `other` (its `shape` at `pose` moving at `velocity`), at step time,
    /// with the normal out of the mover in the world frame.
    fn hit(&self, other: Other, pose: &Pose, velocity: Vector, shape: &dyn Shape) -> Option<Hit> {
        let (p, v, s) = (&self.pose, self.velocity, self.collider.shape());
        let h = parry::query::cast_shapes(p, v, s, pose, velocity, shape, self.options).ok()??;
        Some(Hit {
            time: self.now + h.time_of_impact,
            mover: self.mover,
            other,
            normal: self.pose.rotation * h.normal1,
        })
    }
}

fn vec2(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

fn arr(v: Vector) -> [f64; 2] {
    [v.x, v.y]
}

impl Mover {
    /// The mover of `obstacles[obstacle]` (target `target`, kinematic body `body`) starting at
    /// its collider's centre `start`.
    pub(super) fn new(
        obstacle: usize,
        target: usize,
        body: RigidBodyHandle,
        start: Vector,
        motion: &Motion,
    ) -> Mover {
        let (kind, velocity) = match motion {
            Motion::ConstantVelocity { velocity } => {
                let v = vec2(*velocity);
                let leg = Leg {
                    origin: start,
                    velocity: v,
                    time: 0.0,
                };
                (MoverKind::Bouncing { leg, walk: None }, v)
            }
            Motion::RandomWalk {
                max_speed,
                seed,
                turn_std,
                speed_std,
            } => {
                let walk = RandomWalk::new(*max_speed, *seed, *turn_std, *speed_std);
                let v = vec2(walk.velocity());
                let leg = Leg {
                    origin: start,
                    velocity: v,
                    time: 0.0,
                };
                let walk = Some(Box::new(walk));
                (MoverKind::Bouncing { leg, walk }, v)
            }
            Motion::Waypoints { points, speed } => {
                let path = WaypointLoop::new(arr(start), points, *speed);
                let v = vec2(path.at(0.0).1);
                (MoverKind::Path { path, elapsed: 0.0 }, v)
            }
        };
        Mover {
            target,
            obstacle,
            body,
            position: start,
            velocity,
            kind,
            step: Leg::default(),
        }
    }

    /// Whether its body and target exist in `world` (a restored snapshot's check).
    pub(super) fn consistent(&self, world: &World) -> bool {
        world.physics.bodies.get(self.body).is_some()
            && world.targets.get(self.target).is_some_and(|t| t.moving)
    }

    fn bounces(&self) -> bool {
        matches!(self.kind, MoverKind::Bouncing { .. })
    }

    /// Start a step of `dt`: the leg it moves on.
    fn begin_step(&mut self, dt: f64) {
        self.step = match &mut self.kind {
            MoverKind::Bouncing { leg, walk: None } => *leg,
            MoverKind::Bouncing { leg, walk: Some(w) } => {
                *leg = Leg {
                    origin: self.position,
                    velocity: vec2(w.advance(dt)),
                    time: 0.0,
                };
                *leg
            }
            MoverKind::Path { path, elapsed } => {
                let end = vec2(path.at(*elapsed + dt).0);
                Leg {
                    origin: self.position,
                    velocity: (end - self.position) / dt,
                    time: 0.0,
                }
            }
        };
    }

    /// Bounce at step time `t` off a surface of normal `n` (out of this mover).
    fn bounce(&mut self, t: f64, n: Vector) {
        let at = self.step.at(t);
        let v = vec2(reflect(arr(self.step.velocity), arr(n)));
        self.step = Leg {
            origin: at,
            velocity: v,
            time: -t,
        };
        if let MoverKind::Bouncing { leg, walk } = &mut self.kind {
            *leg = self.step;
            if let Some(w) = walk {
                w.head_along(arr(v));
            }
        }
    }

    /// The velocity it moves on with from where it is (that of its leg, its loop's leg or its
    /// walk's last draw).
    fn moving_velocity(&self) -> Vector {
        match &self.kind {
            MoverKind::Bouncing { leg, .. } => leg.velocity,
            MoverKind::Path { path, elapsed } => vec2(path.at(*elapsed).1),
        }
    }

    /// End the step of `dt`: the new centre and velocity.
    fn end_step(&mut self, dt: f64) {
        match &mut self.kind {
            MoverKind::Bouncing { leg, .. } => {
                self.position = leg.at(dt);
                self.velocity = leg.velocity;
                leg.time += dt;
            }
            MoverKind::Path { path, elapsed } => {
                *elapsed += dt;
                let (p, v) = path.at(*elapsed);
                self.position = vec2(p);
                self.velocity = vec2(v);
            }
        }
    }
}

/// The pose of a collider's shape moved to centre `at`.
fn moved(collider: &Collider, at: Vector) -> Pose {
    Pose {
        translation: at,
        rotation: collider.position().rotation,
    }
}

/// The swept box of `collider` moving from `from` to `to` (its rotation kept).
fn swept_aabb(collider: &Collider, from: Vector, to: Vector) -> Aabb {
    let shape = collider.shape();
    shape
        .compute_aabb(&moved(collider, from))
        .merged(&shape.compute_aabb(&moved(collider, to)))
}

impl World {
    /// Before a physics step of `dt`: move every mover over the step (bounces included) and
    /// set its kinematic body's next position. Does nothing while motion is off (the movers
    /// stand where they are).
    pub(super) fn advance_movers(&mut self, dt: f64) {
        if !self.motion_enabled {
            for m in &mut self.movers {
                m.velocity = Vector::ZERO;
            }
            return;
        }
        for m in &mut self.movers {
            m.begin_step(dt);
        }
        let mut done: Vec<(usize, Other)> = Vec::new();
        let mut now = 0.0;
        for _ in 0..MAX_BOUNCES_PER_STEP {
            let Some(hit) = self.first_hit(now, dt, &done) else {
                break;
            };
            now = hit.time;
            let n = hit.normal;
            let a = self.movers[hit.mover].step.velocity.dot(n);
            if a > 0.0 {
                self.movers[hit.mover].bounce(hit.time, n);
            }
            if let Other::Mover(j) = hit.other
                && self.movers[j].bounces()
                && self.movers[j].step.velocity.dot(n) < 0.0
            {
                self.movers[j].bounce(hit.time, -n);
            }
            done.push((hit.mover, hit.other));
            if let Other::Mover(j) = hit.other {
                done.push((j, Other::Mover(hit.mover)));
            }
        }
        for m in &mut self.movers {
            m.end_step(dt);
            self.physics.bodies[m.body].set_next_kinematic_translation(m.position);
        }
    }

    /// The earliest contact in (`now`, `dt`] of the step of a bouncing mover, every mover
    /// moving on its leg from where it is at step time `now`, over the pairs not in `done`.
    fn first_hit(&self, now: f64, dt: f64, done: &[(usize, Other)]) -> Option<Hit> {
        let filter = QueryFilter::from(
            QueryFilterFlags::EXCLUDE_DYNAMIC | QueryFilterFlags::EXCLUDE_KINEMATIC,
        );
        let query = self.physics.query_pipeline_with_filter(filter);
        let options = ShapeCastOptions {
            max_time_of_impact: dt - now,
            target_distance: 0.0,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: true,
        };
        let collider = |m: &Mover| &self.physics.colliders[self.targets[m.target].collider];
        let mut best: Option<Hit> = None;
        let mut consider = |hit: Option<Hit>| {
            if let Some(hit) = hit
                && best.as_ref().is_none_or(|b| hit.time < b.time)
            {
                best = Some(hit);
            }
        };
        for (i, mi) in self.movers.iter().enumerate() {
            if !mi.bounces() {
                continue;
            }
            let ci = collider(mi);
            let (start, end) = (mi.step.at(now), mi.step.at(dt));
            let vi = mi.step.velocity;
            let box_i = swept_aabb(ci, start, end);
            let caster = Caster {
                now,
                options,
                mover: i,
                collider: ci,
                pose: moved(ci, start),
                velocity: vi,
            };
            if vi != Vector::ZERO {
                for (handle, co) in query.intersect_aabb_conservative(box_i) {
                    let Some(&k) = self.target_of.get(&handle) else {
                        continue;
                    };
                    if !done.contains(&(i, Other::Fixed(k))) {
                        let other = Other::Fixed(k);
                        consider(caster.hit(other, co.position(), Vector::ZERO, co.shape()));
                    }
                }
            }
            for (j, mj) in self.movers.iter().enumerate() {
                // A pair of bouncing movers is cast once, from the first of the two.
                let pair_cast_before = mj.bounces() && j < i;
                let vj = mj.step.velocity;
                if j == i || pair_cast_before || vi == vj || done.contains(&(i, Other::Mover(j))) {
                    continue;
                }
                let cj = collider(mj);
                let (start_j, end_j) = (mj.step.at(now), mj.step.at(dt));
                if box_i.intersects(&swept_aabb(cj, start_j, end_j)) {
                    let pose_j = moved(cj, start_j);
                    consider(caster.hit(Other::Mover(j), &pose_j, vj, cj.shape()));
                }
            }
        }
        best
    }

    /// The pose of `obstacles[index]` now: centre (a polygon's collider centre, its vertex
    /// mean) and rotation; `None` past the last obstacle. A moving obstacle's pose follows its
    /// motion; a fixed one's is where it was described.
    pub fn obstacle_pose(&self, index: usize) -> Option<crate::Pose> {
        let walls = self
            .targets
            .iter()
            .take_while(|t| matches!(t.obstacle, super::ObstacleRef::Wall(_)))
            .count();
        let target = self.targets.get(walls + index)?;
        let pose = self.physics.colliders[target.collider].position();
        let centre = self
            .movers
            .iter()
            .find(|m| m.obstacle == index)
            .map_or(pose.translation, |m| m.position);
        Some(crate::Pose {
            x: centre.x,
            y: centre.y,
            theta: pose.rotation.angle(),
        })
    }

    /// Every moving obstacle, in description order: its index in the description's obstacles,
    /// its pose now (as [`World::obstacle_pose`]) and its velocity now, m/s: the velocity it
    /// moves on with (constant velocity: after its last bounce; waypoints: along its current
    /// leg; random walk: that of the last step), 0 while motion is off
    /// ([`World::set_obstacle_motion`]).
    pub fn moving_obstacles(&self) -> impl Iterator<Item = (usize, crate::Pose, [f64; 2])> + '_ {
        self.movers.iter().map(|m| {
            let rotation = self.physics.colliders[self.targets[m.target].collider]
                .position()
                .rotation;
            let pose = crate::Pose {
                x: m.position.x,
                y: m.position.y,
                theta: rotation.angle(),
            };
            (m.obstacle, pose, arr(m.velocity))
        })
    }

    /// The number of moving obstacles.
    pub fn moving_obstacle_count(&self) -> usize {
        self.movers.len()
    }

    /// Switch the obstacles' motion on or off (on after [`World::new`]). Off, every moving
    /// obstacle stands where it is (velocity 0, no random draws, a waypoint loop's clock
    /// stopped); on again, it goes on from there.
    pub fn set_obstacle_motion(&mut self, enabled: bool) {
        self.motion_enabled = enabled;
        for m in &mut self.movers {
            m.velocity = if enabled {
                m.moving_velocity()
            } else {
                Vector::ZERO
            };
        }
    }

    /// Whether the obstacles move ([`World::set_obstacle_motion`]).
    pub fn obstacle_motion(&self) -> bool {
        self.motion_enabled
    }

    /// The number of passive collisions so far: collision-start events with a moving obstacle
    /// while the robot stood still ([`super::PASSIVE_SPEED`]).
    pub fn passive_collisions(&self) -> u64 {
        self.passive_collisions
    }
}
