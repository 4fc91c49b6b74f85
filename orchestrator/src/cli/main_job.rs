//! `fopid` with no subcommand (`cargo run --release`): the main job.
//!
//! 1. packages the controller as `OUT/FopidController.fmu` ([`fopid_ssp::package`]);
//! 2. writes the scenario it runs, `OUT/scenario.toml`: the built-in `square_obstacles`
//!    (paper §7B-2's square path with a circle, a box and a triangle on it, in the rapier
//!    world, 200 s) plus a `[pso]` table sizing a short tuning run;
//! 3. tunes the ten FOPID gains by PSO through the tuner's library API
//!    ([`fopid_studies::tuning::tune`], in-process controllers, the rapier plant, seed 0) into
//!    `OUT/tune/` (`gains.toml`, `convergence.csv`, `checkpoint.json`, `summary.json`); a
//!    checkpoint of the same problem left by an interrupted run is resumed;
//! 4. simulates the tuned controllers **through the FMU** (the importer, the real C ABI) in
//!    the rapier world ([`fopid_cosim::simulation::simulate`]): `OUT/trajectory.csv` (a row every
//!    10 ms) and `OUT/summary.json`, and copies the gains to `OUT/gains.toml`;
//! 5. runs the scenario's own (hand-tuned) gains in-process as a baseline;
//! 6. renders the plots ([`fopid_cosim::plot`]): `xy.svg`, `errors.svg`, `torques.svg`,
//!    `ranges.svg`, `convergence.svg`, and the tuned loops in the frequency domain on the
//!    paper's linear plant with this robot ([`fopid_studies::loop_robustness::frequency`]):
//!    `bode_velocity.svg`, `bode_azimuth.svg`, `nyquist_velocity.svg`, `nyquist_azimuth.svg`
//!    and `frequency_response.csv` (the sampled loop responses);
//! 7. writes `OUT/replay.html`, the page that plays the tuned run ([`fopid_cosim::replay`]),
//!    and `OUT/main_job.json` and prints a short table (ISE_v, ISE_θ (eq. 27–28),
//!    collisions, minimum clearance, goal reached) and where the files are.
//!
//! The PSO budget ([`PARTICLES`] × [`ITERATIONS`]) is sized to take about two minutes on two
//! cores (see docs/main-job.md for the measured time). The hidden `--quick` flag (tests)
//! shrinks the scenario to [`QUICK_DURATION`] s and the swarm to 3 × 2.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use serde_json::json;

use crate::cli::simulate::{decimation, print_outcome};
use crate::cli::tune::tune_with_progress;
use fopid_cosim::master::{self, Controllers, Stop};
use fopid_cosim::plot::{Scene, plot_run};
use fopid_cosim::simulation::{SimulationRequest, SimulationSummary, simulate};
use fopid_importer::Fmu;
use fopid_robot::scenario::{self, Scenario};
use fopid_studies::tuning::{TuneOutcome, TuneRequest};

/// The built-in scenario of the main job.
pub const SCENARIO: &str = "square_obstacles";
/// Swarm size of the main job's PSO.
pub const PARTICLES: usize = 12;
/// Iterations of the main job's PSO.
pub const ITERATIONS: usize = 12;
/// Seed of the main job's PSO.
pub const SEED: u64 = 0;
/// Scenario duration with `--quick`, s.
pub const QUICK_DURATION: f64 = 10.0;

/// The `[pso]` table the main job adds to the scenario: Table 1's constants, and bounds
/// around the scenario's hand-tuned gains (wide enough to move each gain by a factor of
/// 3–10, narrow enough that a 100-evaluation swarm does not spend itself on unstable loops).
pub const PSO_TABLE: &str = r#"
# Added by the main job (`fopid` with no subcommand): a short PSO, Table 1's constants,
# bounds around the hand-tuned gains above.
[pso]
seed = 0
method = 2
[pso.bounds]
kp_v = [0.0, 100.0]
ki_v = [0.0, 400.0]
lambda_v = [0.1, 1.5]
kd_v = [0.0, 2.0]
mu_v = [0.1, 1.5]
kp_theta = [0.0, 50.0]
ki_theta = [0.0, 10.0]
lambda_theta = [0.1, 1.5]
kd_theta = [0.0, 5.0]
mu_theta = [0.1, 1.5]
"#;

