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

use std::ffi::{CString, c_char, c_void};
use std::ptr;

use arbitrary::Arbitrary;
use fopid_controller_fmu::*;
use fopid_fmu::fmi2::types::*;
use fopid_fmu::variables::GUID;
use libfuzzer_sys::fuzz_target;

#[path = "common/logger.rs"]
mod logger;
use logger::logger;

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
    states: Vec<(usize, fmi2FMUstate)>,
    serialized: Vec<Vec<u8>>,
    strings: Vec<CString>,
    callbacks: fmi2CallbackFunctions,
    /// Every callbacks struct handed to fmi2Instantiate, alive until the harness ends (FMI 2.0:
    /// the pointer stays valid until fmi2FreeInstance).
    given: Vec<Box<fmi2CallbackFunctions>>,
}

/// Calls `get` (one of fmi2GetReal/Integer/Boolean/String) on `c` for the value references
/// `vrs` (mod 32) into a buffer of as many `zero`s.
///
/// # Safety
/// `c` is null or a live instance (`pick`'s contract).
unsafe fn get_into<T: Clone>(
    get: unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status,
    c: fmi2Component,
    vrs: &[u8],
    zero: T,
) -> fmi2Status {
    let vr: Vec<u32> = vrs.iter().map(|&r| r as u32 % 32).collect();
    let mut v = vec![zero; vr.len()];
    // SAFETY: `vr` and `v` hold `vr.len()` elements each; `c` as the caller guarantees.
    unsafe { get(c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) }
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
        let c = CString::new(s).expect("NUL bytes removed");
        let p = c.as_ptr();
        self.strings.push(c);
        p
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
        // string is NUL-terminated and outlives the call (kept in `strings`).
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
                    let mut cb = Box::new(self.callbacks);
                    cb.componentEnvironment = *env as usize as *mut c_void;
                    let cbp: *const fmi2CallbackFunctions = if *callbacks { &*cb } else { ptr::null() };
                    self.given.push(cb);
                    let c = fmi2Instantiate(n, *fmu_type as fmi2Type, g, r, cbp, fmi2False, *logging_on as fmi2Boolean);
                    if !c.is_null() {
                        self.instances.push(c);
                    }
                    fmi2OK
                }
                Op::Free(i) => {
                    if self.instances.is_empty() {
                        fmi2FreeInstance(ptr::null_mut());
                    } else {
                        let k = *i as usize % self.instances.len();
                        let c = self.instances.swap_remove(k);
                        self.states.retain(|(owner, _)| *owner != c as usize);
                        fmi2FreeInstance(c);
                    }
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
                    let vr: Vec<u32> = pairs.iter().map(|p| p.0 as u32 % 32).collect();
                    let v: Vec<f64> = pairs.iter().zip(&vr).map(|(p, &r)| sane_real(r as u8, p.1)).collect();
                    fmi2SetReal(pick(self, *i), vr.as_ptr(), vr.len(), v.as_ptr())
                }
                Op::SetInteger(i, pairs) => {
                    let vr: Vec<u32> = pairs.iter().map(|p| p.0 as u32 % 32).collect();
                    let v: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    fmi2SetInteger(pick(self, *i), vr.as_ptr(), vr.len(), v.as_ptr())
                }
                Op::SetBoolean(i, pairs) => {
                    let vr: Vec<u32> = pairs.iter().map(|p| p.0 as u32 % 32).collect();
                    let v: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    fmi2SetBoolean(pick(self, *i), vr.as_ptr(), vr.len(), v.as_ptr())
                }
                Op::SetString(i, pairs) => {
                    let vr: Vec<u32> = pairs.iter().map(|p| p.0 as u32 % 32).collect();
                    let v: Vec<fmi2String> = pairs.iter().map(|p| self.text(&p.1)).collect();
                    fmi2SetString(pick(self, *i), vr.as_ptr(), vr.len(), v.as_ptr())
                }
                Op::GetReal(i, vrs) => get_into(fmi2GetReal, pick(self, *i), vrs, 0.0),
                Op::GetInteger(i, vrs) => get_into(fmi2GetInteger, pick(self, *i), vrs, 0),
                Op::GetBoolean(i, vrs) => get_into(fmi2GetBoolean, pick(self, *i), vrs, 0),
                Op::GetString(i, vrs) => get_into(fmi2GetString, pick(self, *i), vrs, ptr::null()),
                Op::DoStep(i, t, h, no_prior) => {
                    let h = if h.is_finite() && *h > 0.0 { h.min(0.02) } else { *h };
                    fmi2DoStep(pick(self, *i), *t, h, *no_prior as fmi2Boolean)
                }
                Op::GetState(i, reuse) => {
                    let c = pick(self, *i);
                    let mut s: fmi2FMUstate = ptr::null_mut();
                    if *reuse {
                        if let Some(&(owner, st)) = self.states.iter().find(|(o, _)| *o == c as usize) {
                            let _ = owner;
                            s = st;
                        }
                    }
                    let status = fmi2GetFMUstate(c, &mut s);
                    if status == fmi2OK && !c.is_null() && !s.is_null() && !self.states.contains(&(c as usize, s)) {
                        self.states.push((c as usize, s));
                    }
                    status
                }
                Op::SetState(i, k, garbage) => {
                    let c = pick(self, *i);
                    let s = if *garbage || self.states.is_empty() {
                        (*k as usize * 7919) as fmi2FMUstate
                    } else {
                        self.states[*k as usize % self.states.len()].1
                    };
                    fmi2SetFMUstate(c, s)
                }
                Op::FreeState(i, k) => {
                    let c = pick(self, *i);
                    let mut s = if self.states.is_empty() {
                        ptr::null_mut()
                    } else {
                        self.states[*k as usize % self.states.len()].1
                    };
                    let before = s;
                    let status = fmi2FreeFMUstate(c, &mut s);
                    if status == fmi2OK {
                        self.states.retain(|&(o, st)| !(o == c as usize && st == before));
                    }
                    status
                }
                Op::Serialize(i, k) => {
                    let c = pick(self, *i);
                    let mine: Vec<fmi2FMUstate> =
                        self.states.iter().filter(|(o, _)| *o == c as usize).map(|s| s.1).collect();
                    let s = if mine.is_empty() { (*k as usize + 1) as fmi2FMUstate } else { mine[*k as usize % mine.len()] };
                    let mut size = 0usize;
                    let status = fmi2SerializedFMUstateSize(c, s, &mut size);
                    if status == fmi2OK {
                        assert!(size < 1 << 28, "state of {size} bytes");
                        let mut buf = vec![0 as c_char; size];
                        let st = fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size);
                        if st == fmi2OK {
                            self.serialized.push(buf.iter().map(|&b| b as u8).collect());
                        }
                        st
                    } else {
                        status
                    }
                }
                Op::Deserialize(i, bytes, mutation) => {
                    let c = pick(self, *i);
                    let mut data = match (mutation, self.serialized.last()) {
                        (Some((which, at, xor)), Some(_)) => {
                            let mut d = self.serialized[*which as usize % self.serialized.len()].clone();
                            if !d.is_empty() {
                                let n = d.len();
                                d[*at as usize % n] ^= *xor;
                                if *xor == 0 {
                                    d.truncate(*at as usize % n);
                                }
                            }
                            d
                        }
                        _ => bytes.clone(),
                    };
                    data.shrink_to_fit();
                    let mut s: fmi2FMUstate = ptr::null_mut();
                    let status = fmi2DeSerializeFMUstate(c, data.as_ptr().cast(), data.len(), &mut s);
                    if status == fmi2OK && !c.is_null() && !s.is_null() && !self.states.contains(&(c as usize, s)) {
                        self.states.push((c as usize, s));
                    }
                    status
                }
                Op::Status(i, kind) => {
                    let c = pick(self, *i);
                    let mut st = 0;
                    let mut r = 0.0;
                    let mut n = 0;
                    let mut b = 0;
                    let mut s: fmi2String = ptr::null();
                    let k = *kind as fmi2StatusKind;
                    let a = fmi2GetStatus(c, k, &mut st);
                    let bb = fmi2GetRealStatus(c, k, &mut r);
                    let cc = fmi2GetIntegerStatus(c, k, &mut n);
                    let d = fmi2GetBooleanStatus(c, k, &mut b);
                    let e = fmi2GetStringStatus(c, k, &mut s);
                    for x in [a, bb, cc, d, e] {
                        self.check(x);
                    }
                    a
                }
                Op::Cancel(i) => fmi2CancelStep(pick(self, *i)),
                Op::Derivatives(i, list) => {
                    let vr: Vec<u32> = list.iter().map(|p| p.0 as u32 % 32).collect();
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
        for c in self.instances.drain(..) {
            // SAFETY: every component in `instances` is live and freed exactly once.
            unsafe { fmi2FreeInstance(c) };
        }
    }
}

fuzz_target!(|ops: Vec<Op>| {
    let callbacks = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let mut h = Harness { instances: Vec::new(), states: Vec::new(), serialized: Vec::new(), strings: Vec::new(), callbacks, given: Vec::new() };
    for op in ops.iter().take(64) {
        h.op(op);
    }
});
