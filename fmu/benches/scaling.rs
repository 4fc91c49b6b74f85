//! docs/benchmarks.md rows 3 and 7: per-sample cost (evaluate + commit) of a full FOPID
//! controller (paper eq. 22; P, I with λ = 1.135 split into two integrators and an order-0.865
//! fractional stage, D with μ = 0.7) against the Grünwald–Letnikov memory length
//! L = 100 … 100 000 (short memory, O(L) per sample), beside Oustaloup N = 5, refined Oustaloup
//! and the fast full-memory GL (method 4, tolerance 1e-6) at sample k ≈ 60 000.
//!
//! Run: `cargo bench -p fopid-fmu --bench scaling -- --warm-up-time 1 --measurement-time 3`
//! (benches/run.sh reads the medians from target/criterion/scaling/*/new/estimates.json).
//! Each short-memory controller is first run for L + 1000 samples so its window is full
//! (steady state: the cost no longer depends on k); the fast method is prepared at k = 60 000
//! and every timed batch restarts from a copy of it, so k stays within [60 000, 60 500).

mod common;

use common::{prepared, step};
use criterion::{Criterion, criterion_group, criterion_main};
use fopid_fmu::core::{Controller, Method, Parameters};
use std::hint::black_box;

/// GL memory lengths of the scaling plot.
const LENGTHS: [u32; 7] = [100, 300, 1000, 3000, 10_000, 30_000, 100_000];
/// Samples per timed batch of the fast method.
const CHUNK: u64 = 500;

fn params(method: Method, memory_length: u32) -> Parameters {
    Parameters {
        memory_length,
        ..common::parameters(method)
    }
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling");
    let mut steady: Vec<(String, Controller)> = LENGTHS
        .iter()
        .map(|&l| {
            (
                format!("GL_L{l}"),
                prepared(params(Method::GrunwaldLetnikov, l), u64::from(l) + 1000),
            )
        })
        .collect();
    steady.push((
        "Oustaloup_N5".into(),
        prepared(params(Method::Oustaloup, 0), 2000),
    ));
    steady.push((
        "RefinedOustaloup_N5".into(),
        prepared(params(Method::RefinedOustaloup, 0), 2000),
    ));
    for (name, mut ctl) in steady {
        let mut k = 0u64;
        group.bench_function(&name, |b| {
            b.iter(|| {
                k += 1;
                black_box(step(&mut ctl, k))
            })
        });
    }
    let fast = prepared(params(Method::FastGrunwaldLetnikov, 0), 60_000);
    group.bench_function("FastGL_k60000", |b| {
        b.iter_custom(|iters| common::timed_batches(iters, CHUNK, &fast))
    });
    group.finish();
}

criterion_group!(benches, scaling);
criterion_main!(benches);
