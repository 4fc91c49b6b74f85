//! SSP 1.0 systems of FMUs: the archive (`SystemStructure.ssd` + `resources/*.fmu`), its
//! description ([`ssd`]), and a fixed-step master that runs it through the FMU importer with an
//! explicit coupling ([`Coupling`]).
//!
//! # Coupling
//! - [`Coupling::GaussSeidel`] (the native master's order): at each communication point t_n
//!   the components are visited in the order of their direct feedthrough (an FMU whose outputs
//!   depend on its inputs comes after the FMUs that feed it; the modelDescription's
//!   `<ModelStructure>` says which): each sets its inputs from the values just produced and
//!   publishes its outputs; the components without feedthrough then take the values of this
//!   point (their producers may come after them), and every component steps from t_n to
//!   t_n + h. A controller's feedthrough acts within the step.
//! - [`Coupling::Jacobi`] (libcosim's fixed-step algorithm): initialisation makes one round of
//!   (set inputs, read outputs, transfer) per component, so that the initial values reach
//!   every consumer; then each step every component sets the inputs transferred at the end of
//!   the previous step, all step, and only then are outputs read and transferred. A value that
//!   passes through a feedthrough FMU reaches its consumer one step (h) later.
//!
//! Time is t_n = t0 + n·h from the integer n, never a running sum.
pub mod package;
pub mod robot_loop;
pub mod ssd;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fopid_importer::model_description::{Causality, VariableType};
use fopid_importer::{FmiError, Fmu, ImportError, Instance};
use ssd::{ParameterValue, SsdError, SystemStructure};

/// How values move between components within a step (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Feedthrough acts within the step (ours).
    #[default]
    GaussSeidel,
    /// Every component steps on the previous step's outputs (libcosim).
    Jacobi,
}

impl std::fmt::Display for Coupling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Coupling::GaussSeidel => "gauss-seidel",
            Coupling::Jacobi => "jacobi",
        })
    }
}

/// How communication points are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeBase {
    /// t_n = t0 + n·h in double, every step exactly h (ours).
    #[default]
    Exact,
    /// libcosim's: time in integer nanoseconds, t_n = (n·h_ns)/10⁹ s, each step
    /// t_{n+1} − t_n in double (not always h: an ulp off at most steps). Only to reproduce a
    /// libcosim run exactly.
    Nanoseconds,
}

