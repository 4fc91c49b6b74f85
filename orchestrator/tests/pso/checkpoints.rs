//! Checkpoints: exact JSON round trips, resuming after an interrupted or SIGKILL'ed run to the
//! uninterrupted result, checkpoints of other runs and corrupt files refused; and what an
//! observer (the checkpoint writer is one) sees of every iteration.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::checkpoint::FORMAT;
use fopid_pso::{
    Checkpoint, CheckpointObserver, FnObserver, NoObserver, ObserverError, Progress, Pso,
    PsoConfig, PsoError, SearchSpace, VelocityInit,
};

use super::{PidIse, assert_identical, bits};
use crate::common::kill_at_checkpoint;

fn resumable_config() -> PsoConfig {
    PsoConfig {
        seed: 2024,
        particles: 12,
        iterations: 40,
        threads: 2,
        velocity_init: VelocityInit::Range { fraction: 0.2 },
        ..PsoConfig::default()
    }
}

#[test]
fn checkpoint_json_roundtrips_every_float_exactly() {
    let bench = Benchmark::new(Function::Ackley, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let r = pso.run(&bench, &mut NoObserver).unwrap();
    let json = fopid_pso::checkpoint::to_json(pso.config(), pso.space(), &r.state);
    let back = Checkpoint::from_json(&json, Path::new("test")).unwrap();
    for (a, b) in r.state.positions.iter().zip(&back.state.positions) {
        assert_eq!(bits(a), bits(b));
    }
    for (a, b) in r.state.velocities.iter().zip(&back.state.velocities) {
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(bits(&r.state.pbest_costs), bits(&back.state.pbest_costs));
    assert_eq!(r.state.rng_word_pos, back.state.rng_word_pos);
    assert_eq!(back.config, *pso.config());
    assert_eq!(back.format, FORMAT);
    // Awkward floats (subnormals, extremes, long mantissas) also round-trip bit for bit.
    let mut state = r.state.clone();
    let awkward = [
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        0.1 + 0.2,
        1.0 / 3.0,
        -2.2250738585072014e-308,
        9007199254740993.0,
    ];
    state.velocities[0][..awkward.len()].copy_from_slice(&awkward);
    let json = fopid_pso::checkpoint::to_json(pso.config(), pso.space(), &state);
    let back = Checkpoint::from_json(&json, Path::new("test")).unwrap();
    assert_eq!(bits(&back.state.velocities[0]), bits(&state.velocities[0]));
}

#[test]
fn resume_after_an_interrupted_run_is_bit_identical() {
    let bench = Benchmark::new(Function::Rosenbrock, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let full = pso.run(&bench, &mut NoObserver).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    // Stop the run after iteration 17 (the checkpoint of 17 is written first).
    let mut observers = (
        CheckpointObserver::new(&path),
        FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
            if p.record.iteration == 17 {
                Err("interrupted".into())
            } else {
                Ok(())
            }
        }),
    );
    let err = pso.run(&bench, &mut observers).unwrap_err();
    assert!(
        matches!(err, PsoError::Observer { iteration: 17, .. }),
        "{err}"
    );

    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.state.iteration, 17);
    // Resume with another thread count and pruning off: neither changes the result.
    let pso2 = Pso::new(
        PsoConfig {
            threads: 1,
            prune: false,
            ..resumable_config()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let state = ck.into_state_for(&pso2).unwrap();
    let resumed = pso2.run_from(state, &bench, &mut NoObserver).unwrap();
    assert_identical(&full, &resumed, "resumed vs uninterrupted");
    assert_eq!(resumed.history.len(), 40);
    assert_eq!(resumed.counters, full.counters);
}

/// Environment variable naming the checkpoint file of the child process.
const CHILD_ENV: &str = "FOPID_PSO_KILL_TEST_CHECKPOINT";

fn kill_test_objective() -> PidIse {
    PidIse::new()
}

fn kill_test_pso() -> Pso {
    Pso::new(
        PsoConfig {
            seed: 99,
            particles: 10,
            iterations: 40,
            threads: 2,
            ..PsoConfig::default()
        },
        PidIse::space(),
    )
    .unwrap()
}

/// The child process of [`killed_child_run_resumes_to_the_uninterrupted_result`], which runs it
/// with a checkpoint path in `FOPID_PSO_KILL_TEST_CHECKPOINT` and SIGKILLs it mid-way; slow
/// (sleeps 5 ms in every evaluation) so that the parent can. Run by hand with `--ignored` (the
/// variable unset, a temporary checkpoint), or left alone by a parent, it checks the property
/// the parent relies on: the slowed, checkpointed run ends with exactly the result of a plain
/// run, and its last checkpoint is the finished run.
#[test]
#[ignore = "child process of killed_child_run_resumes_to_the_uninterrupted_result"]
fn kill_test_child() {
    let scratch = tempfile::tempdir().unwrap();
    let path = std::env::var_os(CHILD_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| scratch.path().join("checkpoint.json"));
    let mut objective = kill_test_objective();
    objective.sleep = Some(Duration::from_millis(5));
    let pso = kill_test_pso();
    let r = pso
        .run(&objective, &mut CheckpointObserver::new(path.clone()))
        .unwrap();
    let plain = pso.run(&kill_test_objective(), &mut NoObserver).unwrap();
    assert_identical(&plain, &r, "checkpointed, slowed run vs plain run");
    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.state.iteration, 40, "last checkpoint");
    println!("child finished: best {}", r.best_cost);
}

#[test]
fn killed_child_run_resumes_to_the_uninterrupted_result() {
    let pso = kill_test_pso();
    let uninterrupted = pso.run(&kill_test_objective(), &mut NoObserver).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.json");
    // The child's full test name is its module path without the test binary's name (`suite`).
    let (_, module) = module_path!().split_once("::").unwrap();
    let name = format!("{module}::kill_test_child");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", &name, "--ignored", "--nocapture"])
        .env(CHILD_ENV, &path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for the checkpoint of iteration ≥ 5, then SIGKILL.
    kill_at_checkpoint(&mut child, &path, 5);

    // The file is a complete checkpoint (atomic replacement), written mid-run.
    let ck = Checkpoint::load(&path).unwrap();
    let k = ck.state.iteration;
    assert!((5..40).contains(&k), "killed at iteration {k}");
    let state = ck.into_state_for(&pso).unwrap();
    let resumed = pso
        .run_from(state, &kill_test_objective(), &mut NoObserver)
        .unwrap();
    assert_identical(&uninterrupted, &resumed, "resumed after SIGKILL");
    println!("child killed after iteration {k}; resumed run identical");
}

#[test]
fn checkpoint_of_another_run_is_rejected() {
    let bench = Benchmark::new(Function::Sphere, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let mut config = resumable_config();
    config.iterations = 3;
    Pso::new(config, bench.space().unwrap())
        .unwrap()
        .run(&bench, &mut CheckpointObserver::new(&path))
        .unwrap();
    // `iterations` differs (3 vs 40).
    let mismatch = |pso: &Pso| {
        Checkpoint::load(&path)
            .unwrap()
            .into_state_for(pso)
            .unwrap_err()
    };
    match mismatch(&pso) {
        PsoError::CheckpointMismatch { field, .. } => assert_eq!(field, "iterations"),
        e => panic!("unexpected {e}"),
    }
    let variants: Vec<(PsoConfig, SearchSpace, &str)> = vec![
        (
            PsoConfig {
                seed: 1,
                iterations: 3,
                ..resumable_config()
            },
            bench.space().unwrap(),
            "seed",
        ),
        (
            PsoConfig {
                particles: 13,
                iterations: 3,
                ..resumable_config()
            },
            bench.space().unwrap(),
            "particles",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(9, -100.0, 100.0).unwrap(),
            "dimension",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(10, -50.0, 100.0).unwrap(),
            "coordinate 0 (x0) bounds",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(10, -100.0, 100.0)
                .unwrap()
                .fix(4, 0.0)
                .unwrap(),
            "coordinate 4 (x4) fixed value",
        ),
    ];
    for (config, space, field) in variants {
        let other = Pso::new(config, space).unwrap();
        match mismatch(&other) {
            PsoError::CheckpointMismatch {
                field: f,
                checkpoint,
                current,
            } => {
                assert_eq!(f, field);
                assert_ne!(checkpoint, current);
            }
            e => panic!("unexpected {e}"),
        }
    }
    // The same configuration (threads and prune may differ) is accepted.
    let same = Pso::new(
        PsoConfig {
            iterations: 3,
            threads: 1,
            prune: false,
            ..resumable_config()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let state = Checkpoint::load(&path)
        .unwrap()
        .into_state_for(&same)
        .unwrap();
    assert_eq!(state.iteration, 3);
}

#[test]
fn corrupt_or_foreign_checkpoint_files_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let bench = Benchmark::new(Function::Sphere, 3);
    let pso = Pso::new(
        PsoConfig {
            particles: 4,
            iterations: 2,
            ..PsoConfig::default()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    pso.run(&bench, &mut CheckpointObserver::new(&path))
        .unwrap();
    let good = std::fs::read_to_string(&path).unwrap();

    let invalid = |text: &str| match Checkpoint::from_json(text, &path) {
        Err(PsoError::CheckpointInvalid { message, .. }) => message,
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted {text:.80}"),
    };
    assert!(invalid("not json").contains("not JSON"));
    assert!(invalid(&good[..good.len() / 2]).contains("not JSON"));
    assert!(invalid(r#"{"format":"something else","version":1}"#).contains("format"));
    let version = format!("\"version\":{}", fopid_pso::checkpoint::VERSION);
    assert!(invalid(&good.replacen(&version, "\"version\":99", 1)).contains("reads version 2"));
    // A checkpoint of the layout before infeasibility ranking is refused with what to do.
    let old = invalid(&good.replacen(&version, "\"version\":1", 1));
    assert!(old.contains("start a new run"), "{old}");
    // A cost that is neither a number nor "inf".
    let bad_cost = good.replacen("\"gbest_cost\":", "\"gbest_cost\":\"-inf\",\"x\":", 1);
    assert!(!invalid(&bad_cost).is_empty());

    // Internally inconsistent states are rejected before resuming.
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.positions[1][0] = 1e9; // outside ±100
    match ck.into_state_for(&pso) {
        Err(PsoError::CheckpointInvalid { message, .. }) => {
            assert!(message.contains("positions[1][0]"), "{message}")
        }
        other => panic!("unexpected {other:?}"),
    }
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.pbest_costs.pop();
    assert!(matches!(
        ck.into_state_for(&pso),
        Err(PsoError::CheckpointInvalid { .. })
    ));
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.gbest_cost *= 2.0;
    assert!(matches!(
        ck.into_state_for(&pso),
        Err(PsoError::CheckpointInvalid { .. })
    ));

    // A missing file is an I/O error naming the file.
    let missing = dir.path().join("nope.json");
    match Checkpoint::load(&missing) {
        Err(e @ PsoError::CheckpointIo { .. }) => assert!(e.to_string().contains("nope.json")),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn observer_sees_every_iteration_with_consistent_counts() {
    let bench = Benchmark::new(Function::Sphere, 5);
    let pso = Pso::new(
        PsoConfig {
            particles: 8,
            iterations: 12,
            seed: 5,
            ..PsoConfig::default()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let mut records = Vec::new();
    let mut obs = FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
        records.push(p.record.clone());
        assert_eq!(p.iterations, 12);
        assert_eq!(p.state.iteration, p.record.iteration);
        Ok(())
    });
    let r = pso.run(&bench, &mut obs).unwrap();
    assert_eq!(records, r.history);
    for (t, rec) in records.iter().enumerate() {
        assert_eq!(rec.iteration, t + 1);
        assert_eq!(rec.evaluations, 8 * (t as u64 + 1));
        assert_eq!(rec.completed, 8);
        // The global best never gets worse and is at most the iteration's mean.
        if t > 0 {
            assert!(rec.best_cost <= records[t - 1].best_cost);
        }
        assert!(rec.best_cost <= rec.mean_cost.unwrap());
    }
    assert_eq!(r.best_cost, records.last().unwrap().best_cost);
}
