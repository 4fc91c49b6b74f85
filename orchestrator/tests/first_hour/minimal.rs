//! A scenario of only a name, a duration and one waypoint runs on both plants and reaches its
//! goal: every other key has a default (`cruise_speed` 0.25 m/s among them), and the loops run
//! on the controller's P-only start values (Kp = 1, Ki = Kd = 0), with a warning.
//!
//! Why it must arrive (the paper's robot, eq. 14; a1 = −2.693, b1 = 0.824, a2 = −6.153, b2 =
//! 5.230, docs/scenarios.md): P control of the velocity, v̇ = a1 v + 2 b1 Kp (v_d − v), is a
//! stable first-order loop with the pole a1 − 2 b1 = −4.341 1/s, which settles at
//! 2 b1/(2 b1 − a1) = 1.648/4.341 = 0.380 of v_d > 0; P control of the heading,
//! φ̈ = a2 φ̇ + 2 b2 Kp (θ_d − φ), is s² + 6.153 s + 10.46 (ζ = 0.95, stable) on a plant with an
//! integrator, so the heading follows the bearing of eq. 21 without steady-state error. The
//! robot therefore drives at a positive speed straight at the waypoint until the reference
//! latches "arrived" within `stop_radius` and sets v_d = 0.
use crate::common::{json, simulate_ok, stderr, temp_file};

/// The whole scenario file.
pub const MINIMAL: &str = r#"name = "minimal"
duration = 60.0

[reference.waypoints]
waypoints = [[2.0, 1.0]]
"#;

/// On `--plant paper` and `--plant rapier` (an open plane: no `[world]`), summary.json says the
/// goal, the waypoint at the default tolerance 0.1 m, was reached, at about the time the P-only
/// loop's speed predicts, and the robot stopped within the stop radius plus its coasting.
#[test]
fn a_name_a_duration_and_one_waypoint_reach_the_goal_on_both_plants() {
    let (tmp, file) = temp_file("minimal.toml", MINIMAL);
    // The time to come within the tolerance, from the 0.380 speed ratio (module docs) and the
    // defaults cruise_speed = 0.25 m/s, slow_radius = 0.5 m: √5 − 0.5 m at 0.380·0.25 =
    // 0.0949 m/s, then v = 0.0949·√(d/0.5) (the decelerating profile) from d = 0.5 to 0.1 m,
    // which takes 2√0.5/0.0949·(√0.5 − √0.1) s.
    let cruise = 0.380 * 0.25;
    let estimate = (5f64.sqrt() - 0.5) / cruise
        + 2.0 * 0.5f64.sqrt() / cruise * (0.5f64.sqrt() - 0.1f64.sqrt());
    assert!((estimate - 24.1).abs() < 0.05, "{estimate}");
    for plant in ["paper", "rapier"] {
        let out = tmp.path().join(plant);
        let o = simulate_ok(&file, &["--in-process", "--plant", plant], &out);
        // No gains anywhere: the P-only warning for each loop, and nothing refused.
        let e = stderr(&o);
        assert!(e.contains("no gains for the velocity loop"), "{e}");
        assert!(e.contains("no gains for the azimuth loop"), "{e}");
        let summary = json(&out.join("summary.json"));
        assert_eq!(summary["goal_reached"], true, "{plant}: {summary}");
        let goal = &summary["goal"];
        assert_eq!(goal["position"], serde_json::json!([2.0, 1.0]));
        assert_eq!(goal["tolerance"], 0.1);
        // Within stop_radius = 0.01 m plus the coast after v_d = 0: the speed at the latch is at
        // most 0.0949·√(0.01/0.5) = 0.0134 m/s and decays at 4.341 1/s, 3.1 mm more; 0.02 m
        // leaves room for the heading's last wiggle.
        let distance = goal["distance"].as_f64().unwrap();
        assert!(
            distance < 0.02,
            "{plant}: stopped {distance} m from the goal"
        );
        // The loop's lag (1/4.341 s) and the first turn (26.6°) move the arrival by tenths
        // of a second (measured: 24.19 s on both plants); 10 % faster or slower would mean the
        // loop holds another share of v_d than 38 %.
        let reached_at = goal["reached_at"].as_f64().unwrap();
        assert!(
            (estimate * 0.97..estimate * 1.05).contains(&reached_at),
            "{plant}: within the tolerance from t = {reached_at} s, estimate {estimate:.1} s"
        );
        // The paper's plant has no obstacles; the rapier world (an open plane) has none to hit.
        match plant {
            "paper" => assert!(summary["collisions"].is_null(), "{summary}"),
            _ => assert_eq!(summary["collisions"], 0, "{summary}"),
        }
    }
}