/// Why an SSP cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// The archive cannot be unpacked.
    #[error("{}: {source}", .path.display())]
    Archive {
        /// The `.ssp`.
        path: PathBuf,
        /// Why.
        #[source]
        source: ImportError,
    },
    /// The archive has no SystemStructure.ssd, or it cannot be read.
    #[error("{}: {message}", .path.display())]
    Read {
        /// The `.ssp`.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The SSD is not usable.
    #[error(transparent)]
    Ssd(#[from] SsdError),
    /// A component's FMU cannot be loaded.
    #[error("component {component} ({source_path}): {error}")]
    Component {
        /// Its name.
        component: String,
        /// Its source.
        source_path: String,
        /// Why.
        error: String,
    },
    /// An FMU call failed.
    #[error("component {component} at t = {time}: {error}")]
    Fmi {
        /// Its name.
        component: String,
        /// Time of the failure.
        time: f64,
        /// The importer's error (with the FMU's log).
        error: FmiError,
    },
    /// The run's settings are wrong.
    #[error("{0}")]
    Settings(String),
}

/// A value on a connection.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Signal {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One output of a component that some connection reads.
#[derive(Debug, Clone)]
struct Port {
    vr: u32,
    kind: VariableType,
    slot: usize,
}

/// One loaded component.
struct Node {
    name: String,
    instance: Instance,
    outputs: Vec<Port>,
    /// (input vr, type, slot of the producing output).
    inputs: Vec<Port>,
    feedthrough: bool,
    /// The value reference of the controller's `error` output (FopidController components),
    /// for the loop's ISE (eq. 27–28).
    error_vr: Option<u32>,
}

/// A loaded SSP, ready to run.
pub struct System {
    /// The description.
    pub structure: SystemStructure,
    nodes: Vec<Node>,
    /// Gauss–Seidel visiting order (indices into `nodes`), or why there is none.
    order: Result<Vec<usize>, String>,
    slots: Vec<Signal>,
    /// Slot names `component.connector`, for recording.
    slot_names: Vec<String>,
    _unpacked: tempfile::TempDir,
    _fmus: Vec<Arc<Fmu>>,
}

/// The values of every connected output at one communication point.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// t_n.
    pub time: f64,
    /// One per [`System::signal_names`].
    pub values: Vec<f64>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct SystemRun {
    /// The coupling used.
    pub coupling: Coupling,
    /// Communication step h.
    pub step_size: f64,
    /// Number of steps.
    pub steps: u64,
    /// The recorded samples (every `record_every` steps, and the last point).
    pub samples: Vec<Sample>,
    /// The final values, by `component.variable`, of every connected output.
    pub last: Vec<(String, f64)>,
    /// ISE = h Σ e(t_n)² over the steps (eq. 27–28) of every FopidController component, from
    /// its own `error` output at each communication point, by component name.
    pub ise: Vec<(String, f64)>,
}

fn signal_of(kind: VariableType, instance: &mut Instance, vr: u32) -> Result<Signal, FmiError> {
    Ok(match kind {
        VariableType::Real => {
            let mut v = [0.0];
            instance.get_real(&[vr], &mut v)?;
            Signal::Real(v[0])
        }
        VariableType::Boolean => {
            let mut v = [false];
            instance.get_boolean(&[vr], &mut v)?;
            Signal::Boolean(v[0])
        }
        _ => {
            let mut v = [0];
            instance.get_integer(&[vr], &mut v)?;
            Signal::Integer(v[0])
        }
    })
}

fn set_signal(
    kind: VariableType,
    instance: &mut Instance,
    vr: u32,
    value: Signal,
) -> Result<(), FmiError> {
    let real = |s: Signal| match s {
        Signal::Real(x) => x,
        Signal::Integer(n) => f64::from(n),
        Signal::Boolean(b) => f64::from(u8::from(b)),
    };
    match kind {
        VariableType::Real => instance.set_real(&[vr], &[real(value)]),
        VariableType::Boolean => instance.set_boolean(&[vr], &[real(value) != 0.0]),
        _ => instance.set_integer(&[vr], &[real(value) as i32]),
    }
}

impl Signal {
    fn as_f64(self) -> f64 {
        match self {
            Signal::Real(x) => x,
            Signal::Integer(n) => f64::from(n),
            Signal::Boolean(b) => f64::from(u8::from(b)),
        }
    }
}

impl System {
    /// Unpack and load an `.ssp`: every component's FMU is opened and instantiated, its
    /// parameter bindings set (before initialisation).
    pub fn open(path: &Path) -> Result<System, SspError> {
        Self::open_in(path, &std::env::temp_dir())
    }

    /// [`System::open`], unpacking into a new directory under `parent` (removed when the
    /// system is dropped or the archive is refused) instead of the system's temporary one.
    pub fn open_in(path: &Path, parent: &Path) -> Result<System, SspError> {
        let unpacked = tempfile::Builder::new()
            .prefix("fopid-ssp-")
            .tempdir_in(parent)
            .map_err(|e| SspError::Read {
                path: path.to_path_buf(),
                message: format!("cannot create a temporary directory: {e}"),
            })?;
        fopid_importer::unpack_archive(path, unpacked.path(), &Default::default()).map_err(
            |source| SspError::Archive {
                path: path.to_path_buf(),
                source,
            },
        )?;
        let ssd_path = unpacked.path().join("SystemStructure.ssd");
        if let Ok(meta) = std::fs::metadata(&ssd_path) {
            ssd::check_ssd_size(meta.len())?;
        }
        let text = std::fs::read_to_string(&ssd_path).map_err(|e| SspError::Read {
            path: path.to_path_buf(),
            message: format!("cannot read SystemStructure.ssd from the archive: {e}"),
        })?;
        let structure = SystemStructure::parse(&text)?;
        Self::load(structure, unpacked)
    }

    fn load(structure: SystemStructure, unpacked: tempfile::TempDir) -> Result<System, SspError> {
        let mut fmus = Vec::new();
        let mut nodes = Vec::new();
        let mut slot_of: HashMap<(String, String), usize> = HashMap::new();
        let mut slot_names = Vec::new();
        for c in &structure.connections {
            let key = (c.start_element.clone(), c.start_connector.clone());
            if let std::collections::hash_map::Entry::Vacant(e) = slot_of.entry(key) {
                e.insert(slot_names.len());
                slot_names.push(format!("{}.{}", c.start_element, c.start_connector));
            }
        }
        for component in &structure.components {
            let fail = |error: String| SspError::Component {
                component: component.name.clone(),
                source_path: component.source.clone(),
                error,
            };
            let fmu_path = unpacked.path().join(&component.source);
            if !fmu_path.starts_with(unpacked.path()) || component.source.contains("..") {
                return Err(fail("the source leaves the archive".into()));
            }
            let fmu = Fmu::open(&fmu_path).map_err(|e| fail(e.to_string()))?;
            let md = fmu.model_description();
            let variable = |name: &str| {
                md.model_variables
                    .iter()
                    .position(|v| v.name == name)
                    .ok_or_else(|| fail(format!("the FMU has no variable {name}")))
            };
            let mut instance = fmu
                .instantiate(&component.name, false)
                .map_err(|e| fail(e.to_string()))?;
            for (name, value) in &component.parameters {
                let vr = md.model_variables[variable(name)?].value_reference;
                let result = match value {
                    ParameterValue::Real(x) => instance.set_real(&[vr], &[*x]),
                    ParameterValue::Integer(n) => instance.set_integer(&[vr], &[*n]),
                    ParameterValue::Boolean(b) => instance.set_boolean(&[vr], &[*b]),
                    ParameterValue::String(s) => instance.set_string(&[vr], &[s.as_str()]),
                };
                result.map_err(|e| fail(format!("parameter {name}: {e}")))?;
            }
            let mut outputs = Vec::new();
            for ((element, connector), &slot) in &slot_of {
                if element == &component.name {
                    let i = variable(connector)?;
                    let v = &md.model_variables[i];
                    if v.causality != Causality::Output {
                        return Err(fail(format!("{connector} is not an output of the FMU")));
                    }
                    outputs.push(Port {
                        vr: v.value_reference,
                        kind: v.variable_type,
                        slot,
                    });
                }
            }
            outputs.sort_by_key(|p| p.slot);
            let mut inputs = Vec::new();
            let mut input_indices = Vec::new();
            for c in structure
                .connections
                .iter()
                .filter(|c| c.end_element == component.name)
            {
                let i = variable(&c.end_connector)?;
                let v = &md.model_variables[i];
                if v.causality != Causality::Input {
                    return Err(fail(format!(
                        "{} is not an input of the FMU",
                        c.end_connector
                    )));
                }
                input_indices.push(i + 1);
                inputs.push(Port {
                    vr: v.value_reference,
                    kind: v.variable_type,
                    slot: slot_of[&(c.start_element.clone(), c.start_connector.clone())],
                });
            }
            // Direct feedthrough: some output depends on one of the connected inputs (an
            // output without a `dependencies` attribute depends on everything).
            let feedthrough = md
                .model_structure
                .outputs
                .iter()
                .any(|u| match &u.dependencies {
                    None => true,
                    Some(deps) => deps.iter().any(|d| input_indices.contains(d)),
                });
            let error_vr = md
                .co_simulation
                .as_ref()
                .filter(|cs| cs.model_identifier == fopid_fmu::variables::MODEL_IDENTIFIER)
                .and(md.model_variables.iter().find(|v| v.name == "error"))
                .map(|v| v.value_reference);
            nodes.push(Node {
                name: component.name.clone(),
                instance,
                outputs,
                inputs,
                feedthrough,
                error_vr,
            });
            fmus.push(fmu);
        }
        let order = feedthrough_order(&nodes, &structure);
        Ok(System {
            slots: vec![Signal::Real(0.0); slot_names.len()],
            structure,
            nodes,
            order,
            slot_names,
            _unpacked: unpacked,
            _fmus: fmus,
        })
    }

    /// `component.connector` of every connected output, in the order of [`Sample::values`].
    pub fn signal_names(&self) -> &[String] {
        &self.slot_names
    }

    fn fmi<T>(node: &Node, time: f64, r: Result<T, FmiError>) -> Result<T, SspError> {
        r.map_err(|error| SspError::Fmi {
            component: node.name.clone(),
            time,
            error,
        })
    }

    fn set_inputs(&mut self, i: usize, time: f64) -> Result<(), SspError> {
        let node = &mut self.nodes[i];
        for p in &node.inputs {
            let r = set_signal(p.kind, &mut node.instance, p.vr, self.slots[p.slot]);
            Self::fmi(node, time, r)?;
        }
        Ok(())
    }

    fn publish(&mut self, i: usize, time: f64) -> Result<(), SspError> {
        let node = &mut self.nodes[i];
        for p in &node.outputs {
            let r = signal_of(p.kind, &mut node.instance, p.vr);
            self.slots[p.slot] = Self::fmi(node, time, r)?;
        }
        Ok(())
    }

    /// Jacobi's exchange: every component sets the values transferred so far, then every
    /// component's outputs are read (and so transferred).
    fn jacobi_exchange(&mut self, time: f64) -> Result<(), SspError> {
        for i in 0..self.nodes.len() {
            self.set_inputs(i, time)?;
        }
        for i in 0..self.nodes.len() {
            self.publish(i, time)?;
        }
        Ok(())
    }

    /// Run `steps` steps of `h` from the SSD's start time with `coupling`, recording every
    /// `record_every` steps (0: only the last point).
    pub fn run(
        &mut self,
        coupling: Coupling,
        h: f64,
        steps: u64,
        record_every: u64,
    ) -> Result<SystemRun, SspError> {
        self.run_with(coupling, TimeBase::Exact, h, steps, record_every)
    }

    /// [`System::run`] with the communication points of `time_base`.
    pub fn run_with(
        &mut self,
        coupling: Coupling,
        time_base: TimeBase,
        h: f64,
        steps: u64,
        record_every: u64,
    ) -> Result<SystemRun, SspError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SspError::Settings(format!(
                "communication step h = {h} must be a positive finite number"
            )));
        }
        let order = match (&self.order, coupling) {
            (Ok(order), _) => order.clone(),
            (Err(why), Coupling::GaussSeidel) => return Err(SspError::Settings(why.clone())),
            // Jacobi needs no order: initialisation rounds go in document order.
            (Err(_), Coupling::Jacobi) => (0..self.nodes.len()).collect(),
        };
        let t0 = self.structure.start_time;
        let h_ns = (h * 1e9).round() as i64;
        let t0_ns = (t0 * 1e9).round() as i64;
        if time_base == TimeBase::Nanoseconds
            && (h_ns <= 0 || (h_ns as f64 * 1e-9 - h).abs() > 1e-15)
        {
            return Err(SspError::Settings(format!(
                "h = {h} s is not a whole number of nanoseconds"
            )));
        }
        let point = |n: u64| match time_base {
            TimeBase::Exact => t0 + n as f64 * h,
            TimeBase::Nanoseconds => (t0_ns + n as i64 * h_ns) as f64 / 1e9,
        };
        // The experiment's stop time: the end of the last step.
        let stop = point(steps);
        for i in 0..self.nodes.len() {
            let node = &mut self.nodes[i];
            let r = node.instance.setup_experiment(None, t0, Some(stop));
            Self::fmi(node, t0, r)?;
            let r = node.instance.enter_initialization_mode();
            Self::fmi(node, t0, r)?;
        }
        // Initial values. Gauss–Seidel: one pass in the feedthrough order, so every consumer
        // sees its producers' initial values. Jacobi (libcosim): one round per component of
        // (set every input, read every output, transfer), then, after initialisation, one more.
        match coupling {
            Coupling::GaussSeidel => {
                for &i in &order {
                    self.set_inputs(i, t0)?;
                    self.publish(i, t0)?;
                }
            }
            Coupling::Jacobi => {
                for _ in 0..self.nodes.len() {
                    self.jacobi_exchange(t0)?;
                }
            }
        }
        for i in 0..self.nodes.len() {
            let node = &mut self.nodes[i];
            let r = node.instance.exit_initialization_mode();
            Self::fmi(node, t0, r)?;
        }
        if coupling == Coupling::Jacobi {
            self.jacobi_exchange(t0)?;
        }
        let mut samples = Vec::new();
        let mut sums = vec![0.0_f64; self.nodes.len()];
        let record = |samples: &mut Vec<Sample>, time: f64, slots: &[Signal]| {
            samples.push(Sample {
                time,
                values: slots.iter().map(|s| s.as_f64()).collect(),
            });
        };
        for n in 0..steps {
            let time = point(n);
            let step = match time_base {
                TimeBase::Exact => h,
                TimeBase::Nanoseconds => point(n + 1) - time,
            };
            match coupling {
                Coupling::GaussSeidel => {
                    // A component without feedthrough publishes outputs that do not depend on
                    // its inputs, and may come before its producers in the order (the world
                    // before the controllers that drive it): it takes their values of this
                    // point once, just before the step.
                    for &i in &order {
                        if self.nodes[i].feedthrough {
                            self.set_inputs(i, time)?;
                        }
                        self.publish(i, time)?;
                    }
                    for i in 0..self.nodes.len() {
                        if !self.nodes[i].feedthrough {
                            self.set_inputs(i, time)?;
                        }
                    }
                }
                Coupling::Jacobi => {
                    for i in 0..self.nodes.len() {
                        self.set_inputs(i, time)?;
                    }
                }
            }
            for (node, sum) in self.nodes.iter_mut().zip(&mut sums) {
                if let Some(vr) = node.error_vr {
                    let mut e = [0.0];
                    let r = node.instance.get_real(&[vr], &mut e);
                    Self::fmi(node, time, r)?;
                    *sum += e[0] * e[0];
                }
            }
            if record_every > 0 && n % record_every == 0 {
                record(&mut samples, time, &self.slots);
            }
            for i in 0..self.nodes.len() {
                let node = &mut self.nodes[i];
                let r = node.instance.do_step(time, step, true);
                Self::fmi(node, time, r)?;
            }
            if coupling == Coupling::Jacobi {
                let after = point(n + 1);
                for i in 0..self.nodes.len() {
                    self.publish(i, after)?;
                }
            }
        }
        let end = point(steps);
        if coupling == Coupling::GaussSeidel {
            for &i in &order {
                self.set_inputs(i, end)?;
                self.publish(i, end)?;
            }
        }
        record(&mut samples, end, &self.slots);
        for node in &mut self.nodes {
            let r = node.instance.terminate();
            Self::fmi(node, end, r)?;
        }
        let last = self
            .slot_names
            .iter()
            .zip(&self.slots)
            .map(|(n, s)| (n.clone(), s.as_f64()))
            .collect();
        let ise = self
            .nodes
            .iter()
            .zip(&sums)
            .filter(|(node, _)| node.error_vr.is_some())
            .map(|(node, sum)| (node.name.clone(), sum * h))
            .collect();
        Ok(SystemRun {
            coupling,
            step_size: h,
            steps,
            samples,
            last,
            ise,
        })
    }
}

