//! PSO overhead: a paper-size run (40 particles × 60 iterations, 10-D) on cheap objectives, so
//! the figure is the optimiser's own cost (moves, reductions, thread pool), plus the cost of one
//! checkpoint serialisation. Run: `cargo bench -p fopid-orchestrator --bench pso`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::{NoObserver, Pso, PsoConfig, checkpoint};

fn paper_size_runs(c: &mut Criterion) {
    let bench = Benchmark::new(Function::Rastrigin, 10);
    for threads in [1, 2] {
        let pso = Pso::new(
            PsoConfig {
                threads,
                seed: 1,
                ..PsoConfig::default()
            },
            bench.space().unwrap(),
        )
        .unwrap();
        c.bench_function(&format!("rastrigin 10-D 40x60, {threads} thread(s)"), |b| {
            b.iter(|| black_box(pso.run(&bench, &mut NoObserver).unwrap().best_cost))
        });
    }
}

fn checkpoint_json(c: &mut Criterion) {
    let bench = Benchmark::new(Function::Sphere, 10);
    let pso = Pso::new(PsoConfig::default(), bench.space().unwrap()).unwrap();
    let state = pso.run(&bench, &mut NoObserver).unwrap().state;
    c.bench_function("checkpoint to_json (40 particles, 60 records)", |b| {
        b.iter(|| black_box(checkpoint::to_json(pso.config(), pso.space(), &state).len()))
    });
}

criterion_group!(benches, paper_size_runs, checkpoint_json);
criterion_main!(benches);
