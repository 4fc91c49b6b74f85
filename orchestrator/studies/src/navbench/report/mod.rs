//! The benchmark's files, all under the output directory and each written atomically:
//!
//! | file | what |
//! |---|---|
//! | `navbench.json` | the request, every world (geometry summary and label), every run, the aggregates |
//! | `navbench.md` | the overall lines per class and mode, a table per tier, class and mode, definitions |
//! | `contact_sheet.svg` | one panel per world: obstacles, start, goal, the optimal path (dashed), the travelled path of each mode coloured by success |
//! | `worlds/NAME.toml` | the scenario of every run (`fopid simulate --scenario worlds/NAME.toml` replays it) |
//!
//! Aggregates ([`aggregate`]): a run's success is defined in [`super`]. Ratios are taken over
//! the runs that reached the goal of a solvable world; medians of an even count are the mean
//! of the two middle values; a median over no run is absent.
mod sheet;

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::difficulty::DifficultyBin;
use super::{
    GeneratedWorld, NavbenchError, NavbenchReport, NavbenchRequest, RobotClass, RunRecord, Tier,
    run_name,
};
use fopid_navigation::MapSource;
use fopid_output::{WriteError, write_atomic};
pub use sheet::contact_sheet;

/// The median of `values` (mean of the two middle ones for an even count); `None` if empty.
pub fn median(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// 100 · part / whole; `None` when whole is 0.
fn percent(part: usize, whole: usize) -> Option<f64> {
    (whole > 0).then(|| 100.0 * part as f64 / whole as f64)
}

/// The statistics of one (tier, class, mode).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupStats {
    /// The tier.
    pub tier: Tier,
    /// The robot class.
    pub class: RobotClass,
    /// The map mode.
    pub mode: MapSource,
    /// Runs (one per world).
    pub worlds: usize,
    /// Successful runs.
    pub successes: usize,
    /// 100 · successes / worlds.
    pub success_pct: Option<f64>,
    /// Collision-start events over the runs (robot-caused and passive).
    pub collisions: u64,
    /// Of them, passive ones ([`RunRecord::passive_collisions`]; groups with movers only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_collisions: Option<u64>,
    /// Runs whose only contacts were passive ([`RunRecord::passive_only`]; groups with movers
    /// only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_only_runs: Option<usize>,
    /// Runs that reported the goal unreachable on an unsolvable world.
    pub unreachable_correct: usize,
    /// Runs that reported the goal unreachable on a solvable world.
    pub unreachable_false: usize,
    /// Median travelled / optimal length.
    pub median_path_ratio: Option<f64>,
    /// Median time to goal / (optimal length / cruise speed).
    pub median_time_ratio: Option<f64>,
    /// Mean navigation score over the solvable worlds' runs (failures count 0).
    pub mean_navigation_score: Option<f64>,
    /// Runs that stopped on an error.
    pub errors: usize,
}

/// The overall line of one (class, mode): the figures the benchmark's targets are judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OverallStats {
    /// The robot class.
    pub class: RobotClass,
    /// The map mode.
    pub mode: MapSource,
    /// Runs on solvable worlds.
    pub solvable_runs: usize,
    /// Of them, successful.
    pub solvable_successes: usize,
    /// 100 · solvable successes / solvable runs.
    pub success_pct: Option<f64>,
    /// Runs on unsolvable worlds.
    pub unsolvable_runs: usize,
    /// Of them, successful (unreachable reported, no collision).
    pub unsolvable_successes: usize,
    /// Collision-start events over all runs of the class and mode (robot-caused and passive).
    pub collisions: u64,
    /// Of them, passive ones (when any run has movers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_collisions: Option<u64>,
    /// Runs whose only contacts were passive (when any run has movers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_only_runs: Option<usize>,
    /// Median travelled / optimal length over the solvable runs that reached the goal.
    pub median_path_ratio: Option<f64>,
    /// Median time ratio over the same runs.
    pub median_time_ratio: Option<f64>,
    /// Mean navigation score over the solvable runs (failures count 0).
    pub mean_navigation_score: Option<f64>,
}

