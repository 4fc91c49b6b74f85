//! The cost of navigation per communication step: whole `square_obstacles` runs (200 s,
//! 200 000 steps, in-process controllers) in four set-ups, timed several times each, median
//! µs per step and the ratio to the first:
//!
//! 1. sensors every step (`rate` = 1000 Hz) and the reactive layer only (`[navigation]
//!    enabled = false`): how every obstacle run was simulated before navigation and
//!    sensor rates existed;
//! 2. the reactive layer only, sensors at the default 20 Hz;
//! 3. navigation on the sensed map (the default), 20 Hz;
//! 4. navigation on the known map, 20 Hz.
//!
//! Then whole navigated runs in cluttered worlds: `fopid navbench`'s `pillars` tier (BARN-style
//! pillar fields of 150–400 pillars, 72 rays at 20 Hz, sensed map), worlds 0–2 of each robot
//! class: µs per step of the whole loop (rapier world, navigator, both controllers), no output,
//! with the obstacle count, collisions and the goal verdict.
//!
//! A plain program (each run takes about a second): `cargo bench -p fopid-orchestrator
//! --bench navigation [-- REPEATS [FILTER]]` (default 5; FILTER: run only the set-ups and
//! worlds whose label contains it, e.g. `box-pillars-000` for a profile). Run it on an idle machine; it prints the load.
use std::time::Instant;

use fopid_cosim::master::{self, Controllers, RunSummary};
use fopid_navigation::{MapSource, NavigationSpec};
use fopid_robot::scenario::Scenario;
use fopid_studies::navbench::{self, RobotClass, Tier};

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn main() -> anyhow::Result<()> {
    let positional: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let repeats: usize = positional
        .first()
        .map(|a| a.parse())
        .transpose()?
        .unwrap_or(5);
    let filter = positional.get(1).cloned().unwrap_or_default();
    let base = Scenario::load("square_obstacles")?;
    let with = |rate: f64, navigation: Option<MapSource>| {
        let mut s = base.clone();
        if let Some(w) = &mut s.world {
            w.sensors.rate = rate;
        }
        s.navigation = Some(match navigation {
            Some(map) => NavigationSpec {
                map,
                ..NavigationSpec::default()
            },
            None => NavigationSpec {
                enabled: false,
                ..NavigationSpec::default()
            },
        });
        s
    };
    let setups = [
        (
            "reactive layer, sensors every step (before)",
            with(1000.0, None),
        ),
        ("reactive layer, sensors at 20 Hz", with(20.0, None)),
        (
            "navigation, sensed map, 20 Hz",
            with(20.0, Some(MapSource::Sensed)),
        ),
        (
            "navigation, known map, 20 Hz",
            with(20.0, Some(MapSource::Known)),
        ),
    ];
    println!(
        "square_obstacles, {repeats} runs per set-up, load before: {}",
        load()
    );
    let mut first = None;
    for (label, s) in setups {
        if !label.contains(&filter) {
            continue;
        }
        let resolved = s.resolve(label)?;
        let (median, r) = time_runs(&resolved, repeats)?;
        let ratio = median / *first.get_or_insert(median);
        println!(
            "{label:<46} {median:7.2} µs/step  ×{ratio:.2}  ({})",
            verdict(&r)
        );
    }
    println!();
    println!("navbench pillars worlds, sensed map, {repeats} runs each:");
    let template = navbench::template()?;
    let mut all = Vec::new();
    for class in [RobotClass::Disc, RobotClass::Box] {
        for index in 0..3 {
            let world = navbench::generate::generate(class, Tier::Pillars, 0, index)?;
            if !world.id.contains(&filter) {
                continue;
            }
            let scenario = navbench::scenario_for(&world, MapSource::Sensed, &template)?;
            let resolved = scenario.resolve(&world.id)?;
            let (median, r) = time_runs(&resolved, repeats)?;
            all.push(median);
            println!(
                "{:<24} {:4} obstacles {:3} rays {:7.2} µs/step over {:6} steps  ({})",
                world.id,
                world.obstacles.len(),
                world.description().sensors.count,
                median,
                r.steps,
                verdict(&r)
            );
        }
    }
    all.sort_by(f64::total_cmp);
    if let Some(m) = all.get(all.len() / 2) {
        println!("median over the worlds: {m:.2} µs/step");
    }
    println!("load after: {}", load());
    Ok(())
}

/// Median µs per step of `repeats` whole runs without output, and the last run's summary.
fn time_runs(
    resolved: &fopid_robot::scenario::ResolvedScenario,
    repeats: usize,
) -> anyhow::Result<(f64, RunSummary)> {
    let mut per_step = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let mut m = master::from_scenario(resolved, &Controllers::InProcess)?;
        let t = Instant::now();
        let r = m.run_unrecorded(None)?;
        per_step.push(t.elapsed().as_secs_f64() * 1e6 / r.steps as f64);
        last = Some(r);
    }
    per_step.sort_by(f64::total_cmp);
    Ok((
        per_step[per_step.len() / 2],
        last.expect("at least one run"),
    ))
}

fn verdict(r: &RunSummary) -> String {
    let g = r.goal.as_ref().map(|g| g.reached).unwrap_or(false);
    let c = r.contacts.as_ref().map(|c| c.collisions).unwrap_or(0);
    format!("goal reached {g}, {c} collisions")
}
