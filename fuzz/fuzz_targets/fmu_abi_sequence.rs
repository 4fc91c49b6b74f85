//! Fuzz target: arbitrary FMI 2.0 call sequences through the FMU's exported C functions
//! (linked from the `fopid_controller_fmu` rlib, the same code as `libfopid_controller_fmu.so`).
//!
//! The harness only respects what the FMI standard makes the *caller* responsible for
//! (arrays as long as their length argument, live component pointers, NUL-terminated strings);
//! everything else — call order, value references, NaN/Inf/huge values, orders, methods,
//! garbage or truncated FMU states, NULL pointers where the standard allows the FMU to check
//! them — is chosen by the fuzzer. The FMU must never crash (ASan watches every access), hang,
//! abort, or return a status outside fmi2OK..fmi2Fatal, and every logged string must be a
//! readable C string.
//!
//! Positive finite step sizes and sample periods are kept small (h ≤ 0.02 s, Ts ≥ 1 ms) so one
//! input costs milliseconds: the FMU legitimately runs h/Ts samples per step.
#![no_main]
#![feature(c_variadic)]

use std::ptr;

use arbitrary::Arbitrary;
use fopid_controller_fmu::fmi2;
use fopid_controller_fmu::*;
use fopid_fmu::fmi2::types::*;
use fopid_fmu::variables::GUID;
use libfuzzer_sys::fuzz_target;

#[path = "common/fmi2_calls.rs"]
mod calls;
use calls::{Held, free_all, get_values, set_values, statuses, step_size};

#[derive(Arbitrary, Debug)]
enum Text {
    Null,
    Empty,
    Plain,
    Other(String),
}

#[derive(Arbitrary, Debug)]
enum Op {
    Instantiate {
        name: Text,
        fmu_type: i8,
        right_guid: bool,
        resource: Text,
        callbacks: bool,
        logging_on: bool,
        env: u8,
    },
    Free(u8),
    DebugLogging(u8, bool, Vec<Text>),
    Setup(u8, bool, f64, f64, bool, f64),
    EnterInit(u8),
    ExitInit(u8),
    Terminate(u8),
    Reset(u8),
    SetReal(u8, Vec<(u8, f64)>),
    SetInteger(u8, Vec<(u8, i32)>),
    SetBoolean(u8, Vec<(u8, i32)>),
    SetString(u8, Vec<(u8, Text)>),
    GetReal(u8, Vec<u8>),
    GetInteger(u8, Vec<u8>),
    GetBoolean(u8, Vec<u8>),
    GetString(u8, Vec<u8>),
    DoStep(u8, f64, f64, bool),
    GetState(u8, bool),
    SetState(u8, u8, bool),
    FreeState(u8, u8),
    Serialize(u8, u8),
    Deserialize(u8, Vec<u8>, Option<(u8, u16, u8)>),
    Status(u8, i8),
    Cancel(u8),
    Derivatives(u8, Vec<(u8, i32, f64)>),
}

struct Harness {
    instances: Vec<fmi2Component>,
    /// Strings, callbacks structs and FMU states (all serialised states kept).
    held: Held,
}

/// The value references `vrs` mod 32 (the controller has fewer than 32 variables).
fn vrs_of(vrs: impl Iterator<Item = u8>) -> Vec<u32> {
    vrs.map(|r| r as u32 % 32).collect()
}

fn sane_real(vr: u8, x: f64) -> f64 {
    // Ts (vr 15) positive finite → at least 1 ms, so DoStep stays cheap.
    if vr == 15 && x.is_finite() && x > 0.0 {
        x.max(1e-3)
    } else {
        x
    }
}

impl Harness {
    fn text(&mut self, t: &Text) -> fmi2String {
        let s = match t {
            Text::Null => return ptr::null(),
            Text::Empty => String::new(),
            Text::Plain => "fuzz".to_string(),
            Text::Other(s) => s.replace('\0', ""),
        };
        self.held.string(s)
    }

    fn inst(&self, i: u8) -> Option<fmi2Component> {
        (!self.instances.is_empty()).then(|| self.instances[i as usize % self.instances.len()])
    }

    fn check(&self, status: fmi2Status) {
        assert!((fmi2OK..=fmi2Fatal).contains(&status), "status {status}");
    }

