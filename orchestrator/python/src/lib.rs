//! `fopid._fopid`: the library of `fopid-orchestrator` for Python (PyO3). The Python package
//! `fopid` (`python/fopid/__init__.py`) wraps it; nothing here parses CLI arguments or reads
//! a command's output back.
//!
//! - [`scenarios`], [`PyScenario`] (`fopid.Scenario`): the built-in and user scenarios.
//! - [`simulate`]: one closed-loop run (the library's `simulation::simulate`, the same call as
//!   `fopid simulate`), returning the summary and the trajectory columns as numpy arrays.
//! - [`tune::tune`], [`tune::PyObjective`] (`fopid.Objective`): PSO tuning (paper §5, eq.
//!   24–28) as the library's `tuning::tune`, and the tuning cost (eq. 27–28) for other
//!   optimisers; a tuning's evaluations may go to a Python evaluator (Ray tasks).
//! - [`reproduction::PyReproduction`]: the paper's five experiments as a list of tunings and
//!   the report, for `fopid.ray`.
//! - [`package_fmu`]: `FopidController.fmu` from the controller binary shipped in the wheel.
//!
//! Simulation and tuning release the GIL. Library errors become Python exceptions with the
//! library's message: `fopid.ScenarioError`, `fopid.SimulationError`, `fopid.TuningError`,
//! `fopid.PackageError`, all subclasses of `fopid.FopidError`.
mod reproduction;
mod tune;

use std::path::PathBuf;

use fopid_cosim::master::Controllers;
use fopid_cosim::simulation::{SimulationRequest, simulate as run_simulation};
use fopid_importer::Fmu;
use fopid_robot::gains::GainsFile;
use fopid_robot::scenario::{self, PlantKind, Scenario};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _fopid,
    FopidError,
    PyException,
    "Base class of every fopid error."
);
create_exception!(
    _fopid,
    ScenarioError,
    FopidError,
    "A scenario or gains file that cannot be loaded or used."
);
create_exception!(
    _fopid,
    SimulationError,
    FopidError,
    "A closed-loop run that cannot be built or completed."
);
create_exception!(
    _fopid,
    TuningError,
    FopidError,
    "A tuning that cannot be set up, resumed or completed."
);
create_exception!(
    _fopid,
    PackageError,
    FopidError,
    "An FMU that cannot be packaged or opened."
);

/// A scenario (`fopid.Scenario`): robot, plant, reference, obstacles, controllers, PSO
/// settings, as in the TOML files of `fopid scenarios`.
#[pyclass(module = "fopid", name = "Scenario")]
#[derive(Clone)]
pub struct PyScenario {
    pub(crate) inner: Scenario,
    pub(crate) origin: String,
}

#[pymethods]
impl PyScenario {
    /// A built-in scenario name or a scenario TOML file.
    #[staticmethod]
    fn load(name_or_path: &str) -> PyResult<Self> {
        let inner =
            Scenario::load(name_or_path).map_err(|e| ScenarioError::new_err(e.to_string()))?;
        Ok(PyScenario {
            inner,
            origin: name_or_path.to_string(),
        })
    }

    /// A scenario from TOML text (`origin` names it in errors).
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        let inner =
            Scenario::from_toml(text, origin).map_err(|e| ScenarioError::new_err(e.to_string()))?;
        Ok(PyScenario {
            inner,
            origin: origin.to_string(),
        })
    }

    /// Short name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// One-line description.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// Simulated time T, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    /// Communication step h, s.
    #[getter]
    fn communication_step(&self) -> f64 {
        self.inner.communication_step
    }

    /// `"paper"` (eq. 14 + eq. 5) or `"rapier"` (the physics world).
    #[getter]
    fn plant(&self) -> &'static str {
        plant_name(self.inner.plant)
    }

    /// The scenario as TOML text (reads back to an equal scenario).
    fn to_toml(&self) -> PyResult<String> {
        self.inner
            .to_toml()
            .map_err(|e| ScenarioError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, plant={:?}, duration={}, communication_step={})",
            self.inner.name,
            plant_name(self.inner.plant),
            self.inner.duration,
            self.inner.communication_step
        )
    }
}