/// Options of the main job (`fopid [--out DIR]`).
#[derive(Debug, Clone, clap::Args)]
pub struct MainJobArgs {
    /// Output directory of the main job (created if missing).
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// Worker threads (0 = one per core). They share the PSO's evaluations.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Tiny budget for tests: a 10 s scenario and a 3 × 2 swarm.
    #[arg(long, hide = true)]
    pub quick: bool,
}

/// The scenario file of the main job: the built-in text plus [`PSO_TABLE`] (and, with
/// `quick`, a shorter duration and `require_goal = false`).
pub fn scenario_text(quick: bool) -> anyhow::Result<String> {
    let builtin = scenario::builtin(SCENARIO)
        .with_context(|| format!("internal error: no built-in scenario {SCENARIO}"))?;
    let mut text = builtin.toml.to_owned();
    if quick {
        let mut replaced = false;
        text = text
            .lines()
            .map(|l| {
                if !replaced && l.trim_start().starts_with("duration") {
                    replaced = true;
                    format!("duration = {QUICK_DURATION:?} # --quick")
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        if !replaced {
            bail!("internal error: the built-in {SCENARIO} has no duration line");
        }
    }
    if quick {
        // The goal is the square's last waypoint (0, 0), back at the start after 16 m: a 10 s
        // run cannot reach it, so a tuning that requires it (the default, docs/tuning.md)
        // would fail every evaluation.
        text.push_str(&PSO_TABLE.replacen(
            "[pso]\n",
            "[pso]\nrequire_goal = false # --quick: the goal is out of reach in 10 s\n",
            1,
        ));
    } else {
        text.push_str(PSO_TABLE);
    }
    Scenario::from_toml(&text, "main job scenario")
        .context("internal error: the main job's scenario does not parse")?;
    Ok(text)
}

/// Tune into `tune_dir`, resuming a checkpoint of the same problem left by an interrupted run
/// (and starting afresh when the checkpoint belongs to another one).
fn tune(
    args: &MainJobArgs,
    scenario: &Scenario,
    scenario_file: &Path,
    tune_dir: &Path,
) -> anyhow::Result<TuneOutcome> {
    let (particles, iterations) = if args.quick {
        (3, 2)
    } else {
        (PARTICLES, ITERATIONS)
    };
    let request = |resume| TuneRequest {
        particles: Some(particles),
        iterations: Some(iterations),
        seed: Some(SEED),
        threads: args.threads,
        resume,
        ..TuneRequest::new(scenario.clone(), scenario_file.display().to_string())
    };
    let checkpoint = tune_dir.join("checkpoint.json");
    if checkpoint.exists() {
        match tune_with_progress(&request(true), tune_dir) {
            Ok(outcome) => return Ok(outcome),
            Err(e) => {
                eprintln!(
                    "not resuming {} ({e:#}); starting a new tuning run",
                    checkpoint.display()
                );
                std::fs::remove_file(&checkpoint)
                    .with_context(|| format!("removing {}", checkpoint.display()))?;
            }
        }
    }
    tune_with_progress(&request(false), tune_dir)
}

/// One table row from a `fopid simulate` summary or a baseline run.
#[derive(Debug, Clone, serde::Serialize)]
struct Row {
    label: String,
    ise_v: f64,
    ise_theta: f64,
    ise: f64,
    collisions: Option<u64>,
    min_clearance: Option<f64>,
    goal_reached: Option<bool>,
    note: Option<String>,
}

fn baseline(scenario: &Scenario, origin: &str) -> anyhow::Result<Row> {
    let resolved = scenario.clone().resolve(origin)?;
    let mut m = master::from_scenario(&resolved, &Controllers::InProcess)?;
    let s = m.run_unrecorded(None)?;
    Ok(Row {
        label: "scenario's hand-tuned gains (in-process)".into(),
        ise_v: s.ise_v,
        ise_theta: s.ise_theta,
        ise: s.ise,
        collisions: s.contacts.as_ref().map(|c| c.collisions),
        // Infinite without obstacles or walls: "-" in the table, null in main_job.json.
        min_clearance: s
            .contacts
            .as_ref()
            .map(|c| c.min_clearance)
            .filter(|c| c.is_finite()),
        goal_reached: s.goal.as_ref().map(|g| g.reached),
        note: match s.stop {
            Stop::Diverged { time, reason } => Some(format!("diverged at {time} s: {reason}")),
            _ => None,
        },
    })
}

fn row_from_summary(label: String, s: &SimulationSummary) -> Row {
    Row {
        label,
        ise_v: s.ise_terms.ise_v,
        ise_theta: s.ise_terms.ise_theta,
        ise: s.ise,
        collisions: s.collisions,
        min_clearance: s.min_clearance,
        goal_reached: s.goal_reached,
        note: s.reason.clone(),
    }
}

fn print_table(rows: &[Row]) {
    println!();
    println!(
        "{:<44} {:>11} {:>11} {:>11} {:>10} {:>14} {:>6}",
        "controller", "ISE_v", "ISE_theta", "ISE", "collisions", "clearance, m", "goal"
    );
    for r in rows {
        let opt = |v: Option<String>| v.unwrap_or_else(|| "-".into());
        println!(
            "{:<44} {:>11.4e} {:>11.4e} {:>11.4e} {:>10} {:>14} {:>6}",
            r.label,
            r.ise_v,
            r.ise_theta,
            r.ise,
            opt(r.collisions.map(|c| c.to_string())),
            opt(r.min_clearance.map(|c| format!("{c:.3}"))),
            opt(r
                .goal_reached
                .map(|g| if g { "yes" } else { "NO" }.to_string())),
        );
        if let Some(n) = &r.note {
            println!("{:<44} note: {n}", "");
        }
    }
}

/// Run the main job (see the module docs).
pub fn run(args: MainJobArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;

    let fmu = fopid_ssp::package::package_fmu(out)
        .with_context(|| format!("packaging FopidController.fmu into {}", out.display()))?;
    println!("[1/5] packaged {}", fmu.display());

    let scenario_file = out.join(fopid_cosim::simulation::SCENARIO_FILE);
    fopid_output::write_atomic(&scenario_file, scenario_text(args.quick)?)
        .with_context(|| format!("writing {}", scenario_file.display()))?;
    let scenario = Scenario::load(&scenario_file.display().to_string())?;
    println!(
        "[2/5] scenario {} ({}) -> {}",
        scenario.name,
        scenario.description,
        scenario_file.display()
    );

    let tune_dir = out.join("tune");
    let t_tune = Instant::now();
    println!(
        "[3/5] PSO tuning in the rapier world ({} particles x {} iterations, seed {SEED}) -> {}",
        if args.quick { 3 } else { PARTICLES },
        if args.quick { 2 } else { ITERATIONS },
        tune_dir.display()
    );
    let tuned = tune(&args, &scenario, &scenario_file, &tune_dir).context("tuning the gains")?;
    let tune_seconds = t_tune.elapsed().as_secs_f64();
    let gains = out.join("gains.toml");
    std::fs::copy(tune_dir.join("gains.toml"), &gains)
        .with_context(|| format!("copying the tuned gains to {}", gains.display()))?;
    let tune_summary = &tuned.summary;

    println!("[4/5] simulating the tuned controllers through the FMU in the rapier world");
    let t_sim = Instant::now();
    let origin = scenario_file.display().to_string();
    let resolved = scenario.clone().with_gains(&tuned.gains).resolve(&origin)?;
    let controllers = Controllers::Fmu {
        fmu: Fmu::open(&fmu).with_context(|| format!("opening FMU {}", fmu.display()))?,
        logging_on: log::log_enabled!(target: "fmu", log::Level::Debug),
    };
    let simulated = simulate(
        &SimulationRequest {
            resolved: &resolved,
            controllers: &controllers,
            controllers_label: format!("fmu:{}", fmu.display()),
            record_every: decimation(None, scenario.communication_step)?,
            format: fopid_cosim::trajectory::TrajectoryFormat::Csv,
            // OUT/scenario.toml stays the job's input (the scenario's own gains); the tuned
            // gains are OUT/gains.toml beside it.
            write_scenario: false,
        },
        out,
    )
    .context("simulating the tuned gains through the FMU")?;
    print_outcome(&simulated);
    let sim_seconds = t_sim.elapsed().as_secs_f64();
    let summary = &simulated.summary;
    let base = baseline(&scenario, &origin).context("running the scenario's own gains")?;

    let mut plots = plot_run(
        out,
        &Scene::from_scenario(&scenario),
        Some(&tune_dir.join("convergence.csv")),
    )
    .context("plotting")?;
    // The tuned loops in the frequency domain on the paper's linear plant with this robot
    // (`fopid robustness`'s pictures and table, without its Monte-Carlo).
    plots.extend(
        fopid_studies::loop_robustness::FrequencyPictures::new(
            &scenario.name,
            &resolved.scenario.robot,
            &resolved.velocity,
            &resolved.azimuth,
        )
        .write(out)
        .context("drawing the tuned loops' frequency responses")?,
    );
    println!(
        "[5/5] plots: {}",
        plots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );

    // The page that plays the tuned run (not listed in main_job.json, which keeps its keys).
    let replay = crate::cli::view::write_page(out, &resolved.scenario)?;

    let tuned = row_from_summary(
        format!(
            "PSO-tuned FOPID ({} evaluations, via FMU)",
            tune_summary.evaluations
        ),
        summary,
    );
    let rows = vec![base, tuned];
    let wall = start.elapsed().as_secs_f64();
    let report = json!({
        "scenario": scenario.name,
        "quick": args.quick,
        "pso": {"particles": tune_summary.budget.particles, "iterations": tune_summary.budget.iterations,
                "seed": SEED, "evaluations": tune_summary.evaluations,
                "pruned_evaluations": tune_summary.pruned_evaluations,
                "best_cost": tune_summary.best_cost, "threads": tune_summary.threads},
        "rows": rows,
        "tune_seconds": tune_seconds,
        "simulate_seconds": sim_seconds,
        "wall_seconds": wall,
        "files": {
            "fmu": fmu, "scenario": scenario_file, "gains": gains,
            "trajectory": out.join("trajectory.csv"), "summary": out.join("summary.json"),
            "tuning": tune_dir, "plots": plots,
        },
    });
    let report_path = out.join("main_job.json");
    fopid_output::write_atomic(&report_path, serde_json::to_string_pretty(&report)? + "\n")
        .with_context(|| format!("writing {}", report_path.display()))?;

    print_table(&rows);
    println!();
    println!("tuning {tune_seconds:.1} s, FMU simulation {sim_seconds:.1} s, total {wall:.1} s");
    println!("files in {}:", out.display());
    for (what, p) in [
        ("FMU", fmu.clone()),
        ("scenario", scenario_file.clone()),
        ("tuned gains", gains.clone()),
        ("trajectory", out.join("trajectory.csv")),
        ("summary", out.join("summary.json")),
        ("PSO run", tune_dir.clone()),
        ("this table", report_path.clone()),
        ("replay page", replay.path.clone()),
    ] {
        println!("  {what:<12} {}", p.display());
    }
    for p in &plots {
        println!("  {:<12} {}", "plot", p.display());
    }
    Ok(())
}
