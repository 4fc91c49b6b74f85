//! Building a [`World`] from a [`WorldDescription`]: the arena walls, the obstacles' collider
//! shapes, the chassis body, and the checks of the start pose.
use std::collections::HashMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier2d_f64::parry;
use rapier2d_f64::prelude::*;

use super::clearance::NearTargets;
use super::movers::Mover;
use super::{ObstacleRef, Target, World};
use crate::drive::Traction;
use crate::{Arena, Chassis, Motion, Obstacle, WallSide, WorldDescription, WorldError};

fn vec2(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

pub(super) fn chassis_shape(chassis: &Chassis) -> SharedShape {
    match *chassis {
        Chassis::Disc { radius } => SharedShape::ball(radius),
        Chassis::Box {
            half_length,
            half_width,
        } => SharedShape::cuboid(half_length, half_width),
    }
}

/// The four walls: (side, centre, half-extents); inner faces on the rectangle, corners
/// overlapping.
fn arena_walls(a: &Arena) -> [(WallSide, Vector, Vector); 4] {
    let t = a.wall_thickness;
    let cx = 0.5 * (a.x_min + a.x_max);
    let cy = 0.5 * (a.y_min + a.y_max);
    let hx = 0.5 * (a.x_max - a.x_min) + t;
    let hy = 0.5 * (a.y_max - a.y_min) + t;
    [
        (
            WallSide::South,
            Vector::new(cx, a.y_min - 0.5 * t),
            Vector::new(hx, 0.5 * t),
        ),
        (
            WallSide::East,
            Vector::new(a.x_max + 0.5 * t, cy),
            Vector::new(0.5 * t, hy),
        ),
        (
            WallSide::North,
            Vector::new(cx, a.y_max + 0.5 * t),
            Vector::new(hx, 0.5 * t),
        ),
        (
            WallSide::West,
            Vector::new(a.x_min - 0.5 * t, cy),
            Vector::new(0.5 * t, hy),
        ),
    ]
}

/// The collider shape and pose of an obstacle (already validated).
fn obstacle_shape(o: &Obstacle, name: &str) -> Result<(SharedShape, Pose), WorldError> {
    Ok(match o {
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => (
            SharedShape::cuboid(half_extents[0], half_extents[1]),
            Pose::new(vec2(*center), *angle),
        ),
        Obstacle::Circle { center, radius, .. } => {
            (SharedShape::ball(*radius), Pose::new(vec2(*center), 0.0))
        }
        Obstacle::Polygon { vertices, .. } => {
            let ccw = crate::description::check_convex(vertices).map_err(|reason| {
                WorldError::Polygon {
                    obstacle: name.to_owned(),
                    reason,
                }
            })?;
            let n = ccw.len() as f64;
            let c = ccw.iter().fold(Vector::ZERO, |acc, v| acc + vec2(*v) / n);
            let local: Vec<Vector> = ccw.iter().map(|v| vec2(*v) - c).collect();
            let shape = SharedShape::convex_polyline_unmodified(local).ok_or_else(|| {
                WorldError::Polygon {
                    obstacle: name.to_owned(),
                    reason: "rejected by the collision library".into(),
                }
            })?;
            (shape, Pose::new(c, 0.0))
        }
    })
}

/// A target of the world: what it is, its name, its collider shape and (start) pose.
pub(super) type TargetShape = (ObstacleRef, String, SharedShape, Pose);

/// The world's targets in collider order: the arena's four walls, then the obstacles (the
/// moving ones at their start).
pub(super) fn targets(desc: &WorldDescription) -> Result<Vec<TargetShape>, WorldError> {
    let mut fixed = Vec::new();
    if let Some(a) = &desc.arena {
        for (side, c, h) in arena_walls(a) {
            fixed.push((
                ObstacleRef::Wall(side),
                side.name().to_owned(),
                SharedShape::cuboid(h.x, h.y),
                Pose::new(c, 0.0),
            ));
        }
    }
    for (i, o) in desc.obstacles.iter().enumerate() {
        let name = o.display_name(i);
        let (shape, pose) = obstacle_shape(o, &name)?;
        fixed.push((ObstacleRef::Obstacle(i), name, shape, pose));
    }
    Ok(fixed)
}

/// The name of the first fixed target that `shape` at `pose` overlaps (touching counts; a
/// query the collision library cannot answer counts as an overlap).
fn first_overlap<'a>(fixed: &'a [TargetShape], shape: &dyn Shape, pose: &Pose) -> Option<&'a str> {
    fixed.iter().find_map(|(_, name, target, target_pose)| {
        parry::query::intersection_test(pose, shape, target_pose, target.as_ref())
            .map(|i| i.intersecting)
            .unwrap_or(true)
            .then_some(name.as_str())
    })
}