/// Success and score of one (class, mode) over the solvable worlds of one difficulty tercile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DifficultyStats {
    /// The robot class.
    pub class: RobotClass,
    /// The map mode.
    pub mode: MapSource,
    /// The tercile.
    pub bin: DifficultyBin,
    /// Runs.
    pub runs: usize,
    /// 100 · successes / runs.
    pub success_pct: Option<f64>,
    /// Mean navigation score.
    pub mean_navigation_score: Option<f64>,
}

/// The passive contacts of `runs` and the runs with passive contacts only; `None` when no
/// run is in a world with movers.
fn passive(runs: &[&RunRecord]) -> (Option<u64>, Option<usize>) {
    if runs.iter().all(|r| r.passive_collisions.is_none()) {
        return (None, None);
    }
    (
        Some(runs.iter().filter_map(|r| r.passive_collisions).sum()),
        Some(runs.iter().filter(|r| r.passive_only()).count()),
    )
}

/// Collisions less passive contacts: the robot-caused ones.
fn robot_caused(collisions: u64, passive: Option<u64>) -> u64 {
    collisions - passive.unwrap_or(0)
}

impl GroupStats {
    /// The collisions the robot caused (all but the passive ones).
    pub fn robot_collisions(&self) -> u64 {
        robot_caused(self.collisions, self.passive_collisions)
    }
}

impl OverallStats {
    /// The collisions the robot caused (all but the passive ones).
    pub fn robot_collisions(&self) -> u64 {
        robot_caused(self.collisions, self.passive_collisions)
    }
}

/// The mean of `values`; `None` if empty.
fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (n, sum) = values
        .into_iter()
        .fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
    (n > 0).then(|| sum / n as f64)
}

/// Everything [`aggregate`] computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregates {
    /// Per (tier, class, mode), in the request's order: tier, then class, then mode.
    pub groups: Vec<GroupStats>,
    /// Per (class, mode).
    pub overall: Vec<OverallStats>,
    /// Per (class, mode, difficulty tercile), for the runs that carry a tercile.
    pub by_difficulty: Vec<DifficultyStats>,
    /// Collision-start events over every run (robot-caused and passive).
    pub total_collisions: u64,
    /// Of them, passive ones (when any run has movers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_passive_collisions: Option<u64>,
    /// Runs.
    pub total_runs: usize,
    /// Runs that stopped on an error.
    pub errors: usize,
}