    fn op(&mut self, op: &Op) {
        // The component argument: a live instance, or NULL when there is none (allowed: the
        // FMU must reject NULL with fmi2Error).
        let pick = |h: &Harness, i: u8| h.inst(i).unwrap_or(ptr::null_mut());
        // SAFETY (all calls below): every component is NULL or live (freed ones are removed
        // from `instances`), every array holds as many elements as its length argument, every
        // string is NUL-terminated and outlives the call (kept in `held`).
        let status = unsafe {
            match op {
                Op::Instantiate { name, fmu_type, right_guid, resource, callbacks, logging_on, env } => {
                    if self.instances.len() >= 3 {
                        return;
                    }
                    let n = self.text(name);
                    let g = if *right_guid {
                        self.text(&Text::Other(GUID.to_string()))
                    } else {
                        self.text(&Text::Other("{wrong}".to_string()))
                    };
                    let r = self.text(resource);
                    let cbp = self.held.callbacks(usize::from(*env), *callbacks);
                    let c = fmi2Instantiate(n, *fmu_type as fmi2Type, g, r, cbp, fmi2False, *logging_on as fmi2Boolean);
                    if !c.is_null() {
                        self.instances.push(c);
                    }
                    fmi2OK
                }
                Op::Free(i) => {
                    self.held.free_instance(&mut self.instances, *i, |&c| c);
                    fmi2OK
                }
                Op::DebugLogging(i, on, cats) => {
                    let ptrs: Vec<fmi2String> = cats.iter().take(4).map(|t| self.text(t)).collect();
                    fmi2SetDebugLogging(pick(self, *i), *on as fmi2Boolean, ptrs.len(), ptrs.as_ptr())
                }
                Op::Setup(i, tol_def, tol, start, stop_def, stop) => fmi2SetupExperiment(
                    pick(self, *i), *tol_def as fmi2Boolean, *tol, *start, *stop_def as fmi2Boolean, *stop,
                ),
                Op::EnterInit(i) => fmi2EnterInitializationMode(pick(self, *i)),
                Op::ExitInit(i) => fmi2ExitInitializationMode(pick(self, *i)),
                Op::Terminate(i) => fmi2Terminate(pick(self, *i)),
                Op::Reset(i) => fmi2Reset(pick(self, *i)),
                Op::SetReal(i, pairs) => {
                    let vr = vrs_of(pairs.iter().map(|p| p.0));
                    let v: Vec<f64> = pairs.iter().zip(&vr).map(|(p, &r)| sane_real(r as u8, p.1)).collect();
                    set_values(fmi2SetReal, pick(self, *i), &vr, &v)
                }
                Op::SetInteger(i, pairs) => {
                    let v: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    set_values(fmi2SetInteger, pick(self, *i), &vrs_of(pairs.iter().map(|p| p.0)), &v)
                }
                Op::SetBoolean(i, pairs) => {
                    let v: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    set_values(fmi2SetBoolean, pick(self, *i), &vrs_of(pairs.iter().map(|p| p.0)), &v)
                }
                Op::SetString(i, pairs) => {
                    let v: Vec<fmi2String> = pairs.iter().map(|p| self.text(&p.1)).collect();
                    set_values(fmi2SetString, pick(self, *i), &vrs_of(pairs.iter().map(|p| p.0)), &v)
                }
                Op::GetReal(i, vrs) => get_values(fmi2GetReal, pick(self, *i), &vrs_of(vrs.iter().copied()), 0.0).0,
                Op::GetInteger(i, vrs) => get_values(fmi2GetInteger, pick(self, *i), &vrs_of(vrs.iter().copied()), 0).0,
                Op::GetBoolean(i, vrs) => get_values(fmi2GetBoolean, pick(self, *i), &vrs_of(vrs.iter().copied()), 0).0,
                Op::GetString(i, vrs) => {
                    get_values(fmi2GetString, pick(self, *i), &vrs_of(vrs.iter().copied()), ptr::null()).0
                }
                Op::DoStep(i, t, h, no_prior) => fmi2DoStep(pick(self, *i), *t, step_size(*h), *no_prior as fmi2Boolean),
                Op::GetState(i, reuse) => self.held.get_state(pick(self, *i), *reuse),
                Op::SetState(i, k, garbage) => self.held.set_state(pick(self, *i), *k, *garbage),
                Op::FreeState(i, k) => self.held.free_state(pick(self, *i), *k),
                Op::Serialize(i, k) => self.held.serialize(pick(self, *i), *k),
                Op::Deserialize(i, bytes, mutation) => {
                    let mutation = mutation.map(|(which, at, xor)| (which, usize::from(at), xor));
                    self.held.deserialize(pick(self, *i), bytes, mutation)
                }
                Op::Status(i, kind) => {
                    let all = statuses(pick(self, *i), *kind);
                    for x in all {
                        self.check(x);
                    }
                    all[0]
                }
                Op::Cancel(i) => fmi2CancelStep(pick(self, *i)),
                Op::Derivatives(i, list) => {
                    let vr = vrs_of(list.iter().map(|p| p.0));
                    let order: Vec<i32> = list.iter().map(|p| p.1).collect();
                    let v: Vec<f64> = list.iter().map(|p| p.2).collect();
                    let mut out = vec![0.0; vr.len()];
                    let a = fmi2SetRealInputDerivatives(pick(self, *i), vr.as_ptr(), vr.len(), order.as_ptr(), v.as_ptr());
                    let b = fmi2GetRealOutputDerivatives(pick(self, *i), vr.as_ptr(), vr.len(), order.as_ptr(), out.as_mut_ptr());
                    self.check(b);
                    a
                }
            }
        };
        self.check(status);
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        // SAFETY: every component in `instances` is live.
        unsafe { free_all(&mut self.instances, |&c| c) };
    }
}

fuzz_target!(|ops: Vec<Op>| {
    let mut h = Harness { instances: Vec::new(), held: Held::new(usize::MAX) };
    for op in ops.iter().take(64) {
        h.op(op);
    }
});
