//! `fopid reproduce`: the paper's five experiments (§7: circular, linear, sinusoidal, bending,
//! square), on the paper's plant and in the rapier world, with
//! - the paper's Table 2 gains in the 1 ms sampled loop (they diverge: when and why);
//! - PSO-tuned FOPID and PSO-tuned integer PID (`--pid`: λ = μ = 1), the same budget
//!   (Table 1: 40 particles × 60 iterations) and the same seeds, N seeds each;
//! - the paper's reported ISE values (§7) beside them.
//!
//! ```text
//! fopid reproduce --out DIR [--seeds N] [--plants paper,rapier] [--scenarios a,b]
//!                 [--particles N] [--iterations N] [--threads N] [--report-only]
//! ```
//! Every tuning is a [`crate::cli::tune::run`] into `DIR/runs/PLANT/SCENARIO/MODE/seedS/`; a
//! run with a `summary.json` is done and reused, a run with only a `checkpoint.json` (killed)
//! is resumed, so the command can be interrupted and restarted at any time. Order: plant by
//! plant, then seed by seed (all scenarios and both modes for seed 0, then seed 1, …), so a
//! partial run has comparable FOPID/PID pairs. The rapier variant of a scenario is its
//! built-in text with `plant = "rapier"` (written to `DIR/scenarios/`).
//!
//! Output: `DIR/reproduction.json` (every run, the Table 2 runs, the medians and ranges) and
//! `DIR/reproduction.md` (the table, the verdict FOPID vs PID, and per experiment a plot of
//! the best cost per iteration of every seed, `DIR/plots/PLANT_SCENARIO_convergence.svg`),
//! rewritten after every finished tuning.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;
use serde_json::{Value, json};

use crate::cli::tune::TuneArgs;
use crate::gains::LoopGains;
use crate::master::{self, Controllers, RunOptions, Stop};
use crate::plot::{ConvergenceRow, convergence_from_csv};
use crate::scenario::{self, PlantKind, Scenario};

/// The paper's five experiments (§7), in its order.
pub const EXPERIMENTS: [&str; 5] = ["circular", "linear", "sinusoidal", "bending", "square"];

/// The paper's reported ISE_v and ISE_θ (§7) per experiment.
pub const PAPER_ISE: [(&str, f64, f64); 5] = [
    ("circular", 1.3e-3, 1e-3),
    ("linear", 1e-3, 4.5e-3),
    ("sinusoidal", 1e-3, 0.8e-3),
    ("bending", 1.15e-3, 1e-3),
    ("square", 1e-3, 2.3),
];

/// Arguments of `fopid reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// Output directory (created if missing; an existing one is resumed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seeds per experiment, plant and mode (seeds 0 … N−1).
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub seeds: u64,
    /// Plants, comma-separated (paper, rapier).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "paper,rapier",
        value_delimiter = ','
    )]
    pub plants: Vec<String>,
    /// Experiments, comma-separated (default: all five).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub scenarios: Vec<String>,
    /// Swarm size (paper Table 1: 40).
    #[arg(long, value_name = "N", default_value_t = 40)]
    pub particles: usize,
    /// Iterations (paper Table 1: 60).
    #[arg(long, value_name = "N", default_value_t = 60)]
    pub iterations: usize,
    /// Worker threads per tuning (0 = one per core).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Do not tune: only (re)write the report from the finished runs in DIR.
    #[arg(long)]
    pub report_only: bool,
}

/// One finished tuning, read back from its `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TunedRun {
    /// `paper` or `rapier`.
    pub plant: String,
    /// Experiment name.
    pub scenario: String,
    /// `fopid` or `pid`.
    pub mode: String,
    /// PSO seed.
    pub seed: u64,
    /// ISE_v of the best gains (eq. 27), m²/s.
    pub ise_v: f64,
    /// ISE_θ of the best gains (eq. 27), rad²·s.
    pub ise_theta: f64,
    /// Evaluations of the run.
    pub evaluations: u64,
    /// Wall time of the last invocation, s.
    pub wall_seconds: f64,
    /// The best position (gains), by coordinate name.
    pub gains: Value,
    /// The run directory.
    pub dir: PathBuf,
}