/// The aggregates of a set of runs for the classes, modes and tiers of `request`.
pub fn aggregate(request: &NavbenchRequest, runs: &[RunRecord]) -> Aggregates {
    let mut groups = Vec::new();
    for &tier in &request.tiers {
        for &class in &request.classes {
            for &mode in &request.modes {
                let g: Vec<&RunRecord> = runs
                    .iter()
                    .filter(|r| r.tier == tier && r.class == class && r.mode == mode)
                    .collect();
                let successes = g.iter().filter(|r| r.success).count();
                let (passive_collisions, passive_only_runs) = passive(&g);
                groups.push(GroupStats {
                    tier,
                    class,
                    mode,
                    worlds: g.len(),
                    successes,
                    success_pct: percent(successes, g.len()),
                    collisions: g.iter().map(|r| r.collisions).sum(),
                    passive_collisions,
                    passive_only_runs,
                    unreachable_correct: g
                        .iter()
                        .filter(|r| !r.solvable && r.unreachable_reported)
                        .count(),
                    unreachable_false: g
                        .iter()
                        .filter(|r| r.solvable && r.unreachable_reported)
                        .count(),
                    median_path_ratio: median(g.iter().filter_map(|r| r.path_length_ratio)),
                    median_time_ratio: median(g.iter().filter_map(|r| r.time_ratio)),
                    mean_navigation_score: mean(g.iter().filter_map(|r| r.navigation_score)),
                    errors: g.iter().filter(|r| r.error.is_some()).count(),
                });
            }
        }
    }
    let mut overall = Vec::new();
    for &class in &request.classes {
        for &mode in &request.modes {
            let all: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.class == class && r.mode == mode)
                .collect();
            let solvable: Vec<&RunRecord> = all.iter().copied().filter(|r| r.solvable).collect();
            let unsolvable: Vec<&RunRecord> = all.iter().copied().filter(|r| !r.solvable).collect();
            let solvable_successes = solvable.iter().filter(|r| r.success).count();
            let (passive_collisions, passive_only_runs) = passive(&all);
            overall.push(OverallStats {
                class,
                mode,
                solvable_runs: solvable.len(),
                solvable_successes,
                success_pct: percent(solvable_successes, solvable.len()),
                unsolvable_runs: unsolvable.len(),
                unsolvable_successes: unsolvable.iter().filter(|r| r.success).count(),
                collisions: all.iter().map(|r| r.collisions).sum(),
                passive_collisions,
                passive_only_runs,
                median_path_ratio: median(solvable.iter().filter_map(|r| r.path_length_ratio)),
                median_time_ratio: median(solvable.iter().filter_map(|r| r.time_ratio)),
                mean_navigation_score: mean(solvable.iter().filter_map(|r| r.navigation_score)),
            });
        }
    }
    let mut by_difficulty = Vec::new();
    for &class in &request.classes {
        for &mode in &request.modes {
            for bin in DifficultyBin::ALL {
                let g: Vec<&RunRecord> = runs
                    .iter()
                    .filter(|r| r.class == class && r.mode == mode && r.difficulty == Some(bin))
                    .collect();
                if g.is_empty() {
                    continue;
                }
                by_difficulty.push(DifficultyStats {
                    class,
                    mode,
                    bin,
                    runs: g.len(),
                    success_pct: percent(g.iter().filter(|r| r.success).count(), g.len()),
                    mean_navigation_score: mean(g.iter().filter_map(|r| r.navigation_score)),
                });
            }
        }
    }
    Aggregates {
        groups,
        overall,
        by_difficulty,
        total_collisions: runs.iter().map(|r| r.collisions).sum(),
        total_passive_collisions: passive(&runs.iter().collect::<Vec<_>>()).0,
        total_runs: runs.len(),
        errors: runs.iter().filter(|r| r.error.is_some()).count(),
    }
}

/// A world as `navbench.json` lists it (the geometry is in its scenario files).
#[derive(Debug, Serialize)]
struct WorldEntry<'a> {
    id: &'a str,
    class: RobotClass,
    tier: Tier,
    index: usize,
    variant: &'static str,
    attempts: usize,
    arena: [f64; 4],
    obstacles: usize,
    #[serde(skip_serializing_if = "is_zero")]
    movers: usize,
    start: [f64; 3],
    goal: [f64; 2],
    solvable: bool,
    verdict: Option<String>,
    optimal_length: Option<f64>,
    optimal_path: &'a [[f64; 2]],
    straight_distance: f64,
    difficulty: Option<super::difficulty::Difficulty>,
    scenarios: Vec<String>,
}

#[derive(Debug, Serialize)]
struct JsonReport<'a> {
    request: &'a NavbenchRequest,
    cruise_speed: f64,
    goal_tolerance: f64,
    generation_seconds: f64,
    run_seconds: f64,
    aggregates: Aggregates,
    worlds: Vec<WorldEntry<'a>>,
    runs: &'a [RunRecord],
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The file name of a run's scenario under `worlds/`.
pub fn scenario_file(world: &GeneratedWorld, mode: MapSource) -> String {
    format!("{}.toml", run_name(world, mode))
}

