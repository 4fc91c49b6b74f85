//! The harness of the `robot_world_abi` and `navigator_abi` fuzz targets: arbitrary FMI 2.0
//! call sequences through the 34 `fmi2*` functions the binary exports for one scenario model
//! (`crate::fmi2`, written by `fopid_fmu::export_fmi2!` in [`abi_target!`], the same code as
//! `RobotWorld.so` / `Navigator.so`), over up to three instances alive at once and
//! interleaved.
//!
//! As in `fmu_abi_sequence` (the controller's), the harness respects only what FMI makes the
//! caller responsible for (arrays as long as their length, live component pointers,
//! NUL-terminated strings); the call order, value references (the model's own, or any
//! number), values (NaN, Inf, huge), FMU states (real, freed, foreign, serialised and then
//! bit-flipped or cut, arbitrary bytes) are the fuzzer's. Each instance gets one of two
//! resource directories (`square_obstacles`, or the example `moving_obstacles.toml` with its
//! movers), a NULL resource location or a URI that is not a directory, the right GUID or not.
//! Two limits keep one input cheap and on this process's files: a positive step size is capped
//! at 20 ms, and a `scenario` String parameter is a built-in name, `scenario.toml`, or fuzzed
//! text without `/` (a file in the resources directory or the working directory, never a path
//! elsewhere such as `/dev/zero`).
//!
//! Property: no crash, no sanitizer report, no hang, no panic (the shell catches a model's
//! panic as fmi2Error, but the fuzzer's panic hook aborts on it first, so one counts), statuses
//! in fmi2OK..fmi2Fatal, every logged string readable.
use std::ffi::CString;
use std::ptr;
use std::sync::OnceLock;

use arbitrary::Arbitrary;
use fopid_fmu::fmi2::shell::{Fmi2Model, file_uri};
use fopid_fmu::fmi2::types::*;
use fopid_robot::fmu_models::scenario_parameter::{SCENARIO_FILE, ScenarioModel};
use fopid_robot::scenario::all_builtins;

use crate::fmi2::*;

#[path = "fmi2_calls.rs"]
mod calls;
use calls::{Held, free_all, get_values, set_values, statuses, step_size};

/// The body of an ABI fuzz target of scenario model `$model`: the model's `fmi2*` exports
/// (`crate::fmi2`, as its FMU binary has them) and the fuzz entry point running [`run`].
macro_rules! abi_target {
    ($model:ty) => {
        fopid_fmu::export_fmi2!($model);

        libfuzzer_sys::fuzz_target!(|ops: Vec<abi::Op>| {
            abi::run::<$model>(&ops);
        });
    };
}

/// A string argument.
#[derive(Arbitrary, Debug)]
pub enum Text {
    Null,
    Empty,
    Plain,
    Builtin(u8),
    Other(String),
}

/// A value reference: one of the model's (index into its table) or any number.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    Known(u16),
    Any(u32),
}

/// One call.
#[derive(Arbitrary, Debug)]
pub enum Op {
    Instantiate { name: Text, fmu_type: i8, right_guid: bool, resource: u8, callbacks: bool, logging_on: bool },
    Free(u8),
    DebugLogging(u8, bool, Vec<Text>),
    Setup(u8, bool, f64, f64, bool, f64),
    EnterInit(u8),
    ExitInit(u8),
    Terminate(u8),
    Reset(u8),
    SetReal(u8, Vec<(Vr, f64)>),
    SetInteger(u8, Vec<(Vr, i32)>),
    SetBoolean(u8, Vec<(Vr, i32)>),
    SetString(u8, Vec<(Vr, Text)>),
    GetReal(u8, Vec<Vr>),
    GetInteger(u8, Vec<Vr>),
    GetBoolean(u8, Vec<Vr>),
    GetString(u8, Vec<Vr>),
    /// Instance, the communication point (None: the end of its last step as the harness
    /// tracked it), h, noSetFMUStatePriorToCurrentPoint.
    DoStep(u8, Option<f64>, f64, bool),
    GetState(u8, bool),
    SetState(u8, u8, bool),
    FreeState(u8, u8),
    Serialize(u8, u8),
    Deserialize(u8, Vec<u8>, Option<(u8, u32, u8)>),
    Status(u8, i8),
    Cancel(u8),
}

/// The resource directories and what the harness needs of the model.
struct Setup {
    /// `file:` URIs of the resource directories, and the GUID of the model packaged there.
    resources: Vec<(CString, String)>,
    /// Every value reference of the model's tables.
    vrs: Vec<u32>,
    _dirs: Vec<tempfile::TempDir>,
}