/// The paper's Table 2 gains in the sampled loop of one experiment and plant.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Run {
    /// `paper` or `rapier`.
    pub plant: String,
    /// Experiment name.
    pub scenario: String,
    /// Whether the run diverged (or the plant failed).
    pub diverged: bool,
    /// t_n at which divergence was detected, s.
    pub time: Option<f64>,
    /// What went out of bounds.
    pub reason: Option<String>,
    /// ISE_v up to the end or the divergence.
    pub ise_v: f64,
    /// ISE_θ up to the end or the divergence.
    pub ise_theta: f64,
}

/// Median and range of some values.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// How many values.
    pub n: usize,
}

/// The median and range of `v` (`None` when empty or not all finite).
pub fn spread(v: &[f64]) -> Option<Spread> {
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    Some(Spread {
        median,
        min: s[0],
        max: s[n - 1],
        n,
    })
}

fn parse_plant(s: &str) -> anyhow::Result<PlantKind> {
    match s.trim() {
        "paper" => Ok(PlantKind::Paper),
        "rapier" => Ok(PlantKind::Rapier),
        other => bail!("--plants: unknown plant {other:?} (the plants are paper, rapier)"),
    }
}

fn plant_name(p: PlantKind) -> &'static str {
    match p {
        PlantKind::Paper => "paper",
        PlantKind::Rapier => "rapier",
    }
}