pub(crate) fn plant_name(p: PlantKind) -> &'static str {
    match p {
        PlantKind::Paper => "paper",
        PlantKind::Rapier => "rapier",
    }
}

/// Every built-in scenario as `{"name", "description", "plant"}`, the paper's five first.
#[pyfunction]
fn scenarios(py: Python<'_>) -> PyResult<Py<PyList>> {
    let list = PyList::empty(py);
    for b in scenario::all_builtins() {
        let s = Scenario::from_toml(b.toml, b.name)
            .map_err(|e| ScenarioError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        d.set_item("name", b.name)?;
        d.set_item("description", s.description)?;
        d.set_item("plant", plant_name(s.plant))?;
        list.append(d)?;
    }
    Ok(list.unbind())
}

/// The scenario argument: a `Scenario` or a name/path.
#[derive(FromPyObject)]
// One value per call, extracted and consumed at once: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub(crate) enum ScenarioArg {
    Loaded(PyScenario),
    Name(String),
}

impl ScenarioArg {
    /// The scenario and how it was named.
    pub(crate) fn load(self) -> PyResult<(Scenario, String)> {
        Ok(match self {
            ScenarioArg::Loaded(s) => (s.inner, s.origin),
            ScenarioArg::Name(n) => (
                Scenario::load(&n).map_err(|e| ScenarioError::new_err(e.to_string()))?,
                n,
            ),
        })
    }
}

/// `"paper"`, `"rapier"` or None as a plant.
pub(crate) fn parse_plant(plant: Option<&str>) -> PyResult<Option<PlantKind>> {
    match plant {
        None => Ok(None),
        Some("paper") => Ok(Some(PlantKind::Paper)),
        Some("rapier") => Ok(Some(PlantKind::Rapier)),
        Some(other) => Err(ScenarioError::new_err(format!(
            "plant {other:?} is not \"paper\" or \"rapier\""
        ))),
    }
}

/// One closed-loop run: the library's simulation, the same call as `fopid simulate`, into the
/// results directory `out` (a temporary one when None). Returns `{"summary": dict,
/// "trajectory": {column: numpy.ndarray}, "out": str | None}`: the summary is
/// `summary.json`'s, the columns are `trajectory.csv`'s, number for number, a row every
/// `output_interval` s (None: the library's default, as `fopid simulate`).
#[pyfunction]
#[pyo3(signature = (scenario, gains = None, plant = None, backend = "fmu", fmu_library = None, out = None, output_interval = None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: ScenarioArg,
    gains: Option<PathBuf>,
    plant: Option<&str>,
    backend: &str,
    fmu_library: Option<PathBuf>,
    out: Option<PathBuf>,
    output_interval: Option<f64>,
) -> PyResult<Py<PyDict>> {
    let (mut scenario, origin) = scenario.load()?;
    if let Some(path) = &gains {
        let file = GainsFile::load(path).map_err(|e| ScenarioError::new_err(format!("{e:#}")))?;
        scenario = scenario.with_gains(&file);
    }
    if let Some(p) = parse_plant(plant)? {
        scenario.plant = p;
    }
    let resolved = scenario
        .resolve(&origin)
        .map_err(|e| ScenarioError::new_err(e.to_string()))?;
    let record_every = fopid_cosim::simulation::record_every(
        output_interval,
        resolved.scenario.communication_step,
    )
    .map_err(|e| ScenarioError::new_err(e.to_string()))?;
    let keep = out.clone();
    let (summary_text, columns) = py
        .detach(move || -> Result<(String, Columns), PyErrKind> {
            let temporary =
                tempfile::tempdir().map_err(|e| PyErrKind::Simulation(e.to_string()))?;
            let dir = out.unwrap_or_else(|| temporary.path().to_path_buf());
            std::fs::create_dir_all(&dir).map_err(|e| PyErrKind::Simulation(e.to_string()))?;
            let (controllers, label) = match backend {
                "in-process" => (Controllers::InProcess, "in-process".to_string()),
                "fmu" => {
                    let library = fmu_library.ok_or_else(|| {
                        PyErrKind::Package("the fmu backend needs the controller library".into())
                    })?;
                    let fmu_path = fopid_ssp::package::write_fmu(temporary.path(), &library)
                        .map_err(|e| PyErrKind::Package(e.to_string()))?;
                    let fmu =
                        Fmu::open(&fmu_path).map_err(|e| PyErrKind::Package(e.to_string()))?;
                    (
                        Controllers::Fmu {
                            fmu,
                            logging_on: false,
                        },
                        format!("fmu:{}", fmu_path.display()),
                    )
                }
                other => {
                    return Err(PyErrKind::Scenario(format!(
                        "backend {other:?} is not \"fmu\" or \"in-process\""
                    )));
                }
            };
            run_simulation(
                &SimulationRequest {
                    resolved: &resolved,
                    controllers: &controllers,
                    controllers_label: label,
                    record_every,
                    format: fopid_cosim::trajectory::TrajectoryFormat::Csv,
                    write_scenario: true,
                },
                &dir,
            )
            .map_err(|e| PyErrKind::Simulation(e.to_string()))?;
            let summary = std::fs::read_to_string(dir.join("summary.json"))
                .map_err(|e| PyErrKind::Simulation(e.to_string()))?;
            let csv = std::fs::read_to_string(dir.join("trajectory.csv"))
                .map_err(|e| PyErrKind::Simulation(e.to_string()))?;
            Ok((summary, read_columns(&csv, "trajectory.csv")?))
        })
        .map_err(PyErrKind::into_py)?;
    let json = py.import("json")?;
    let result = PyDict::new(py);
    result.set_item("summary", json.call_method1("loads", (summary_text,))?)?;
    let trajectory = PyDict::new(py);
    for (name, values) in columns {
        trajectory.set_item(name, PyArray1::from_vec(py, values))?;
    }
    result.set_item("trajectory", trajectory)?;
    result.set_item("out", keep.map(|p| p.display().to_string()))?;
    Ok(result.unbind())
}

