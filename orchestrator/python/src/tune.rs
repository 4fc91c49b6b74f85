//! Tuning from Python: `fopid.tune` is the library's `tuning::tune_with` (PSO, paper §5,
//! eq. 24–25, Table 1; cost ISE = ISE_v + ISE_θ, eq. 27–28), and `fopid.Objective` is the
//! same cost for other optimisers (optuna, pyswarms) and for evaluations on other machines.
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use fopid_fmu::core::Method;
use fopid_pso::{Coordinate, Evaluation, FnObserver, Objective, ObserverError, Progress, Status};
use fopid_studies::tuning::objective::RobotObjective;
use fopid_studies::tuning::{self, IterationEvaluator, TuneError, TuneRequest, TuneSetup};
use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;

use crate::{PyErrKind, ScenarioArg, TuningError, parse_plant, read_columns};

/// The library's request from the Python arguments (None: the scenario's `[pso]`, then paper
/// Table 1).
#[allow(clippy::too_many_arguments)]
fn request(
    scenario: ScenarioArg,
    plant: Option<&str>,
    particles: Option<usize>,
    iterations: Option<usize>,
    seed: Option<u64>,
    threads: usize,
    pid: bool,
    method: Option<i32>,
) -> PyResult<TuneRequest> {
    let (scenario, origin) = scenario.load()?;
    let method = method
        .map(Method::from_code)
        .transpose()
        .map_err(|e| TuningError::new_err(format!("method: {e}")))?;
    Ok(TuneRequest {
        plant: parse_plant(plant)?,
        particles,
        iterations,
        seed,
        threads,
        integer_pid: pid,
        method,
        ..TuneRequest::new(scenario, origin)
    })
}

/// A library tuning error as a Python exception: a bad scenario is a `ScenarioError`, the
/// rest `TuningError`s, each with the library's message.
fn tune_error(e: TuneError) -> PyErrKind {
    match e {
        TuneError::Scenario(s) => PyErrKind::Scenario(s.to_string()),
        other => PyErrKind::Tuning(other.to_string()),
    }
}

/// `{"iteration", "iterations", "best", "mean", "completed", "pruned", "failed",
/// "evaluations", "elapsed"}` of one finished PSO iteration, for the progress callback.
fn progress_dict<'py>(
    py: Python<'py>,
    p: &Progress<'_>,
    elapsed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let r = p.record;
    d.set_item("iteration", r.iteration)?;
    d.set_item("iterations", p.iterations)?;
    d.set_item("best", r.best_cost)?;
    d.set_item("mean", r.mean_cost)?;
    d.set_item("completed", r.completed)?;
    d.set_item("pruned", r.pruned)?;
    d.set_item("failed", r.failed)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item("elapsed", elapsed)?;
    Ok(d)
}

/// The penalty scale of [`penalised`]: above every finite cost of a run that stays within the
/// divergence limits (|v| ≤ 100 m/s and |ω| ≤ 1000 rad/s for ≤ 60 s keep ISE_v ≤ 6.1e5 and
/// ISE_θ ≤ 2.2e11; docs/tuning.md).
const PENALTY: f64 = 1e12;

/// One scalar for rank-based samplers (optuna TPE, CMA-ES): the cost when the evaluation
/// completed, else `PENALTY·(1 + s/(1 + s))` with s its infeasibility, which lies in
/// (PENALTY, 2·PENALTY], is finite even for s = +∞, and grows with s: failures rank above
/// every finite cost and among themselves by how infeasible they are.
fn penalised(e: &Evaluation) -> f64 {
    match e.status {
        Status::Completed if e.cost.is_finite() => e.cost,
        _ => {
            let s = e.infeasibility;
            let graded = if s.is_infinite() { 1.0 } else { s / (1.0 + s) };
            PENALTY * (1.0 + graded)
        }
    }
}

/// An evaluation as the Python tuple `(status, cost, detail, infeasibility)`:
/// `("completed", ISE, None, 0.0)`, `("pruned", partial ISE, steps saved, 0.0)` or
/// `("failed", inf, reason, infeasibility > 0)`.
fn evaluation_tuple<'py>(py: Python<'py>, e: &Evaluation) -> PyResult<Bound<'py, PyTuple>> {
    let (status, detail): (&str, Bound<'py, PyAny>) = match &e.status {
        Status::Completed => ("completed", py.None().into_bound(py)),
        Status::Pruned { steps_saved } => ("pruned", steps_saved.into_pyobject(py)?.into_any()),
        Status::Failed { reason } => ("failed", reason.into_pyobject(py)?.into_any()),
    };
    PyTuple::new(
        py,
        [
            status.into_pyobject(py)?.into_any(),
            e.cost.into_pyobject(py)?.into_any(),
            detail,
            e.infeasibility.into_pyobject(py)?.into_any(),
        ],
    )
}

