//! The co-simulation master: a fixed communication step h, two FOPID loops, one plant.
//!
//! # One step (t_n = n·h, computed as a product, never a running sum)
//! 1. plant outputs y(t_n) = (v, θ, ω, x, y);
//! 2. reference (v_d, θ_d) at t_n (path planning uses the position), then the navigator
//!    when the scenario navigates ([`fopid_navigation::navigator`]: map, planner, path
//!    follower, safety check on the newest scan), else the obstacle avoidance layer when the
//!    scenario has one ([`fopid_navigation::avoidance`], from the plant's range readings at t_n): one
//!    call of [`ReferenceLayer::step`], the code `Navigator.fmu` runs too;
//! 3. controller inputs: `velocity` gets (setpoint v_d, measurement v), `azimuth` gets
//!    (θ_d, θ) with `wrap_error` on;
//! 4. controller outputs u_v, u_φ (direct feedthrough: the control for the current sample);
//! 5. plant inputs u_r = u_v + u_φ, u_l = u_v − u_φ (eq. 16–17);
//! 6. fmi2DoStep(t_n, h) on every controller;
//! 7. the plant advances over [t_n, t_n + h] with u_r, u_l held.
//!
//! # Cost (eq. 27–28)
//! ISE_v = Σ_{n=0}^{N−1} e_v(t_n)² h and ISE_θ = Σ e_θ(t_n)² h: the rectangle rule over the
//! sampled errors, which is what a 1 ms sampled Simulink loop accumulates. e_v = v_d − v
//! (eq. 18), e_θ = θ_d − θ (eq. 19) wrapped to (−π, π] when the azimuth loop wraps. The
//! combined cost ISE = ISE_v + ISE_θ is ∫ (e_v² + e_θ²) dt of eq. 27–28.
//!
//! # Goal, collisions, clearance
//! A scenario's goal ([`fopid_robot::scenario::Scenario::goal_point`]) is judged at the end of the
//! run (its time limit): reached when the final position is within the tolerance; the time
//! from which the robot stayed within the tolerance is recorded too. Plants with obstacles report the
//! collision-start events and the minimum clearance ([`Plant::contacts`]).
//!
//! # Stopping
//! A non-finite value or a value beyond [`DivergenceLimits`] ends the run as *diverged*
//! (time and reason recorded); an optional cost bound ends it as soon as the partial ISE
//! exceeds it (ISE only grows, so the verdict "worse than the bound" is final). FMU errors
//! and plant errors end the run with an error carrying the FMU's logged message.
mod backend;
mod divergence;
mod fmu_controller;

pub use backend::{BackendError, ControllerBackend, InProcessController};
pub use fmu_controller::FmuController;

use fopid_navigation::Navigator;
use fopid_navigation::avoidance::Avoidance;
use fopid_robot::plant::{ContactSummary, Plant, PlantError, PlantOutputs};
use fopid_robot::reference::{Reference, ReferenceSample, wrap_angle};
use fopid_robot::reference_layer::{ReferenceLayer, goal_reached};
use fopid_robot::scenario::DivergenceLimits;

/// One recorded row of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepRecord {
    /// t_n, s.
    pub time: f64,
    /// Plant outputs at t_n.
    pub plant: PlantOutputs,
    /// Reference at t_n.
    pub reference: ReferenceSample,
    /// Velocity loop output u_v.
    pub u_v: f64,
    /// Azimuth loop output u_φ.
    pub u_phi: f64,
    /// Right wheel input u_r = u_v + u_φ (eq. 16).
    pub u_r: f64,
    /// Left wheel input u_l = u_v − u_φ (eq. 17).
    pub u_l: f64,
    /// e_v = v_d − v (eq. 18).
    pub e_v: f64,
    /// e_θ = θ_d − θ (eq. 19), wrapped if the azimuth loop wraps.
    pub e_theta: f64,
    /// True when the avoidance layer turned the robot away from the reference's bearing.
    pub avoiding: bool,
}

