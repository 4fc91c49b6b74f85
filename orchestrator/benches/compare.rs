//! The Rust half of `benches/run.sh` (docs/benchmarks.md): every figure this workspace
//! produces for the side-by-side rows, written as JSON for `benches/report.py`.
//!
//! - row 1–2: the circular scenario (paper eq. 29, 60 000 steps of h = 1 ms) through our master
//!   with two instances of `FopidController.fmu` (the `.so`, through the importer's C ABI) and
//!   with the in-process controller core (no FFI), interleaved, median wall time of the step
//!   loop (no recording); also writes `cosim_setup.json` for `benches/fmpy_cosim.py` (same FMU,
//!   same parameters, same plant constants);
//! - row 4: the paper-scale tune (Table 1: 40 × 60, circular, seed 0, default bounds, the tuning
//!   default method) with 1 and 2 threads, pruning on and off, on the paper's plant and on the
//!   rapier world;
//! - row 5: our PSO on Sphere/Rosenbrock/Rastrigin/Ackley (10-D, 40 × 60, periodic), seeds 0..29,
//!   with the defaults and with pyswarms' settings (no clamp, U[0, 1) velocities);
//! - row 6: the rapier plant adapter (`RapierRobot::advance`) against `World::step` of the same
//!   world (the world-vs-bare-rapier2d part is the criterion bench `rapier-world/benches/obstacles.rs`);
//! - row 7: paper-scale tune wall time against the swarm size (10, 40, 160 particles).
//!
//! A plain program (one tune is seconds): `cargo bench -p fopid-orchestrator --bench compare --
//! --out DIR [--repeats R] [--tune-repeats T] [--quick]`. No figure is asserted: these are
//! benchmarks, the numbers go to the report.
mod common;
use common::timed_tune;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use serde_json::{Value, json};

use fopid_cosim::master::{self, Controllers, RunSummary};
use fopid_fmu::variables::Value as FmuValue;
use fopid_importer::Fmu;
use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::{NoObserver, Pso, PsoConfig, VelocityInit};
use fopid_robot::gains::fmu_parameters;
use fopid_robot::plant::{Plant, RapierRobot};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::PlantKind;
use fopid_robot::scenario::{ResolvedScenario, Scenario};
use fopid_studies::tuning::TuneRequest;
use rapier_world::{World, WorldDescription};

/// Median of a non-empty sample.
fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Options {
    out: PathBuf,
    repeats: usize,
    tune_repeats: usize,
    quick: bool,
}

fn parse() -> anyhow::Result<Options> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut o = Options {
        out: PathBuf::from("target/bench-results"),
        repeats: 7,
        tune_repeats: 3,
        quick: false,
    };
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .with_context(|| format!("{name} needs a value"))
        };
        match a.as_str() {
            "--out" => o.out = PathBuf::from(value("--out")?),
            "--repeats" => {
                o.repeats = value("--repeats")?
                    .parse()
                    .context("--repeats must be a positive integer")?
            }
            "--tune-repeats" => {
                o.tune_repeats = value("--tune-repeats")?
                    .parse()
                    .context("--tune-repeats must be a positive integer")?
            }
            "--quick" => o.quick = true,
            // cargo bench passes --bench to harness = false targets.
            "--bench" => {}
            other => bail!(
                "unknown argument {other:?} (expected --out DIR, --repeats R, --tune-repeats T, \
                 --quick)"
            ),
        }
    }
    if o.repeats == 0 || o.tune_repeats == 0 {
        bail!("--repeats and --tune-repeats must be at least 1");
    }
    Ok(o)
}

fn circular() -> anyhow::Result<ResolvedScenario> {
    Ok(Scenario::load("circular")?.resolve("circular")?)
}

fn run_loop(
    resolved: &ResolvedScenario,
    controllers: &Controllers,
) -> anyhow::Result<(f64, RunSummary)> {
    let mut m = master::from_scenario(resolved, controllers)?;
    let start = Instant::now();
    let summary = m.run_unrecorded(None)?;
    Ok((start.elapsed().as_secs_f64(), summary))
}

fn variables_json(p: &fopid_fmu::core::Parameters) -> Value {
    let (mut reals, mut ints, mut bools) = (
        serde_json::Map::new(),
        serde_json::Map::new(),
        serde_json::Map::new(),
    );
    for (var, value) in fmu_parameters(p) {
        let name = var.name.to_string();
        match value {
            FmuValue::Real(x) => reals.insert(name, json!(x)),
            FmuValue::Integer(n) => ints.insert(name, json!(n)),
            FmuValue::Boolean(b) => bools.insert(name, json!(b)),
        };
    }
    json!({"reals": reals, "integers": ints, "booleans": bools})
}