/// The inverse of [`evaluation_tuple`]; the message names what is wrong. A 3-tuple without
/// the infeasibility is accepted: a failure then ranks last (+∞).
fn evaluation_from(item: &Bound<'_, PyAny>, index: usize) -> Result<Evaluation, String> {
    let bad = |what: String| format!("evaluation {index}: {what}");
    let (status, cost, detail, infeasibility): (String, f64, Bound<'_, PyAny>, f64) = item
        .extract()
        .or_else(|_| {
            item.extract::<(String, f64, Bound<'_, PyAny>)>()
                .map(|(s, c, d)| (s, c, d, f64::INFINITY))
        })
        .map_err(|e| {
            bad(format!(
                "expected a (status, cost, detail, infeasibility) tuple: {e}"
            ))
        })?;
    match status.as_str() {
        "completed" => Ok(Evaluation::completed(cost)),
        "pruned" => {
            let steps_saved: u64 = detail.extract().map_err(|e| {
                bad(format!(
                    "a pruned evaluation's detail is its steps saved: {e}"
                ))
            })?;
            Ok(Evaluation::pruned(cost, steps_saved))
        }
        "failed" => {
            let reason: String = detail
                .extract()
                .map_err(|e| bad(format!("a failed evaluation's detail is its reason: {e}")))?;
            Ok(Evaluation::infeasible(reason, infeasibility))
        }
        other => Err(bad(format!(
            "status {other:?} is not \"completed\", \"pruned\" or \"failed\""
        ))),
    }
}

/// A Python callable evaluating whole PSO iterations: called with a list of `(position,
/// prune_above)` pairs (position a list of 10 floats), it returns one `(status, cost,
/// detail, infeasibility)` per pair, each what `Objective.evaluate` gives for it.
struct PythonEvaluator {
    callable: Py<PyAny>,
    /// The exception it raised, re-raised by `tune` as it is.
    raised: Mutex<Option<PyErr>>,
}

impl IterationEvaluator for PythonEvaluator {
    fn evaluate_iteration(&self, points: &[(&[f64], f64)]) -> Result<Vec<Evaluation>, String> {
        Python::attach(|py| {
            let call = || -> PyResult<Bound<'_, PyAny>> {
                let list = PyList::empty(py);
                for (x, bound) in points {
                    list.append((x.to_vec(), *bound))?;
                }
                self.callable.bind(py).call1((list,))
            };
            let returned = call().map_err(|e| {
                let message = format!("the evaluator raised {e}");
                *self.raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                message
            })?;
            let items: Vec<Bound<'_, PyAny>> = returned
                .try_iter()
                .and_then(|it| it.collect())
                .map_err(|e| format!("the evaluator did not return a list: {e}"))?;
            items
                .iter()
                .enumerate()
                .map(|(i, item)| evaluation_from(item, i))
                .collect()
        })
    }
}

/// Tune the ten FOPID gains of `scenario` by PSO: the library's tuning, the same call as
/// `fopid tune` (same arguments, same files in `out`, the same gains bit for bit). Returns
/// `{"gains": {name: value}, "best_cost", "convergence": {column: numpy.ndarray}, "summary":
/// dict, "gains_toml": str, "out": str | None}`.
///
/// `progress(dict)` is called after every iteration; an exception it raises (or Ctrl-C)
/// stops the run after that iteration's checkpoint, and `resume=True` continues it.
/// `evaluator(points)` evaluates whole iterations elsewhere (`fopid.ray`).
#[pyfunction]
#[pyo3(signature = (scenario, particles = None, iterations = None, seed = None, threads = 0,
                    pid = false, plant = None, method = None, prune = true, resume = false,
                    out = None, progress = None, evaluator = None))]
