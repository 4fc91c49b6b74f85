//! `fopid navbench`: the navigation benchmark on generated worlds ([`fopid_studies::navbench`]).
//!
//! ```text
//! fopid navbench --out DIR [--worlds N] [--seed SEED] [--tiers T,...] [--classes disc,box]
//!                [--modes sensed,known] [--cruise-speed M_PER_S] [--noise] [--threads N]
//! ```
//!
//! Generates N worlds per tier and robot class, writes every run's scenario to `DIR/worlds/`
//! first (each can be replayed with `fopid simulate --scenario FILE`), runs every (world,
//! map mode) with the in-process controllers, then writes `DIR/navbench.json`,
//! `DIR/navbench.md` and `DIR/contact_sheet.svg` and prints the overall lines.
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use fopid_navigation::MapSource;
use fopid_studies::navbench::{
    self, NavbenchReport, NavbenchRequest, Progress, RobotClass, SensorNoise, Tier, report,
};

use super::choices::MapSourceChoice;

/// Arguments of `fopid navbench`.
#[derive(Debug, Clone, clap::Args)]
pub struct NavbenchArgs {
    /// Worlds per tier and robot class (the default, 35 over the 8 tiers, gives 280 worlds per
    /// class, 245 of them solvable).
    #[arg(long = "worlds", value_name = "N", default_value_t = 35,
          value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub worlds: u64,
    /// Seed of the random streams. Here: the world generator's (the same seed gives the same
    /// worlds) and, with --noise, each world's sensor noise.
    #[arg(long, value_name = "SEED", default_value_t = 0)]
    pub seed: u64,
    /// Tiers, comma-separated (`dynamic`: fixed obstacles and moving discs).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "TIER,...",
          default_values_t = Tier::ALL)]
    pub tiers: Vec<Tier>,
    /// Robot classes, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "CLASS,...",
          default_values_t = RobotClass::ALL)]
    pub classes: Vec<RobotClass>,
    /// Map modes of the navigator, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "MODE,...",
          default_values_t = [MapSourceChoice::Sensed, MapSourceChoice::Known])]
    pub modes: Vec<MapSourceChoice>,
    /// Cruise speed of every run, m/s, up to the robots' top speed of 1 m/s (default: the
    /// template's 0.25).
    #[arg(long, value_name = "M_PER_S")]
    pub cruise_speed: Option<f64>,
    /// Noisy range sensors in every run: Gaussian noise of σ = 0.03 m, 2 % dropouts (no
    /// return) and 1 % spurious returns (uniform below the true range) per ray and scan, seeded
    /// per world (default: exact sensors).
    #[arg(long)]
    pub noise: bool,
    /// Worker threads (0 = one per core). Does not change the worlds or the runs.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

impl NavbenchArgs {
    /// The library request these arguments describe (checked).
    pub fn request(&self) -> anyhow::Result<NavbenchRequest> {
        let request = NavbenchRequest {
            worlds_per_tier: self.worlds as usize,
            classes: self.classes.clone(),
            modes: self.modes.iter().map(|&m| MapSource::from(m)).collect(),
            seed: self.seed,
            tiers: self.tiers.clone(),
            threads: self.threads,
            cruise_speed: self.cruise_speed,
            noise: self.noise.then_some(SensorNoise::NOISY),
        };
        request.validate()?;
        Ok(request)
    }
}

fn bar(template: &str, prefix: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(template)
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_owned());
    bar
}

