//! Shared pieces of the controller benches: the benchmarked FOPID controller (paper eq. 22; P,
//! I with λ = 1.135, D with μ = 0.7), its warm-up with a sine error, one timed sample and the
//! timed batches that restart from a prepared copy.
#![allow(dead_code)] // each bench binary uses a different part

use fopid_fmu::core::{Controller, Method, Parameters};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The benchmarked controller's parameters for `method` (all other fields at their defaults).
pub fn parameters(method: Method) -> Parameters {
    Parameters {
        kp: 1.0,
        ki: 0.5,
        kd: 0.1,
        lambda: 1.135,
        mu: 0.7,
        method,
        ..Default::default()
    }
}

/// A controller advanced by `samples` commits of a sine error.
pub fn prepared(p: Parameters, samples: u64) -> Controller {
    let mut c = Controller::new(p).expect("valid benchmark parameters");
    for k in 0..samples {
        c.commit((1e-3 * k as f64).sin(), 0.0);
    }
    c
}

/// One sample (evaluate + commit) at index `k` of a setpoint ramp; returns the output u.
pub fn step(ctl: &mut Controller, k: u64) -> f64 {
    let sp = black_box((k % 1000) as f64 * 1e-3);
    let out = ctl.evaluate(sp, 0.1);
    ctl.commit(sp, 0.1);
    out.u
}

/// The time of `iters` samples, run in batches of at most `chunk`, each from a fresh (untimed)
/// copy of `start` so the sample index stays within [k0, k0 + chunk).
pub fn timed_batches(iters: u64, chunk: u64, start: &Controller) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(chunk);
        let mut ctl = start.clone();
        let t0 = Instant::now();
        for i in 0..n {
            black_box(step(&mut ctl, i));
        }
        total += t0.elapsed();
        left -= n;
    }
    total
}