#[allow(clippy::too_many_arguments)]
pub fn tune(
    py: Python<'_>,
    scenario: ScenarioArg,
    particles: Option<usize>,
    iterations: Option<usize>,
    seed: Option<u64>,
    threads: usize,
    pid: bool,
    plant: Option<&str>,
    method: Option<i32>,
    prune: bool,
    resume: bool,
    out: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
    evaluator: Option<Py<PyAny>>,
) -> PyResult<Py<PyDict>> {
    let request = TuneRequest {
        prune,
        resume,
        ..request(
            scenario, plant, particles, iterations, seed, threads, pid, method,
        )?
    };
    let keep = out.clone();
    let evaluator = evaluator.map(|callable| PythonEvaluator {
        callable,
        raised: Mutex::new(None),
    });
    let raised: Mutex<Option<PyErr>> = Mutex::new(None);
    let result = py.detach(|| -> Result<(String, String, String), PyErrKind> {
        let temporary = tempfile::tempdir().map_err(|e| PyErrKind::Tuning(e.to_string()))?;
        let dir = out.unwrap_or_else(|| temporary.path().to_path_buf());
        let start = Instant::now();
        let mut observer = FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
            Python::attach(|py| -> PyResult<()> {
                if let Some(callback) = &progress {
                    let d = progress_dict(py, p, start.elapsed().as_secs_f64())?;
                    callback.bind(py).call1((d,))?;
                }
                py.check_signals()
            })
            .map_err(|e| {
                let message = e.to_string();
                *raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                ObserverError::from(message)
            })
        });
        let remote = evaluator.as_ref().map(|e| e as &dyn IterationEvaluator);
        tuning::tune_with(&request, &dir, &mut observer, remote).map_err(tune_error)?;
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name))
                .map_err(|e| PyErrKind::Tuning(format!("{}: {e}", dir.join(name).display())))
        };
        Ok((
            read("summary.json")?,
            read("convergence.csv")?,
            read("gains.toml")?,
        ))
    });
    let (summary, convergence, gains_toml) = match result {
        Ok(r) => r,
        Err(e) => {
            let python = raised
                .into_inner()
                .unwrap_or_else(|p| p.into_inner())
                .or_else(|| {
                    evaluator.and_then(|e| e.raised.into_inner().unwrap_or_else(|p| p.into_inner()))
                });
            return Err(python.unwrap_or_else(|| e.into_py()));
        }
    };
    let summary = py.import("json")?.call_method1("loads", (summary,))?;
    let result = PyDict::new(py);
    result.set_item("gains", summary.get_item("best_position")?)?;
    result.set_item("best_cost", summary.get_item("best_cost")?)?;
    let columns = PyDict::new(py);
    for (name, values) in
        read_columns(&convergence, "convergence.csv").map_err(PyErrKind::into_py)?
    {
        columns.set_item(name, PyArray1::from_vec(py, values))?;
    }
    result.set_item("convergence", columns)?;
    result.set_item("summary", summary)?;
    result.set_item("gains_toml", gains_toml)?;
    result.set_item("out", keep.map(|p| p.display().to_string()))?;
    Ok(result.unbind())
}

/// The tuning cost of a scenario (`fopid.Objective`): ISE = ISE_v + ISE_θ (eq. 27–28) of one
/// closed-loop run per position, over the ten gains `names` (velocity loop Kp, Ki, Kd, λ, μ,
/// then azimuth loop), built exactly as `fopid.tune` builds it (the scenario's tuning method,
/// `pid=True` fixes λ = μ = 1).
#[pyclass(module = "fopid", name = "Objective", frozen)]
pub struct PyObjective {
    objective: RobotObjective,
    setup: TuneSetup,
}

impl PyObjective {
    fn check(&self, x: &[f64]) -> PyResult<()> {
        let d = self.objective.dimension();
        if x.len() != d {
            return Err(TuningError::new_err(format!(
                "a position has {d} coordinates ({}), not {}",
                self.names().join(", "),
                x.len()
            )));
        }
        Ok(())
    }

    fn names(&self) -> Vec<String> {
        self.each_coordinate(|c| c.name.clone())
    }

    /// `value` of every coordinate of the search space, in position order.
    fn each_coordinate<T>(&self, value: impl Fn(&Coordinate) -> T) -> Vec<T> {
        self.setup.space.coordinates().iter().map(value).collect()
    }
}

/// Cost of a full run: the tuning cost (the ISE, or the scenario's `[pso]` cost) when it
/// completes, +∞ when it fails or diverges.
fn full_cost(e: Evaluation) -> f64 {
    match e.status {
        Status::Completed => e.cost,
        _ => f64::INFINITY,
    }
}

#[pymethods]
impl PyObjective {
    #[new]
    #[pyo3(signature = (scenario, plant = None, pid = false, method = None))]
    fn new(
        scenario: ScenarioArg,
        plant: Option<&str>,
        pid: bool,
        method: Option<i32>,
    ) -> PyResult<Self> {
        let request = request(scenario, plant, None, None, None, 1, pid, method)?;
        let setup = tuning::setup(&request).map_err(|e| tune_error(e).into_py())?;
        Ok(PyObjective {
            objective: setup.objective(),
            setup,
        })
    }