/// The columns of a CSV file: `(name, values)` in file order.
pub(crate) type Columns = Vec<(String, Vec<f64>)>;

/// An error made without the GIL, raised once it is back.
pub(crate) enum PyErrKind {
    Scenario(String),
    Simulation(String),
    Tuning(String),
    Package(String),
}

impl PyErrKind {
    pub(crate) fn into_py(self) -> PyErr {
        match self {
            PyErrKind::Scenario(m) => ScenarioError::new_err(m),
            PyErrKind::Simulation(m) => SimulationError::new_err(m),
            PyErrKind::Tuning(m) => TuningError::new_err(m),
            PyErrKind::Package(m) => PackageError::new_err(m),
        }
    }
}

/// The columns of a CSV file of numbers (the library's reader: `inf` is +∞, an empty
/// field NaN, every value the bits it was written from).
pub(crate) fn read_columns(csv: &str, origin: &str) -> Result<Columns, PyErrKind> {
    fopid_cosim::plot::numeric_columns(csv, origin)
        .map_err(|e| PyErrKind::Simulation(e.to_string()))
}

/// Write `dir/FopidController.fmu` from the controller library `library` (the wheel ships
/// it); returns the FMU's path.
#[pyfunction]
fn package_fmu(dir: PathBuf, library: PathBuf) -> PyResult<String> {
    fopid_ssp::package::write_fmu(&dir, &library)
        .map(|p| p.display().to_string())
        .map_err(|e| PackageError::new_err(e.to_string()))
}

/// The module `fopid._fopid`.
#[pymodule]
fn _fopid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<tune::PyObjective>()?;
    m.add_class::<reproduction::PyReproduction>()?;
    m.add_function(wrap_pyfunction!(tune::tune, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(package_fmu, m)?)?;
    let py = m.py();
    m.add("FopidError", py.get_type::<FopidError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("TuningError", py.get_type::<TuningError>())?;
    m.add("PackageError", py.get_type::<PackageError>())?;
    // `tune`'s swarm when neither the call nor the scenario's `[pso]` table names one.
    m.add(
        "DEFAULT_PARTICLES",
        fopid_robot::pso_settings::DEFAULT_PARTICLES,
    )?;
    m.add(
        "DEFAULT_ITERATIONS",
        fopid_robot::pso_settings::DEFAULT_ITERATIONS,
    )?;
    Ok(())
}
