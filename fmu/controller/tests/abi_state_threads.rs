//! Concurrency and FMU state through the real C ABI: instances in parallel threads are
//! independent, and a saved (or serialised) FMU state restores the run bit for bit.
//!
//! Truth: an instance owns all of its state (FMI 2.0 §2.1.5; the FMU has no global mutable
//! state), so running two instances at the same time in two threads must not change a single
//! bit; and an FMU state is the complete state of an instance (FMI 2.0 §2.1.8), so a run
//! serialised half-way and restored into a fresh instance continues bit for bit.

mod common;

use std::sync::{Arc, Barrier};
use std::time::Instant;

use common::*;

const TS: f64 = 1e-3;

fn inputs(k: usize, h: f64, phase: f64) -> (f64, f64) {
    let t = k as f64 * h;
    let setpoint = if t >= 0.01 { 1.0 } else { 0.0 } + 0.1 * (7.0 * t + phase).cos();
    let measurement = 0.4 * (std::f64::consts::TAU * t + phase).sin();
    (setpoint, measurement)
}

type Params = (Vec<(&'static str, f64)>, Vec<(&'static str, i32)>);

fn gl_full() -> Params {
    (
        vec![
            ("Kp", 1.2),
            ("Ki", 0.8),
            ("Kd", 0.03),
            ("lambda", 0.87),
            ("mu", 0.9),
            ("u_min", -0.9),
            ("u_max", 0.9),
        ],
        vec![("method", 1), ("memory_length", 0)],
    )
}

fn oustaloup() -> Params {
    (
        vec![
            ("Kp", 0.5),
            ("Ki", 2.0),
            ("Kd", 0.01),
            ("lambda", 1.135),
            ("mu", 0.6),
        ],
        vec![("method", 2)],
    )
}

/// Every output's bits at one communication point.
fn outputs(inst: &Instance) -> [u64; 6] {
    [
        inst.real("u").to_bits(),
        inst.real("error").to_bits(),
        inst.real("p_term").to_bits(),
        inst.real("i_term").to_bits(),
        inst.real("d_term").to_bits(),
        inst.boolean("saturated") as u64,
    ]
}

/// Steps k in `range` with communication step h: set inputs(k), read outputs, doStep(k·h, h).
fn run(inst: &Instance, range: std::ops::Range<usize>, h: f64, phase: f64) -> Vec<[u64; 6]> {
    range
        .map(|k| {
            let (r, y) = inputs(k, h, phase);
            assert_eq!(
                inst.set_reals(&[("setpoint", r), ("measurement", y)]),
                fmi2OK
            );
            let out = outputs(inst);
            inst.step(k as f64 * h, h);
            out
        })
        .collect()
}

fn fresh(name: &str, params: &Params) -> Instance {
    let inst = Instance::new(name);
    inst.initialize(&params.0, &params.1);
    inst
}

#[test]
fn two_instances_in_two_threads_match_sequential_runs() {
    let n = 5000;
    let cases = [(gl_full(), 0.0), (oustaloup(), 1.0)];
    let sequential: Vec<_> = cases
        .iter()
        .map(|(p, phase)| run(&fresh("sequential", p), 0..n, TS, *phase))
        .collect();

    // On a loaded machine one thread may finish before the other is scheduled: repeat until
    // the two runs were seen overlapping in time (every attempt must match bit for bit).
    let mut overlapped = false;
    for _attempt in 0..20 {
        let barrier = Arc::new(Barrier::new(2));
        let handles: Vec<_> = cases
            .iter()
            .cloned()
            .map(|(p, phase)| {
                let barrier = Arc::clone(&barrier);
                std::thread::spawn(move || {
                    let inst = fresh("threaded", &p);
                    barrier.wait();
                    let start = Instant::now();
                    let out = run(&inst, 0..n, TS, phase);
                    (out, start, Instant::now())
                })
            })
            .collect();
        let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
        for (i, (threaded, ..)) in results.iter().enumerate() {
            assert!(
                threaded == &sequential[i],
                "instance {i}: threaded run differs"
            );
        }
        let overlap_start = results[0].1.max(results[1].1);
        let overlap_end = results[0].2.min(results[1].2);
        if overlap_start < overlap_end {
            overlapped = true;
            break;
        }
    }
    assert!(
        overlapped,
        "the two runs never overlapped in time in 20 attempts"
    );
}