/// The goal verdict of a run (see the module docs); also the `goal` of a `summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GoalOutcome {
    /// The goal [x, y], m.
    pub position: [f64; 2],
    /// Tolerance, m.
    pub tolerance: f64,
    /// Final distance to the goal, m (NaN if the final state is not finite).
    pub distance: f64,
    /// Whether the final position is within the tolerance.
    pub reached: bool,
    /// The t_n from which the robot stayed within the tolerance up to the end, s (`None`
    /// when it ended outside).
    pub reached_at: Option<f64>,
    /// Why the goal counts as not reached (`None` when reached).
    pub reason: Option<String>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// All N steps done.
    Completed,
    /// A value became non-finite or left the bounds at `time`.
    Diverged {
        /// t_n at which it was detected, s.
        time: f64,
        /// What was out of bounds.
        reason: String,
    },
    /// The partial ISE exceeded [`RunOptions::cost_bound`] at `time`.
    CostBound {
        /// t_n after whose step the bound was exceeded, s.
        time: f64,
    },
    /// The robot stayed within the goal's tolerance for [`RunOptions::goal_hold`] (from `time`
    /// minus that hold on): the run ended early.
    GoalHeld {
        /// t_n at which the hold was complete, s.
        time: f64,
    },
    /// The navigator's map proves the goal unreachable for the robot's footprint.
    Unreachable {
        /// t_n at which it was found, s.
        time: f64,
        /// Why (the planner's verdict).
        reason: String,
    },
}

/// The two terms of the cost (eq. 27): serialised as the `ise_v` and `ise_theta` keys of
/// the summaries that carry them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ise {
    /// ISE of the velocity error, m²/s.
    pub ise_v: f64,
    /// ISE of the azimuth error, rad² s.
    pub ise_theta: f64,
}

impl Ise {
    /// ISE_v + ISE_θ (eq. 27–28).
    pub fn total(&self) -> f64 {
        self.ise_v + self.ise_theta
    }
}

impl From<&RunSummary> for Ise {
    fn from(s: &RunSummary) -> Self {
        Self {
            ise_v: s.ise_v,
            ise_theta: s.ise_theta,
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// ISE of the velocity error (eq. 27), m²/s.
    pub ise_v: f64,
    /// ISE of the azimuth error (eq. 27), rad² s.
    pub ise_theta: f64,
    /// ISE_v + ISE_θ (eq. 27–28).
    pub ise: f64,
    /// Distance of the final position from the reference's final point (the ideal robot's
    /// position for path tracking, the last waypoint for path planning), m; `None` if the
    /// final state is not finite.
    pub final_position_error: Option<f64>,
    /// Largest |u_r|, |u_l| seen.
    pub max_abs_u: f64,
    /// Communication steps completed.
    pub steps: u64,
    /// How the run ended.
    pub stop: Stop,
    /// The final plant outputs.
    pub final_outputs: PlantOutputs,
    /// Collisions and minimum clearance (plants with obstacles only).
    pub contacts: Option<ContactSummary>,
    /// The goal verdict (scenarios with a goal only).
    pub goal: Option<GoalOutcome>,
    /// What the navigator did (navigated runs only).
    pub navigation: Option<fopid_navigation::NavigationSummary>,
    /// The cost function's parts ([`Master::with_cost`] only).
    pub cost: Option<fopid_robot::cost::CostBreakdown>,
    /// For a diverged run, the time at which the diverging quantity crossed its limit,
    /// interpolated in log scale between the last two samples (s, ≤ the detection time of
    /// [`Stop::Diverged`]; continuous in the gains); `None` otherwise.
    pub divergence_crossing: Option<f64>,
}

/// Options of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Record every k-th step (0 = none); the final time T is always recorded when k > 0.
    pub record_every: u64,
    /// Stop as soon as the partial ISE (or the partial cost of [`Master::with_cost`])
    /// exceeds this.
    pub cost_bound: Option<f64>,
    /// End the run once the robot has stayed within the goal's tolerance for this long, s
    /// (a benchmark's "goal held"; a tuning run integrates its cost to T and leaves it `None`).
    pub goal_hold: Option<f64>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            record_every: 1,
            cost_bound: None,
            goal_hold: None,
        }
    }
}

