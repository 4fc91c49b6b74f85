//! Tuning for the costs of `[pso]` other than the ISE: the master's cost matches the same
//! cost summed independently over the recorded trajectory, pruning stays exact, and an
//! input constraint keeps the tuned peak input inside a 24 V motor's range.
//!
//! Simulation-heavy: run with `cargo test --release -p fopid-orchestrator --test suite cost::`.
use crate::common;

use fopid_cosim::master::{Controllers, RunOptions, from_scenario};
use fopid_pso::{NoObserver, Objective, Pso, PsoConfig};
use fopid_robot::cost::{
    ConstraintHandling, Constraints, CostFunction, Criterion, DEFAULT_PENALTY_WEIGHT,
    DEFAULT_SETTLING_BAND,
};
use fopid_robot::scenario::Scenario;
use fopid_studies::tuning::objective::{RobotObjective, gain_space};

fn itae_with_effort() -> CostFunction {
    CostFunction {
        criterion: Criterion::Itae,
        effort_weight: 1e-4,
        rate_weight: 1e-9,
        constraints: Constraints {
            max_abs_u: Some(40.0),
            max_overshoot: None,
            max_settling_time: None,
            settling_band: DEFAULT_SETTLING_BAND,
            handling: ConstraintHandling::Penalty,
            penalty_weight: DEFAULT_PENALTY_WEIGHT,
        },
    }
}

fn short_circular() -> fopid_robot::scenario::ResolvedScenario {
    let mut s = Scenario::load("circular").unwrap();
    s.duration = 1.0;
    s.resolve("circular").unwrap()
}

#[test]
fn the_masters_cost_is_the_trajectorys() {
    // Independent sum over the recorded rows (every step) of ITAE, effort and input rate, as
    // the cost module defines them: Σ t|e| h, Σ u² h, Σ (Δu/h)² h.
    let f = itae_with_effort();
    let resolved = short_circular();
    let h = resolved.scenario.communication_step;
    let mut master = from_scenario(&resolved, &Controllers::InProcess)
        .unwrap()
        .with_cost(f);
    let mut rows = Vec::new();
    let summary = master
        .run(RunOptions::default(), &mut |r| {
            rows.push((r.time, r.e_v, r.e_theta, r.u_r, r.u_l));
            Ok(())
        })
        .unwrap();
    rows.pop(); // the final row at T is not a step of the sum
    let (mut itae, mut effort, mut rate, mut peak) = (0.0, 0.0, 0.0, 0.0_f64);
    for (k, &(t, ev, et, ur, ul)) in rows.iter().enumerate() {
        itae += t * ev.abs() * h + t * et.abs() * h;
        effort += (ur * ur + ul * ul) * h;
        if k > 0 {
            let (_, _, _, pr, pl) = rows[k - 1];
            rate += (((ur - pr) / h).powi(2) + ((ul - pl) / h).powi(2)) * h;
        }
        peak = peak.max(ur.abs()).max(ul.abs());
    }
    let c = summary.cost.expect("a cost function was given");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
    assert!(close(c.tracking, itae), "{} vs {itae}", c.tracking);
    assert!(close(c.effort, effort), "{} vs {effort}", c.effort);
    assert!(close(c.input_rate, rate), "{} vs {rate}", c.input_rate);
    assert_eq!(c.max_abs_u, peak);
    let penalty = 100.0 * ((peak - 40.0) / 40.0).max(0.0);
    assert!(close(c.total, itae + 1e-4 * effort + 1e-9 * rate + penalty));
    // The ISE is computed as always beside it.
    let plain = from_scenario(&resolved, &Controllers::InProcess)
        .unwrap()
        .run(RunOptions::default(), &mut |_| Ok(()))
        .unwrap();
    assert_eq!(plain.ise.to_bits(), summary.ise.to_bits());
    assert!(plain.cost.is_none());
}