fn state_cases() -> Vec<(&'static str, Params, f64)> {
    let mut short = gl_full();
    short.0.push(("derivative_filter", 0.01));
    short.0.retain(|(n, _)| !n.starts_with("u_m"));
    short.1 = vec![("method", 1), ("memory_length", 40)];
    let mut refined = oustaloup();
    refined.1 = vec![("method", 3)];
    let mut wrapped = gl_full();
    wrapped.0.push(("derivative_filter", 0.005));
    wrapped.1.push(("memory_length", 100));
    vec![
        ("GL full memory, saturating", gl_full(), TS),
        ("GL short memory, filtered derivative", short, TS),
        ("Oustaloup", oustaloup(), TS),
        ("refined Oustaloup, h = 10 Ts", refined, 10.0 * TS),
        // The state is taken between two samples: the held output must be part of it.
        ("GL, h = Ts/4 (state between samples)", wrapped, 0.25 * TS),
    ]
}

#[test]
fn serialized_state_restored_into_a_fresh_instance_continues_bit_identically() {
    let (n, half) = (600, 301);
    for (name, params, h) in state_cases() {
        let full = run(&fresh("uninterrupted", &params), 0..n, h, 0.3);

        let first = fresh("first-half", &params);
        let head = run(&first, 0..half, h, 0.3);
        let bytes = first.serialize();
        // Roll the same instance further, then back to the saved point.
        run(&first, half..n, h, 0.3);
        assert_eq!(first.restore(&bytes), fmi2OK, "{:?}", first.errors());
        let rolled_back = run(&first, half..n, h, 0.3);

        // A fresh instance with default parameters only: everything comes from the state.
        let second = fresh("second-half", &(vec![], vec![]));
        assert_eq!(second.restore(&bytes), fmi2OK, "{:?}", second.errors());
        let tail = run(&second, half..n, h, 0.3);

        assert!(head == full[..half], "{name}: first half differs");
        assert!(tail == full[half..], "{name}: restored run differs");
        assert!(
            rolled_back == full[half..],
            "{name}: rolled-back run differs"
        );
        assert!(first.errors().is_empty() && second.errors().is_empty());
    }
}

#[test]
fn fmu_state_in_memory_is_reused_and_restores_mode_and_parameters() {
    let api = api();
    let inst = fresh("in-memory", &gl_full());
    run(&inst, 0..50, TS, 0.0);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live component, valid out-pointer.
    unsafe { assert_eq!((api.get_fmu_state)(inst.c, &mut state), fmi2OK) };
    let first_handle = state;
    run(&inst, 50..100, TS, 0.0);
    // Overwriting a live state in place returns the same handle (FMI 2.0 §2.1.8).
    // SAFETY: as above.
    unsafe { assert_eq!((api.get_fmu_state)(inst.c, &mut state), fmi2OK) };
    assert_eq!(state, first_handle);
    // The handle now holds the snapshot at t = 0.1 s.
    let from_100 = run(&inst, 100..120, TS, 0.0);
    // SAFETY: a live state of this instance.
    unsafe { assert_eq!((api.set_fmu_state)(inst.c, state), fmi2OK) };
    assert!(run(&inst, 100..120, TS, 0.0) == from_100);
    // A reset instance restored from a state is back in StepComplete with the saved
    // parameters (Ki = 0.8 etc., not the defaults).
    // SAFETY: live component and state.
    unsafe {
        assert_eq!((api.reset)(inst.c), fmi2OK);
        assert_eq!((api.set_fmu_state)(inst.c, state), fmi2OK);
    }
    assert_eq!(inst.real("Ki"), 0.8);
    assert!(run(&inst, 100..120, TS, 0.0) == from_100);
    // SAFETY: live state; freeing sets it to NULL, a second free of NULL is ignored.
    unsafe {
        assert_eq!((api.free_fmu_state)(inst.c, &mut state), fmi2OK);
        assert!(state.is_null());
        assert_eq!((api.free_fmu_state)(inst.c, &mut state), fmi2OK);
    }
    // A state left unfreed is released by fmi2FreeInstance (no crash, no leak by design).
    let mut leftover: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live component, valid out-pointer.
    unsafe { assert_eq!((api.get_fmu_state)(inst.c, &mut leftover), fmi2OK) };
}
