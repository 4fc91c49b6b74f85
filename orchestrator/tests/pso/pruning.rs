//! Exact pruning: an evaluation stopped once its partial cost exceeds the bound leaves the swarm's
//! path unchanged, on a PID loop and on the robot's closed loop (ISE, eq. 27–28).

use std::sync::atomic::Ordering;

use fopid_pso::{NoObserver, Pso, PsoConfig, PsoResult};

use super::{PidIse, bits};
use crate::common;

#[test]
fn pruning_leaves_the_swarm_path_unchanged_and_saves_steps() {
    let run = |prune: bool| {
        let objective = PidIse::new();
        let pso = Pso::new(
            PsoConfig {
                seed: 7,
                particles: 20,
                iterations: 25,
                prune,
                threads: 2,
                ..PsoConfig::default()
            },
            PidIse::space(),
        )
        .unwrap();
        let r = pso.run(&objective, &mut NoObserver).unwrap();
        (r, objective.steps_run.load(Ordering::Relaxed))
    };
    let (off, steps_off) = run(false);
    let (on, steps_on) = run(true);
    assert_eq!(off.counters.pruned, 0);
    assert!(on.counters.pruned > 0, "nothing was pruned");
    // Same positions, velocities, pbests, gbest, RNG positions and best-cost history.
    assert_eq!(bits(&on.best_position), bits(&off.best_position));
    assert_eq!(on.best_cost.to_bits(), off.best_cost.to_bits());
    assert_eq!(on.state.positions, off.state.positions);
    assert_eq!(on.state.velocities, off.state.velocities);
    assert_eq!(on.state.pbest_positions, off.state.pbest_positions);
    assert_eq!(bits(&on.state.pbest_costs), bits(&off.state.pbest_costs));
    assert_eq!(on.state.rng_word_pos, off.state.rng_word_pos);
    let best =
        |r: &PsoResult| -> Vec<u64> { r.history.iter().map(|h| h.best_cost.to_bits()).collect() };
    assert_eq!(best(&on), best(&off));
    // The saved steps are real: the objective ran exactly that many fewer steps.
    assert_eq!(steps_off - steps_on, on.counters.steps_saved);
    assert!(on.counters.steps_saved > 0);
    assert_eq!((on.counters.failed, off.counters.failed), (0, 0));
    assert!(
        off.best_cost.is_finite() && off.best_cost < 0.05,
        "{}",
        off.best_cost
    );
    println!(
        "pruning: {} of {} evaluations pruned, {} of {} steps saved ({:.0} %)",
        on.counters.pruned,
        on.counters.evaluations,
        on.counters.steps_saved,
        steps_off,
        100.0 * on.counters.steps_saved as f64 / steps_off as f64
    );
}

// ---------------------------------------------------------------------------------------------
// Robot objective (ISE of the closed loop, eq. 27–28)

fn short_circular() -> fopid_studies::tuning::objective::RobotObjective {
    let mut s = fopid_robot::scenario::Scenario::load("circular").unwrap();
    s.duration = 1.0;
    fopid_studies::tuning::objective::RobotObjective::new(s.resolve("circular").unwrap())
}

#[test]
fn robot_objective_prunes_exactly_and_reproduces_its_cost() {
    let objective = short_circular();
    let run = |prune: bool, threads: usize| {
        common::small_pruning_pso(prune, threads)
            .run(&objective, &mut NoObserver)
            .unwrap()
    };
    let off = run(false, 2);
    let on = run(true, 1);
    assert_eq!(bits(&on.best_position), bits(&off.best_position));
    assert_eq!(on.best_cost.to_bits(), off.best_cost.to_bits());
    assert_eq!(on.state.positions, off.state.positions);
    assert_eq!(bits(&on.state.pbest_costs), bits(&off.state.pbest_costs));
    assert!(on.counters.pruned > 0 && on.counters.steps_saved > 0);
    // The best cost is the master's ISE of a fresh run with the best gains (eq. 27–28).
    let summary = objective.simulate(&on.best_position, None).unwrap();
    assert_eq!(summary.ise.to_bits(), on.best_cost.to_bits());
    assert_eq!(summary.ise, summary.ise_v + summary.ise_theta);
    // Sampling floor: e_v(0) = v_d = 0.25 cannot be removed before the first step ends.
    assert!(summary.ise_v >= 0.25f64.powi(2) * 1e-3);
    println!(
        "robot (circular, 1 s): best ISE {:.4e}, {} of {} evaluations pruned, {} steps saved, \
         {} failed",
        on.best_cost,
        on.counters.pruned,
        on.counters.evaluations,
        on.counters.steps_saved,
        on.counters.failed
    );
}
