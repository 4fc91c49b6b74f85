//! Moving obstacles end to end: the scenario's checks of a `motion` table (whatever the plant),
//! `fopid simulate`'s `passive_collisions` in `summary.json` (only in a world with movers), and
//! the loop as FMUs alone (`fopid ssp`'s archive of the moving-obstacles example) against the
//! native master, to the bit. Expected messages and times are derived from the geometry in the
//! test.
use crate::common::{fopid_ok, json, simulate_ok, stderr, write_file};

use fopid_robot::scenario::Scenario;

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/examples/moving_obstacles.toml"
);

/// A straight run to (1, 0) in the arena x, y ∈ (−3, 7) × (−3, 3), on `plant`, with one more
/// obstacle `cart` (its `[[world.obstacles]]` body lines, `motion` included) and `goal` lines.
fn scenario_text(plant: &str, cart: &str, goal: &str) -> String {
    format!(
        r#"name = "movers"
duration = 20.0
plant = "{plant}"

[reference.waypoints]
waypoints = [[1.0, 0.0]]

[world]
arena = {{ x_min = -3.0, y_min = -3.0, x_max = 7.0, y_max = 3.0 }}

[[world.obstacles]]
shape = "circle"
name = "cart"
{cart}

[goal]
{goal}
"#
    )
}

/// [`scenario_text`] with the built-in scenarios' controller gains (those of
/// `square_obstacles`), as a file in `dir`.
fn scenario_file(dir: &std::path::Path, name: &str, cart: &str) -> String {
    let mut s = Scenario::from_toml(&scenario_text("rapier", cart, ""), name).unwrap();
    let gains = Scenario::load("square_obstacles").unwrap();
    (s.velocity, s.azimuth) = (gains.velocity, gains.azimuth);
    write_file(dir, name, s.to_toml().unwrap())
}

fn refusal(text: &str) -> String {
    Scenario::from_toml(text, "movers.toml")
        .expect_err("the scenario must be refused")
        .to_string()
}

#[test]
fn a_mover_on_the_start_or_a_loop_leaving_the_arena_is_refused_whatever_the_plant() {
    for plant in ["paper", "rapier"] {
        // The cart (r = 0.3) at (0.5, 0) overlaps the robot's 0.42 m disc at the origin.
        let on_start = "center = [0.5, 0.0]\nradius = 0.3\nmotion = { kind = \"constant_velocity\", velocity = [1.0, 0.0] }";
        let e = refusal(&scenario_text(plant, on_start, ""));
        assert!(
            e.contains("[[world.obstacles]]") && e.contains("cart") && e.contains("robot's start"),
            "{plant}: {e}"
        );
        // Its loop's second point puts its right edge at 6.9 + 0.3 = 7.2 > x_max = 7.
        let leaves = "center = [3.0, 2.0]\nradius = 0.3\nmotion = { kind = \"waypoints\", points = [[5.0, 2.0], [6.9, 2.0]], speed = 0.5 }";
        let e = refusal(&scenario_text(plant, leaves, ""));
        assert!(
            e.contains("cart") && e.contains("motion.points[1]") && e.contains("outside the arena"),
            "{plant}: {e}"
        );
        let slow = "center = [3.0, 2.0]\nradius = 0.3\nmotion = { kind = \"waypoints\", points = [[5.0, 2.0]], speed = 0.0 }";
        let e = refusal(&scenario_text(plant, slow, ""));
        assert!(e.contains("(cart).motion.speed = 0"), "{plant}: {e}");
    }
    // A goal on a mover's start is no target the robot can never reach: it moves away.
    let goal_on_cart = "center = [3.0, 0.0]\nradius = 0.3\nmotion = { kind = \"waypoints\", points = [[3.0, 2.0]], speed = 0.5 }";
    Scenario::from_toml(
        &scenario_text("rapier", goal_on_cart, "position = [3.0, 0.1]"),
        "movers.toml",
    )
    .unwrap();
}