/// The text of `navbench.json`.
pub fn json(report: &NavbenchReport) -> String {
    let worlds = report
        .worlds
        .iter()
        .map(|w| WorldEntry {
            id: &w.id,
            class: w.class,
            tier: w.tier,
            index: w.index,
            variant: w.variant,
            attempts: w.attempts,
            arena: [w.arena.x_min, w.arena.y_min, w.arena.x_max, w.arena.y_max],
            obstacles: w.obstacles.len(),
            movers: w.movers.len(),
            start: [w.start.x, w.start.y, w.start.theta],
            goal: w.goal,
            solvable: w.label.solvable,
            verdict: w.label.verdict.map(|e| e.to_string()),
            optimal_length: w.label.optimal_length,
            optimal_path: &w.label.optimal_path,
            straight_distance: w.straight_distance(),
            difficulty: w.difficulty,
            scenarios: report
                .request
                .modes
                .iter()
                .map(|&m| format!("worlds/{}", scenario_file(w, m)))
                .collect(),
        })
        .collect();
    let doc = JsonReport {
        request: &report.request,
        cruise_speed: report.cruise_speed,
        goal_tolerance: super::GOAL_TOLERANCE,
        generation_seconds: report.generation_seconds,
        run_seconds: report.run_seconds,
        aggregates: aggregate(&report.request, &report.runs),
        worlds,
        runs: &report.runs,
    };
    serde_json::to_string_pretty(&doc).expect("the report serialises") + "\n"
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "–".into())
}

fn names<T>(v: &[T], name: impl Fn(&T) -> &'static str) -> String {
    v.iter().map(name).collect::<Vec<_>>().join(", ")
}

/// The contact columns of the Markdown tables: `collisions`, or, when any run is in a world
/// with movers, robot-caused collisions, passive contacts and passive-only runs.
struct Contacts {
    movers: bool,
    header: &'static str,
    rule: &'static str,
}

impl Contacts {
    fn new(movers: bool) -> Self {
        if movers {
            Contacts {
                movers,
                header: "robot-caused collisions | passive contacts | runs with passive \
                         contacts only",
                rule: "---:|---:|---:|",
            }
        } else {
            Contacts {
                movers,
                header: "collisions",
                rule: "---:|",
            }
        }
    }

    /// The cells of a group's contacts.
    /// A table's header line and its rule, the contact columns in place of `{contacts}` in
    /// each.
    fn table_head(&self, s: &mut String, columns: &str, rule: &str) {
        for (line, contacts) in [(columns, self.header), (rule, self.rule)] {
            s.push_str(&line.replace("{contacts}", contacts));
            s.push('\n');
        }
    }

    fn cells(&self, collisions: u64, passive: Option<u64>, passive_only: Option<usize>) -> String {
        if !self.movers {
            return collisions.to_string();
        }
        let or_dash = |v: Option<String>| v.unwrap_or_else(|| "–".into());
        format!(
            "{} | {} | {}",
            robot_caused(collisions, passive),
            or_dash(passive.map(|p| p.to_string())),
            or_dash(passive_only.map(|p| p.to_string()))
        )
    }
}