/// Where a point lies in a world ([`WorldDescription::place_point`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PointPlacement {
    /// In the free space: inside the arena (if any) and in no obstacle.
    Free,
    /// Outside the arena's inner rectangle (or on its edge).
    OutsideArena,
    /// Inside (or on the boundary of) the named obstacle's own shape.
    InsideObstacle(String),
}

impl WorldDescription {
    /// Where the point `p` lies: outside the arena (the start pose's rule: strictly inside
    /// the inner rectangle is inside), inside a fixed obstacle's own shape (the start pose's
    /// overlap test, with a point instead of the chassis: not grown by the robot), or free.
    /// A moving obstacle's start place does not count: it moves away. Errors name a
    /// malformed polygon.
    pub fn place_point(&self, p: [f64; 2]) -> Result<PointPlacement, WorldError> {
        if self.arena.as_ref().is_some_and(|a| !a.contains(p)) {
            return Ok(PointPlacement::OutsideArena);
        }
        let mut fixed = targets(self)?;
        fixed.retain(|t| match t.0 {
            ObstacleRef::Obstacle(i) => self.obstacles[i].motion().is_none(),
            ObstacleRef::Wall(_) => true,
        });
        // A ball of radius 0 overlaps a shape exactly when the shape contains its centre.
        let point = parry::shape::Ball::new(0.0);
        Ok(
            match first_overlap(&fixed, &point, &Pose::new(vec2(p), 0.0)) {
                Some(name) => PointPlacement::InsideObstacle(name.to_owned()),
                None => PointPlacement::Free,
            },
        )
    }
}

impl World {
    /// Build the world: validate the description, create the fixed colliders (arena walls,
    /// obstacles), a kinematic body for each moving obstacle and the robot's chassis at its
    /// start pose, at rest.
    ///
    /// Errors name the bad field, the malformed polygon, the obstacle the start pose
    /// overlaps, or what a moving obstacle's motion cannot do
    /// ([`WorldDescription::check_moving_obstacles`]).
    pub fn new(desc: &WorldDescription) -> Result<World, WorldError> {
        desc.validate_numbers()?;
        desc.check_moving_obstacles()?;
        let robot = desc.robot;
        let start = desc.start;
        if let Some(a) = &desc.arena
            && !a.contains([start.x, start.y])
        {
            return Err(WorldError::StartOutsideArena {
                x: start.x,
                y: start.y,
            });
        }
        let chassis_shape = chassis_shape(&desc.chassis);
        let start_pose = Pose::new(Vector::new(start.x, start.y), start.theta);

        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = 1e-3;

        let fixed = targets(desc)?;
        if let Some(name) = first_overlap(&fixed, chassis_shape.as_ref(), &start_pose) {
            return Err(WorldError::StartOverlaps {
                obstacle: name.to_owned(),
            });
        }
        let mut targets = Vec::with_capacity(fixed.len());
        let mut target_of = HashMap::with_capacity(fixed.len());
        let mut movers = Vec::new();
        for (obstacle, name, shape, pose) in fixed {
            let motion = match obstacle {
                ObstacleRef::Obstacle(i) => desc.obstacles[i].motion(),
                ObstacleRef::Wall(_) => None,
            };
            let collider = ColliderBuilder::new(shape).friction(0.0).restitution(0.0);
            let handle = match (motion, obstacle) {
                (Some(motion), ObstacleRef::Obstacle(i)) => {
                    let body = RigidBodyBuilder::kinematic_position_based()
                        .pose(pose)
                        .can_sleep(false)
                        .build();
                    let body = physics.bodies.insert(body);
                    movers.push(Mover::new(i, targets.len(), body, pose.translation, motion));
                    physics
                        .colliders
                        .insert_with_parent(collider, body, &mut physics.bodies)
                }
                _ => physics.colliders.insert(collider.position(pose).build()),
            };
            target_of.insert(handle, targets.len());
            targets.push(Target {
                obstacle,
                name,
                collider: handle,
                touching: false,
                peak_force: 0.0,
                moving: motion.is_some(),
                passive_now: false,
            });
        }

        let body = RigidBodyBuilder::dynamic()
            .pose(start_pose)
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                robot.mass,
                robot.inertia_v,
            ))
            .can_sleep(false)
            .ccd_enabled(true)
            .build();
        let collider = ColliderBuilder::new(chassis_shape.clone())
            .density(0.0)
            .friction(0.0)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(CoefficientCombineRule::Min)
            .build();
        let (chassis, chassis_collider) = physics.insert(body, collider);
        // Build the broad phase so that scene queries work before the first step.
        physics.detect_collisions(&(), &());

        let sensors = desc.sensors;
        let mut world = World {
            physics,
            chassis,
            chassis_collider,
            chassis_description: desc.chassis,
            chassis_shape,
            robot,
            max_wheel_force: desc.max_wheel_force(),
            sensors,
            ray_angles: sensors.ray_angles(),
            targets,
            target_of,
            wheel_speeds: [0.0; 2],
            motor_currents: [0.0; 2],
            applied_inputs: [0.0; 2],
            traction: Traction::default(),
            theta: start.theta,
            time: 0.0,
            time_compensation: 0.0,
            steps: 0,
            exact_ranges: Vec::new(),
            ranges: Vec::new(),
            scans: 0,
            next_scan: 0,
            scan_pose: start,
            scan_time: 0.0,
            rng: ChaCha8Rng::seed_from_u64(sensors.seed),
            events: Vec::new(),
            contacts: Vec::new(),
            clearance: f64::INFINITY,
            min_clearance: f64::INFINITY,
            near: NearTargets::default(),
            touching: Vec::new(),
            scratch_forces: Vec::new(),
            scratch_visit: Vec::new(),
            movers,
            motion_enabled: true,
            passive_collisions: 0,
            start_speed: 0.0,
            passive_ended: None,
        };
        world.update_clearance_and_events(1.0);
        world.scan();
        Ok(world)
    }
}