/// The robot drives 1 m to (1, 0) at 0.25 m/s and stops there (by t ≈ 6 s). A disc of
/// radius 0.3 m starting at x = 6 comes at 0.25 m/s along y = 0: it touches the robot's 0.42 m
/// disc at t = (6 − 0.72 − x_robot) / 0.25 = 17.12 s with x_robot = 1 (the goal; the robot is
/// within the 0.1 m tolerance, so the time within ±0.4 s), pushing a robot at rest: passive.
#[test]
fn a_mover_driving_into_the_robot_at_its_goal_is_a_passive_collision_in_summary_json() {
    let dir = tempfile::tempdir().unwrap();
    let moving = "center = [6.0, 0.0]\nradius = 0.3\nmotion = { kind = \"constant_velocity\", velocity = [-0.25, 0.0] }";
    let path = scenario_file(dir.path(), "moving.toml", moving);
    let out = dir.path().join("moving");
    let o = simulate_ok(&path, &["--in-process"], &out);
    let summary = json(&out.join("summary.json"));
    let passive = summary["passive_collisions"].as_u64().unwrap();
    let collisions = summary["collisions"].as_u64().unwrap();
    assert!(passive >= 1 && collisions >= passive, "{summary}");
    let first = &summary["first_collision"];
    assert_eq!(first["obstacle"], "cart");
    let t = first["time"].as_f64().unwrap();
    assert!((t - 17.12).abs() < 0.4, "first contact at {t} s");
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed.contains(&format!("{collisions} collision(s) ({passive} passive)")),
        "{printed}{}",
        stderr(&o)
    );
    // The same disc standing still: no contact, and no passive_collisions key at all.
    let fixed = "center = [6.0, 0.0]\nradius = 0.3";
    let path = scenario_file(dir.path(), "fixed.toml", fixed);
    let out = dir.path().join("fixed");
    simulate_ok(&path, &["--in-process"], &out);
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["collisions"], 0);
    assert!(summary.get("passive_collisions").is_none(), "{summary}");
}

/// `fopid ssp`'s archive of the example (RobotWorld.fmu packaged with its movers, Navigator.fmu,
/// two controllers) run by `fopid simulate --ssp` with Gauss–Seidel coupling makes the native
/// master's calls (`fopid simulate --scenario`, the controllers through the FMU) in the same
/// order: the final pose and both ISEs agree to the bit (as for the static scenarios,
/// orchestrator/tests/ssp.rs), so the movers travel into the FMU unchanged. The reference
/// layer is the §3C avoidance (`[navigation] enabled = false`), which reads only the scans:
/// what is compared is the world, not the navigator's tracking of movers.
#[test]
fn the_moving_obstacles_example_as_fmus_alone_is_the_native_run_to_the_bit() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::load(EXAMPLE).unwrap();
    let mut navigation = scenario.navigation_spec().expect("the example navigates");
    navigation.enabled = false;
    scenario.navigation = Some(navigation);
    // The first 25 s: the ball crosses the robot's first side.
    scenario.duration = 25.0;
    let file = write_file(dir.path(), "movers.toml", scenario.to_toml().unwrap());
    let archive = dir.path().join("ssp");
    fopid_ok(&[
        "ssp",
        "--scenario",
        &file,
        "--out",
        archive.to_str().unwrap(),
    ]);
    let ssp = archive.join("moving_obstacles.ssp");
    let (fmus, native) = (dir.path().join("fmus"), dir.path().join("native"));
    fopid_ok(&[
        "simulate",
        "--ssp",
        ssp.to_str().unwrap(),
        "--out",
        fmus.to_str().unwrap(),
    ]);
    simulate_ok(&file, &[], &native);
    let (fmus, native) = (
        json(&fmus.join("summary.json")),
        json(&native.join("summary.json")),
    );
    for signal in ["x", "y", "theta", "v"] {
        let ours = &fmus["last"][format!("world.{signal}")];
        assert_eq!(*ours, native["final"][signal], "{signal}");
    }
    assert_eq!(fmus["ise"]["velocity"], native["ise_v"]);
    assert_eq!(fmus["ise"]["azimuth"], native["ise_theta"]);
    // The run went round the first corner, in a world with movers (the summary says so).
    let (x, y) = (
        native["final"]["x"].as_f64().unwrap(),
        native["final"]["y"].as_f64().unwrap(),
    );
    assert!(x > 3.5 && y > 1.0, "{native}");
    assert_eq!(native["passive_collisions"], 0);
}
