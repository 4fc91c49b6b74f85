//! µs per step: the full world (arena + obstacles + no-slip drive + 9 range rays + clearance
//! and events), the same without rays, and a bare rapier2d step of the same colliders and
//! chassis body for comparison. dt = 1 ms, the robot circling between the obstacles. The rays
//! scan at the default 20 Hz (every 50th step); `world_9_rays_1000hz` scans every step
//! (rate = 1/dt), the cost of the sensors before they had a rate.
mod common;
use common::{bench_bare, bench_world, with_rays};
use criterion::{Criterion, criterion_group, criterion_main};
use rapier_world::{SensorParams, WorldDescription};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    // The benchmark world: the robot circles between its obstacles.
    for rays in [9, 0] {
        let desc = with_rays(rays, WorldDescription::benchmark());
        bench_world(&mut group, format!("world_{rays}_rays"), &desc, 0.5);
    }
    let every_step = with_rays(9, WorldDescription::benchmark());
    let every_step = WorldDescription {
        sensors: SensorParams {
            rate: 1000.0,
            ..every_step.sensors
        },
        ..every_step
    };
    bench_world(&mut group, "world_9_rays_1000hz".into(), &every_step, 0.5);
    let desc = with_rays(0, WorldDescription::benchmark());
    bench_bare(&mut group, "bare_rapier".into(), &desc);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