/// Why a run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// A controller call failed (the message has the FMU's log).
    #[error("at t = {time} s: {source}")]
    Controller {
        /// t_n of the failing step, s.
        time: f64,
        /// The failure.
        #[source]
        source: BackendError,
    },
    /// The plant rejected a step.
    #[error("at t = {time} s: {source}")]
    Plant {
        /// t_n of the failing step, s.
        time: f64,
        /// The failure.
        #[source]
        source: PlantError,
    },
    /// The recorder failed (e.g. writing the CSV).
    #[error("at t = {time} s: writing the trajectory failed: {source}")]
    Record {
        /// t_n of the row, s.
        time: f64,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Bad master settings.
    #[error("{0}")]
    Setup(String),
}

/// A closed loop ready to run once.
pub struct Master {
    plant: Box<dyn Plant>,
    layer: ReferenceLayer,
    velocity: Box<dyn ControllerBackend>,
    azimuth: Box<dyn ControllerBackend>,
    h: f64,
    steps: u64,
    limits: DivergenceLimits,
    wrap_azimuth: bool,
    goal: Option<([f64; 2], f64)>,
    /// The plant's supply limit on the wheel inputs ([`Plant::input_limit`]).
    input_limit: Option<f64>,
    /// A cost function summed besides the ISE ([`Master::with_cost`]).
    cost: Option<fopid_robot::cost::CostFunction>,
}

impl std::fmt::Debug for Master {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Master")
            .field("velocity", &self.velocity.name())
            .field("azimuth", &self.azimuth.name())
            .field("h", &self.h)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// The pieces of a closed loop.
pub struct ClosedLoop {
    /// The plant, in its initial state.
    pub plant: Box<dyn Plant>,
    /// The reference, at time 0.
    pub reference: Reference,
    /// The velocity controller (setpoint v_d, measurement v).
    pub velocity: Box<dyn ControllerBackend>,
    /// The azimuth controller (setpoint θ_d, measurement θ).
    pub azimuth: Box<dyn ControllerBackend>,
    /// Communication step h, s.
    pub h: f64,
    /// Number of steps N.
    pub steps: u64,
    /// Divergence bounds.
    pub limits: DivergenceLimits,
    /// Whether e_θ is wrapped to (−π, π] (as the azimuth controller's `wrap_error`).
    pub wrap_azimuth: bool,
    /// The obstacle-avoidance layer on the reference (needs a plant with range sensors;
    /// inactive without readings).
    pub avoidance: Option<Avoidance>,
    /// The navigator (map, planner, path follower, safety check) on the reference; when
    /// present it replaces the avoidance layer's steering ([`fopid_navigation::navigator`]).
    pub navigator: Option<Navigator>,
    /// The goal ([x, y], tolerance) judged at the end of the run.
    pub goal: Option<([f64; 2], f64)>,
}

fn check_outputs(o: &PlantOutputs, l: &DivergenceLimits) -> Option<String> {
    if !o.is_finite() {
        return Some(format!("plant state is not finite: {o:?}"));
    }
    if o.v.abs() > l.max_speed {
        return Some(format!(
            "|v| = {} m/s exceeds max_speed = {}",
            o.v.abs(),
            l.max_speed
        ));
    }
    if o.omega.abs() > l.max_rate {
        return Some(format!(
            "|omega| = {} rad/s exceeds max_rate = {}",
            o.omega.abs(),
            l.max_rate
        ));
    }
    let d = o.x.abs().max(o.y.abs());
    if d > l.max_distance {
        return Some(format!(
            "position {d} m from the origin exceeds max_distance = {}",
            l.max_distance
        ));
    }
    None
}

fn check_controls(u_v: f64, u_phi: f64, l: &DivergenceLimits) -> Option<String> {
    for (name, u) in [("u_v", u_v), ("u_phi", u_phi)] {
        if !u.is_finite() {
            return Some(format!("controller output {name} = {u} is not finite"));
        }
        if u.abs() > l.max_control {
            return Some(format!(
                "|{name}| = {} exceeds max_control = {}",
                u.abs(),
                l.max_control
            ));
        }
    }
    None
}

impl Master {
    /// A master for this loop; checks h and N.
    pub fn new(parts: ClosedLoop) -> Result<Self, MasterError> {
        if !(parts.h.is_finite() && parts.h > 0.0) {
            return Err(MasterError::Setup(format!(
                "communication step h = {} must be a positive number of seconds",
                parts.h
            )));
        }
        if parts.steps == 0 {
            return Err(MasterError::Setup("the run needs at least one step".into()));
        }
        Ok(Master {
            cost: None,
            input_limit: parts.plant.input_limit(),
            plant: parts.plant,
            layer: ReferenceLayer::new(parts.reference, parts.avoidance, parts.navigator),
            velocity: parts.velocity,
            azimuth: parts.azimuth,
            h: parts.h,
            steps: parts.steps,
            limits: parts.limits,
            wrap_azimuth: parts.wrap_azimuth,
            goal: parts.goal,
        })
    }

