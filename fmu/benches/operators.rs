//! Per-sample cost (evaluate + commit) of a full FOPID controller (paper eq. 22): P, I (λ = 1.135,
//! split into two integrators and an order-0.865 fractional stage) and D (μ = 0.7) paths, for
//! short-memory Grünwald–Letnikov with L = 100, 1000, 10000 and (refined) Oustaloup N = 5.
//!
//! Run: `cargo bench -p fopid-fmu --bench operators -- --warm-up-time 1 --measurement-time 3`.
//! Each controller is first run for 2L samples so the history windows are full (steady state).

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use fopid_fmu::core::{Controller, Method, Parameters};
use std::hint::black_box;

fn controller(method: Method, memory_length: u32) -> Controller {
    let p = Parameters {
        memory_length,
        ..common::parameters(method)
    };
    common::prepared(p, 2 * u64::from(memory_length.max(1000)))
}

fn per_sample(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_sample");
    let cases = [
        ("GL_L100", Method::GrunwaldLetnikov, 100),
        ("GL_L1000", Method::GrunwaldLetnikov, 1000),
        ("GL_L10000", Method::GrunwaldLetnikov, 10_000),
        ("Oustaloup_N5", Method::Oustaloup, 0),
        ("RefinedOustaloup_N5", Method::RefinedOustaloup, 0),
    ];
    for (name, method, memory) in cases {
        let mut ctl = controller(method, memory);
        let mut k = 0u64;
        group.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                black_box(common::step(&mut ctl, k))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, per_sample);
criterion_main!(benches);