/// Components in an order where every feedthrough component comes after the components that
/// feed it; a loop of feedthrough components (an algebraic loop) is refused.
fn feedthrough_order(nodes: &[Node], structure: &SystemStructure) -> Result<Vec<usize>, String> {
    let index: HashMap<&str, usize> = nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.name.as_str(), i))
        .collect();
    // Edges producer → feedthrough consumer.
    let mut incoming = vec![0usize; nodes.len()];
    let mut edges = vec![Vec::new(); nodes.len()];
    for c in &structure.connections {
        let (from, to) = (
            index[c.start_element.as_str()],
            index[c.end_element.as_str()],
        );
        if nodes[to].feedthrough && from != to && !edges[from].contains(&to) {
            edges[from].push(to);
            incoming[to] += 1;
        }
    }
    let mut ready: Vec<usize> = (0..nodes.len()).filter(|&i| incoming[i] == 0).collect();
    ready.reverse();
    let mut order = Vec::new();
    while let Some(i) = ready.pop() {
        order.push(i);
        for &j in edges[i].iter().rev() {
            incoming[j] -= 1;
            if incoming[j] == 0 {
                ready.push(j);
            }
        }
    }
    if order.len() != nodes.len() {
        let stuck: Vec<&str> = (0..nodes.len())
            .filter(|i| !order.contains(i))
            .map(|i| nodes[i].name.as_str())
            .collect();
        return Err(format!(
            "the direct-feedthrough components {} form an algebraic loop, which a fixed-step \
             Gauss-Seidel master cannot order (use --coupling jacobi)",
            stuck.join(", ")
        ));
    }
    Ok(order)
}