    /// The wheel inputs of eq. 16–17 for the loop outputs, saturated at the plant's supply
    /// limit when it has one (a motor's ±V_max): what the plant's drivers are handed and what a
    /// trajectory records.
    fn wheel_inputs(&self, u_v: f64, u_phi: f64) -> (f64, f64) {
        let (u_r, u_l) = fopid_robot::plant::wheel_inputs(u_v, u_phi);
        match self.input_limit {
            None => (u_r, u_l),
            Some(limit) => (u_r.clamp(-limit, limit), u_l.clamp(-limit, limit)),
        }
    }

    /// Also sum `cost` over the run ([`fopid_robot::cost`]): it is reported in
    /// [`RunSummary::cost`] and it is what `cost_bound` stops on. The ISE is computed as
    /// always.
    pub fn with_cost(mut self, cost: fopid_robot::cost::CostFunction) -> Self {
        self.cost = Some(cost);
        self
    }

    /// Number of steps N.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Communication step h.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The plant, in its current state.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }

    /// The reference at t_n through the reference layer ([`ReferenceLayer::step`], with the
    /// plant's newest scan); the flag tells whether the navigator or the avoidance layer
    /// changed it.
    fn reference_at(&mut self, time: f64, o: &PlantOutputs) -> (ReferenceSample, bool) {
        let out = self.layer.step(time, o, self.plant.sensing().as_ref());
        (out.sample, out.steering)
    }

    fn errors(&self, r: &ReferenceSample, o: &PlantOutputs) -> (f64, f64) {
        let e_v = r.v_d - o.v;
        let raw = r.theta_d - o.theta;
        let e_theta = if self.wrap_azimuth {
            wrap_angle(raw)
        } else {
            raw
        };
        (e_v, e_theta)
    }

    fn controls(
        &mut self,
        time: f64,
        r: &ReferenceSample,
        o: &PlantOutputs,
    ) -> Result<(f64, f64), MasterError> {
        let u_v = self
            .velocity
            .evaluate(r.v_d, o.v)
            .map_err(|source| MasterError::Controller { time, source })?;
        let u_phi = self
            .azimuth
            .evaluate(r.theta_d, o.theta)
            .map_err(|source| MasterError::Controller { time, source })?;
        Ok((u_v, u_phi))
    }