/// The text of `navbench.md`.
pub fn markdown(report: &NavbenchReport) -> String {
    use std::fmt::Write;
    let r = &report.request;
    let a = aggregate(r, &report.runs);
    let mut s = String::new();
    let _ = writeln!(s, "# Navigation benchmark\n");
    let _ = writeln!(
        s,
        "Seed {}, {} world(s) per tier and class; classes {}; map modes {}; tiers {}. \
         Cruise speed {} m/s, goal tolerance {} m. {} runs; generation {:.1} s, runs {:.1} s \
         (wall clock).\n",
        r.seed,
        r.worlds_per_tier,
        names(&r.classes, |c| c.name()),
        names(&r.modes, |m| m.name()),
        names(&r.tiers, |t| t.name()),
        report.cruise_speed,
        super::GOAL_TOLERANCE,
        a.total_runs,
        report.generation_seconds,
        report.run_seconds
    );
    if let Some(noise) = r.noise {
        let _ = writeln!(
            s,
            "Noisy range sensors: {noise} (`[world.sensors]` noise_std, dropout, spurious), \
             seeded per world.\n"
        );
    }
    let contacts = Contacts::new(report.runs.iter().any(|r| r.passive_collisions.is_some()));
    let _ = writeln!(s, "## Overall\n");
    contacts.table_head(
        &mut s,
        "| class | mode | solvable runs | success % | unsolvable runs | unreachable reported | \
         {contacts} | median path-length ratio | median time ratio | navigation score |",
        "|---|---|---:|---:|---:|---:|{contacts}---:|---:|---:|",
    );
    for o in &a.overall {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.class,
            o.mode.name(),
            o.solvable_runs,
            cell(o.success_pct, 1),
            o.unsolvable_runs,
            o.unsolvable_successes,
            contacts.cells(o.collisions, o.passive_collisions, o.passive_only_runs),
            cell(o.median_path_ratio, 3),
            cell(o.median_time_ratio, 3),
            cell(o.mean_navigation_score, 3)
        );
    }
    match a.total_passive_collisions.filter(|_| contacts.movers) {
        None => {
            let _ = writeln!(
                s,
                "\nTotal collisions over all {} runs: **{}**. Runs stopped on an error: {}.\n",
                a.total_runs, a.total_collisions, a.errors
            );
        }
        Some(passive) => {
            let _ = writeln!(
                s,
                "\nRobot-caused collisions over all {} runs: **{}**; passive contacts (a mover \
                 touching the robot standing still): {}. Runs stopped on an error: {}.\n",
                a.total_runs,
                robot_caused(a.total_collisions, Some(passive)),
                passive,
                a.errors
            );
        }
    }
    let _ = writeln!(s, "## Per tier\n");
    contacts.table_head(
        &mut s,
        "| tier | class | mode | worlds | success % | {contacts} | unreachable correctly \
         reported | unreachable falsely reported | median path-length ratio | median time \
         ratio | navigation score | errors |",
        "|---|---|---|---:|---:|{contacts}---:|---:|---:|---:|---:|---:|",
    );
    for g in &a.groups {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            g.tier,
            g.class,
            g.mode.name(),
            g.worlds,
            cell(g.success_pct, 1),
            contacts.cells(g.collisions, g.passive_collisions, g.passive_only_runs),
            if g.tier.solvable() {
                "–".to_owned()
            } else {
                g.unreachable_correct.to_string()
            },
            g.unreachable_false,
            cell(g.median_path_ratio, 3),
            cell(g.median_time_ratio, 3),
            cell(g.mean_navigation_score, 3),
            g.errors
        );
    }
    if !a.by_difficulty.is_empty() {
        let _ = writeln!(s, "\n## By difficulty (solvable worlds)\n");
        let _ = writeln!(
            s,
            "| class | mode | difficulty | runs | success % | navigation score |"
        );
        let _ = writeln!(s, "|---|---|---|---:|---:|---:|");
        for d in &a.by_difficulty {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                d.class,
                d.mode.name(),
                d.bin.name(),
                d.runs,
                cell(d.success_pct, 1),
                cell(d.mean_navigation_score, 3)
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Definitions\n\n\
         - **Success** on a solvable world: the goal reached (within the tolerance at the time \
         limit) with no collision. On an unsolvable world: the navigator reported the goal \
         unreachable (the run stopped as unreachable, or its navigation summary gives a \
         reason) with no collision.\n\
         - **Labels**: the planner on the true map (0.05 m cells) for the class's footprint \
         (chassis + the navigator's planning margin); the **optimal length** is its smoothed \
         shortest path.\n\
         - **Time limit** of a run: 3 × optimal length / cruise speed + 30 s, rounded up to \
         whole seconds (unsolvable worlds: the arena's perimeter for the optimal length).\n\
         - **Path-length ratio**: travelled length / optimal length; **time ratio**: time to \
         goal / (optimal length / cruise speed). Both over the runs that reached the goal of \
         a solvable world; the time to goal is when the robot entered the tolerance for \
         good.\n\
         - **Collisions**: collision-start events of the chassis with an obstacle or wall.{passive}\n\
         - **Navigation score** (BARN's): success · OT / clip(T, 2·OT, 8·OT), T the time to \
         goal, OT the optimal length / the robots' top speed ({top} m/s); 0 for a failure, \
         at most 0.5, and at most c / {top} at a cruise speed c up to half the top speed; the \
         mean over a group's solvable worlds.\n\
         - **Difficulty**: BARN's five metrics along the optimal path on the labelling map \
         (distance to the closest obstacle, average visibility, dispersion, characteristic \
         dimension, tortuosity); a world's rank is the mean of its five percentile ranks among \
         its class's solvable worlds (each oriented so that higher is harder), cut at 1/3 and \
         2/3: easy, medium, hard (a mean of five ranks gathers in the middle, so medium holds \
         the most worlds).\n\
         - Every run's scenario is in `worlds/`: `fopid simulate --scenario \
         worlds/NAME.toml --in-process --out DIR` replays it. The contact sheet is \
         `contact_sheet.svg`.\n",
        top = super::TOP_SPEED,
        passive = if contacts.movers {
            format!(
                " A contact is **passive** when a mover touched the robot while it stood \
                 still (its footprint slower than {} m/s), or began within {} s of such a \
                 contact (the mover's push); it does not fail a run. Robot-caused collisions \
                 are all the others, and any fails the run.",
                rapier_world::PASSIVE_SPEED,
                rapier_world::ENCOUNTER_GAP
            )
        } else {
            String::new()
        }
    );
    s
}

