//! What the world benchmarks share: the step, the wheel inputs that keep the robot circling
//! about (0, 1.8) with radius 1.8 m, the timed `World::step` and a bare rapier2d pipeline with
//! the same colliders and chassis body for comparison.
use criterion::BenchmarkGroup;
use criterion::measurement::WallTime;
use rapier_world::{Obstacle, SensorParams, World, WorldDescription};
use rapier2d_f64::prelude::*;
use std::hint::black_box;

pub const DT: f64 = 1e-3;
/// Wheel inputs u_r, u_l = u_v ± u_φ (eq. 16–17): v∞ = 0.61 m/s on a circle of radius
/// l u_v / u_φ = 1.8 m.
pub const U_R: f64 = 1.2;
pub const U_L: f64 = 0.8;

/// `desc` with `count` range rays.
pub fn with_rays(count: usize, desc: WorldDescription) -> WorldDescription {
    WorldDescription {
        sensors: SensorParams {
            count,
            ..SensorParams::default()
        },
        ..desc
    }
}

/// Times `World::step` on `desc` as `id`; afterwards the robot must have kept more than
/// `clearance` from every obstacle.
pub fn bench_world(
    group: &mut BenchmarkGroup<WallTime>,
    id: String,
    desc: &WorldDescription,
    clearance: f64,
) {
    let mut world = World::new(desc).expect("valid benchmark world");
    group.bench_function(id, |b| {
        b.iter(|| {
            world.step(black_box(U_R), black_box(U_L), DT).unwrap();
            black_box(world.pose())
        })
    });
    assert!(
        world.min_clearance() > clearance,
        "the benchmark robot came close to an obstacle: {}",
        world.min_clearance()
    );
}

/// Times a bare rapier2d step of `desc`'s colliders and chassis body as `id`.
pub fn bench_bare(group: &mut BenchmarkGroup<WallTime>, id: String, desc: &WorldDescription) {
    let mut bare = Bare::new(desc);
    group.bench_function(id, |b| {
        b.iter(|| {
            bare.step();
            black_box(bare.physics.bodies[bare.body].translation())
        })
    });
}

/// The same fixed colliders (arena walls, obstacles) and chassis body in a bare rapier2d
/// pipeline; the chassis is kept on its circle by the centripetal force alone (no drive
/// model, no queries).
struct Bare {
    physics: PhysicsWorld,
    body: RigidBodyHandle,
}

impl Bare {
    fn new(desc: &WorldDescription) -> Self {
        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = DT;
        if let Some(a) = desc.arena {
            let t = a.wall_thickness;
            let (cx, cy) = ((a.x_min + a.x_max) / 2.0, (a.y_min + a.y_max) / 2.0);
            let (hx, hy) = ((a.x_max - a.x_min) / 2.0 + t, (a.y_max - a.y_min) / 2.0 + t);
            for (c, h) in [
                ([cx, a.y_min - t / 2.0], [hx, t / 2.0]),
                ([cx, a.y_max + t / 2.0], [hx, t / 2.0]),
                ([a.x_min - t / 2.0, cy], [t / 2.0, hy]),
                ([a.x_max + t / 2.0, cy], [t / 2.0, hy]),
            ] {
                physics.colliders.insert(
                    ColliderBuilder::cuboid(h[0], h[1]).translation(Vector::new(c[0], c[1])),
                );
            }
        }
        for o in &desc.obstacles {
            let collider = match o {
                Obstacle::Box {
                    center,
                    half_extents,
                    angle,
                    ..
                } => ColliderBuilder::cuboid(half_extents[0], half_extents[1])
                    .translation(Vector::new(center[0], center[1]))
                    .rotation(*angle),
                Obstacle::Circle { center, radius, .. } => {
                    ColliderBuilder::ball(*radius).translation(Vector::new(center[0], center[1]))
                }
                Obstacle::Polygon { vertices, .. } => ColliderBuilder::convex_hull(
                    &vertices
                        .iter()
                        .map(|v| Vector::new(v[0], v[1]))
                        .collect::<Vec<_>>(),
                )
                .unwrap(),
            };
            physics.colliders.insert(collider);
        }
        let p = desc.robot;
        let v = p.k * p.r * (U_R + U_L) / (2.0 * p.c);
        let body = RigidBodyBuilder::dynamic()
            .additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass, p.inertia_v))
            .linvel(Vector::new(v, 0.0))
            .angvel(v / 1.8)
            .can_sleep(false)
            .ccd_enabled(true)
            .build();
        let (body, _) = physics.insert(body, ColliderBuilder::ball(0.42).density(0.0));
        Bare { physics, body }
    }

    fn step(&mut self) {
        let b = &mut self.physics.bodies[self.body];
        let (v, w) = (b.linvel(), b.angvel());
        let m = b.mass();
        b.reset_forces(false);
        b.add_force(Vector::new(-v.y, v.x) * (m * w), true);
        self.physics.step();
    }
}
