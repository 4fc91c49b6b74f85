//! The FMI 2.0 calls the ABI fuzz harnesses (`fmu_abi_sequence`, the controller's, and
//! `common/abi.rs`, the scenario models') make alike, through `crate::fmi2` (the exports of
//! the FMU under test): what a harness holds across calls ([`Held`]: strings, callbacks
//! structs, FMU states and serialised states), the FMU-state calls on it, the freeing of
//! instances, the five status getters and the value getters and setters of one base type.
//!
//! Every `unsafe fn` here has one contract: `c` is NULL or a live component of the FMU under
//! test, and every component in `instances` is a live one.
use std::ffi::{CString, c_char, c_void};
use std::ptr;

use fopid_fmu::fmi2::types::*;

use crate::fmi2::*;

#[path = "logger.rs"]
mod logger;

/// An `fmi2Get{Real,Integer,Boolean,String}` of the FMU under test.
pub type GetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
/// An `fmi2Set{Real,Integer,Boolean,String}` of the FMU under test.
pub type SetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;

/// What a harness hands the FMU and must keep alive, and the FMU states it got back.
pub struct Held {
    /// Live FMU states and the component (as an address) each belongs to.
    pub states: Vec<(usize, fmi2FMUstate)>,
    /// Serialised FMU states, the material of later fmi2DeSerializeFMUstate calls.
    pub serialized: Vec<Vec<u8>>,
    /// How many serialised states are kept at the most.
    keep: usize,
    /// Every string handed to the FMU, alive until the harness ends.
    strings: Vec<CString>,
    /// The callbacks with the checking logger, copied into every struct handed out.
    callbacks: fmi2CallbackFunctions,
    /// Every callbacks struct handed to fmi2Instantiate, alive until the harness ends (FMI 2.0:
    /// the pointer stays valid until fmi2FreeInstance).
    given: Vec<Box<fmi2CallbackFunctions>>,
}

