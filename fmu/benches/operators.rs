//! Per-sample cost (evaluate + commit) of a full FOPID controller (paper eq. 22): P, I (λ = 1.135,
//! split into two integrators and an order-0.865 fractional stage) and D (μ = 0.7) paths, for
//! short-memory Grünwald–Letnikov with L = 100, 1000, 10000 and (refined) Oustaloup N = 5.
//!
//! Run: `cargo bench -p fopid-fmu --bench operators -- --warm-up-time 1 --measurement-time 3`.
//! Each controller is first run for 2L samples so the history windows are full (steady state).

use criterion::{Criterion, criterion_group, criterion_main};
use fopid_fmu::core::{Controller, Method, Parameters};
use std::hint::black_box;

fn controller(method: Method, memory_length: u32) -> Controller {
    let p = Parameters {
        kp: 1.0,
        ki: 0.5,
        kd: 0.1,
        lambda: 1.135,
        mu: 0.7,
        method,
        memory_length,
        ..Default::default()
    };
    let mut c = Controller::new(p).expect("valid benchmark parameters");
    for k in 0..2 * memory_length.max(1000) as usize {
        c.commit((1e-3 * k as f64).sin(), 0.0);
    }
    c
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
                let sp = black_box(((k % 1000) as f64) * 1e-3);
                let out = ctl.evaluate(sp, 0.1);
                ctl.commit(sp, 0.1);
                black_box(out.u)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, per_sample);
criterion_main!(benches);
