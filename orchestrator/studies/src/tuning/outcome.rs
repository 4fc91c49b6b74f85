//! What a tuning reports about its answer: the fractional method each loop was tuned with and
//! where that choice came from ([`choose_methods`]), and the best run's outcome
//! ([`BestRunOutcome`]: the cost with its terms named, the goal, the clearance, the peak
//! input), which `fopid tune` prints, `summary.json` holds under `outcome` and the
//! `gains.toml` header names.
//!
//! # Which method
//! Each loop is tuned with, in this order of precedence: the request's method (`--method`),
//! the scenario's `[pso] method`, the loop's own `method` in the scenario's `[velocity]` /
//! `[azimuth]` table, else [`super::DEFAULT_METHOD`]. When a higher rule replaces a method the
//! scenario's controller table names, a note says so (printed, and kept in `summary.json`
//! under `methods.notes`).
use std::collections::BTreeMap;

use fopid_cosim::master::{RunSummary, Stop};
use fopid_fmu::core::{Method, ParameterError};
use fopid_robot::cost::{CostFunction, Criterion};
use fopid_robot::scenario::Scenario;
use serde::Serialize;

use super::JsonCost;
use super::rules::RunRules;

/// Where a loop's tuning method came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodSource {
    /// The request (`fopid tune --method`).
    Request,
    /// The scenario's `[pso] method`.
    PsoTable,
    /// The loop's `method` in the scenario's controller table.
    Scenario,
    /// Nothing named one: [`super::DEFAULT_METHOD`].
    Default,
}

impl MethodSource {
    /// How a message names the source.
    fn describe(self) -> &'static str {
        match self {
            MethodSource::Request => "--method",
            MethodSource::PsoTable => "[pso] method",
            MethodSource::Scenario => "the scenario's controller table",
            MethodSource::Default => "the default",
        }
    }
}

/// One loop's tuning method in a summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopMethod {
    /// The FMU `method` code.
    pub code: i32,
    /// Its name.
    pub name: &'static str,
    /// Where it came from.
    pub source: MethodSource,
    /// The method the scenario's table names for this loop, when it names one.
    pub scenario: Option<i32>,
}

impl LoopMethod {
    /// The method itself.
    pub fn method(&self) -> Method {
        Method::from_code(self.code).expect("a LoopMethod holds a valid code")
    }
}

/// The methods of both loops and why (module docs): `summary.json`'s `methods`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodChoice {
    /// The velocity loop's.
    pub velocity: LoopMethod,
    /// The azimuth loop's.
    pub azimuth: LoopMethod,
    /// Why a method the scenario names was not kept (empty when every one was).
    pub notes: Vec<String>,
}

/// A method's name as a summary writes it.
fn method_name(m: Method) -> &'static str {
    match m {
        Method::GrunwaldLetnikov => "GrunwaldLetnikov",
        Method::Oustaloup => "Oustaloup",
        Method::RefinedOustaloup => "RefinedOustaloup",
        Method::FastGrunwaldLetnikov => "FastGrunwaldLetnikov",
    }
}

/// The tuning method of each loop (module docs): `requested` (the request's), the `[pso]`
/// table's code, and the scenario's `[velocity]` / `[azimuth]` codes. An invalid code is the
/// core's error, naming where it came from.
pub fn choose_methods(
    requested: Option<Method>,
    pso_method: Option<i32>,
    scenario: &Scenario,
) -> Result<MethodChoice, (String, ParameterError)> {
    let table = pso_method
        .map(Method::from_code)
        .transpose()
        .map_err(|e| ("[pso] method".to_owned(), e))?;
    let mut notes = Vec::new();
    let mut one = |name: &str, own: Option<i32>| -> Result<LoopMethod, (String, ParameterError)> {
        let own_method = own
            .map(Method::from_code)
            .transpose()
            .map_err(|e| (format!("[{name}] method"), e))?;
        let (method, source) = match (requested, table, own_method) {
            (Some(m), _, _) => (m, MethodSource::Request),
            (None, Some(m), _) => (m, MethodSource::PsoTable),
            (None, None, Some(m)) => (m, MethodSource::Scenario),
            (None, None, None) => (super::DEFAULT_METHOD, MethodSource::Default),
        };
        if let Some(own) = own_method
            && own != method
        {
            notes.push(format!(
                "[{name}] method = {} ({}) in the scenario is replaced by {} ({}) from {} \
                 while tuning; gains.toml records method {}",
                own.code(),
                method_name(own),
                method.code(),
                method_name(method),
                source.describe(),
                method.code()
            ));
        }
        Ok(LoopMethod {
            code: method.code(),
            name: method_name(method),
            source,
            scenario: own,
        })
    };
    let velocity = one("velocity", scenario.velocity.method)?;
    let azimuth = one("azimuth", scenario.azimuth.method)?;
    Ok(MethodChoice {
        velocity,
        azimuth,
        notes,
    })
}

