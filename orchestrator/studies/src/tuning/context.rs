//! The tuning context: what determines the cost of a PSO position besides the gains. It is
//! written into every checkpoint, and a resumed run must have the same one, so a checkpoint of
//! another problem is refused, naming every field that differs.
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use fopid_fmu::core::Parameters;
use serde_json::Value;

use super::TuneError;
use super::rules::RunRules;
use fopid_robot::cost::CostFunction;
use fopid_robot::scenario::{PlantKind, ResolvedScenario};

/// The parameters of one loop that the PSO does not tune, as JSON.
fn fixed_parameters(p: &Parameters) -> Value {
    let mut v = serde_json::to_value(p).expect("parameters serialise to JSON");
    if let Value::Object(m) = &mut v {
        for k in ["kp", "ki", "kd", "lambda", "mu"] {
            m.remove(k);
        }
    }
    v
}

/// The whole scenario (plant, reference, robot, initial state, limits, duration, step and any
/// other table that a plant reads; `robustness_specs`: its `[pso.robustness]` table with the
/// constraint handling, when it has one) except its description, its `[pso]` table (whose
/// settings are in the checkpoint's configuration and search space) and its controller tables, which
/// are replaced by the resolved non-tuned parameters of both loops (method and its
/// parameters, Ts, limits, …).
pub fn tuning_context(r: &ResolvedScenario) -> Value {
    let mut v = serde_json::to_value(&r.scenario).expect("a scenario serialises to JSON");
    if let Value::Object(m) = &mut v {
        for k in ["description", "pso"] {
            m.remove(k);
        }
        m.insert("velocity".into(), fixed_parameters(&r.velocity));
        m.insert("azimuth".into(), fixed_parameters(&r.azimuth));
        // `[pso.robustness]` and its handling decide which candidates run (absent without one).
        if let Some(check) = super::constraints::RobustnessCheck::from_scenario(r) {
            m.insert("robustness_specs".into(), check.context());
        }
    }
    v
}

/// `context` with the tuning's settings that change what an evaluation scores: a cost other
/// than the paper's ISE (`cost`), the run rules where they can fail a run (`run_rules`: a
/// scenario with a goal, or the rapier plant, which reports contacts) and the first particle's
/// start (`start`). Each is absent where it cannot matter, so a checkpoint of a run without
/// them keeps its context.
pub fn with_tuning_settings(
    mut context: Value,
    r: &ResolvedScenario,
    cost: &CostFunction,
    rules: RunRules,
    start: Option<&[f64]>,
) -> Value {
    if let Value::Object(m) = &mut context {
        if !cost.is_plain_ise() {
            m.insert(
                "cost".into(),
                serde_json::to_value(cost).expect("a cost function serialises to JSON"),
            );
        }
        if r.scenario.goal_point().is_some() || r.scenario.plant == PlantKind::Rapier {
            m.insert(
                "run_rules".into(),
                serde_json::to_value(rules).expect("run rules serialise to JSON"),
            );
        }
        if let Some(x) = start {
            m.insert("start".into(), x.into());
        }
    }
    context
}

/// `a.b.c → value` for every leaf of a JSON document.
fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) if !m.is_empty() => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        _ => {
            out.insert(prefix.to_owned(), v.clone());
        }
    }
}

/// Checks that a checkpoint's tuning context equals the current one; the error names every
/// field that differs.
pub fn check_context(
    path: &Path,
    checkpoint: Option<&Value>,
    current: &Value,
) -> Result<(), TuneError> {
    let Some(checkpoint) = checkpoint else {
        return Err(TuneError::Checkpoint {
            path: path.to_owned(),
            message: "it has no tuning context (it was not written by `fopid tune`); choose \
                      another output directory"
                .into(),
        });
    };
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    flatten("", checkpoint, &mut a);
    flatten("", current, &mut b);
    let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let show = |v: Option<&Value>| v.map_or("absent".to_owned(), |v| v.to_string());
    // Every field that differs (one change, such as the plant, can move several).
    let differences: Vec<String> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            format!(
                "scenario {k} is {} in the checkpoint but {} now",
                show(a.get(k)),
                show(b.get(k))
            )
        })
        .collect();
    if !differences.is_empty() {
        return Err(TuneError::Checkpoint {
            path: path.to_owned(),
            message: format!("it belongs to another run: {}", differences.join("; ")),
        });
    }
    Ok(())
}
