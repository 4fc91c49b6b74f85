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

use criterion::{Criterion, criterion_group, criterion_main};
use fopid_fmu::core::{Controller, Method, Parameters};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Samples per timed batch: k stays within [k0, k0 + CHUNK).
const CHUNK: u64 = 500;

fn params(method: Method, fast_tolerance: f64) -> Parameters {
    Parameters {
        kp: 1.0,
        ki: 0.5,
        kd: 0.1,
        lambda: 1.135,
        mu: 0.7,
        method,
        memory_length: 0,
        fast_tolerance,
        ..Default::default()
    }
}

/// A controller advanced to sample k0 with a sine error.
fn prepared(p: &Parameters, k0: u64) -> Controller {
    let mut c = Controller::new(p.clone()).expect("valid benchmark parameters");
    for k in 0..k0 {
        c.commit((1e-3 * k as f64).sin(), 0.0);
    }
    c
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
            let start = prepared(p, k0);
            group.bench_function(format!("{name}/k{k0}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    let mut left = iters;
                    while left > 0 {
                        let n = left.min(CHUNK);
                        let mut ctl = start.clone();
                        let t0 = Instant::now();
                        for i in 0..n {
                            let sp = black_box((i % 1000) as f64 * 1e-3);
                            let out = ctl.evaluate(sp, 0.1);
                            ctl.commit(sp, 0.1);
                            black_box(out.u);
                        }
                        total += t0.elapsed();
                        left -= n;
                    }
                    total
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, per_sample);
criterion_main!(benches);
