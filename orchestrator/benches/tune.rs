//! Tuning performance figures: the paper-scale tuning run (Table 1: 40 particles × 60
//! iterations, circular scenario, the paper's plant, default bounds and seed) timed with 1 and
//! 2 threads, with and without exact pruning; then the cost of one 60 s evaluation with each
//! fractional method. A plain program (no criterion: one run is seconds, not microseconds).
//!
//! `cargo bench -p fopid-orchestrator --bench tune` (add `-- --quick` to skip the methods
//! table, `-- --plant rapier` to time the rapier plant instead of the paper's).
mod common;
use common::timed_tune;
use std::time::Instant;

use fopid_fmu::core::Method;
use fopid_pso::{NoObserver, Pso};
use fopid_robot::scenario::PlantKind;
use fopid_studies::tuning::objective::RobotObjective;
use fopid_studies::tuning::{TuneRequest, setup};

fn args(
    threads: usize,
    prune: bool,
    method: Option<Method>,
    plant: PlantKind,
) -> anyhow::Result<TuneRequest> {
    Ok(TuneRequest {
        method,
        ..common::circular(plant, threads, prune)?
    })
}

fn main() -> anyhow::Result<()> {
    let argv: Vec<String> = std::env::args().collect();
    let quick = argv.iter().any(|a| a == "--quick");
    let plant = match argv.iter().position(|a| a == "--plant") {
        Some(i) if argv.get(i + 1).map(String::as_str) == Some("rapier") => PlantKind::Rapier,
        _ => PlantKind::Paper,
    };

    println!(
        "paper-scale tune, circular, plant {plant:?}, 40 x 60, seed 0, default bounds, method 2"
    );
    println!(
        "threads prune   wall_s  evals/s  pruned_evals  failed  simulated_steps  steps_saved  \
         best_ISE"
    );
    let mut walls = Vec::new();
    for (threads, prune) in [(1, true), (2, true), (1, false), (2, false)] {
        let t = timed_tune(&args(threads, prune, None, plant)?)?;
        let (c, wall, steps) = (&t.result.counters, t.wall, t.steps);
        walls.push(wall);
        println!(
            "{threads:>7} {prune:>5} {wall:>8.2} {:>8.0} {:>13} {:>7} {:>16} {:>12} {:.6e}  \
             ({:.1} % of {} steps simulated)",
            c.evaluations as f64 / wall,
            c.pruned,
            c.failed,
            t.simulated_steps,
            c.steps_saved,
            t.result.best_cost,
            100.0 * t.simulated_steps as f64 / (c.evaluations * steps) as f64,
            c.evaluations * steps
        );
    }
    println!(
        "parallel efficiency (T1 / (2 T2)): pruning {:.2}, no pruning {:.2}; pruning speed-up: \
         {:.2}x (1 thread), {:.2}x (2 threads)",
        walls[0] / (2.0 * walls[1]),
        walls[2] / (2.0 * walls[3]),
        walls[2] / walls[0],
        walls[3] / walls[1]
    );
    if quick {
        return Ok(());
    }

    // One 60 s closed-loop run per method, with the gains the default tune finds.
    let s = setup(&args(0, true, None, plant)?)?;
    let pso = Pso::new(s.config, s.space)?;
    let best = pso
        .run(&RobotObjective::new(s.resolved), &mut NoObserver)?
        .best_position;
    println!("one 60 s evaluation (60 000 steps, both loops) with the tuned gains, per method:");
    for code in 1..=4 {
        let Ok(method) = Method::from_code(code) else {
            continue;
        };
        let s = setup(&args(1, true, Some(method), plant)?)?;
        let objective = RobotObjective::new(s.resolved);
        let reps = if code == 1 { 1 } else { 10 };
        let start = Instant::now();
        let mut summary = None;
        for _ in 0..reps {
            summary = Some(objective.simulate(&best, None));
        }
        let wall = start.elapsed().as_secs_f64() / reps as f64;
        match summary.expect("at least one run") {
            Ok(r) => println!(
                "  method {code} {method:?}: {:.4} s per evaluation ({:.2} µs/step), ISE_v {:.6e}, \
                 ISE_theta {:.6e}, stop {:?}",
                wall,
                1e6 * wall / r.steps.max(1) as f64,
                r.ise_v,
                r.ise_theta,
                r.stop
            ),
            Err(e) => println!("  method {code} {method:?}: failed: {e}"),
        }
    }
    Ok(())
}