fn write(path: &Path, text: &str) -> Result<PathBuf, NavbenchError> {
    write_atomic(path, text.as_bytes()).map_err(WriteError::at(path))?;
    Ok(path.to_owned())
}

/// Write the scenario of every (world, mode of `request`) to `out/worlds/` (created if
/// missing), at the request's cruise speed; returns the files written.
pub fn write_worlds(
    out: &Path,
    worlds: &[GeneratedWorld],
    request: &NavbenchRequest,
) -> Result<Vec<PathBuf>, NavbenchError> {
    let dir = out.join("worlds");
    std::fs::create_dir_all(&dir).map_err(WriteError::at(&dir))?;
    let mut written = Vec::new();
    for (k, mode, scenario) in super::scenarios(request, worlds)? {
        let file = scenario_file(&worlds[k], mode);
        let text = scenario
            .to_toml()
            .map_err(|source| NavbenchError::Scenario {
                id: scenario.name.clone(),
                source,
            })?;
        let header = format!(
            "# {}\n# Replay: fopid simulate --scenario {file} --in-process --out DIR\n",
            scenario.description
        );
        written.push(write(&dir.join(&file), &(header + &text))?);
    }
    Ok(written)
}

/// Write `navbench.json`, `navbench.md` and `contact_sheet.svg` into `out` (created if
/// missing); returns the files written. The scenarios are written by [`write_worlds`].
pub fn write_report(out: &Path, report: &NavbenchReport) -> Result<Vec<PathBuf>, NavbenchError> {
    std::fs::create_dir_all(out).map_err(WriteError::at(out))?;
    Ok(vec![
        write(&out.join("navbench.json"), &json(report))?,
        write(&out.join("navbench.md"), &markdown(report))?,
        write(&out.join("contact_sheet.svg"), &contact_sheet(report)?)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_by_hand() {
        assert_eq!(median([3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median([4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median([f64::NAN, 5.0]), Some(5.0));
        assert_eq!(median(std::iter::empty()), None);
    }
}