impl Held {
    /// Nothing held yet; at most `keep` serialised states will be.
    pub fn new(keep: usize) -> Self {
        let callbacks = fmi2CallbackFunctions {
            logger: Some(logger::logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        Held { states: Vec::new(), serialized: Vec::new(), keep, strings: Vec::new(), callbacks, given: Vec::new() }
    }

    /// `s` (without NUL bytes) as a C string that outlives the harness's calls.
    pub fn string(&mut self, s: String) -> fmi2String {
        let c = CString::new(s).expect("NUL bytes removed");
        let p = c.as_ptr();
        self.strings.push(c);
        p
    }

    /// A callbacks struct with environment `env` that outlives the instance, or NULL if not
    /// `pass`.
    pub fn callbacks(&mut self, env: usize, pass: bool) -> *const fmi2CallbackFunctions {
        let mut cb = Box::new(self.callbacks);
        cb.componentEnvironment = env as *mut c_void;
        let cbp: *const fmi2CallbackFunctions = if pass { &*cb } else { ptr::null() };
        self.given.push(cb);
        cbp
    }

    /// fmi2FreeInstance of instance `i` (mod their number) of `instances`, which is removed
    /// with its states, or of NULL when there is none. `component`: the component of an entry.
    pub unsafe fn free_instance<T>(&mut self, instances: &mut Vec<T>, i: u8, component: fn(&T) -> fmi2Component) {
        if instances.is_empty() {
            // SAFETY: NULL is a valid argument (the FMU must ignore it).
            unsafe { fmi2FreeInstance(ptr::null_mut()) };
        } else {
            let c = component(&instances.swap_remove(usize::from(i) % instances.len()));
            self.states.retain(|(owner, _)| *owner != c as usize);
            // SAFETY: `c` was live (the caller's contract on `instances`) and is freed once.
            unsafe { fmi2FreeInstance(c) };
        }
    }

    /// Keeps the new state `s` of `c` if the call gave one.
    fn got(&mut self, status: fmi2Status, c: fmi2Component, s: fmi2FMUstate) {
        if status == fmi2OK && !c.is_null() && !s.is_null() && !self.states.contains(&(c as usize, s)) {
            self.states.push((c as usize, s));
        }
    }

    /// fmi2GetFMUstate of `c`, into a state of its own if `reuse` and it has one.
    pub unsafe fn get_state(&mut self, c: fmi2Component, reuse: bool) -> fmi2Status {
        let mut s: fmi2FMUstate = ptr::null_mut();
        if reuse {
            if let Some(&(_, st)) = self.states.iter().find(|(o, _)| *o == c as usize) {
                s = st;
            }
        }
        // SAFETY: `c` as the caller guarantees; `s` is a valid out-pointer.
        let status = unsafe { fmi2GetFMUstate(c, &mut s) };
        self.got(status, c, s);
        status
    }

    /// fmi2SetFMUstate of `c` with state `k` (of any instance), or with a garbage pointer if
    /// `garbage` or there is none.
    pub unsafe fn set_state(&self, c: fmi2Component, k: u8, garbage: bool) -> fmi2Status {
        let s = if garbage || self.states.is_empty() {
            (usize::from(k) * 7919) as fmi2FMUstate
        } else {
            self.states[usize::from(k) % self.states.len()].1
        };
        // SAFETY: `c` as the caller guarantees; the FMU must reject a state not its own.
        unsafe { fmi2SetFMUstate(c, s) }
    }

    /// fmi2FreeFMUstate of `c` with state `k` (of any instance), or NULL if there is none.
    pub unsafe fn free_state(&mut self, c: fmi2Component, k: u8) -> fmi2Status {
        let mut s = if self.states.is_empty() {
            ptr::null_mut()
        } else {
            self.states[usize::from(k) % self.states.len()].1
        };
        let before = s;
        // SAFETY: `c` as the caller guarantees; `s` is a valid in/out-pointer.
        let status = unsafe { fmi2FreeFMUstate(c, &mut s) };
        if status == fmi2OK {
            self.states.retain(|&(o, st)| !(o == c as usize && st == before));
        }
        status
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate of `c` with its state `k`, or a
    /// garbage pointer if it has none; the bytes are kept (up to `keep` of them).
    pub unsafe fn serialize(&mut self, c: fmi2Component, k: u8) -> fmi2Status {
        let mine: Vec<fmi2FMUstate> = self.states.iter().filter(|(o, _)| *o == c as usize).map(|s| s.1).collect();
        let s = if mine.is_empty() { (usize::from(k) + 1) as fmi2FMUstate } else { mine[usize::from(k) % mine.len()] };
        let mut size = 0usize;
        // SAFETY: `c` as the caller guarantees; `size` is a valid out-pointer.
        let status = unsafe { fmi2SerializedFMUstateSize(c, s, &mut size) };
        if status != fmi2OK {
            return status;
        }
        assert!(size < 1 << 28, "state of {size} bytes");
        let mut buf = vec![0 as c_char; size];
        // SAFETY: `c` as the caller guarantees; `buf` holds `size` bytes.
        let st = unsafe { fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size) };
        if st == fmi2OK && self.serialized.len() < self.keep {
            self.serialized.push(buf.iter().map(|&b| b as u8).collect());
        }
        st
    }

    /// fmi2DeSerializeFMUstate of `c` from `bytes`, or, given `(which, at, xor)` and a
    /// serialised state, from that one with byte `at` XORed with `xor` (`xor` 0: cut there).
    pub unsafe fn deserialize(&mut self, c: fmi2Component, bytes: &[u8], mutation: Option<(u8, usize, u8)>) -> fmi2Status {
        let mut data = match (mutation, self.serialized.is_empty()) {
            (Some((which, at, xor)), false) => {
                let mut d = self.serialized[usize::from(which) % self.serialized.len()].clone();
                if !d.is_empty() {
                    let n = d.len();
                    d[at % n] ^= xor;
                    if xor == 0 {
                        d.truncate(at % n);
                    }
                }
                d
            }
            _ => bytes.to_vec(),
        };
        data.shrink_to_fit();
        let mut s: fmi2FMUstate = ptr::null_mut();
        // SAFETY: `c` as the caller guarantees; `data` holds `data.len()` bytes; `s` is a
        // valid out-pointer.
        let status = unsafe { fmi2DeSerializeFMUstate(c, data.as_ptr().cast(), data.len(), &mut s) };
        self.got(status, c, s);
        status
    }
}

/// fmi2FreeInstance of every entry of `instances` (all live), which ends empty.
/// `component`: the component of an entry.
pub unsafe fn free_all<T>(instances: &mut Vec<T>, component: fn(&T) -> fmi2Component) {
    for entry in instances.drain(..) {
        // SAFETY: every component in `instances` is live and freed exactly once.
        unsafe { fmi2FreeInstance(component(&entry)) };
    }
}

/// fmi2GetStatus, fmi2GetRealStatus, fmi2GetIntegerStatus, fmi2GetBooleanStatus and
/// fmi2GetStringStatus of `c` for status kind `kind`, in that order.
pub unsafe fn statuses(c: fmi2Component, kind: i8) -> [fmi2Status; 5] {
    let (mut st, mut r, mut n, mut b) = (0, 0.0, 0, 0);
    let mut s: fmi2String = ptr::null();
    let k = kind as fmi2StatusKind;
    // SAFETY: `c` as the caller guarantees; every out-pointer is valid.
    unsafe {
        [
            fmi2GetStatus(c, k, &mut st),
            fmi2GetRealStatus(c, k, &mut r),
            fmi2GetIntegerStatus(c, k, &mut n),
            fmi2GetBooleanStatus(c, k, &mut b),
            fmi2GetStringStatus(c, k, &mut s),
        ]
    }
}

/// `get` of `c` for the value references `vr` into a buffer of as many `zero`s: the status
/// and the values.
pub unsafe fn get_values<T: Clone>(get: GetFn<T>, c: fmi2Component, vr: &[u32], zero: T) -> (fmi2Status, Vec<T>) {
    let mut v = vec![zero; vr.len()];
    // SAFETY: `vr` and `v` hold `vr.len()` elements each; `c` as the caller guarantees.
    let status = unsafe { get(c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
    (status, v)
}

/// `set` of `c` for the value references `vr` to the values `v` (as many).
pub unsafe fn set_values<T>(set: SetFn<T>, c: fmi2Component, vr: &[u32], v: &[T]) -> fmi2Status {
    assert_eq!(vr.len(), v.len(), "as many values as value references");
    // SAFETY: `vr` and `v` hold `vr.len()` elements each; `c` as the caller guarantees.
    unsafe { set(c, vr.as_ptr(), vr.len(), v.as_ptr()) }
}

/// A step size as the harnesses pass it: a positive finite one capped at 20 ms, so that one
/// input stays cheap; any other (zero, negative, NaN, Inf) as it is.
pub fn step_size(h: f64) -> f64 {
    if h.is_finite() && h > 0.0 { h.min(0.02) } else { h }
}