impl WorldDescription {
    /// Whether an obstacle has a `motion` table.
    pub fn has_moving_obstacles(&self) -> bool {
        self.obstacles.iter().any(|o| o.motion().is_some())
    }

    /// The geometry a moving obstacle needs (its numbers checked first by
    /// [`WorldDescription::validate_numbers`]): it starts inside the arena and clear of the
    /// walls, the other obstacles and the robot's start pose, and a waypoint loop keeps its
    /// shape inside the arena at every point (so along the whole path: the arena is convex).
    /// The error ([`WorldError::Motion`]) names the obstacle and the key.
    pub fn check_moving_obstacles(&self) -> Result<(), WorldError> {
        if !self.has_moving_obstacles() {
            return Ok(());
        }
        let targets = targets(self)?;
        let chassis = chassis_shape(&self.chassis);
        let start = Pose::new(Vector::new(self.start.x, self.start.y), self.start.theta);
        for (i, o) in self.obstacles.iter().enumerate() {
            let Some(motion) = o.motion() else {
                continue;
            };
            let name = o.display_name(i);
            let error = |reason: String| WorldError::Motion {
                obstacle: name.clone(),
                reason,
            };
            let key = |k: &str| format!("obstacles[{i}] ({name}).{k}");
            let Some((_, _, shape, pose)) =
                targets.iter().find(|t| t.0 == ObstacleRef::Obstacle(i))
            else {
                continue;
            };
            let touches = |other_shape: &dyn Shape, other: &Pose| {
                parry::query::intersection_test(pose, shape.as_ref(), other, other_shape)
                    .map(|x| x.intersecting)
                    .unwrap_or(true)
            };
            if touches(chassis.as_ref(), &start) {
                return Err(error(format!(
                    "it overlaps the robot's start pose ({}, {}, {}) where it starts",
                    self.start.x, self.start.y, self.start.theta
                )));
            }
            for (other, other_name, other_shape, other_pose) in &targets {
                if *other != ObstacleRef::Obstacle(i) && touches(other_shape.as_ref(), other_pose) {
                    return Err(error(format!(
                        "it overlaps {other_name} where it starts (a moving obstacle must start \
                         clear of the walls and the other obstacles)"
                    )));
                }
            }
            let Some(arena) = &self.arena else {
                continue;
            };
            let centre_key = match o {
                Obstacle::Polygon { .. } => "vertices (their mean)",
                _ => "center",
            };
            let centre = [pose.translation.x, pose.translation.y];
            let mut places = vec![(centre_key.to_owned(), centre)];
            if let Motion::Waypoints { points, .. } = motion {
                for (j, p) in points.iter().enumerate() {
                    places.push((format!("motion.points[{j}]"), *p));
                }
            }
            for (k, p) in places {
                let b = shape.compute_aabb(&Pose {
                    translation: vec2(p),
                    rotation: pose.rotation,
                });
                let inside = b.mins.x >= arena.x_min
                    && b.mins.y >= arena.y_min
                    && b.maxs.x <= arena.x_max
                    && b.maxs.y <= arena.y_max;
                if !inside {
                    return Err(error(format!(
                        "{} = {p:?} puts it outside the arena (its shape spans x {} to {}, y {} \
                         to {}; the arena's inside is x {} to {}, y {} to {})",
                        key(&k),
                        b.mins.x,
                        b.maxs.x,
                        b.mins.y,
                        b.maxs.y,
                        arena.x_min,
                        arena.x_max,
                        arena.y_min,
                        arena.y_max
                    )));
                }
            }
        }
        Ok(())
    }
}