/// One named term of a cost, as it enters the sum: `weight · value` (no weight: the value
/// itself).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostTerm {
    /// `ise_v`, `ise_theta`, the criterion (`ise`, `iae`, `itae`, `itse`), `effort`,
    /// `input_rate` or `penalty`.
    pub name: &'static str,
    /// The term's weight (`effort_weight`, `rate_weight`), if it has one.
    pub weight: Option<f64>,
    /// The unweighted value.
    pub value: f64,
}

/// The terms of `cost` for `run`: ISE_v and ISE_θ for the paper's plain ISE (eq. 27–28),
/// else the criterion, the weighted effort and input rate (when weighted) and the penalty
/// (when there is one) of [`fopid_robot::cost`].
pub fn cost_terms(cost: &CostFunction, run: &RunSummary) -> Vec<CostTerm> {
    let term = |name, weight, value| CostTerm {
        name,
        weight,
        value,
    };
    let Some(parts) = run.cost.as_ref().filter(|_| !cost.is_plain_ise()) else {
        return vec![
            term("ise_v", None, run.ise_v),
            term("ise_theta", None, run.ise_theta),
        ];
    };
    let criterion = match cost.criterion {
        Criterion::Ise => "ise",
        Criterion::Iae => "iae",
        Criterion::Itae => "itae",
        Criterion::Itse => "itse",
    };
    let mut terms = vec![term(criterion, None, parts.tracking)];
    if cost.effort_weight > 0.0 {
        terms.push(term("effort", Some(cost.effort_weight), parts.effort));
    }
    if cost.rate_weight > 0.0 {
        terms.push(term("input_rate", Some(cost.rate_weight), parts.input_rate));
    }
    if parts.penalty > 0.0 {
        terms.push(term("penalty", None, parts.penalty));
    }
    terms
}

/// `ISE_v 6.2776e-5 + ISE_theta 1.7500e-8 = 6.277601e-5`, or `ITAE 1.2e-3 + effort
/// 0.01·4.5e2 = …`: the terms and the total (shortest round-trip form, so the header gives
/// the cost to the bit).
pub fn cost_text(terms: &[CostTerm], total: f64) -> String {
    let parts: Vec<String> = terms
        .iter()
        .map(|t| {
            let name = match t.name {
                "ise_v" => "ISE_v".to_owned(),
                "ise_theta" => "ISE_theta".to_owned(),
                "input_rate" => "input rate".to_owned(),
                n @ ("effort" | "penalty") => n.to_owned(),
                criterion => criterion.to_uppercase(),
            };
            match t.weight {
                Some(w) => format!("{name} {w}·{:.4e}", t.value),
                None => format!("{name} {:.4e}", t.value),
            }
        })
        .collect();
    format!("{} = {total:e}", parts.join(" + "))
}

/// The best gains' run, from the tuner's full re-simulation: `summary.json`'s `outcome`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BestRunOutcome {
    /// The cost minimised.
    pub cost: JsonCost,
    /// Its terms ([`cost_terms`]).
    pub terms: Vec<CostTerm>,
    /// The cost written out ([`cost_text`]).
    pub cost_text: String,
    /// How the run ended: `completed`, `diverged`, `cost bound` or `unreachable`.
    pub stop: &'static str,
    /// Whether the goal was reached (scenarios with a goal only).
    pub goal_reached: Option<bool>,
    /// The time from which the robot stayed within the goal's tolerance, s.
    pub time_to_goal: Option<f64>,
    /// Final distance to the goal, m.
    pub goal_distance: Option<f64>,
    /// Collision-start events (plants with obstacles only).
    pub collisions: Option<u64>,
    /// Smallest chassis–obstacle distance of the run, m (worlds with obstacles only).
    pub min_clearance: Option<f64>,
    /// The avoidance layer's safety margin, m (when on).
    pub safety_margin: Option<f64>,
    /// Largest |u_r|, |u_l|.
    pub max_abs_u: f64,
    /// Why this run would fail an evaluation ([`RunRules::violation`]; `None` when it passes).
    pub failure: Option<&'static str>,
}