    /// The coordinates' names, in position order.
    #[getter(names)]
    fn py_names(&self) -> Vec<String> {
        self.names()
    }

    /// Lower bounds (paper Table 1 unless the scenario's `[pso]` says otherwise).
    #[getter]
    fn lower(&self) -> Vec<f64> {
        self.each_coordinate(|c| c.lower)
    }

    /// Upper bounds.
    #[getter]
    fn upper(&self) -> Vec<f64> {
        self.each_coordinate(|c| c.upper)
    }

    /// The fixed value of each coordinate (λ = μ = 1 for a PID), None when free.
    #[getter]
    fn fixed(&self) -> Vec<Option<f64>> {
        self.each_coordinate(|c| c.fixed)
    }

    /// The fractional method code used in every evaluation (1 GL, 2 Oustaloup, …).
    #[getter]
    fn method(&self) -> i32 {
        self.setup.method.code()
    }

    /// The full position from the free coordinates' values (the fixed ones filled in).
    fn position(&self, free: Vec<f64>) -> PyResult<Vec<f64>> {
        let coordinates = self.setup.space.coordinates();
        let n_free = coordinates.iter().filter(|c| c.fixed.is_none()).count();
        if free.len() != n_free {
            return Err(TuningError::new_err(format!(
                "{n_free} free coordinates, got {} values",
                free.len()
            )));
        }
        let mut values = free.into_iter();
        Ok(coordinates
            .iter()
            .map(|c| {
                c.fixed
                    .unwrap_or_else(|| values.next().expect("counted above"))
            })
            .collect())
    }

    /// One evaluation as the PSO makes it: `(status, cost, detail, infeasibility)` with
    /// status `"completed"`, `"pruned"` (stopped once the partial cost exceeded
    /// `prune_above`; detail = steps saved) or `"failed"` (cost inf; detail = reason); the
    /// infeasibility is 0 unless failed, then > 0, larger = worse (for a divergence
    /// 2 − t*/T, t* the interpolated time the run crossed its limit; docs/tuning.md).
    #[pyo3(signature = (x, prune_above = f64::INFINITY))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: Vec<f64>,
        prune_above: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.check(&x)?;
        let e = py.detach(|| self.objective.evaluate(&x, prune_above));
        evaluation_tuple(py, &e)
    }

    /// The tuning cost of a full run at `x` (the ISE unless the scenario's `[pso]` names
    /// another cost; +∞ when the run fails or diverges).
    fn __call__(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<f64> {
        self.check(&x)?;
        Ok(py.detach(|| full_cost(self.objective.evaluate(&x, f64::INFINITY))))
    }

    /// The scalar for rank-based samplers at `x` (full run): the cost when the run
    /// completes, else `PENALTY·(1 + s/(1 + s))` for its infeasibility s, in
    /// (PENALTY, 2·PENALTY] (above every finite cost, graded by how badly it failed).
    fn penalised(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<f64> {
        self.check(&x)?;
        Ok(py.detach(|| penalised(&self.objective.evaluate(&x, f64::INFINITY))))
    }

    /// The penalty scale of `penalised` (1e12): above every finite cost.
    #[classattr]
    #[pyo3(name = "PENALTY")]
    fn penalty() -> f64 {
        PENALTY
    }

    /// The tuning cost of every row of `positions` (an n × 10 array), on `threads` threads
    /// (0 = one per core); +∞ where a run fails.
    #[pyo3(signature = (positions, threads = 0))]
    fn costs<'py>(
        &self,
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let array = positions.as_array();
        let rows: Vec<Vec<f64>> = array.rows().into_iter().map(|r| r.to_vec()).collect();
        if let Some(r) = rows.first() {
            self.check(r)?;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| TuningError::new_err(format!("cannot build {threads} threads: {e}")))?;
        let costs: Vec<f64> = py.detach(|| {
            pool.install(|| {
                rows.par_iter()
                    .map(|x| full_cost(self.objective.evaluate(x, f64::INFINITY)))
                    .collect()
            })
        });
        Ok(PyArray1::from_vec(py, costs))
    }

    fn __repr__(&self) -> String {
        format!(
            "Objective({:?}, plant={:?}, method={}, free={})",
            self.setup.resolved.scenario.name,
            crate::plant_name(self.setup.resolved.scenario.plant),
            self.setup.method.code(),
            self.setup.space.free_dimension()
        )
    }
}