/// Rows 1 and 2: FMU vs in-process master, and the setup file for fmpy.
fn cosim(o: &Options) -> anyhow::Result<Value> {
    let resolved = circular()?;
    let fmu_path =
        fopid_ssp::package::package_fmu(&o.out).context("packaging FopidController.fmu")?;
    let fmu = Fmu::open(&fmu_path).with_context(|| format!("opening {}", fmu_path.display()))?;
    let via_fmu = Controllers::Fmu {
        fmu,
        logging_on: false,
    };
    let (mut t_fmu, mut t_core) = (Vec::new(), Vec::new());
    let (mut s_fmu, mut s_core) = (None, None);
    // One untimed warm-up of each, then interleaved timed runs.
    run_loop(&resolved, &via_fmu)?;
    run_loop(&resolved, &Controllers::InProcess)?;
    for _ in 0..o.repeats {
        let (t, s) = run_loop(&resolved, &via_fmu)?;
        t_fmu.push(t);
        s_fmu = Some(s);
        let (t, s) = run_loop(&resolved, &Controllers::InProcess)?;
        t_core.push(t);
        s_core = Some(s);
    }
    let (s_fmu, s_core) = (s_fmu.expect("repeats ≥ 1"), s_core.expect("repeats ≥ 1"));
    let steps = resolved.steps as f64;
    let s = &resolved.scenario;
    let ReferenceSpec::Circular { v_d, m } = s.reference.clone() else {
        bail!("the circular scenario has no circular reference");
    };
    let r = s.robot;
    let setup = json!({
        "fmu": fmu_path,
        "h": s.communication_step,
        "steps": resolved.steps,
        "reference": {"v_d": v_d, "m": m},
        "robot": {"M": r.mass, "Iv": r.inertia_v, "Iw": r.inertia_w, "l": r.l, "r": r.r,
                  "c": r.c, "k": r.k},
        "velocity": variables_json(&resolved.velocity),
        "azimuth": variables_json(&resolved.azimuth),
    });
    std::fs::write(
        o.out.join("cosim_setup.json"),
        serde_json::to_string_pretty(&setup)?,
    )?;
    let summary = |t: &[f64], s: &RunSummary| {
        let med = median(t);
        json!({"wall_s_all": t, "wall_s_median": med, "steps_per_s": steps / med,
               "ise_v": s.ise_v, "ise_theta": s.ise_theta, "steps": s.steps,
               "stop": format!("{:?}", s.stop),
               "final": {"x": s.final_outputs.x, "y": s.final_outputs.y,
                         "v": s.final_outputs.v, "theta": s.final_outputs.theta}})
    };
    let ratio = median(&t_fmu) / median(&t_core);
    eprintln!(
        "cosim: FMU {:.0} steps/s, in-process {:.0} steps/s, FFI ratio {ratio:.3}",
        steps / median(&t_fmu),
        steps / median(&t_core)
    );
    Ok(
        json!({"fmu": summary(&t_fmu, &s_fmu), "in_process": summary(&t_core, &s_core),
              "ffi_ratio": ratio, "repeats": o.repeats}),
    )
}

/// One paper-scale tune, timed, as JSON.
fn tune_once(args: &TuneRequest) -> anyhow::Result<Value> {
    let t = timed_tune(args)?;
    let (c, wall) = (&t.result.counters, t.wall);
    Ok(json!({
        "wall_s": wall,
        "evaluations": c.evaluations,
        "evals_per_s": c.evaluations as f64 / wall,
        "completed": c.completed,
        "pruned": c.pruned,
        "failed": c.failed,
        "steps_saved": c.steps_saved,
        "simulated_steps": t.simulated_steps,
        "steps_if_all_ran": c.evaluations * t.steps,
        "best_cost": t.result.best_cost,
    }))
}

/// Median over `repeats` tunes of the same configuration (the counters are deterministic).
fn tune(args: &TuneRequest, repeats: usize, label: &str) -> anyhow::Result<Value> {
    let mut walls = Vec::new();
    let mut last = Value::Null;
    for _ in 0..repeats {
        last = tune_once(args)?;
        walls.push(last["wall_s"].as_f64().expect("wall_s is a number"));
    }
    let med = median(&walls);
    let evals = last["evaluations"]
        .as_f64()
        .expect("evaluations is a number");
    last["wall_s"] = json!(med);
    last["wall_s_all"] = json!(walls);
    last["evals_per_s"] = json!(evals / med);
    last["threads"] = json!(args.threads);
    last["prune"] = json!(args.prune);
    let particles = args
        .particles
        .expect("the benchmark requests name their swarm");
    last["particles"] = json!(particles);
    eprintln!(
        "tune {label}: threads {} prune {} particles {}: {med:.2} s, best {:.6e}",
        args.threads,
        args.prune,
        particles,
        last["best_cost"].as_f64().unwrap_or(f64::NAN)
    );
    Ok(last)
}

