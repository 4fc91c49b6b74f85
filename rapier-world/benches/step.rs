//! µs per step: the full world (arena + obstacles + no-slip drive + 9 range rays + clearance
//! and events), the same without rays, and a bare rapier2d step of the same colliders and
//! chassis body for comparison. dt = 1 ms, the robot circling between the obstacles.
use criterion::{Criterion, criterion_group, criterion_main};
use rapier_world::{Obstacle, SensorParams, World, WorldDescription};
use rapier2d_f64::prelude::*;
use std::hint::black_box;

const DT: f64 = 1e-3;
/// u_v ± u_φ (eq. 16–17): v∞ = 0.61 m/s on a circle of radius l u_v / u_φ = 1.8 m about
/// (0, 1.8), clear of every obstacle below.
const U_R: f64 = 1.2;
const U_L: f64 = 0.8;

/// The benchmark world ([`WorldDescription::benchmark`]) with `rays` range rays.
fn description(rays: usize) -> WorldDescription {
    WorldDescription {
        sensors: SensorParams {
            count: rays,
            ..SensorParams::default()
        },
        ..WorldDescription::benchmark()
    }
}

/// The same fixed colliders and chassis body in a bare rapier2d pipeline; the chassis is
/// kept on its circle by the centripetal force alone (no drive model, no queries).
struct Bare {
    physics: PhysicsWorld,
    body: RigidBodyHandle,
}

impl Bare {
    fn new() -> Self {
        let desc = description(0);
        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = DT;
        let a = desc.arena.unwrap();
        let t = a.wall_thickness;
        for (c, h) in [
            (
                Vector::new(0.0, a.y_min - t / 2.0),
                Vector::new(8.0 + t, t / 2.0),
            ),
            (
                Vector::new(0.0, a.y_max + t / 2.0),
                Vector::new(8.0 + t, t / 2.0),
            ),
            (
                Vector::new(a.x_min - t / 2.0, 0.0),
                Vector::new(t / 2.0, 8.0 + t),
            ),
            (
                Vector::new(a.x_max + t / 2.0, 0.0),
                Vector::new(t / 2.0, 8.0 + t),
            ),
        ] {
            physics
                .colliders
                .insert(ColliderBuilder::cuboid(h.x, h.y).translation(c));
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

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for rays in [9, 0] {
        let mut world = World::new(&description(rays)).unwrap();
        group.bench_function(format!("world_{rays}_rays"), |b| {
            b.iter(|| {
                world.step(black_box(U_R), black_box(U_L), DT).unwrap();
                black_box(world.pose())
            })
        });
        assert!(
            world.min_clearance() > 0.5,
            "the benchmark robot came close to an obstacle: {}",
            world.min_clearance()
        );
    }
    let mut bare = Bare::new();
    group.bench_function("bare_rapier", |b| {
        b.iter(|| {
            bare.step();
            black_box(bare.physics.bodies[bare.body].translation())
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
