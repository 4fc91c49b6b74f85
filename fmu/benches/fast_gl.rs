//! Per-sample cost (evaluate + commit) of a full FOPID controller (paper eq. 22) with the fast
//! full-memory GL method (`method` = 4) for `fast_tolerance` 1e-4, 1e-6 and 1e-9, beside
//! full-memory GL (`method` = 1, `memory_length` = 0) and Oustaloup N = 5, each measured at
//! sample index k ≈ 1 000 and k ≈ 60 000 (1 s and 60 s at Ts = 1 ms).
//!
//! The controller is the one of `benches/operators.rs`: P, I with λ = 1.135 and D with μ = 0.7,
//! both fractional paths active; `fast_horizon` = 0 (no experiment: 3600 s).
//!
//! Run: `cargo bench -p fopid-fmu --bench fast_gl -- --warm-up-time 1 --measurement-time 3`.
//! The K of each kernel is printed at start. To keep k where it is named, every timed batch
//! starts again from a copy of the controller prepared at that k (the copy is not timed), and
//! runs at most [`CHUNK`] samples.

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use fopid_fmu::core::{Controller, Method, Parameters};

/// Samples per timed batch: k stays within [k0, k0 + CHUNK).
const CHUNK: u64 = 500;

fn params(method: Method, fast_tolerance: f64) -> Parameters {
    Parameters {
        memory_length: 0,
        fast_tolerance,
        ..common::parameters(method)
    }
}

fn per_sample(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_sample_vs_k");
    let mut cases = Vec::new();
    for tol in [1e-4, 1e-6, 1e-9] {
        cases.push((
            format!("fast_tol{tol:e}"),
            params(Method::FastGrunwaldLetnikov, tol),
        ));
    }
    cases.push((
        "GL_full".to_string(),
        params(Method::GrunwaldLetnikov, 1e-6),
    ));
    cases.push(("Oustaloup_N5".to_string(), params(Method::Oustaloup, 1e-6)));
    for (name, p) in &cases {
        let ctl = Controller::new(p.clone()).expect("valid benchmark parameters");
        if let (Some(ki), Some(kd)) = ctl.fast_kernels() {
            eprintln!(
                "{name}: W = {}, K = {} (I, order {:.3}) + {} (D, order {:.3}), verified errors {:.1e} / {:.1e}",
                ki.window(),
                ki.terms(),
                ki.order(),
                kd.terms(),
                kd.order(),
                ki.verified_error(),
                kd.verified_error()
            );
        }
        for k0 in [1_000u64, 60_000] {
            let start = common::prepared(p.clone(), k0);
            group.bench_function(format!("{name}/k{k0}"), |b| {
                b.iter_custom(|iters| common::timed_batches(iters, CHUNK, &start))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, per_sample);
criterion_main!(benches);
