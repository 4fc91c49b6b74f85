//! docs/benchmarks.md rows 6 and 7: µs per world step against the number of fixed obstacles
//! (1, 100, 1000, 10 000), for the full world (no-slip drive, 9 range rays, clearance and
//! events), the world without rays, and a bare rapier2d pipeline stepping the same colliders
//! and the same chassis body (no drive model, no queries): the world's overhead over rapier.
//!
//! The obstacles are circles of radius 0.05 m on a square grid of pitch 0.25 m starting 3 m to
//! the right of the origin (within the rays' 4 m range), open plane, dt = 1 ms; the robot
//! circles about (0, 1.8) with radius 1.8 m, clear of the grid.
//!
//! Run: `cargo bench -p rapier-world --bench obstacles -- --warm-up-time 1 --measurement-time 3`.
use criterion::{Criterion, criterion_group, criterion_main};
use rapier_world::{Obstacle, SensorParams, World, WorldDescription};
use rapier2d_f64::prelude::*;
use std::hint::black_box;

const DT: f64 = 1e-3;
/// Wheel inputs u_r, u_l (eq. 16–17): v∞ = 0.61 m/s on a circle of radius l u_v / u_φ = 1.8 m.
const U_R: f64 = 1.2;
const U_L: f64 = 0.8;
/// Obstacle counts of the scaling plot.
const COUNTS: [usize; 4] = [1, 100, 1000, 10_000];

fn obstacles(n: usize) -> Vec<Obstacle> {
    let side = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| Obstacle::Circle {
            name: None,
            center: [
                3.0 + 0.25 * (i % side) as f64,
                -0.125 * side as f64 + 0.25 * (i / side) as f64,
            ],
            radius: 0.05,
        })
        .collect()
}

fn description(n: usize, rays: usize) -> WorldDescription {
    WorldDescription {
        arena: None,
        obstacles: obstacles(n),
        sensors: SensorParams {
            count: rays,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    }
}

/// The same fixed colliders and chassis body in a bare rapier2d pipeline; the chassis is kept
/// on its circle by the centripetal force alone.
struct Bare {
    physics: PhysicsWorld,
    body: RigidBodyHandle,
}

impl Bare {
    fn new(n: usize) -> Self {
        let desc = description(n, 0);
        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = DT;
        for o in &desc.obstacles {
            if let Obstacle::Circle { center, radius, .. } = o {
                physics.colliders.insert(
                    ColliderBuilder::ball(*radius).translation(Vector::new(center[0], center[1])),
                );
            }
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
    let mut group = c.benchmark_group("obstacles");
    for n in COUNTS {
        for rays in [9, 0] {
            let mut world = World::new(&description(n, rays)).expect("valid benchmark world");
            group.bench_function(format!("world_{rays}_rays/{n}"), |b| {
                b.iter(|| {
                    world.step(black_box(U_R), black_box(U_L), DT).unwrap();
                    black_box(world.pose())
                })
            });
            assert!(
                world.min_clearance() > 0.3,
                "the benchmark robot came close to an obstacle: {}",
                world.min_clearance()
            );
        }
        let mut bare = Bare::new(n);
        group.bench_function(format!("bare_rapier/{n}"), |b| {
            b.iter(|| {
                bare.step();
                black_box(bare.physics.bodies[bare.body].translation())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