/// Run `fopid navbench`.
pub fn run(args: NavbenchArgs) -> anyhow::Result<()> {
    let request = args.request()?;
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let template = "{prefix} [{bar:30}] {pos}/{len} | {msg} | {elapsed} elapsed, ETA {eta}";

    let generating = bar(template, "generate");
    let t0 = std::time::Instant::now();
    let worlds = navbench::generate_worlds(&request, &|p| {
        if let Progress::World { done, total, world } = p {
            generating.set_length(total as u64);
            generating.set_position(done as u64);
            generating.set_message(world.id.clone());
        }
    })
    .context("generating the worlds")?;
    let generation_seconds = t0.elapsed().as_secs_f64();
    generating.finish_and_clear();
    let files = report::write_worlds(out, &worlds, &request).with_context(|| {
        format!(
            "writing the scenarios into {}",
            out.join("worlds").display()
        )
    })?;
    eprintln!(
        "{} worlds generated in {generation_seconds:.1} s; {} scenarios in {}",
        worlds.len(),
        files.len(),
        out.join("worlds").display()
    );

    let running = bar(template, "run");
    let counts = Mutex::new((0usize, 0u64));
    let t1 = std::time::Instant::now();
    let runs = navbench::run_worlds(&request, &worlds, &|p| {
        if let Progress::Run { done, total, run } = p {
            let mut c = counts.lock().expect("no panic holds the lock");
            c.0 += usize::from(run.success);
            c.1 += run.collisions;
            running.set_length(total as u64);
            running.set_position(done as u64);
            running.set_message(format!("{} succeeded, {} collisions", c.0, c.1));
            log::info!(
                "{} {}: {} ({} collisions, {:.1} s)",
                run.world,
                run.mode.name(),
                if run.success { "success" } else { "failure" },
                run.collisions,
                run.wall_seconds
            );
        }
    })
    .context("running the worlds")?;
    running.finish_and_clear();
    let report = NavbenchReport {
        cruise_speed: navbench::cruise_speed(&navbench::template_for(&request)?)?,
        request,
        worlds,
        runs,
        generation_seconds,
        run_seconds: t1.elapsed().as_secs_f64(),
    };
    let written = report::write_report(out, &report)
        .with_context(|| format!("writing the report into {}", out.display()))?;
    print_summary(&report);
    for f in written {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn pct(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.1} %")).unwrap_or_else(|| "–".into())
}

fn ratio(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into())
}

/// Print the overall lines: per class and mode the success rate over the solvable worlds,
/// the unsolvable worlds reported, collisions and the median ratios; with movers in any
/// world the collisions are the robot-caused ones, and the passive contacts follow.
pub fn print_summary(report: &NavbenchReport) {
    let a = report::aggregate(&report.request, &report.runs);
    let movers = a.total_passive_collisions.is_some();
    println!(
        "navbench: {} runs of {} worlds (seed {}) in {:.1} s",
        a.total_runs,
        report.worlds.len(),
        report.request.seed,
        report.run_seconds
    );
    if let Some(noise) = report.request.noise {
        println!("noisy range sensors: {noise}, seeded per world");
    }
    println!(
        "{:<5} {:<6} {:>17} {:>14} {:>10} {:>11} {:>11}{}",
        "class",
        "mode",
        "solvable success",
        "unreachable",
        "collisions",
        "path ratio",
        "time ratio",
        if movers { "     passive" } else { "" }
    );
    for o in &a.overall {
        let passive = match (movers, o.passive_collisions) {
            (false, _) => String::new(),
            (true, p) => format!(" {:>11}", p.map_or("–".into(), |p| p.to_string())),
        };
        println!(
            "{:<5} {:<6} {:>17} {:>14} {:>10} {:>11} {:>11}{passive}",
            o.class.name(),
            o.mode.name(),
            format!(
                "{}/{} {}",
                o.solvable_successes,
                o.solvable_runs,
                pct(o.success_pct)
            ),
            format!("{}/{}", o.unsolvable_successes, o.unsolvable_runs),
            o.robot_collisions(),
            ratio(o.median_path_ratio),
            ratio(o.median_time_ratio)
        );
    }
    match a.total_passive_collisions {
        None => println!(
            "total collisions {}; runs stopped on an error {}",
            a.total_collisions, a.errors
        ),
        Some(p) => println!(
            "total robot-caused collisions {}, passive contacts {p}; runs stopped on an error {}",
            a.total_collisions - p,
            a.errors
        ),
    }
}
