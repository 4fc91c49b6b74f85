//! µs per step: the full world (arena + obstacles + no-slip drive + 9 range rays + clearance
//! and events), the same without rays, and a bare rapier2d step of the same colliders and
//! chassis body for comparison. dt = 1 ms, the robot circling between the obstacles.
mod common;
use common::{bench_bare, bench_world, with_rays};
use criterion::{Criterion, criterion_group, criterion_main};
use rapier_world::WorldDescription;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    // The benchmark world: the robot circles between its obstacles.
    for rays in [9, 0] {
        let desc = with_rays(rays, WorldDescription::benchmark());
        bench_world(&mut group, format!("world_{rays}_rays"), &desc, 0.5);
    }
    let desc = with_rays(0, WorldDescription::benchmark());
    bench_bare(&mut group, "bare_rapier".into(), &desc);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