    /// The row at t_n for the plant outputs `o` and the reference `r` at t_n: the errors
    /// (eq. 18–19), the loop outputs (the controllers evaluated, no step taken) and the wheel
    /// inputs (eq. 16–17).
    fn row(
        &mut self,
        time: f64,
        o: PlantOutputs,
        r: ReferenceSample,
        avoiding: bool,
    ) -> Result<StepRecord, MasterError> {
        let (e_v, e_theta) = self.errors(&r, &o);
        let (u_v, u_phi) = self.controls(time, &r, &o)?;
        let (u_r, u_l) = self.wheel_inputs(u_v, u_phi);
        Ok(StepRecord {
            time,
            plant: o,
            reference: r,
            u_v,
            u_phi,
            u_r,
            u_l,
            e_v,
            e_theta,
            avoiding,
        })
    }

    /// Run the N steps (or until a stop), handing recorded rows to `record`.
    /// No allocation per step with the paper's plant (the recorder decides what it does with
    /// a row).
    pub fn run(
        &mut self,
        options: RunOptions,
        record: &mut dyn FnMut(&StepRecord) -> std::io::Result<()>,
    ) -> Result<RunSummary, MasterError> {
        self.run_observed(options, &mut |r, _| record(r))
    }

    /// [`Master::run`] recording no row: only the summary, stopping at `cost_bound` when
    /// given ([`RunOptions::cost_bound`]).
    pub fn run_unrecorded(&mut self, cost_bound: Option<f64>) -> Result<RunSummary, MasterError> {
        let options = RunOptions {
            record_every: 0,
            cost_bound,
            goal_hold: None,
        };
        self.run(options, &mut |_| Ok(()))
    }