#[test]
fn a_cost_function_prunes_exactly() {
    let objective = RobotObjective::new(short_circular()).with_cost(itae_with_effort());
    let run = |prune: bool| {
        common::small_pruning_pso(prune, 1)
            .run(&objective, &mut NoObserver)
            .unwrap()
    };
    let (off, on) = (run(false), run(true));
    assert_eq!(on.best_cost.to_bits(), off.best_cost.to_bits());
    assert_eq!(on.state.positions, off.state.positions);
    assert!(on.counters.pruned > 0, "nothing was pruned");
    let again = objective.simulate(&on.best_position, None).unwrap();
    assert_eq!(objective.cost_of(&again).to_bits(), on.best_cost.to_bits());
    assert_ne!(
        on.best_cost.to_bits(),
        again.ise.to_bits(),
        "the ISE was minimised"
    );
    // A rejecting constraint fails an evaluation that breaks it.
    let strict = RobotObjective::new(short_circular()).with_cost(CostFunction {
        constraints: Constraints {
            max_abs_u: Some(1e-3),
            handling: ConstraintHandling::Reject,
            ..itae_with_effort().constraints
        },
        ..itae_with_effort()
    });
    let e = strict.evaluate(&on.best_position, f64::INFINITY);
    assert!(
        format!("{e:?}").contains("constraint violated: max |u|"),
        "{e:?}"
    );
}

#[test]
fn an_input_constraint_keeps_the_tuned_peak_in_the_motors_range() {
    // The paper's square path on the paper's plant, tuned with a small budget for ISE alone and
    // for ISE with an effort weight and max |u| ≤ 24 (a 24 V motor's supply) as a penalty.
    let resolved = Scenario::load("square").unwrap().resolve("square").unwrap();
    // Bounds around the scenario's hand-tuned gains (peak |u| 49 with them).
    let space = gain_space(
        [0.0, 0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.5],
        [100.0, 200.0, 1.5, 2.0, 1.5, 50.0, 10.0, 1.5, 3.0, 1.5],
        false,
    )
    .unwrap();
    let tune = |objective: &RobotObjective| {
        let pso = Pso::new(
            PsoConfig {
                seed: 3,
                particles: 10,
                iterations: 8,
                threads: 2,
                ..PsoConfig::default()
            },
            space.clone(),
        )
        .unwrap();
        let best = pso.run(objective, &mut NoObserver).unwrap().best_position;
        objective.simulate(&best, None).unwrap()
    };
    let plain = tune(&RobotObjective::new(resolved.clone()));
    let limited = tune(&RobotObjective::new(resolved).with_cost(CostFunction {
        criterion: Criterion::Ise,
        effort_weight: 1e-5,
        rate_weight: 0.0,
        constraints: Constraints {
            max_abs_u: Some(24.0),
            handling: ConstraintHandling::Penalty,
            ..itae_with_effort().constraints
        },
    }));
    println!(
        "square, 10 x 8: ISE tune peak |u| {:.1} (ISE {:.4}); constrained tune peak {:.1} (ISE {:.4})",
        plain.max_abs_u, plain.ise, limited.max_abs_u, limited.ise
    );
    assert!(limited.max_abs_u <= 24.0, "{}", limited.max_abs_u);
    assert!(
        plain.max_abs_u > 24.0,
        "the ISE alone already stayed in range: no test"
    );
}

#[test]
fn the_pso_table_names_its_cost_and_refuses_bad_values() {
    let base = fopid_robot::scenario::builtin("square").unwrap().toml;
    let with = |pso: &str| format!("{base}\n[pso]\n{pso}\n");
    let s = Scenario::from_toml(
        &with(
            "cost = \"itse\"\neffort_weight = 0.5\nmax_overshoot = 0.1\nconstraints = \"reject\"",
        ),
        "t.toml",
    )
    .unwrap();
    let f = s.pso.unwrap().cost_function();
    assert_eq!(f.criterion, Criterion::Itse);
    assert_eq!(f.effort_weight, 0.5);
    assert_eq!(f.constraints.max_overshoot, Some(0.1));
    assert_eq!(f.constraints.handling, ConstraintHandling::Reject);
    assert!(!f.is_plain_ise());
    for (pso, named) in [
        ("cost = \"mse\"", "mse"),
        ("effort_weight = -1.0", "effort_weight"),
        ("max_abs_u = 0.0", "max_abs_u"),
        ("settling_band = 1.0", "settling_band"),
        ("constraints = \"ignore\"", "ignore"),
    ] {
        let e = Scenario::from_toml(&with(pso), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(named), "{pso}: {e}");
    }
}
