//! docs/benchmarks.md rows 6 and 7: µs per world step against the number of fixed obstacles
//! (1, 100, 1000, 10 000), for the full world (no-slip drive, 9 range rays scanning at the
//! default 20 Hz, clearance and events), the world without rays, and a bare rapier2d pipeline
//! stepping the same colliders and the same chassis body (no drive model, no queries): the
//! world's overhead over rapier.
//!
//! The obstacles are circles of radius 0.05 m on a square grid of pitch 0.25 m starting 3 m to
//! the right of the origin (within the rays' 4 m range), open plane, dt = 1 ms; the robot
//! circles about (0, 1.8) with radius 1.8 m, clear of the grid.
//!
//! Run: `cargo bench -p rapier-world --bench obstacles -- --warm-up-time 1 --measurement-time 3`.
mod common;
use common::{bench_bare, bench_world, with_rays};
use criterion::{Criterion, criterion_group, criterion_main};
use rapier_world::{Obstacle, WorldDescription};

/// Obstacle counts of the scaling plot.
const COUNTS: [usize; 4] = [1, 100, 1000, 10_000];

fn obstacles(n: usize) -> Vec<Obstacle> {
    let side = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let (column, row) = ((i % side) as f64, (i / side) as f64);
            Obstacle::circle(
                [3.0 + 0.25 * column, -0.125 * side as f64 + 0.25 * row],
                0.05,
            )
        })
        .collect()
}

/// The open plane with `n` obstacles and `rays` range rays.
fn description(n: usize, rays: usize) -> WorldDescription {
    let open = WorldDescription {
        arena: None,
        obstacles: obstacles(n),
        ..WorldDescription::default()
    };
    with_rays(rays, open)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("obstacles");
    for n in COUNTS {
        for rays in [9, 0] {
            let id = format!("world_{rays}_rays/{n}");
            bench_world(&mut group, id, &description(n, rays), 0.3);
        }
        bench_bare(&mut group, format!("bare_rapier/{n}"), &description(n, 0));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
