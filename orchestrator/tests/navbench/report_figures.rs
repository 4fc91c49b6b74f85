//! The report: its figures against counts made by hand from the run records.

use fopid_navigation::MapSource;
use fopid_robot::scenario::Scenario;
use fopid_studies::navbench::difficulty::DifficultyBin;
use fopid_studies::navbench::report::{self, aggregate};
use fopid_studies::navbench::{
    self, GeneratedWorld, NavbenchReport, NavbenchRequest, RunRecord, Tier,
};

use crate::common;

fn record(world: &GeneratedWorld, mode: MapSource) -> RunRecord {
    RunRecord {
        final_distance: Some(1.0),
        stop: "completed",
        min_clearance: Some(0.2),
        travelled_length: 5.0,
        wall_seconds: 1.0,
        path: vec![[world.start.x, world.start.y], world.goal],
        ..RunRecord::unscored(world, mode, 100.0)
    }
}

/// Aggregates of hand-made runs: counts, percentages and medians worked out by hand; the
/// files parse and carry the same figures; the contact sheet has a panel per world.
#[test]
fn report_figures_match_hand_counts() {
    let request = super::disc_request(2, MapSource::Known, &[Tier::Mixed, Tier::Unsolvable], 4);
    let ws = navbench::generate_worlds(&request, &|_| {}).unwrap();
    assert_eq!(ws.len(), 4);
    let mut runs: Vec<RunRecord> = ws.iter().map(|w| record(w, MapSource::Known)).collect();
    // mixed 0: success, ratios 1.2 and 2.0; mixed 1: reached but 3 collisions, ratios 1.4 and
    // 3.0 (counted in the medians: it reached the goal of a solvable world).
    runs[0].success = true;
    runs[0].reached = true;
    runs[0].path_length_ratio = Some(1.2);
    runs[0].time_ratio = Some(2.0);
    runs[1].reached = true;
    runs[1].collisions = 3;
    runs[1].path_length_ratio = Some(1.4);
    runs[1].time_ratio = Some(3.0);
    // Navigation scores: mixed 0 arrived at T = 2·OT, so OT / clip(2·OT, 2·OT, 8·OT) = 1/2;
    // mixed 1 failed (its collisions), 0. Both are hard worlds: that bin has 2 runs, 50 %,
    // mean score 0.25.
    runs[0].navigation_score = Some(0.5);
    runs[1].navigation_score = Some(0.0);
    runs[0].difficulty = Some(DifficultyBin::Hard);
    runs[1].difficulty = Some(DifficultyBin::Hard);
    // unsolvable 0: reported, success; unsolvable 1: reported but 1 collision.
    runs[2].unreachable_reported = true;
    runs[2].success = true;
    runs[3].unreachable_reported = true;
    runs[3].collisions = 1;
    let a = aggregate(&request, &runs);
    assert_eq!(a.total_runs, 4);
    assert_eq!(a.total_collisions, 4);
    let mixed = &a.groups[0];
    assert_eq!(
        (mixed.tier, mixed.worlds, mixed.successes),
        (Tier::Mixed, 2, 1)
    );
    assert_eq!(mixed.success_pct, Some(50.0));
    assert_eq!(mixed.collisions, 3);
    assert!((mixed.median_path_ratio.unwrap() - 1.3).abs() < 1e-12);
    assert!((mixed.median_time_ratio.unwrap() - 2.5).abs() < 1e-12);
    assert_eq!(mixed.mean_navigation_score, Some(0.25));
    assert_eq!(a.by_difficulty.len(), 1);
    let hard = &a.by_difficulty[0];
    assert_eq!(
        (
            hard.bin,
            hard.runs,
            hard.success_pct,
            hard.mean_navigation_score
        ),
        (DifficultyBin::Hard, 2, Some(50.0), Some(0.25))
    );
    let uns = &a.groups[1];
    assert_eq!(
        (uns.unreachable_correct, uns.successes, uns.collisions),
        (2, 1, 1)
    );
    assert_eq!(uns.median_path_ratio, None);
    let o = &a.overall[0];
    assert_eq!(
        (o.solvable_runs, o.solvable_successes, o.success_pct),
        (2, 1, Some(50.0))
    );
    assert_eq!(
        (o.unsolvable_runs, o.unsolvable_successes, o.collisions),
        (2, 1, 4)
    );

    let report = NavbenchReport {
        request: request.clone(),
        cruise_speed: 0.25,
        worlds: ws.clone(),
        runs,
        generation_seconds: 0.5,
        run_seconds: 2.0,
    };
    let dir = tempfile::tempdir().unwrap();
    let written = report::write_report(dir.path(), &report).unwrap();
    assert_eq!(written.len(), 3);
    let json = common::json(&dir.path().join("navbench.json"));
    assert_eq!(json["aggregates"]["total_collisions"], 4);
    assert_eq!(json["aggregates"]["overall"][0]["success_pct"], 50.0);
    assert_eq!(json["runs"].as_array().unwrap().len(), 4);
    assert_eq!(json["worlds"][0]["id"], ws[0].id.as_str());
    assert!(
        json["runs"][0].get("path").is_none(),
        "paths stay out of the JSON"
    );
    let md = std::fs::read_to_string(dir.path().join("navbench.md")).unwrap();
    assert!(
        md.contains("| disc | known | 2 | 50.0 | 2 | 1 | 4 | 1.300 | 2.500 | 0.250 |"),
        "{md}"
    );
    assert!(
        md.contains("| mixed | disc | known | 2 | 50.0 | 3 | – | 0 | 1.300 | 2.500 | 0.250 | 0 |")
    );
    assert!(md.contains("| unsolvable | disc | known | 2 | 50.0 | 1 | 2 | 0 | – | – | – | 0 |"));
    assert!(
        md.contains("| disc | known | hard | 2 | 50.0 | 0.250 |"),
        "{md}"
    );
    let svg = std::fs::read_to_string(dir.path().join("contact_sheet.svg")).unwrap();
    for w in &ws {
        assert_eq!(svg.matches(&format!("{} ", w.id)).count(), 1, "{}", w.id);
    }
    let files = report::write_worlds(dir.path(), &ws, &request).unwrap();
    assert_eq!(files.len(), 4);
    for (w, f) in ws.iter().zip(&files) {
        let s = Scenario::load(f.to_str().unwrap()).unwrap();
        let want = navbench::scenario_for(w, MapSource::Known, &navbench::template().unwrap());
        assert_eq!(s, want.unwrap());
    }
    // At another cruise speed the files carry it: a replay runs what the benchmark ran.
    let fast = NavbenchRequest {
        cruise_speed: Some(0.5),
        ..request.clone()
    };
    let other = tempfile::tempdir().unwrap();
    for f in report::write_worlds(other.path(), &ws, &fast).unwrap() {
        let s = Scenario::load(f.to_str().unwrap()).unwrap();
        assert_eq!(navbench::cruise_speed(&s).unwrap(), 0.5, "{}", f.display());
    }
}