fn setup<M: ScenarioModel>() -> &'static Setup {
    static SETUP: OnceLock<Setup> = OnceLock::new();
    SETUP.get_or_init(|| {
        let square = all_builtins().find(|b| b.name == "square_obstacles").expect("built-in").toml;
        let moving = include_str!("../../../orchestrator/scenarios/examples/moving_obstacles.toml");
        let mut resources = Vec::new();
        let mut dirs = Vec::new();
        let mut vrs = Vec::new();
        for text in [square, moving] {
            let dir = tempfile::tempdir().expect("tempdir");
            std::fs::write(dir.path().join(SCENARIO_FILE), text).expect("scenario");
            let uri = file_uri(dir.path().as_os_str().as_encoded_bytes());
            let model = M::instantiate(Some(&uri)).expect("the packaged scenario loads");
            vrs.extend(model.variables().iter().map(|v| v.value_reference));
            resources.push((CString::new(uri).expect("no NUL"), model.guid()));
            dirs.push(dir);
        }
        vrs.sort_unstable();
        vrs.dedup();
        Setup { resources, vrs, _dirs: dirs }
    })
}

struct Harness {
    setup: &'static Setup,
    /// Live instances and the end of their last step as far as the harness knows.
    instances: Vec<(fmi2Component, f64)>,
    /// Strings, callbacks structs, FMU states and up to 8 serialised states.
    held: Held,
}

impl Harness {
    fn text(&mut self, t: &Text) -> fmi2String {
        let s = match t {
            Text::Null => return ptr::null(),
            Text::Empty => String::new(),
            Text::Plain => SCENARIO_FILE.to_string(),
            Text::Builtin(i) => {
                let names: Vec<_> = all_builtins().map(|b| b.name).collect();
                names[usize::from(*i) % names.len()].to_string()
            }
            Text::Other(s) => s.replace(['\0', '/'], ""),
        };
        self.held.string(s)
    }

    fn vrs(&self, list: impl Iterator<Item = Vr>) -> Vec<u32> {
        list.take(64)
            .map(|v| match v {
                Vr::Known(i) => self.setup.vrs[usize::from(i) % self.setup.vrs.len()],
                Vr::Any(n) => n,
            })
            .collect()
    }

    fn pick(&self, i: u8) -> fmi2Component {
        if self.instances.is_empty() {
            ptr::null_mut()
        } else {
            self.instances[usize::from(i) % self.instances.len()].0
        }
    }

    fn time_of(&mut self, c: fmi2Component) -> Option<&mut f64> {
        self.instances.iter_mut().find(|(x, _)| *x == c).map(|(_, t)| t)
    }

    fn check(&self, status: fmi2Status) {
        assert!((fmi2OK..=fmi2Fatal).contains(&status), "status {status}");
    }

    /// The value references and (as many) values of `pairs`.
    fn pairs<T, U>(&mut self, pairs: &[(Vr, T)], mut value: impl FnMut(&mut Self, &T) -> U) -> (Vec<u32>, Vec<U>) {
        let vr = self.vrs(pairs.iter().map(|p| p.0));
        let v = pairs.iter().take(vr.len()).map(|p| value(self, &p.1)).collect();
        (vr, v)
    }