/// Row 4 and row 7 (particles).
fn tuning(o: &Options) -> anyhow::Result<Value> {
    let mut paper = Vec::new();
    for (threads, prune) in [(1, true), (2, true), (1, false), (2, false)] {
        paper.push(tune(
            &common::circular(PlantKind::Paper, threads, prune)?,
            o.tune_repeats,
            "paper",
        )?);
    }
    let mut rapier = Vec::new();
    let rapier_cases: &[(usize, bool)] = if o.quick {
        &[]
    } else {
        &[(1, true), (2, true)]
    };
    for &(threads, prune) in rapier_cases {
        rapier.push(tune(
            &common::circular(PlantKind::Rapier, threads, prune)?,
            1,
            "rapier",
        )?);
    }
    let mut particles = Vec::new();
    for n in [10, 40, 160] {
        // 160 particles is 4× the work: one run (the time budget of a full report).
        let repeats = if n > 40 { 1 } else { o.tune_repeats };
        particles.push(tune(
            &TuneRequest {
                particles: Some(n),
                ..common::circular(PlantKind::Paper, 2, true)?
            },
            repeats,
            "paper",
        )?);
    }
    Ok(
        json!({"paper": paper, "rapier": rapier, "particles": particles,
              "repeats": o.tune_repeats}),
    )
}

/// Row 5: our PSO on the four functions, seeds 0..29, defaults and pyswarms-like settings.
fn pso_functions() -> anyhow::Result<Value> {
    let mut out = serde_json::Map::new();
    for (label, clamp, init) in [
        ("defaults", Some(0.5), VelocityInit::default()),
        ("pyswarms_settings", None, VelocityInit::Pyswarms),
    ] {
        let mut per = serde_json::Map::new();
        for f in [
            Function::Sphere,
            Function::Rosenbrock,
            Function::Rastrigin,
            Function::Ackley,
        ] {
            let bench = Benchmark::new(f, 10);
            let (mut best, mut walls) = (Vec::new(), Vec::new());
            for seed in 0..30 {
                let pso = Pso::new(
                    PsoConfig {
                        seed,
                        threads: 1,
                        velocity_clamp: clamp,
                        velocity_init: init,
                        ..PsoConfig::default()
                    },
                    bench.space()?,
                )?;
                let start = Instant::now();
                let r = pso.run(&bench, &mut NoObserver)?;
                walls.push(start.elapsed().as_secs_f64());
                best.push(r.best_cost);
            }
            per.insert(
                f.name().into(),
                json!({"median_best": median(&best), "best": best,
                       "wall_s_per_run": median(&walls), "bound": f.bound()}),
            );
        }
        out.insert(label.into(), Value::Object(per));
    }
    Ok(Value::Object(out))
}

/// Row 6 (adapter part): µs per step of `RapierRobot::advance` + `outputs` against
/// `World::step` + `pose`, same world and wheel inputs. The two advance through identical
/// states (the world is deterministic), in alternating batches of [`BATCH`] steps (order
/// swapped every pair), so both see the same load; medians over the batches.
fn rapier_adapter(o: &Options) -> anyhow::Result<Value> {
    const DT: f64 = 1e-3;
    const BATCH: usize = 200;
    let (u_r, u_l) = (1.2, 0.8);
    let desc = WorldDescription::benchmark();
    let pairs = 25 * o.repeats.max(2);
    let mut plant = RapierRobot::new(&desc)?;
    let mut world = World::new(&desc)?;
    let (mut t_plant, mut t_world) = (Vec::new(), Vec::new());
    let mut acc = 0.0;
    for i in 0..pairs {
        for which in [i % 2, 1 - i % 2] {
            let start = Instant::now();
            if which == 0 {
                for _ in 0..BATCH {
                    plant.advance(u_r, u_l, DT)?;
                    acc += plant.outputs().x;
                }
                t_plant.push(start.elapsed().as_secs_f64() / BATCH as f64);
            } else {
                for _ in 0..BATCH {
                    world.step(u_r, u_l, DT)?;
                    acc += world.pose().x;
                }
                t_world.push(start.elapsed().as_secs_f64() / BATCH as f64);
            }
        }
    }
    std::hint::black_box(acc);
    if plant.outputs().x.to_bits() != world.pose().x.to_bits() {
        bail!("the rapier plant and the world took different paths");
    }
    let ratio = median(&t_plant) / median(&t_world);
    eprintln!(
        "rapier adapter: plant {:.2} µs, world {:.2} µs per step, ratio {ratio:.3}",
        1e6 * median(&t_plant),
        1e6 * median(&t_world)
    );
    Ok(
        json!({"plant_us": 1e6 * median(&t_plant), "world_us": 1e6 * median(&t_world),
              "ratio": ratio, "batch_steps": BATCH, "batches": pairs}),
    )
}

fn write(dir: &Path, name: &str, v: &Value) -> anyhow::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(v)?)
        .with_context(|| format!("writing {}", path.display()))
}

fn main() -> anyhow::Result<()> {
    let o = parse()?;
    std::fs::create_dir_all(&o.out).with_context(|| format!("creating {}", o.out.display()))?;
    write(&o.out, "cosim.json", &cosim(&o)?)?;
    write(&o.out, "rapier_adapter.json", &rapier_adapter(&o)?)?;
    write(&o.out, "pso_functions.json", &pso_functions()?)?;
    write(&o.out, "tuning.json", &tuning(&o)?)?;
    Ok(())
}