impl BestRunOutcome {
    /// The outcome of `run` (scored `total` by `cost`) under `rules`, in `scenario`.
    pub fn of(
        run: &RunSummary,
        total: f64,
        cost: &CostFunction,
        rules: RunRules,
        scenario: &Scenario,
    ) -> Self {
        let terms = cost_terms(cost, run);
        let contacts = run.contacts.as_ref();
        BestRunOutcome {
            cost: JsonCost(total),
            cost_text: cost_text(&terms, total),
            terms,
            stop: match run.stop {
                Stop::Completed => "completed",
                Stop::Diverged { .. } => "diverged",
                Stop::CostBound { .. } => "cost bound",
                Stop::GoalHeld { .. } => "goal held",
                Stop::Unreachable { .. } => "unreachable",
            },
            goal_reached: run.goal.as_ref().map(|g| g.reached),
            time_to_goal: run.goal.as_ref().and_then(|g| g.reached_at),
            goal_distance: run.goal.as_ref().map(|g| g.distance),
            collisions: contacts.map(|c| c.collisions),
            min_clearance: contacts.map(|c| c.min_clearance).filter(|c| c.is_finite()),
            safety_margin: scenario.avoidance.map(|a| a.safety_margin),
            max_abs_u: run.max_abs_u,
            failure: rules.violation(run),
        }
    }

    /// One line for people: the goal, the clearance and the peak input, e.g. `goal reached at
    /// t = 41.3 s (0.052 m from it); min clearance 0.081 m (safety margin 0.05 m), 0
    /// collisions; max |u| = 24.1`.
    pub fn text(&self) -> String {
        let mut parts = Vec::new();
        match (self.goal_reached, self.time_to_goal, self.goal_distance) {
            (Some(true), Some(t), d) => parts.push(format!(
                "goal reached at t = {t} s ({:.3} m from it at the end)",
                d.unwrap_or(0.0)
            )),
            (Some(true), None, _) => parts.push("goal reached".to_owned()),
            (Some(false), _, d) => parts.push(format!(
                "goal NOT reached ({:.3} m from it at the end)",
                d.unwrap_or(f64::NAN)
            )),
            (None, ..) => {}
        }
        if let Some(c) = self.min_clearance {
            let margin = self
                .safety_margin
                .map_or(String::new(), |m| format!(" (safety margin {m} m)"));
            parts.push(format!("min clearance {c:.3} m{margin}"));
        }
        if let Some(n) = self.collisions {
            parts.push(format!("{n} collision(s)"));
        }
        parts.push(format!("max |u| = {:.4}", self.max_abs_u));
        if let Some(why) = self.failure {
            parts.push(format!("FAILS the tuning's rules: {why}"));
        }
        parts.join("; ")
    }
}

/// The comment lines at the top of a tuning's `gains.toml`: what was tuned, how, the best
/// cost with its terms named ([`cost_text`]), the best run's outcome and how to replay it.
pub fn gains_header(
    setup: &super::TuneSetup,
    request: &super::TuneRequest,
    outcome: &BestRunOutcome,
) -> String {
    let s = &setup.resolved.scenario;
    let (v, a) = (&setup.methods.velocity, &setup.methods.azimuth);
    let method = if v.code == a.code {
        format!("method {} ({})", v.code, v.name)
    } else {
        format!(
            "methods {} ({}) velocity, {} ({}) azimuth",
            v.code, v.name, a.code, a.name
        )
    };
    format!(
        "# fopid tune: scenario {}, plant {:?}, {method}, seed {}, {} particles × {} \
         iterations{}{}\n# best cost = {} (rectangle rule, h = {} s)\n# best run: {}\n\
         # use: fopid simulate --scenario {} --gains gains.toml\n",
        s.name,
        s.plant,
        setup.config.seed,
        setup.config.particles,
        setup.config.iterations,
        if request.integer_pid {
            ", integer PID (λ = μ = 1)"
        } else {
            ""
        },
        if setup.start.is_some() {
            ", started from given gains"
        } else {
            ""
        },
        outcome.cost_text,
        s.communication_step,
        outcome.text(),
        request.origin,
    )
}

/// Failed evaluations counted by reason, as `n× reason` joined by "; " (for a message).
pub fn failure_reasons(failures: &BTreeMap<String, u64>) -> String {
    let reasons: Vec<String> = failures
        .iter()
        .map(|(why, n)| format!("{n}× {why}"))
        .collect();
    reasons.join("; ")
}