    fn op(&mut self, op: &Op) {
        // SAFETY (all calls below): every component is NULL or live (freed ones are removed
        // from `instances`), every array holds as many elements as its length argument, every
        // string is NUL-terminated and outlives the call (kept in `held`).
        let status = unsafe {
            match op {
                Op::Instantiate { name, fmu_type, right_guid, resource, callbacks, logging_on } => {
                    if self.instances.len() >= 3 {
                        return;
                    }
                    let n = self.text(name);
                    let k = usize::from(*resource) % (self.setup.resources.len() + 2);
                    let (r, guid) = match self.setup.resources.get(k) {
                        Some((uri, guid)) => (uri.as_ptr(), guid.clone()),
                        None if k == self.setup.resources.len() => (ptr::null(), String::new()),
                        None => (self.text(&Text::Other("file:nowhere".into())), String::new()),
                    };
                    let g = if *right_guid { guid } else { "{wrong}".to_string() };
                    let g = self.text(&Text::Other(g));
                    let cbp = self.held.callbacks(k, *callbacks);
                    let c = fmi2Instantiate(n, *fmu_type as fmi2Type, g, r, cbp, fmi2False, *logging_on as fmi2Boolean);
                    if !c.is_null() {
                        self.instances.push((c, 0.0));
                    }
                    fmi2OK
                }
                Op::Free(i) => {
                    self.held.free_instance(&mut self.instances, *i, |&(c, _)| c);
                    fmi2OK
                }
                Op::DebugLogging(i, on, cats) => {
                    let ptrs: Vec<fmi2String> = cats.iter().take(4).map(|t| self.text(t)).collect();
                    fmi2SetDebugLogging(self.pick(*i), *on as fmi2Boolean, ptrs.len(), ptrs.as_ptr())
                }
                Op::Setup(i, tol_def, tol, start, stop_def, stop) => {
                    let c = self.pick(*i);
                    let s = fmi2SetupExperiment(c, *tol_def as fmi2Boolean, *tol, *start, *stop_def as fmi2Boolean, *stop);
                    if s == fmi2OK {
                        if let Some(t) = self.time_of(c) {
                            *t = *start;
                        }
                    }
                    s
                }
                Op::EnterInit(i) => fmi2EnterInitializationMode(self.pick(*i)),
                Op::ExitInit(i) => fmi2ExitInitializationMode(self.pick(*i)),
                Op::Terminate(i) => fmi2Terminate(self.pick(*i)),
                Op::Reset(i) => {
                    let c = self.pick(*i);
                    let s = fmi2Reset(c);
                    if let Some(t) = self.time_of(c) {
                        *t = 0.0;
                    }
                    s
                }
                Op::SetReal(i, pairs) => {
                    let (vr, v) = self.pairs(pairs, |_, x| *x);
                    set_values(fmi2SetReal, self.pick(*i), &vr, &v)
                }
                Op::SetInteger(i, pairs) => {
                    let (vr, v) = self.pairs(pairs, |_, x| *x);
                    set_values(fmi2SetInteger, self.pick(*i), &vr, &v)
                }
                Op::SetBoolean(i, pairs) => {
                    let (vr, v) = self.pairs(pairs, |_, x| *x);
                    set_values(fmi2SetBoolean, self.pick(*i), &vr, &v)
                }
                Op::SetString(i, pairs) => {
                    let (vr, v) = self.pairs(pairs, |h, t| h.text(t));
                    set_values(fmi2SetString, self.pick(*i), &vr, &v)
                }
                Op::GetReal(i, list) => get_values(fmi2GetReal, self.pick(*i), &self.vrs(list.iter().copied()), 0.0).0,
                Op::GetInteger(i, list) => get_values(fmi2GetInteger, self.pick(*i), &self.vrs(list.iter().copied()), 0).0,
                Op::GetBoolean(i, list) => get_values(fmi2GetBoolean, self.pick(*i), &self.vrs(list.iter().copied()), 0).0,
                Op::GetString(i, list) => {
                    let vr = self.vrs(list.iter().copied());
                    let (s, v) = get_values(fmi2GetString, self.pick(*i), &vr, ptr::null());
                    if s == fmi2OK {
                        for p in v {
                            assert!(!p.is_null(), "fmi2GetString gave NULL with fmi2OK");
                            // SAFETY: the FMU returned a NUL-terminated string (ASan checks).
                            let _ = std::ffi::CStr::from_ptr(p).to_bytes().len();
                        }
                    }
                    s
                }
                Op::DoStep(i, t, h, no_prior) => {
                    let c = self.pick(*i);
                    let h = step_size(*h);
                    let t = t.unwrap_or_else(|| self.time_of(c).map_or(0.0, |t| *t));
                    let s = fmi2DoStep(c, t, h, *no_prior as fmi2Boolean);
                    if s == fmi2OK {
                        if let Some(end) = self.time_of(c) {
                            *end = t + h;
                        }
                    }
                    s
                }
                Op::GetState(i, reuse) => self.held.get_state(self.pick(*i), *reuse),
                Op::SetState(i, k, garbage) => self.held.set_state(self.pick(*i), *k, *garbage),
                Op::FreeState(i, k) => self.held.free_state(self.pick(*i), *k),
                Op::Serialize(i, k) => self.held.serialize(self.pick(*i), *k),
                Op::Deserialize(i, bytes, mutation) => {
                    let mutation = mutation.map(|(which, at, xor)| (which, at as usize, xor));
                    self.held.deserialize(self.pick(*i), bytes, mutation)
                }
                Op::Status(i, kind) => {
                    let all = statuses(self.pick(*i), *kind);
                    for x in all {
                        self.check(x);
                    }
                    all[0]
                }
                Op::Cancel(i) => fmi2CancelStep(self.pick(*i)),
            }
        };
        self.check(status);
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        // SAFETY: every component in `instances` is live.
        unsafe { free_all(&mut self.instances, |&(c, _)| c) };
    }
}

/// Runs up to 64 calls of `ops` on model `M` (the model `crate::fmi2` exports).
pub fn run<M: ScenarioModel + Fmi2Model>(ops: &[Op]) {
    let mut h = Harness { setup: setup::<M>(), instances: Vec::new(), held: Held::new(8) };
    for op in ops.iter().take(64) {
        h.op(op);
    }
}
