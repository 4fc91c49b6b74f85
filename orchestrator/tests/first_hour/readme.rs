//! README.md's "Write your own world": its TOML blocks, in order, each appended to the ones
//! before, load, run through the library as `fopid simulate` runs them and reach the goal
//! without a collision; the times the section states follow from the loop (derivations below).
use fopid_cosim::master::Controllers;
use fopid_cosim::simulation::{SimulationRequest, SimulationSummary, simulate};
use fopid_cosim::trajectory::TrajectoryFormat;
use fopid_robot::scenario::Scenario;

/// The section's TOML blocks, in order.
fn blocks() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md is readable");
    let start = readme
        .find("\n## Write your own world\n")
        .expect("README.md has the section");
    let section = &readme[start + 1..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    section
        .split("```toml\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap().to_string())
        .collect()
}

/// One run of `text` in-process into a temporary directory, as `fopid simulate` does it.
fn run(text: &str, step: usize) -> SimulationSummary {
    let scenario = Scenario::from_toml(text, &format!("README step {step}"))
        .unwrap_or_else(|e| panic!("README step {step} does not load: {e}\n{text}"));
    let resolved = scenario.resolve("README").unwrap();
    let every = fopid_cosim::simulation::record_every(None, 1e-3).unwrap();
    let out = tempfile::tempdir().unwrap();
    let request = SimulationRequest {
        resolved: &resolved,
        controllers: &Controllers::InProcess,
        controllers_label: "in-process".into(),
        record_every: every,
        format: TrajectoryFormat::Csv,
        write_scenario: true,
    };
    simulate(&request, out.path()).unwrap().summary
}

#[test]
fn every_step_of_write_your_own_world_reaches_its_goal_without_a_collision() {
    let blocks = blocks();
    // The minimal file, then obstacles, sensors, a box robot, navigation, gains.
    assert_eq!(blocks.len(), 6, "{blocks:?}");
    let mut file = String::new();
    let mut arrivals = Vec::new();
    for (i, block) in blocks.iter().enumerate() {
        file += block;
        let s = run(&file, i + 1);
        let step = format!("README step {}:\n{file}", i + 1);
        assert_eq!(s.goal_reached, Some(true), "{step}\n{:?}", s.goal);
        assert_eq!(s.collisions, Some(0), "{step}");
        assert!(!s.diverged, "{step}");
        arrivals.push(s.goal.unwrap().reached_at.unwrap());
        if i + 1 == 6 {
            // With the gains the robot holds 0.25 m/s: the planned path at that speed, plus
            // the slower last 0.5 m (√-profile: 2√0.5/0.25·(√0.5 − √0.1) = 2.21 s instead of
            // 1.6 s) and the turns.
            let planned = s.navigation.as_ref().unwrap().planned_length;
            let at_cruise = planned / 0.25;
            assert!(
                (at_cruise..at_cruise * 1.25).contains(&arrivals[i]),
                "{step}: {} s for {planned} m",
                arrivals[i]
            );
        }
    }
    // Step 1 with P-only loops: √17 − 0.5 m at 38 % of 0.25 m/s, then the √-profile from 0.5
    // to 0.1 m (first_hour/minimal.rs): (√17 − 0.5)/0.095 + 2√0.5/0.095·(√0.5 − √0.1) = 44.0 s,
    // the "after 44 s" of the section.
    let cruise = 0.380 * 0.25;
    let estimate = (17f64.sqrt() - 0.5) / cruise
        + 2.0 * 0.5f64.sqrt() / cruise * (0.5f64.sqrt() - 0.1f64.sqrt());
    assert!(
        (arrivals[0] - estimate).abs() < 0.03 * estimate,
        "{arrivals:?} {estimate}"
    );
    // The gains make the navigated robot arrive in about half the time (section: 19 s
    // instead of 37 s).
    assert!(arrivals[5] < 0.6 * arrivals[4], "{arrivals:?}");
}
