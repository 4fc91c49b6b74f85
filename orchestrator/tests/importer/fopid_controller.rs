//! (a) Our FopidController.fmu, from its archive and from an unpacked directory: the analytic
//! fractional integral of a step, t^λ/Γ(1+λ), the exact discrete integral for λ = 1, a state
//! round trip and the FMU's own error messages.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fopid_importer::{Causality, Fmu, Status, Variability, VariableType};

use crate::{assert_says, start};

/// The workspace root (the orchestrator's parent directory).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Our FMU twice: the archive written by the orchestrator's packager
/// (`package::write_fmu`, deflate-compressed, generated model description) and an unpacked
/// directory laid out here from the checked-in `modelDescription/FopidController.xml` and the
/// cdylib of the `fmu` crate (`package::locate_fmu_library`). Returns (archive, directory).
fn build_fopid_fmu(dir: &Path) -> (PathBuf, PathBuf) {
    let xml = repo_root().join("modelDescription/FopidController.xml");
    let so = fopid_ssp::package::locate_fmu_library().unwrap();
    assert!(
        xml.is_file(),
        "{} is missing (written by the fmu crate)",
        xml.display()
    );
    assert!(
        so.is_file(),
        "{} is missing: build it with `cargo build -p fopid-controller-fmu` (same profile as the tests)",
        so.display()
    );
    let archive = fopid_ssp::package::write_fmu(&dir.join("packaged"), &so).unwrap();
    let unpacked = dir.join("FopidController");
    std::fs::create_dir_all(unpacked.join("binaries/linux64")).unwrap();
    std::fs::copy(&xml, unpacked.join("modelDescription.xml")).unwrap();
    std::fs::copy(&so, unpacked.join("binaries/linux64/FopidController.so")).unwrap();
    (archive, unpacked)
}

/// Γ(1.5) = √π / 2.
const GAMMA_1_5: f64 = 0.886_226_925_452_758;

/// Runs the FOPID FMU with a constant error e = 1 for `steps` steps of 1 ms and returns u at
/// every step (read before the doStep that commits the sample).
fn run_fopid(fmu: &Arc<Fmu>, kp: f64, ki: f64, lambda: f64, steps: usize) -> Vec<f64> {
    let mut c = fmu.instantiate("velocity", false).unwrap();
    let vr = |name: &str| c.value_reference(name).unwrap();
    let (kp_vr, ki_vr, kd_vr, lambda_vr) = (vr("Kp"), vr("Ki"), vr("Kd"), vr("lambda"));
    let (sp, meas, u) = (vr("setpoint"), vr("measurement"), vr("u"));
    c.set_real(&[kp_vr, ki_vr, kd_vr, lambda_vr], &[kp, ki, 0.0, lambda])
        .unwrap();
    start(&mut c);
    let h = 1e-3;
    let mut out = Vec::with_capacity(steps);
    for n in 0..steps {
        c.set_real(&[sp, meas], &[1.0, 0.0]).unwrap();
        let mut value = [0.0];
        c.get_real(&[u], &mut value).unwrap();
        out.push(value[0]);
        c.do_step(n as f64 * h, h, true).unwrap();
    }
    out
}

#[test]
fn fopid_fmu_from_archive_and_directory_matches_the_analytic_integral() {
    let tmp = tempfile::tempdir().unwrap();
    let (archive, directory) = build_fopid_fmu(tmp.path());
    for path in [archive, directory] {
        let fmu = Fmu::open(&path).unwrap();
        let md = fmu.model_description();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(fmu.co_simulation().model_identifier, "FopidController");
        let u = fmu.variable("u").unwrap();
        assert_eq!(
            (u.causality, u.variable_type),
            (Causality::Output, VariableType::Real)
        );
        assert_eq!(
            fmu.variable("Kp").unwrap().variability,
            Variability::Tunable
        );

        // λ = 1: the I-term is an exact running integral of e = 1: each 1 ms sample adds
        // Ki·e·Ts, and after k samples it is within one sample of Ki·e·t.
        let (kp, ki) = (2.0, 3.0);
        let u = run_fopid(&fmu, kp, ki, 1.0, 1000);
        for k in 1..u.len() {
            let increment = u[k] - u[k - 1];
            assert!(
                (increment - ki * 1e-3).abs() < 1e-9,
                "sample {k}: increment {increment}"
            );
            let t = k as f64 * 1e-3;
            assert!(
                (u[k] - (kp + ki * t)).abs() <= ki * 1e-3 * (1.0 + 1e-9),
                "sample {k}: u = {}",
                u[k]
            );
        }

        // λ = 0.5: I^0.5 of a unit step is t^0.5/Γ(1.5) (full-memory GL, default method).
        let u = run_fopid(&fmu, 0.0, 1.0, 0.5, 1001);
        let exact = 1.0f64.sqrt() / GAMMA_1_5;
        let relative = (u[1000] - exact).abs() / exact;
        println!(
            "{}: I^0.5 of a unit step at t = 1 s: {} vs t^0.5/Γ(1.5) = {exact} (relative {relative:.2e})",
            path.display(),
            u[1000]
        );
        assert!(
            relative < 1e-3,
            "I^0.5 at t = 1 s: {} vs {exact} ({relative:e})",
            u[1000]
        );
    }
}

#[test]
fn fopid_fmu_state_round_trip_and_error_messages() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&build_fopid_fmu(tmp.path()).0).unwrap();
    let mut c = fmu.instantiate("azimuth", true).unwrap();
    let (ki, sp, u) = (
        c.value_reference("Ki").unwrap(),
        c.value_reference("setpoint").unwrap(),
        c.value_reference("u").unwrap(),
    );
    c.set_real(&[ki], &[1.0]).unwrap();
    start(&mut c);
    let h = 1e-3;
    let step = |c: &mut fopid_importer::Instance, n: usize| -> f64 {
        c.set_real(&[sp], &[(n as f64 * h).sin()]).unwrap();
        let mut value = [0.0];
        c.get_real(&[u], &mut value).unwrap();
        c.do_step(n as f64 * h, h, false).unwrap();
        value[0]
    };
    for n in 0..200 {
        step(&mut c, n);
    }
    let saved = c.serialize_fmu_state().unwrap();
    let first: Vec<f64> = (200..400).map(|n| step(&mut c, n)).collect();
    c.deserialize_fmu_state(&saved).unwrap();
    let again: Vec<f64> = (200..400).map(|n| step(&mut c, n)).collect();
    assert_eq!(first, again, "a restored run must continue bit-identically");

    // An unknown value reference: fmi2Error, and the FMU's message (naming it) travels with it.
    let err = c.set_real(&[987_654], &[1.0]).unwrap_err();
    assert_eq!(err.status(), Some(Status::Error), "{err}");
    assert_says(&err, &["fmi2SetReal", "987654"]);
    // Garbage state bytes: fmi2Error, never a crash.
    let err = c
        .deserialize_fmu_state(b"definitely not a state")
        .unwrap_err();
    assert!(matches!(err.status(), Some(Status::Error)), "{err}");
}