    /// [`Master::run`], also handing the recorder the plant in the state of the row (to read
    /// e.g. its range readings, [`Plant::sensing`]).
    pub fn run_observed(
        &mut self,
        options: RunOptions,
        record: &mut dyn FnMut(&StepRecord, &dyn Plant) -> std::io::Result<()>,
    ) -> Result<RunSummary, MasterError> {
        let h = self.h;
        let (mut sum_v, mut sum_theta) = (0.0_f64, 0.0_f64);
        let mut max_abs_u = 0.0_f64;
        let mut cost = self
            .cost
            .map(|f| fopid_robot::cost::CostAccumulator::new(f, h));
        let mut stop = Stop::Completed;
        let mut divergence_crossing = None;
        // The previous sample's outputs and controls (for the crossing's interpolation).
        let (mut outputs_before, mut controls_before) = (None, None);
        let mut done = 0_u64;
        let mut reached_at = None;
        let goal = self.goal;
        // Whether the robot is within the goal's tolerance at `time`, and since when.
        let mut check_goal = |time: f64, o: &PlantOutputs| -> Option<f64> {
            if let Some(goal) = goal {
                if goal_reached(goal, o) {
                    reached_at.get_or_insert(time);
                } else {
                    reached_at = None;
                }
            }
            reached_at
        };
        let emit =
            |rec: &StepRecord,
             plant: &dyn Plant,
             record: &mut dyn FnMut(&StepRecord, &dyn Plant) -> std::io::Result<()>| {
                record(rec, plant).map_err(|source| MasterError::Record {
                    time: rec.time,
                    source,
                })
            };
        for n in 0..self.steps {
            let time = n as f64 * h;
            let o = self.plant.outputs();
            if let Some(reason) = check_outputs(&o, &self.limits) {
                let after = divergence::output_ratio(&o, &self.limits);
                divergence_crossing = Some(divergence::crossing_time(
                    outputs_before.map(|p| divergence::output_ratio(&p, &self.limits)),
                    after,
                    time,
                    h,
                ));
                stop = Stop::Diverged { time, reason };
                break;
            }
            outputs_before = Some(o);
            if let (Some(since), Some(hold)) = (check_goal(time, &o), options.goal_hold)
                && time - since >= hold
            {
                stop = Stop::GoalHeld { time };
                break;
            }
            let (r, avoiding) = self.reference_at(time, &o);
            if let Some(reason) = self.layer.unreachable() {
                stop = Stop::Unreachable {
                    time,
                    reason: reason.to_string(),
                };
                break;
            }
            let rec = self.row(time, o, r, avoiding)?;
            if let Some(reason) = check_controls(rec.u_v, rec.u_phi, &self.limits) {
                let after = divergence::control_ratio(rec.u_v, rec.u_phi, &self.limits);
                divergence_crossing = Some(divergence::crossing_time(
                    controls_before
                        .map(|(u_v, u_phi)| divergence::control_ratio(u_v, u_phi, &self.limits)),
                    after,
                    time,
                    h,
                ));
                stop = Stop::Diverged { time, reason };
                break;
            }
            controls_before = Some((rec.u_v, rec.u_phi));
            let StepRecord {
                e_v,
                e_theta,
                u_r,
                u_l,
                ..
            } = rec;
            sum_v += e_v * e_v;
            sum_theta += e_theta * e_theta;
            max_abs_u = max_abs_u.max(u_r.abs()).max(u_l.abs());
            if let Some(acc) = &mut cost {
                acc.sample(time, [e_v, e_theta], [u_r, u_l]);
            }
            if options.record_every > 0 && n.is_multiple_of(options.record_every) {
                emit(&rec, self.plant.as_ref(), record)?;
            }
            for c in [&mut self.velocity, &mut self.azimuth] {
                c.do_step(time, h)
                    .map_err(|source| MasterError::Controller { time, source })?;
            }
            self.plant
                .advance(u_r, u_l, h)
                .map_err(|source| MasterError::Plant { time, source })?;
            done = n + 1;
            let partial = |cost: &Option<fopid_robot::cost::CostAccumulator>| match cost {
                Some(acc) => acc.partial(),
                None => (sum_v + sum_theta) * h,
            };
            if let Some(bound) = options.cost_bound
                && partial(&cost) > bound
            {
                stop = Stop::CostBound { time };
                break;
            }
        }
        let t_end = done as f64 * h;
        let o = self.plant.outputs();
        if stop == Stop::Completed {
            check_goal(t_end, &o);
            if let Some(reason) = check_outputs(&o, &self.limits) {
                divergence_crossing = Some(divergence::crossing_time(
                    outputs_before.map(|p| divergence::output_ratio(&p, &self.limits)),
                    divergence::output_ratio(&o, &self.limits),
                    t_end,
                    h,
                ));
                stop = Stop::Diverged {
                    time: t_end,
                    reason,
                };
            } else if options.record_every > 0 {
                // The final row at T: the state the last step reached, with the reference
                // and the controls for it (inputs set, no step taken).
                let (r, avoiding) = self.reference_at(t_end, &o);
                let rec = self.row(t_end, o, r, avoiding)?;
                emit(&rec, self.plant.as_ref(), record)?;
            }
        }
        let final_position_error = o.is_finite().then(|| {
            let (xt, yt) = self.layer.final_target(t_end, &o);
            (o.x - xt).hypot(o.y - yt)
        });
        for c in [&mut self.velocity, &mut self.azimuth] {
            c.terminate().map_err(|source| MasterError::Controller {
                time: t_end,
                source,
            })?;
        }
        let (ise_v, ise_theta) = (sum_v * h, sum_theta * h);
        let goal = self.goal.map(|(position, tolerance)| {
            let distance = (o.x - position[0]).hypot(o.y - position[1]);
            let reached = distance <= tolerance;
            let reason = (!reached).then(|| {
                let why = match &stop {
                    Stop::Completed => format!("at the time limit t = {t_end} s"),
                    Stop::Diverged { time, reason } => {
                        format!("the run diverged at t = {time} s ({reason})")
                    }
                    Stop::CostBound { time } => {
                        format!("the run stopped at the cost bound at t = {time} s")
                    }
                    Stop::GoalHeld { time } => {
                        format!("the run ended with the goal held at t = {time} s")
                    }
                    Stop::Unreachable { time, reason } => {
                        format!("the goal was found unreachable at t = {time} s ({reason})")
                    }
                };
                format!(
                    "goal not reached: {why}, the robot is {distance:.3} m from the goal \
                     ({}, {}), more than the tolerance {tolerance} m",
                    position[0], position[1]
                )
            });
            GoalOutcome {
                position,
                tolerance,
                distance,
                reached,
                reached_at: reached.then_some(reached_at).flatten(),
                reason,
            }
        });
        Ok(RunSummary {
            ise_v,
            ise_theta,
            ise: ise_v + ise_theta,
            final_position_error,
            max_abs_u,
            steps: done,
            stop,
            final_outputs: o,
            contacts: self.plant.contacts(),
            goal,
            navigation: self.layer.navigation_summary(),
            cost: cost.map(|acc| acc.finish()),
            divergence_crossing,
        })
    }
}

/// Which controller implementation closes the loops.
#[derive(Debug, Clone)]
pub enum Controllers {
    /// The controller core in this process (no FFI).
    InProcess,
    /// Two instances of an FMU through the importer.
    Fmu {
        /// The opened FMU.
        fmu: std::sync::Arc<fopid_importer::Fmu>,
        /// `loggingOn` for fmi2Instantiate.
        logging_on: bool,
    },
}

/// Build the closed loop of a resolved scenario: its plant in its initial state, its
/// reference, and the two controllers `velocity` and `azimuth`.
pub fn from_scenario(
    resolved: &fopid_robot::scenario::ResolvedScenario,
    controllers: &Controllers,
) -> Result<Master, MasterError> {
    let s = &resolved.scenario;
    let plant_error = |source| MasterError::Plant { time: 0.0, source };
    let plant: Box<dyn Plant> = match s.plant {
        fopid_robot::scenario::PlantKind::Paper => {
            Box::new(fopid_robot::plant::PaperRobot::new(s.robot, s.initial).map_err(plant_error)?)
        }
        fopid_robot::scenario::PlantKind::Rapier => {
            fopid_robot::plant::RapierRobot::check_at_rest(&s.initial).map_err(plant_error)?;
            Box::new(
                fopid_robot::plant::RapierRobot::new(&s.world_description())
                    .map_err(plant_error)?,
            )
        }
    };
    let (reference, avoidance, navigator) = ReferenceLayer::from_scenario(s, &plant.outputs())
        .map_err(|e| MasterError::Setup(e.to_string()))?
        .into_parts();
    // The experiment ends with the last communication step: the controllers' stop time, and
    // so the horizon their fast GL kernels are designed for (method 4, `fast_horizon` = 0).
    let stop_time = Some(resolved.stop_time());
    let make = |name: &str,
                params: &fopid_fmu::core::Parameters|
     -> Result<Box<dyn ControllerBackend>, MasterError> {
        let setup = |source| MasterError::Controller { time: 0.0, source };
        Ok(match controllers {
            Controllers::InProcess => {
                Box::new(InProcessController::new(name, params.clone(), stop_time).map_err(setup)?)
            }
            Controllers::Fmu { fmu, logging_on } => Box::new(
                FmuController::new(fmu, name, params, 0.0, stop_time, *logging_on)
                    .map_err(setup)?,
            ),
        })
    };
    Master::new(ClosedLoop {
        plant,
        reference,
        velocity: make("velocity", &resolved.velocity)?,
        azimuth: make("azimuth", &resolved.azimuth)?,
        h: s.communication_step,
        steps: resolved.steps,
        limits: s.limits,
        wrap_azimuth: resolved.azimuth.wrap_error,
        avoidance,
        navigator,
        goal: s.goal_point(),
    })
}
