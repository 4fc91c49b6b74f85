//! The `fmi` 0.8 crate — a second FMI 2.0 importer, written independently of ours (bindgen
//! bindings, its own unpacking, its own callbacks with a NULL componentEnvironment) — loads
//! FopidController.fmu and steps it; its u must be bit-identical to what our importer
//! (`fopid_orchestrator::importer`, the master's) computes for the same inputs, sample by
//! sample, with the GL, Oustaloup and refined-Oustaloup methods, and with communication steps
//! that are not a multiple of Ts.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use fopid_orchestrator::importer::Fmu;

/// Parameters (name, value) of the runs, and the method.
struct Case {
    method: i32,
    h: f64,
    steps: usize,
}

const REALS: [(&str, f64); 6] = [
    ("Kp", 1.5),
    ("Ki", 0.8),
    ("lambda", 0.87),
    ("Kd", 0.05),
    ("mu", 0.9),
    ("Ts", 0.001),
];

/// The inputs at communication point n: a setpoint step and a measured sine.
fn inputs(t: f64) -> [f64; 2] {
    [1.0, 0.3 * (0.7 * t).sin()]
}

/// u at every communication point through the `fmi` crate.
fn run_fmi_crate(fmu: &std::path::Path, case: &Case) -> Vec<f64> {
    let import: Fmi2Import = fmi::import::from_path(fmu).expect("fmi crate: import");
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let vr = |name: &str| {
        md.get_model_variables()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("fmi crate: no variable {name}"))
            .value_reference
    };
    let mut inst = import
        .instantiate_cs("fmi-crate", false, true)
        .expect("fmi crate: instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    for (name, value) in REALS {
        inst.set_real(&[vr(name)], &[value]).expect(name);
    }
    inst.set_integer(&[vr("method")], &[case.method])
        .expect("method");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let (u, io) = (vr("u"), [vr("setpoint"), vr("measurement")]);
    let mut out = Vec::with_capacity(case.steps);
    for n in 0..case.steps {
        let t = n as f64 * case.h;
        inst.set_real(&io, &inputs(t)).expect("set inputs");
        let mut v = [0.0];
        inst.get_real(&[u], &mut v).expect("get u");
        out.push(v[0]);
        inst.do_step(t, case.h, true).expect("do step");
    }
    inst.terminate().expect("terminate");
    out
}

/// u at every communication point through our importer.
fn run_ours(fmu: &std::path::Path, case: &Case) -> Vec<f64> {
    let fmu = Fmu::open(fmu).expect("our importer: open");
    let mut inst = fmu.instantiate("ours", true).expect("instantiate");
    let vr = |name: &str| inst.value_reference(name).expect(name);
    let (u, io) = (vr("u"), [vr("setpoint"), vr("measurement")]);
    let params: Vec<(u32, f64)> = REALS.iter().map(|&(n, v)| (vr(n), v)).collect();
    let method = vr("method");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    for (r, v) in params {
        inst.set_real(&[r], &[v]).expect("param");
    }
    inst.set_integer(&[method], &[case.method]).expect("method");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut out = Vec::with_capacity(case.steps);
    for n in 0..case.steps {
        let t = n as f64 * case.h;
        inst.set_real(&io, &inputs(t)).expect("set inputs");
        let mut v = [0.0];
        inst.get_real(&[u], &mut v).expect("get u");
        out.push(v[0]);
        inst.do_step(t, case.h, true).expect("do step");
    }
    inst.terminate().expect("terminate");
    out
}

#[test]
fn fmi_crate_and_our_importer_compute_identical_u() {
    let work = tempfile::tempdir().expect("tempdir");
    let library = fopid_orchestrator::package::locate_fmu_library().expect("libfopid_fmu.so");
    let fmu = fopid_orchestrator::package::write_fmu(work.path(), &library).expect("package");
    let cases = [
        Case {
            method: 1,
            h: 0.001,
            steps: 2000,
        },
        Case {
            method: 2,
            h: 0.001,
            steps: 2000,
        },
        Case {
            method: 3,
            h: 0.001,
            steps: 2000,
        },
        // 2.5 Ts per communication step: samples inside a step use the held inputs.
        Case {
            method: 1,
            h: 0.0025,
            steps: 800,
        },
    ];
    for case in &cases {
        let theirs = run_fmi_crate(&fmu, case);
        let ours = run_ours(&fmu, case);
        assert_eq!(theirs.len(), case.steps);
        let first = theirs
            .iter()
            .zip(&ours)
            .position(|(a, b)| a.to_bits() != b.to_bits());
        assert_eq!(
            first,
            None,
            "method {} h {}: fmi crate and our importer differ at step {:?}",
            case.method,
            case.h,
            first.map(|k| (k, theirs[k], ours[k]))
        );
        // Not a vacuous agreement: u starts at the P + D kick of the unit step and varies.
        assert!(theirs[0] > 1.5, "u(0) = {}", theirs[0]);
        assert!(theirs.iter().all(|u| u.is_finite()));
        // Integral action: with e ≈ 1 − 0.3 sin(0.7 t) > 0 the I-term keeps u growing
        // after the derivative kick has decayed.
        let late = theirs.len() - 1;
        assert!(
            theirs[late] > theirs[late / 2],
            "u not growing: {} vs {}",
            theirs[late],
            theirs[late / 2]
        );
    }
}
