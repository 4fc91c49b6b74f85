//! The paper's five experiments (§7) as a plan of tunings, for a front end that runs them
//! elsewhere (`fopid.ray.reproduce`): the library's `reproduction::prepare` lists them and
//! writes the scenarios and the Table 2 runs, `write_report` writes the same
//! `reproduction.json` / `reproduction.md` as `fopid reproduce`.
use std::path::PathBuf;
use std::sync::Mutex;

use fopid_studies::reproduction::{
    self, EXPERIMENTS, PreparedReproduction, ReproductionError, ReproductionPlan,
};
use fopid_studies::tuning::Budget;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::{PyErrKind, ScenarioError, TuningError, parse_plant};

fn reproduction_error(e: ReproductionError) -> PyErr {
    match e {
        ReproductionError::Scenario(s) => ScenarioError::new_err(s.to_string()),
        other => TuningError::new_err(other.to_string()),
    }
}

/// A reproduction plan (`fopid.Reproduction`): plants × experiments × seeds 0…N−1 × {FOPID,
/// PID}, each a tuning of `particles` × `iterations` into `out/runs/PLANT/SCENARIO/MODE/seedS/`.
#[pyclass(module = "fopid", name = "Reproduction", frozen)]
pub struct PyReproduction {
    plan: ReproductionPlan,
    prepared: Mutex<Option<PreparedReproduction>>,
}

#[pymethods]
impl PyReproduction {
    #[new]
    #[pyo3(signature = (out, seeds = 5, plants = vec!["paper".to_string()], experiments = None,
                        particles = 40, iterations = 60, threads = 0, command = String::new()))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        out: PathBuf,
        seeds: u64,
        plants: Vec<String>,
        experiments: Option<Vec<String>>,
        particles: usize,
        iterations: usize,
        threads: usize,
        command: String,
    ) -> PyResult<Self> {
        let plants = plants
            .iter()
            .map(|p| parse_plant(Some(p)).map(|k| k.expect("a name was given")))
            .collect::<PyResult<Vec<_>>>()?;
        let plan = ReproductionPlan {
            out,
            seeds,
            plants,
            experiments: experiments
                .unwrap_or_else(|| EXPERIMENTS.iter().map(|e| e.to_string()).collect()),
            budget: Budget {
                particles,
                iterations,
            },
            threads,
            command,
            study: fopid_studies::reproduction::Study::Paper,
        };
        plan.validate().map_err(reproduction_error)?;
        Ok(PyReproduction {
            plan,
            prepared: Mutex::new(None),
        })
    }

    /// Writes the scenario files, runs Table 2 and writes the report; returns every tuning as
    /// `{"plant", "scenario", "mode", "pid", "seed", "dir", "scenario_file", "particles",
    /// "iterations", "threads", "finished"}` in the plan's order.
    fn prepare<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let prepared = py
            .detach(|| reproduction::prepare(&self.plan))
            .map_err(reproduction_error)?;
        let list = PyList::empty(py);
        for t in &prepared.tunings {
            let d = PyDict::new(py);
            d.set_item("plant", t.plant)?;
            d.set_item("scenario", &t.scenario)?;
            d.set_item("mode", t.mode)?;
            d.set_item("pid", t.request.integer_pid)?;
            d.set_item("seed", t.seed)?;
            d.set_item("dir", t.dir.display().to_string())?;
            d.set_item("scenario_file", t.scenario_file.display().to_string())?;
            d.set_item("particles", self.plan.budget.particles)?;
            d.set_item("iterations", self.plan.budget.iterations)?;
            d.set_item("threads", self.plan.threads)?;
            d.set_item("finished", t.finished)?;
            list.append(d)?;
        }
        *self.prepared.lock().unwrap_or_else(|p| p.into_inner()) = Some(prepared);
        Ok(list)
    }

    /// Rewrites `reproduction.json` and `reproduction.md` from the finished runs (after
    /// `prepare`).
    fn write_report(&self, py: Python<'_>) -> PyResult<()> {
        let guard = self.prepared.lock().unwrap_or_else(|p| p.into_inner());
        let prepared = guard.as_ref().ok_or_else(|| {
            PyErrKind::Tuning("call prepare() before write_report()".into()).into_py()
        })?;
        py.detach(|| prepared.write_report(&self.plan))
            .map_err(reproduction_error)
    }

    /// The output directory.
    #[getter]
    fn out(&self) -> String {
        self.plan.out.display().to_string()
    }
}
