//! (b) A third-party FMU built by pythonfmu 0.7.0: an integrator whose numbers are known
//! exactly, and the advice given when its libpython was not preloaded.

use std::path::{Path, PathBuf};
use std::process::Command;

use fopid_importer::{FmiError, Fmu, ImportError, preload_global};

use crate::start;

const PYTHON_SLAVE: &str = r#"
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Integrator(Fmi2Slave):
    """x' = gain * u (exact for u constant over a step), y = 2 * u."""

    author = "fopid importer test"
    description = "integrator test slave"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.x = 0.0
        self.y = 0.0
        self.gain = 1.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        self.x += self.gain * self.u * step_size
        self.y = 2.0 * self.u
        if abs(current_time - 0.5) < 1e-9:
            self.log(f"halfway: x = {self.x:.6f} (python side)")
        return True
"#;

/// A program of the tests' venv (pythonfmu 0.7.0 and its Python), built on first use.
fn venv_tool(name: &str) -> PathBuf {
    fopid_test_support::venv_tool(name)
}

/// Builds Integrator.fmu with `pythonfmu build -f Integrator.py --dest DIR`.
fn build_python_fmu(dir: &Path) -> PathBuf {
    let script = dir.join("Integrator.py");
    std::fs::write(&script, PYTHON_SLAVE).unwrap();
    let built = Command::new(venv_tool("pythonfmu"))
        .args(["build", "-f"])
        .arg(&script)
        .arg("--dest")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "pythonfmu build failed: {}",
        String::from_utf8_lossy(&built.stderr)
    );
    dir.join("Integrator.fmu")
}

/// `LIBDIR/LDLIBRARY` of the venv's Python: the shared libpython the FMU's binary needs.
fn libpython() -> PathBuf {
    let output = Command::new(venv_tool("python"))
        .args([
            "-c",
            "import sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + s.get_config_var('LDLIBRARY'))",
        ])
        .output()
        .unwrap();
    let path = PathBuf::from(String::from_utf8(output.stdout).unwrap().trim());
    assert!(path.is_file(), "{} (libpython) is missing", path.display());
    path
}

/// Environment variable that turns a re-executed copy of this test binary into the child of
/// [`pythonfmu_fmu_without_libpython_fails_with_advice`].
const NO_PRELOAD_CHILD: &str = "FOPID_IMPORTER_TEST_NO_PRELOAD_FMU";

#[test]
fn pythonfmu_fmu_without_libpython_fails_with_advice() {
    if let Some(archive) = std::env::var_os(NO_PRELOAD_CHILD) {
        // Child process: libpython was never loaded here, so dlopen (RTLD_NOW) must fail on
        // the first Python symbol and the error must say how to fix it.
        let err = Fmu::open(Path::new(&archive)).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ImportError::Load { .. }), "{text}");
        assert!(
            text.contains("undefined symbol: _Py") || text.contains("undefined symbol: Py"),
            "{text}"
        );
        assert!(text.contains("preload_global"), "{text}");
        println!("child verdict: refused with advice");
        return;
    }
    // Parent: another test of this binary preloads libpython into this process, so the check
    // runs in a fresh copy of the binary with only this test selected. Its full name is its
    // module path without the crate's name.
    let tmp = tempfile::tempdir().unwrap();
    let archive = build_python_fmu(tmp.path());
    let (_, module) = module_path!().split_once("::").unwrap();
    let name = format!("{module}::pythonfmu_fmu_without_libpython_fails_with_advice");
    let child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", &name, "--nocapture", "--test-threads=1"])
        .env(NO_PRELOAD_CHILD, &archive)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&child.stdout);
    assert!(
        child.status.success() && stdout.contains("child verdict: refused with advice"),
        "child failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&child.stderr)
    );
}

#[test]
fn pythonfmu_fmu_loads_and_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = build_python_fmu(tmp.path());
    // The FMU's binary calls into libpython without linking it: load it with RTLD_GLOBAL
    // first (see pythonfmu_fmu_without_libpython_fails_with_advice for what happens if not).
    preload_global(&libpython()).unwrap();

    // pythonfmu copies itself into resources/ and the binary puts resources/ on sys.path, so
    // the embedded interpreter needs neither PYTHONHOME nor PYTHONPATH: its stdlib comes from
    // the libpython's own prefix (LIBDIR/..).
    let fmu = Fmu::open(&archive).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.generation_tool.as_deref(), Some("PythonFMU 0.7.0"));
    assert_eq!(fmu.co_simulation().model_identifier, "Integrator");
    let mut c = fmu.instantiate("integrator", true).unwrap();
    let (u, x, y, gain) = (
        c.value_reference("u").unwrap(),
        c.value_reference("x").unwrap(),
        c.value_reference("y").unwrap(),
        c.value_reference("gain").unwrap(),
    );
    c.set_real(&[gain], &[3.0]).unwrap();
    start(&mut c);
    // Piecewise-constant input u_n = n/100 over steps of h = 0.01: x after N steps is
    // gain·h·Σ u_n = 3·0.01·(N−1)N/200 exactly (up to rounding), y = 2·u of the last step.
    let h = 0.01;
    let n_steps = 100;
    for n in 0..n_steps {
        c.set_real(&[u], &[n as f64 / 100.0]).unwrap();
        c.do_step(n as f64 * h, h, true).unwrap();
    }
    let mut values = [0.0; 2];
    c.get_real(&[x, y], &mut values).unwrap();
    let n = n_steps as f64;
    let expected_x = 3.0 * h * (n - 1.0) * n / 200.0;
    assert!(
        (values[0] - expected_x).abs() < 1e-12,
        "x = {} vs {expected_x}",
        values[0]
    );
    assert!((values[1] - 2.0 * 0.99).abs() < 1e-12, "y = {}", values[1]);

    // The slave's own log line comes through the logger callback.
    let log = c.take_log();
    assert!(
        log.iter()
            .any(|r| r.message.contains("halfway: x = 0.382500 (python side)")),
        "{log:?}"
    );
    let err = c.set_real(&[u, x], &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                value_references: 2,
                values: 1,
                ..
            }
        ),
        "{err}"
    );
    c.terminate().unwrap();
}
