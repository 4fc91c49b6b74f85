//! The reproduction report: `reproduction.md` (per plant a table of the experiments: the
//! paper's ISE, Table 2 in the 1 ms loop, PSO-tuned FOPID and PID as median [min – max] over
//! the seeds, their ratio and paired wins; the verdict FOPID vs PID; why Table 2 diverges; the
//! convergence plots) and `reproduction.json` (the same data), from the finished runs.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::json;

use super::{
    PAPER_BUDGET, PAPER_ISE, ReproductionError, ReproductionPlan, Spread, Table2Run, TunedRun,
    plant_name, read_run, run_dir, sampled_kp_limit, spread,
};
use fopid_cosim::plot::{ConvergenceRow, convergence_from_csv};
use fopid_output::{WriteError, write_atomic};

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
) -> Result<Option<PathBuf>, ReproductionError> {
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
    let svg = fopid_cosim::plot::best_cost_comparison_svg(&curves, title)?;
    write_atomic(path, svg).map_err(WriteError::at(path))?;
    Ok(Some(path.to_owned()))
}

/// Writes `reproduction.json` and `reproduction.md` from the finished runs in `out`.
pub fn write(plan: &ReproductionPlan, table2_runs: &[Table2Run]) -> Result<(), ReproductionError> {
    let (out, plants, experiments, command) =
        (&plan.out, &plan.plants, &plan.experiments, &plan.command);
    let mut runs: Vec<TunedRun> = Vec::new();
    for &p in plants.iter() {
        let pn = plant_name(p);
        for e in experiments {
            for mode in ["fopid", "pid"] {
                for seed in 0..plan.seeds {
                    if let Some(r) = read_run(&run_dir(out, pn, e, mode, seed), pn, e, mode, seed)?
                    {
                        runs.push(r);
                    }
                }
            }
        }
    }
    let plots = out.join("plots");
    std::fs::create_dir_all(&plots).map_err(WriteError::at(&plots))?;

    let mut md = String::new();
    let _ = writeln!(md, "# Reproduction of the paper's five experiments\n");
    let _ = writeln!(
        md,
        "Command: `{command}`  \nBudget per tuning: {} particles × {} iterations ({}), \
         seeds 0–{} (the same seeds for FOPID and PID), method 2 (Oustaloup) while tuning, 1 ms \
         loop (h = Ts = 1 ms), cost {}. Cells: median [min – max] of ISE_v, ISE_θ (eq. 27–28, \
         rectangle rule) over the finished seeds; `n` = finished seeds FOPID/PID.\n",
        plan.budget.particles,
        plan.budget.iterations,
        if plan.budget == PAPER_BUDGET {
            "paper Table 1"
        } else {
            "reduced from paper Table 1's 40 × 60"
        },
        plan.seeds.saturating_sub(1),
        if plan.study.limits() {
            format!(
                "J = ISE + {:e} ∫(u_r² + u_l²) dt + {:e} ∫(u̇_r² + u̇_l²) dt with 24 V DC motors \
                 on both wheels (the limits study, docs/realism.md)",
                super::LIMITS_EFFORT_WEIGHT,
                super::LIMITS_RATE_WEIGHT
            )
        } else {
            "ISE_v + ISE_θ".to_owned()
        }
    );
    let mut summary = Vec::new();
    let mut verdicts: Vec<(String, String, f64, usize, usize)> = Vec::new();
    for &p in plants.iter() {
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
                    sci(t.ise_terms.ise_v),
                    sci(t.ise_terms.ise_theta)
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
                sv(&f, |r| r.ise_terms.ise_v),
                sv(&f, |r| r.ise_terms.ise_theta),
                sv(&f, |r| r.ise_terms.total()),
            );
            let (qv, qt, qs) = (
                sv(&q, |r| r.ise_terms.ise_v),
                sv(&q, |r| r.ise_terms.ise_theta),
                sv(&q, |r| r.ise_terms.total()),
            );
            let ratio = match (fs, qs) {
                (Some(a), Some(b)) => a.median / b.median,
                _ => f64::NAN,
            };
            let mut paired = (0usize, 0usize);
            for a in &f {
                if let Some(b) = q.iter().find(|b| b.seed == a.seed) {
                    paired.1 += 1;
                    if a.ise_terms.total() < b.ise_terms.total() {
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

    if plan.study.limits() {
        limits_section(plan, &runs, &mut md, &mut summary)?;
    }

    // Table 2 explanation with the numbers of the paper's robot.
    let robot = fopid_robot::plant::RobotParameters::default();
    let limit = sampled_kp_limit(robot.a1(), robot.b1(), 1e-3);
    if plan.study.limits() {
        let _ = writeln!(
            md,
            "## Table 2 under the limits\n\nWith the motors, Table 2's gains no longer diverge: \
             their sign-flipping inputs saturate at the ±24 V supply and the loop stays \
             bounded without tracking (the ISE in the table). Without motors they diverge in the \
             1 ms loop (Kp1 = 5789 is {:.1}× the sampled P limit {limit:.0}; the paper's study, \
             docs/reproduction.md).\n",
            5789.0 / limit
        );
    }
    if !plan.study.limits() {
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
    }

    let _ = writeln!(md, "## Plots (best cost per iteration, every seed)\n");
    for &p in plants.iter() {
        for e in experiments {
            let name = format!("{}_{e}_convergence.svg", plant_name(p));
            if plots.join(&name).exists() {
                let _ = writeln!(md, "![{e}, {} plant](plots/{name})\n", plant_name(p));
            }
        }
    }
    let json = json!({
        "command": command,
        "particles": plan.budget.particles,
        "iterations": plan.budget.iterations,
        "seeds": plan.seeds,
        "plants": plants.iter().map(|p| plant_name(*p)).collect::<Vec<_>>(),
        "experiments": experiments,
        "paper_ise": PAPER_ISE.iter().map(|x| json!({"scenario": x.0, "ise_v": x.1, "ise_theta": x.2})).collect::<Vec<_>>(),
        "table2": table2_runs,
        "sampled_kp_limit_paper_robot_1ms": limit,
        "runs": runs,
        "summary": summary,
    });
    let json_path = out.join("reproduction.json");
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| ReproductionError::Internal(format!("reproduction.json: {e}")))?
        + "\n";
    write_atomic(&json_path, text).map_err(WriteError::at(&json_path))?;
    let md_path = out.join("reproduction.md");
    write_atomic(&md_path, md).map_err(WriteError::at(&md_path))?;
    Ok(())
}

/// The robustness of one finished run of the limits study: its `robustness.json`, computed
/// (margins, [`super::LIMITS_DRAWS`] Monte-Carlo draws of ±[`super::LIMITS_SPREAD`], seed 0)
/// and written with its table and plot into the run directory the first time.
fn run_robustness(
    run: &TunedRun,
    study: super::Study,
) -> Result<serde_json::Value, ReproductionError> {
    let failed = |message: String| ReproductionError::Robustness {
        dir: run.dir.display().to_string(),
        message,
    };
    let path = run.dir.join(crate::loop_robustness::REPORT_JSON);
    if let Ok(text) = std::fs::read_to_string(&path) {
        return serde_json::from_str(&text).map_err(|e| failed(format!("{}: {e}", path.display())));
    }
    let plant = match run.plant.as_str() {
        "rapier" => fopid_robot::scenario::PlantKind::Rapier,
        _ => fopid_robot::scenario::PlantKind::Paper,
    };
    let (_, scenario) = super::experiment_scenario(&run.scenario, plant, study)?;
    let gains = fopid_robot::gains::GainsFile::load(&run.dir.join("gains.toml"))
        .map_err(|e| failed(e.to_string()))?;
    let resolved = scenario
        .with_gains(&gains)
        .resolve(&run.scenario)
        .map_err(|e| failed(e.to_string()))?;
    let report =
        crate::loop_robustness::study(&resolved, super::LIMITS_DRAWS, super::LIMITS_SPREAD, 0)
            .map_err(|e| failed(e.to_string()))?;
    report.write(&run.dir).map_err(|e| failed(e.to_string()))?;
    serde_json::to_value(&report).map_err(|e| failed(e.to_string()))
}

/// One controller's medians in one experiment of the limits study: cost J, sensitivity peak
/// Ms, Monte-Carlo worst-over-nominal ratio, and its Monte-Carlo failures.
type LimitsCell = (f64, f64, f64, u64);

/// The limits study's robustness table and verdict (margins, Monte-Carlo, the cost J).
fn limits_section(
    plan: &ReproductionPlan,
    runs: &[TunedRun],
    md: &mut String,
    summary: &mut [serde_json::Value],
) -> Result<(), ReproductionError> {
    let _ = writeln!(
        md,
        "## Robustness under the limits (the {} study)\n\n{}Per run: the loops' margins on \
         the paper's linear plant with the motors, as the loops are sampled (discrete time at \
         Ts with the zero-order hold, docs/realism.md) and a Monte-Carlo in the rapier world, \
         {} draws with M, \
         Iv, Iw, c, μ, R and k_t each scaled by a factor in [1 − {s}, 1 + {s}]. Cells: median \
         over the finished seeds; GM_θ is the factor the azimuth loop's gain may grow by (∞: \
         no phase crossover with |L| < 1); a conditionally stable loop also has a phase \
         crossover where |L| > 1 (a lower gain margin: the gain may not shrink below it); Ms \
         is the larger of the two loops'; MC ratio = the worst passing draw's ISE over the \
         nominal ISE; failures are summed over the seeds' draws.\n",
        plan.study.name(),
        if plan.study == super::Study::RobustLimits {
            format!(
                "Both controllers were tuned under the same robustness specs, rejected before \
                 their run when a sampled loop violates one: `{}`.\n\n",
                super::ROBUSTNESS_SPECS.trim().replace('\n', ", ")
            )
        } else {
            String::new()
        },
        super::LIMITS_DRAWS,
        s = super::LIMITS_SPREAD
    );
    let _ = writeln!(
        md,
        "| plant | experiment | controller | J | ISE | PM_v | PM_θ | GM_θ (dB) | θ loop conditionally stable | Ms | MC ratio | MC failures |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    // The median of values that may be ∞ (a margin without a crossover): the middle of the
    // sorted values (the mean of the two middle ones for an even count).
    let median = |mut v: Vec<f64>| {
        v.retain(|x| !x.is_nan());
        v.sort_by(f64::total_cmp);
        let n = v.len();
        (n > 0).then(|| {
            if n % 2 == 1 {
                v[n / 2]
            } else {
                0.5 * (v[n / 2 - 1] + v[n / 2])
            }
        })
    };
    let fmt = |x: Option<f64>, digits: usize| {
        x.map_or("-".to_owned(), |x| {
            if x.is_finite() {
                format!("{x:.digits$}")
            } else {
                "∞".to_owned()
            }
        })
    };
    // (plant, experiment) → per mode: J, Ms, MC ratio, failures.
    let mut compared: Vec<(String, String, [Option<LimitsCell>; 2])> = Vec::new();
    for &p in plan.plants.iter() {
        let pn = plant_name(p);
        for e in &plan.experiments {
            let mut pair = [None, None];
            for (m, mode) in ["fopid", "pid"].into_iter().enumerate() {
                let chosen: Vec<&TunedRun> = runs
                    .iter()
                    .filter(|r| r.plant == pn && &r.scenario == e && r.mode == mode)
                    .collect();
                if chosen.is_empty() {
                    continue;
                }
                let mut robust = Vec::new();
                for r in &chosen {
                    robust.push(run_robustness(r, plan.study)?);
                }
                let margin = |v: &serde_json::Value, i: usize, key: &str| {
                    v["sampled_margins"][i][key]
                        .as_f64()
                        .unwrap_or(f64::INFINITY)
                };
                let cost = median(chosen.iter().map(|r| r.best_cost).collect());
                let ise = median(chosen.iter().map(|r| r.ise_terms.total()).collect());
                // The median over the seeds of one number of their robustness reports.
                let over_seeds = |of: &dyn Fn(&serde_json::Value) -> f64| {
                    median(robust.iter().map(of).collect())
                };
                let pm_v = over_seeds(&|v| margin(v, 0, "phase_margin_deg"));
                let pm_t = over_seeds(&|v| margin(v, 1, "phase_margin_deg"));
                let gm_t = over_seeds(&|v| margin(v, 1, "gain_margin_db"));
                let ms = over_seeds(&|v| {
                    margin(v, 0, "sensitivity_peak").max(margin(v, 1, "sensitivity_peak"))
                });
                let ratio = over_seeds(&|v| {
                    v["monte_carlo"]["spread"]["max_over_nominal"]
                        .as_f64()
                        .unwrap_or(f64::INFINITY)
                });
                let conditional = robust
                    .iter()
                    .filter(|v| {
                        v["sampled_margins"][1]["lower_gain_margin"]
                            .as_f64()
                            .is_some()
                    })
                    .count();
                let failures: u64 = robust
                    .iter()
                    .map(|v| v["monte_carlo"]["failures"].as_u64().unwrap_or(0))
                    .sum();
                let draws = robust.len() * super::LIMITS_DRAWS;
                let _ = writeln!(
                    md,
                    "| {pn} | {e} | {} | {} | {} | {}° | {}° | {} | {conditional} of {} | {} | {} | {failures} of {draws} |",
                    mode.to_uppercase(),
                    cost.map_or("-".into(), sci),
                    ise.map_or("-".into(), sci),
                    fmt(pm_v, 1),
                    fmt(pm_t, 1),
                    fmt(gm_t, 1),
                    robust.len(),
                    fmt(ms, 3),
                    fmt(ratio, 3),
                );
                if let (Some(c), Some(peak), Some(r)) = (cost, ms, ratio) {
                    pair[m] = Some((c, peak, r, failures));
                }
                if let Some(entry) = summary
                    .iter_mut()
                    .find(|s| s["plant"] == pn && s["scenario"] == e.as_str())
                {
                    entry[mode]["limits"] = json!({
                        "cost": cost, "ise": ise, "phase_margin_v": pm_v,
                        "phase_margin_theta": pm_t, "gain_margin_theta_db": gm_t,
                        "sensitivity_peak": ms, "monte_carlo_max_over_nominal": ratio,
                        "monte_carlo_failures": failures, "monte_carlo_draws": draws,
                    });
                }
            }
            compared.push((pn.into(), e.clone(), pair));
        }
    }
    let both: Vec<_> = compared
        .iter()
        .filter_map(|(p, e, [f, q])| Some((p, e, (*f)?, (*q)?)))
        .collect();
    let _ = writeln!(md);
    if both.is_empty() {
        let _ = writeln!(
            md,
            "No experiment has both FOPID and PID runs of the limits study yet.\n"
        );
        return Ok(());
    }
    let lower_cost = both.iter().filter(|(_, _, f, q)| f.0 < q.0).count();
    let lower_ms = both.iter().filter(|(_, _, f, q)| f.1 < q.1).count();
    let lower_ratio = both.iter().filter(|(_, _, f, q)| f.2 < q.2).count();
    let (ff, qf) = both
        .iter()
        .fold((0, 0), |acc, (_, _, f, q)| (acc.0 + f.3, acc.1 + q.3));
    let n = both.len();
    let _ = writeln!(
        md,
        "Over the {n} experiment/plant cells with both controllers: FOPID has the lower median \
         cost J in **{lower_cost} of {n}**, the lower median sensitivity peak Ms in \
         **{lower_ms} of {n}**, and the smaller Monte-Carlo spread (worst draw over nominal) in \
         **{lower_ratio} of {n}**; Monte-Carlo failures: FOPID {ff}, PID {qf}.\n"
    );
    Ok(())
}