/// File names of an SSP run's results.
pub const SIGNALS_FILE: &str = "signals.csv";
/// See [`SIGNALS_FILE`].
pub const SSP_SUMMARY_FILE: &str = "summary.json";

/// What `summary.json` of an SSP run holds.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SspSummary {
    /// The archive that was run.
    pub ssp: String,
    /// The system's name.
    pub system: String,
    /// The coupling.
    pub coupling: Coupling,
    /// h, s.
    pub step_size: f64,
    /// N.
    pub steps: u64,
    /// ISE of each FopidController component (eq. 27–28).
    pub ise: std::collections::BTreeMap<String, f64>,
    /// The final value of every connected output.
    pub last: std::collections::BTreeMap<String, f64>,
}

/// Run an `.ssp` for its default experiment (or `step_size` when given) and write
/// `signals.csv` (every `record_every` steps and the last point) and `summary.json` into
/// `out` atomically.
pub fn simulate_ssp(
    path: &Path,
    coupling: Coupling,
    step_size: Option<f64>,
    record_every: u64,
    out: &Path,
) -> Result<SspSummary, SspError> {
    let mut system = System::open(path)?;
    let s = &system.structure;
    let h = step_size.or(s.step_size).ok_or_else(|| {
        SspError::Settings(
            "the SSD gives no step size (an OSP FixedStepAlgorithm baseStepSize annotation): \
             give --step"
                .into(),
        )
    })?;
    let stop = s
        .stop_time
        .ok_or_else(|| SspError::Settings("the SSD's DefaultExperiment has no stopTime".into()))?;
    let steps = fopid_robot::scenario::whole_steps(stop - s.start_time, h).ok_or_else(|| {
        SspError::Settings(format!(
            "the experiment from {} to {stop} s is not a whole number of steps of {h} s",
            s.start_time
        ))
    })?;
    let run = system.run(coupling, h, steps, record_every)?;
    let io = |e: std::io::Error| SspError::Settings(format!("{}: {e}", out.display()));
    std::fs::create_dir_all(out).map_err(io)?;
    let mut csv = String::from("time");
    for name in system.signal_names() {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push('\n');
    for sample in &run.samples {
        fopid_output::csv_number(&mut csv, sample.time);
        for v in &sample.values {
            csv.push(',');
            fopid_output::csv_number(&mut csv, *v);
        }
        csv.push('\n');
    }
    fopid_output::write_atomic(&out.join(SIGNALS_FILE), csv).map_err(io)?;
    let summary = SspSummary {
        ssp: path.display().to_string(),
        system: system.structure.name.clone(),
        coupling,
        step_size: h,
        steps: run.steps,
        ise: run.ise.iter().cloned().collect(),
        last: run.last.iter().cloned().collect(),
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| SspError::Settings(format!("cannot write the summary: {e}")))?;
    fopid_output::write_atomic(&out.join(SSP_SUMMARY_FILE), json).map_err(io)?;
    Ok(summary)
}
