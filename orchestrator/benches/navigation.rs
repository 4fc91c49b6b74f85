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
//! A plain program (each run takes about a second): `cargo bench -p fopid-orchestrator
//! --bench navigation [-- REPEATS]` (default 5). Run it on an idle machine; it prints the load.
use std::time::Instant;

use fopid_orchestrator::master::{self, Controllers, RunOptions};
use fopid_orchestrator::navigation::{MapSource, NavigationSpec};
use fopid_orchestrator::scenario::Scenario;

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn main() -> anyhow::Result<()> {
    let repeats: usize = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .map(|a| a.parse())
        .transpose()?
        .unwrap_or(5);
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
        let resolved = s.resolve(label)?;
        let mut per_step = Vec::new();
        let mut verdict = String::new();
        for _ in 0..repeats {
            let mut m = master::from_scenario(&resolved, &Controllers::InProcess)?;
            let t = Instant::now();
            let r = m.run(
                RunOptions {
                    record_every: 0,
                    cost_bound: None,
                },
                &mut |_| Ok(()),
            )?;
            per_step.push(t.elapsed().as_secs_f64() * 1e6 / r.steps as f64);
            let g = r.goal.as_ref().map(|g| g.reached).unwrap_or(false);
            let c = r.contacts.as_ref().map(|c| c.collisions).unwrap_or(0);
            verdict = format!("goal reached {g}, {c} collisions");
        }
        per_step.sort_by(f64::total_cmp);
        let median = per_step[per_step.len() / 2];
        let ratio = median / *first.get_or_insert(median);
        println!("{label:<46} {median:7.2} µs/step  ×{ratio:.2}  ({verdict})");
    }
    println!("load after: {}", load());
    Ok(())
}