/// The scenario text of `name` for `plant`: the built-in text, with `plant = "rapier"` for
/// the rapier world.
pub fn scenario_text(name: &str, plant: PlantKind) -> anyhow::Result<String> {
    let b = scenario::builtin(name).with_context(|| {
        format!(
            "--scenarios: unknown experiment {name:?} (the experiments are {})",
            EXPERIMENTS.join(", ")
        )
    })?;
    let line = format!("plant = \"{}\"", plant_name(plant));
    let mut found = false;
    let mut text: String = b
        .toml
        .lines()
        .map(|l| {
            if !found && l.trim_start().starts_with("plant") && l.contains('=') {
                found = true;
                line.clone()
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    if !found {
        text = format!("{line}\n{text}");
    }
    text.push('\n');
    let s = Scenario::from_toml(&text, name)?;
    if s.plant != plant {
        bail!("internal error: scenario {name} did not take plant {plant:?}");
    }
    Ok(text)
}

/// Table 2 in the experiment's 1 ms loop: the scenario's controller settings (Oustaloup),
/// Table 2's ten gains, no derivative filter (the paper's controller), in-process.
fn table2(text: &str, name: &str, plant: PlantKind) -> anyhow::Result<Table2Run> {
    let scenario = Scenario::from_toml(text, name)?;
    let mut resolved = scenario.resolve(name)?;
    let g = LoopGains::PAPER_TABLE2;
    for (p, l) in [
        (&mut resolved.velocity, &g.velocity),
        (&mut resolved.azimuth, &g.azimuth),
    ] {
        p.kp = l.kp;
        p.ki = l.ki;
        p.lambda = l.lambda;
        p.kd = l.kd;
        p.mu = l.mu;
        p.derivative_filter = 0.0;
    }
    let run = master::from_scenario(&resolved, &Controllers::InProcess).and_then(|mut m| {
        m.run(
            RunOptions {
                record_every: 0,
                cost_bound: None,
            },
            &mut |_| Ok(()),
        )
    });
    let (diverged, time, reason, ise_v, ise_theta) = match run {
        Ok(s) => match s.stop {
            Stop::Diverged { time, reason } => {
                (true, Some(time), Some(reason), s.ise_v, s.ise_theta)
            }
            _ => (false, None, None, s.ise_v, s.ise_theta),
        },
        Err(e) => (true, None, Some(e.to_string()), f64::NAN, f64::NAN),
    };
    Ok(Table2Run {
        plant: plant_name(plant).into(),
        scenario: name.into(),
        diverged,
        time,
        reason,
        ise_v,
        ise_theta,
    })
}

/// The sampled stability limit of a P velocity loop on the paper's plant (docs/scenarios.md):
/// v_{n+1} = Φ v_n + Γ u_n with Φ = e^{a1 h}, Γ = 2 b1 (e^{a1 h} − 1)/a1 (ZOH of eq. 14
/// row 1, u_r = u_l = u); the pole Φ − Γ Kp leaves the unit circle at Kp = (1 + Φ)/Γ.
pub fn sampled_kp_limit(a1: f64, b1: f64, h: f64) -> f64 {
    let phi = (a1 * h).exp();
    let gamma = 2.0 * b1 * ((a1 * h).exp() - 1.0) / a1;
    (1.0 + phi) / gamma
}

fn run_dir(out: &Path, plant: &str, scenario: &str, mode: &str, seed: u64) -> PathBuf {
    out.join("runs")
        .join(plant)
        .join(scenario)
        .join(mode)
        .join(format!("seed{seed}"))
}

fn read_run(dir: &Path, plant: &str, scenario: &str, mode: &str, seed: u64) -> Option<TunedRun> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let j: Value = serde_json::from_str(&text).ok()?;
    let f = |k: &str| j.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
    Some(TunedRun {
        plant: plant.into(),
        scenario: scenario.into(),
        mode: mode.into(),
        seed,
        ise_v: f("ise_v"),
        ise_theta: f("ise_theta"),
        evaluations: j.get("evaluations").and_then(Value::as_u64).unwrap_or(0),
        wall_seconds: f("wall_seconds"),
        gains: j.get("best_position").cloned().unwrap_or(Value::Null),
        dir: dir.to_owned(),
    })
}

/// The settings a run directory was tuned with must be the ones asked for now.
fn check_budget(dir: &Path, particles: usize, iterations: usize) -> anyhow::Result<()> {
    let path = dir.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let j: Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    let got = (
        j.get("particles").and_then(Value::as_u64),
        j.get("iterations").and_then(Value::as_u64),
    );
    if got != (Some(particles as u64), Some(iterations as u64)) {
        bail!(
            "{} was tuned with {:?} particles × {:?} iterations, not {particles} × {iterations}: \
             use the same budget or another --out",
            path.display(),
            got.0,
            got.1
        );
    }
    Ok(())
}

fn tune_one(
    args: &ReproduceArgs,
    scenario_file: &Path,
    dir: &Path,
    seed: u64,
    pid: bool,
) -> anyhow::Result<()> {
    let resume = dir.join("checkpoint.json").exists();
    crate::cli::tune::run(TuneArgs {
        scenario: scenario_file.display().to_string(),
        plant: None,
        particles: Some(args.particles),
        iterations: Some(args.iterations),
        seed: Some(seed),
        threads: args.threads,
        pid,
        no_prune: false,
        resume,
        method: None,
        out: dir.to_owned(),
    })
}

/// `text` with every number rounded to 4 significant digits (`418.39842698566594` →
/// `418.4`).
fn short_numbers(text: &str) -> String {
    text.split(' ')
        .map(|w| match w.parse::<f64>() {
            Ok(x) if x.is_finite() && w.len() > 6 => {
                format!("{}", format!("{x:.3e}").parse::<f64>().unwrap_or(x))
            }
            _ => w.to_owned(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "-".into()
    }
}

fn cell(s: Option<Spread>) -> String {
    match s {
        Some(s) if s.n == 1 => sci(s.median),
        Some(s) => format!("{} [{} – {}]", sci(s.median), sci(s.min), sci(s.max)),
        None => "not run".into(),
    }
}

fn convergence_plot(
    runs: &[&TunedRun],
    title: &str,
    path: &Path,
) -> anyhow::Result<Option<PathBuf>> {
    let mut curves: Vec<(String, bool, Vec<ConvergenceRow>)> = Vec::new();
    for r in runs {
        let c = r.dir.join("convergence.csv");
        let Ok(text) = std::fs::read_to_string(&c) else {
            continue;
        };
        let rows = convergence_from_csv(&text, &c.display().to_string())?;
        curves.push((
            format!("{} seed {}", r.mode.to_uppercase(), r.seed),
            r.mode == "fopid",
            rows,
        ));
    }
    if curves.is_empty() {
        return Ok(None);
    }
    let svg = crate::plot::best_cost_comparison_svg(&curves, title)?;
    crate::output::write_atomic(path, svg)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(Some(path.to_owned()))
}

/// Writes `reproduction.json` and `reproduction.md` from the finished runs in `out`.
fn report(
    args: &ReproduceArgs,
    plants: &[PlantKind],
    experiments: &[String],
    table2_runs: &[Table2Run],
    command: &str,
) -> anyhow::Result<()> {
    let out = &args.out;
    let mut runs: Vec<TunedRun> = Vec::new();
    for &p in plants {
        let pn = plant_name(p);
        for e in experiments {
            for mode in ["fopid", "pid"] {
                for seed in 0..args.seeds {
                    if let Some(r) = read_run(&run_dir(out, pn, e, mode, seed), pn, e, mode, seed) {
                        runs.push(r);
                    }
                }
            }
        }
    }
    let plots = out.join("plots");
    std::fs::create_dir_all(&plots)?;

    let mut md = String::new();
    let _ = writeln!(md, "# Reproduction of the paper's five experiments\n");
    let _ = writeln!(
        md,
        "Command: `{command}`  \nBudget per tuning: {} particles × {} iterations ({}), \
         seeds 0–{} (the same seeds for FOPID and PID), method 2 (Oustaloup) while tuning, 1 ms \
         loop (h = Ts = 1 ms), cost ISE_v + ISE_θ (eq. 27–28, rectangle rule). Cells: median \
         [min – max] over the finished seeds; `n` = finished seeds FOPID/PID.\n",
        args.particles,
        args.iterations,
        if (args.particles, args.iterations) == (40, 60) {
            "paper Table 1"
        } else {
            "reduced from paper Table 1's 40 × 60"
        },
        args.seeds.saturating_sub(1)
    );
    let mut summary = Vec::new();
    let mut verdicts: Vec<(String, String, f64, usize, usize)> = Vec::new();
    for &p in plants {
        let pn = plant_name(p);
        let _ = writeln!(
            md,
            "## {} plant\n",
            if pn == "paper" {
                "The paper's"
            } else {
                "The rapier world"
            }
        );
        let _ = writeln!(
            md,
            "| experiment | paper ISE_v / ISE_θ | Table 2 gains at 1 ms | FOPID ISE_v | FOPID ISE_θ | PID ISE_v | PID ISE_θ | n | ISE FOPID / PID (median) | FOPID better (paired seeds) |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for e in experiments {
            let paper = PAPER_ISE.iter().find(|x| x.0 == e.as_str());
            let t2 = table2_runs
                .iter()
                .find(|t| t.plant == pn && &t.scenario == e);
            let t2_cell = match t2 {
                Some(t) if t.diverged => format!(
                    "diverges at t = {} s ({})",
                    t.time.map_or("?".into(), |x| format!("{x}")),
                    short_numbers(t.reason.as_deref().unwrap_or("?"))
                ),
                Some(t) => format!(
                    "bounded, not tracking: ISE {} / {}",
                    sci(t.ise_v),
                    sci(t.ise_theta)
                ),
                None => "-".into(),
            }
            .replace('|', "\\|");
            let pick = |mode: &str| -> Vec<&TunedRun> {
                runs.iter()
                    .filter(|r| r.plant == pn && &r.scenario == e && r.mode == mode)
                    .collect()
            };
            let (f, q) = (pick("fopid"), pick("pid"));
            let sv = |v: &[&TunedRun], k: fn(&TunedRun) -> f64| {
                spread(&v.iter().map(|r| k(r)).collect::<Vec<_>>())
            };
            let (fv, ft, fs) = (
                sv(&f, |r| r.ise_v),
                sv(&f, |r| r.ise_theta),
                sv(&f, |r| r.ise_v + r.ise_theta),
            );
            let (qv, qt, qs) = (
                sv(&q, |r| r.ise_v),
                sv(&q, |r| r.ise_theta),
                sv(&q, |r| r.ise_v + r.ise_theta),
            );
            let ratio = match (fs, qs) {
                (Some(a), Some(b)) => a.median / b.median,
                _ => f64::NAN,
            };
            let mut paired = (0usize, 0usize);
            for a in &f {
                if let Some(b) = q.iter().find(|b| b.seed == a.seed) {
                    paired.1 += 1;
                    if a.ise_v + a.ise_theta < b.ise_v + b.ise_theta {
                        paired.0 += 1;
                    }
                }
            }
            if ratio.is_finite() {
                verdicts.push((pn.into(), e.clone(), ratio, paired.0, paired.1));
            }
            let _ = writeln!(
                md,
                "| {e} | {} | {t2_cell} | {} | {} | {} | {} | {}/{} | {} | {} |",
                paper.map_or("-".into(), |x| format!("{:.3e} / {:.3e}", x.1, x.2)),
                cell(fv),
                cell(ft),
                cell(qv),
                cell(qt),
                f.len(),
                q.len(),
                if ratio.is_finite() {
                    format!("{ratio:.3}")
                } else {
                    "-".into()
                },
                if paired.1 > 0 {
                    format!("{} of {}", paired.0, paired.1)
                } else {
                    "-".into()
                }
            );
            let mut all: Vec<&TunedRun> = f.clone();
            all.extend(q.iter().copied());
            let plot = convergence_plot(
                &all,
                &format!("Best cost per iteration - {e} ({pn} plant)"),
                &plots.join(format!("{pn}_{e}_convergence.svg")),
            )?;
            summary.push(json!({
                "plant": pn, "scenario": e,
                "paper": paper.map(|x| json!({"ise_v": x.1, "ise_theta": x.2})),
                "fopid": {"ise_v": fv, "ise_theta": ft, "ise": fs},
                "pid": {"ise_v": qv, "ise_theta": qt, "ise": qs},
                "ise_ratio_fopid_over_pid": ratio.is_finite().then_some(ratio),
                "fopid_better_paired": paired.0, "pairs": paired.1,
                "plot": plot,
            }));
        }
        let _ = writeln!(md);
    }

    // Verdict.
    let _ = writeln!(md, "## FOPID vs integer PID\n");
    if verdicts.is_empty() {
        let _ = writeln!(
            md,
            "No experiment has both FOPID and PID runs finished yet.\n"
        );
    } else {
        let better = verdicts.iter().filter(|v| v.2 < 1.0).count();
        let (wins, pairs) = verdicts
            .iter()
            .fold((0, 0), |acc, v| (acc.0 + v.3, acc.1 + v.4));
        let ratios: Vec<f64> = verdicts.iter().map(|v| v.2).collect();
        let r = spread(&ratios).expect("finite ratios");
        let _ = writeln!(
            md,
            "Median ISE (ISE_v + ISE_θ) of PSO-tuned FOPID divided by that of PSO-tuned integer \
             PID, same budget and seeds: below 1 in **{better} of {}** experiment/plant cells; \
             the ratio's median over the cells is **{:.3}** (range {:.3} – {:.3}). Paired by \
             seed, FOPID has the lower cost in {wins} of {pairs} pairs.\n",
            verdicts.len(),
            r.median,
            r.min,
            r.max
        );
        for v in &verdicts {
            let _ = writeln!(
                md,
                "- {} plant, {}: FOPID/PID = {:.3} ({})",
                v.0,
                v.1,
                v.2,
                if v.2 < 1.0 {
                    format!("FOPID {:.1} % lower", 100.0 * (1.0 - v.2))
                } else {
                    format!("PID {:.1} % lower", 100.0 * (1.0 - 1.0 / v.2))
                }
            );
        }
        let _ = writeln!(md);
    }

    // Table 2 explanation with the numbers of the paper's robot.
    let robot = crate::plant::RobotParameters::default();
    let limit = sampled_kp_limit(robot.a1(), robot.b1(), 1e-3);
    let _ = writeln!(
        md,
        "## Why Table 2 diverges in the 1 ms loop\n\nTable 2 (Kp1 = 5789, Ki1 = 150, λ1 = 0.87, \
         Kd1 = 56, μ1 = 0.9; Kp2 = 322.3, Ki2 = 583, λ2 = 1.135, Kd2 = 0.0001, μ2 = 0.8) was run \
         with Oustaloup operators and no derivative filter, in-process, h = Ts = 1 ms. With a \
         zero-order hold the velocity channel is v_(n+1) = Φ v_n + Γ u_n (Φ = e^(a1 h), \
         Γ = 2 b1 (e^(a1 h) − 1)/a1); a P loop is stable only for Kp < (1 + Φ)/Γ = **{limit:.0}** \
         at h = 1 ms, and Kp1 = 5789 is {:.1}× that, so the velocity error flips sign and grows \
         every step; the derivative term (Kd1 (2/T)^μ1 at Nyquist) makes it worse. In continuous \
         time the same loop is stable for any positive gains: Table 2 only makes sense for a \
         continuous (or much finer, band-limited) controller. See docs/scenarios.md.\n\nIn the \
         rapier world the same gains do not blow up but do not track either (ISE two to five \
         orders of magnitude above the tuned controllers'): each wheel's traction is capped by \
         friction (μN, docs/rapier-world.md), so the huge, sign-flipping wheel torques spin \
         the wheels instead of accelerating the chassis, whose speed and rate stay bounded.\n",
        5789.0 / limit
    );

    let _ = writeln!(md, "## Plots (best cost per iteration, every seed)\n");
    for &p in plants {
        for e in experiments {
            let name = format!("{}_{e}_convergence.svg", plant_name(p));
            if plots.join(&name).exists() {
                let _ = writeln!(md, "![{e}, {} plant](plots/{name})\n", plant_name(p));
            }
        }
    }
    let json = json!({
        "command": command,
        "particles": args.particles,
        "iterations": args.iterations,
        "seeds": args.seeds,
        "plants": plants.iter().map(|p| plant_name(*p)).collect::<Vec<_>>(),
        "experiments": experiments,
        "paper_ise": PAPER_ISE.iter().map(|x| json!({"scenario": x.0, "ise_v": x.1, "ise_theta": x.2})).collect::<Vec<_>>(),
        "table2": table2_runs,
        "sampled_kp_limit_paper_robot_1ms": limit,
        "runs": runs,
        "summary": summary,
    });
    crate::output::write_atomic(
        &out.join("reproduction.json"),
        serde_json::to_string_pretty(&json)? + "\n",
    )
    .context("writing reproduction.json")?;
    crate::output::write_atomic(&out.join("reproduction.md"), md)
        .context("writing reproduction.md")?;
    Ok(())
}

/// Run `fopid reproduce`.
pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    let plants: Vec<PlantKind> = args
        .plants
        .iter()
        .map(|p| parse_plant(p))
        .collect::<anyhow::Result<_>>()?;
    if plants.is_empty() {
        bail!("--plants: give at least one of paper, rapier");
    }
    let experiments: Vec<String> = if args.scenarios.is_empty() {
        EXPERIMENTS.iter().map(|s| s.to_string()).collect()
    } else {
        args.scenarios.clone()
    };
    for e in &experiments {
        if !EXPERIMENTS.contains(&e.as_str()) {
            bail!(
                "--scenarios: {e:?} is not one of the paper's experiments ({})",
                EXPERIMENTS.join(", ")
            );
        }
    }
    if args.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let out = &args.out;
    let scen_dir = out.join("scenarios");
    std::fs::create_dir_all(&scen_dir)
        .with_context(|| format!("creating {}", scen_dir.display()))?;
    let command = std::env::args()
        .map(|a| if a.contains(' ') { format!("{a:?}") } else { a })
        .collect::<Vec<_>>()
        .join(" ");

    let mut files: BTreeMap<(usize, String), PathBuf> = BTreeMap::new();
    let mut table2_runs = Vec::new();
    for (pi, &p) in plants.iter().enumerate() {
        for e in &experiments {
            let text = scenario_text(e, p)?;
            let file = scen_dir.join(format!("{e}_{}.toml", plant_name(p)));
            crate::output::write_atomic(&file, &text)
                .with_context(|| format!("writing {}", file.display()))?;
            table2_runs.push(table2(&text, e, p)?);
            files.insert((pi, e.clone()), file);
        }
    }
    report(&args, &plants, &experiments, &table2_runs, &command)?;
    if args.report_only {
        println!("report: {}", out.join("reproduction.md").display());
        return Ok(());
    }

    let total = plants.len() * experiments.len() * 2 * args.seeds as usize;
    let mut done = 0usize;
    let start = Instant::now();
    for (pi, &p) in plants.iter().enumerate() {
        let pn = plant_name(p);
        for seed in 0..args.seeds {
            for e in &experiments {
                for (mode, pid) in [("fopid", false), ("pid", true)] {
                    done += 1;
                    let dir = run_dir(out, pn, e, mode, seed);
                    if dir.join("summary.json").exists() {
                        check_budget(&dir, args.particles, args.iterations)?;
                        continue;
                    }
                    std::fs::create_dir_all(&dir)
                        .with_context(|| format!("creating {}", dir.display()))?;
                    println!(
                        "[{done}/{total}] {pn} {e} {mode} seed {seed} ({:.0} s so far)",
                        start.elapsed().as_secs_f64()
                    );
                    // A failed tuning (e.g. every evaluation diverged) is reported and
                    // left out of the table; the next invocation retries it.
                    if let Err(err) = tune_one(&args, &files[&(pi, e.clone())], &dir, seed, pid) {
                        eprintln!("tuning {pn} {e} {mode} seed {seed} failed: {err:#}");
                    }
                    report(&args, &plants, &experiments, &table2_runs, &command)?;
                }
            }
        }
    }
    report(&args, &plants, &experiments, &table2_runs, &command)?;
    println!("report: {}", out.join("reproduction.md").display());
    Ok(())
}
