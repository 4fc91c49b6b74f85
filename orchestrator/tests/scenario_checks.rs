//! A new user's own scenario file: what is refused when it loads (targets inside obstacles or
//! outside the arena, a track wider than the chassis), what loads with a warning (an implausible
//! wheel radius or mass, loops without gains), the documented defaults of the waypoint radii, and
//! what a run without obstacles prints. Every expected message and number below is derived by
//! hand from the geometry written in the test.
use crate::common::{
    assert_contains_all, fails_naming, fopid_ok, json, simulate_args, simulate_ok, stderr,
    temp_file, write_file,
};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{Scenario, all_builtins, builtin};

/// A world with every obstacle shape: the arena x ∈ (−2, 10), y ∈ (−4, 4); a box `box` centred
/// at (4, 0) with half-extents (0.4, 0.6); a box `rotated` centred at (2, −2) with half-extents
/// (1, 0.1) turned by π/4; a circle `pillar` centred at (6, 2) of radius 0.5; a triangle
/// `wedge` (7, −2), (9, −2), (7, 0). The robot starts at the origin (a 0.42 m disc, clear of
/// all of them). `targets` is the `[reference.waypoints]` body, `goal` any `[goal]` lines.
fn world(targets: &str, goal: &str) -> String {
    format!(
        r#"name = "t"
duration = 1.0
plant = "rapier"

[reference.waypoints]
{targets}
cruise_speed = 0.25

[world.arena]
x_min = -2.0
y_min = -4.0
x_max = 10.0
y_max = 4.0

[[world.obstacles]]
shape = "box"
name = "box"
center = [4.0, 0.0]
half_extents = [0.4, 0.6]

[[world.obstacles]]
shape = "box"
name = "rotated"
center = [2.0, -2.0]
half_extents = [1.0, 0.1]
angle = 0.7853981633974483

[[world.obstacles]]
shape = "circle"
name = "pillar"
center = [6.0, 2.0]
radius = 0.5

[[world.obstacles]]
shape = "polygon"
name = "wedge"
vertices = [[7.0, -2.0], [9.0, -2.0], [7.0, 0.0]]

[goal]
{goal}

[velocity]
Kp = 28.3

[azimuth]
Kp = 13.2
"#
    )
}

/// The `circular` built-in cut to 0.1 s (100 steps), for runs that only look at what is
/// printed before and after.
fn short_circular() -> String {
    let text = builtin("circular").unwrap().toml;
    assert!(text.contains("duration = 60.0\n"), "{text}");
    text.replace("duration = 60.0\n", "duration = 0.1\n")
}

fn load_error(text: &str) -> String {
    match Scenario::from_toml(text, "t") {
        Ok(_) => panic!("should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Each shape refuses a target inside it and accepts one just outside, the arena refuses a
/// target outside or on its edge, and the message names the key, the point and the obstacle.
#[test]
fn a_waypoint_or_goal_inside_an_obstacle_or_outside_the_arena_is_refused_naming_the_key() {
    let inside = |key: &str, p: &str, name: &str| {
        format!(
            "scenario t: {key} = {p} is inside the obstacle {name} ([[world.obstacles]]): the \
             robot can never reach it"
        )
    };
    // A free last waypoint, so that only the point under test can be refused.
    let end = "[1.0, 3.0]";
    // (waypoint 0, what is refused: None = accepted). By hand:
    // box: |4.35 − 4| = 0.35 < 0.4 and |0.55| < 0.6 inside; |4.45 − 4| = 0.45 > 0.4 outside
    //   (0.05 m from the box: well within the robot's 0.42 m radius, yet not the box's shape).
    // rotated: the offset (0.6, 0.6) is (0.849, 0) in the box's frame (turned by −π/4): inside;
    //   (0.9, 0) is (0.636, −0.636): |−0.636| > 0.1 outside (unrotated it would be inside).
    // pillar: |(0.3, 0.3)| = 0.424 < 0.5 inside; |(0.4, 0.4)| = 0.566 > 0.5 outside.
    // wedge: (0.9, 0.9) from (7, −2) has 0.9 + 0.9 = 1.8 < 2 inside; (1.1, 1.1): 2.2 > 2.
    let cases = [
        ("[4.35, 0.55]", Some("box")),
        ("[4.45, 0.0]", None),
        ("[2.6, -1.4]", Some("rotated")),
        ("[2.9, -2.0]", None),
        ("[6.3, 2.3]", Some("pillar")),
        ("[6.4, 2.4]", None),
        ("[7.9, -1.1]", Some("wedge")),
        ("[8.1, -0.9]", None),
    ];
    for (p, refused) in cases {
        let text = world(&format!("waypoints = [{p}, {end}]"), "");
        match refused {
            Some(name) => assert_eq!(
                load_error(&text),
                inside("[reference.waypoints] waypoints[0]", p, name)
            ),
            None => {
                Scenario::from_toml(&text, "t").unwrap_or_else(|e| panic!("{p}: {e}"));
            }
        }
    }
    // The last waypoint is the goal when [goal] gives no position, and the message says so.
    let text = world("waypoints = [[1.0, 3.0], [4.35, 0.55]]", "");
    assert_eq!(
        load_error(&text),
        inside(
            "[reference.waypoints] waypoints[1] (the last waypoint: the goal)",
            "[4.35, 0.55]",
            "box"
        )
    );
    // [goal] position is checked as well, beside free waypoints.
    let text = world("waypoints = [[1.0, 3.0]]", "position = [6.3, 2.3]");
    assert_eq!(
        load_error(&text),
        inside("[goal] position", "[6.3, 2.3]", "pillar")
    );
    // Outside the arena, and on its edge (the start pose's rule: strictly inside).
    let outside = |key: &str, p: &str| {
        format!(
            "scenario t: {key} = {p} is outside the arena: [world.arena] x_min = -2, x_max = 10, \
             y_min = -4, y_max = 4 (a target must lie strictly inside)"
        )
    };
    for p in ["[10.5, 0.0]", "[3.0, -4.0]"] {
        let text = world(&format!("waypoints = [{p}, {end}]"), "");
        assert_eq!(
            load_error(&text),
            outside("[reference.waypoints] waypoints[0]", p)
        );
    }
    let text = world("waypoints = [[1.0, 3.0]]", "position = [-2.5, 0.0]");
    assert_eq!(load_error(&text), outside("[goal] position", "[-2.5, 0.0]"));
    // The CLI refuses the file before anything runs, with the same message and no panic.
    let (tmp, file) = temp_file(
        "inside.toml",
        world("waypoints = [[4.35, 0.55], [1.0, 3.0]]", ""),
    );
    let out = tmp.path().join("out");
    let e = fails_naming(
        &simulate_args(&file, &["--in-process"], &out),
        &["[reference.waypoints] waypoints[0] = [4.35, 0.55] is inside the obstacle box"],
    );
    assert!(!out.join("summary.json").exists(), "{e}");
}

/// The start pose's check is unchanged (the same geometry, now shared with the targets): a
/// start inside the box is refused, naming it.
#[test]
fn a_start_inside_an_obstacle_is_still_refused() {
    let text = world("waypoints = [[1.0, 3.0]]", "")
        .replace("[goal]\n", "[initial]\nx = 4.0\ny = 0.0\n\n[goal]\n");
    let e = load_error(&text);
    assert!(e.contains("the robot's start pose overlaps box"), "{e}");
}

/// A box chassis 0.43 m wide (half_width 0.215) carries wheels up to 0.43 m apart: l = 0.215
/// loads, l = 0.3 (wheels 0.6 m apart) is refused naming both keys and both values. A disc
/// chassis is not checked.
#[test]
fn a_track_wider_than_the_box_chassis_is_refused_naming_both_keys() {
    let with = |l: f64, chassis: &str| {
        world("waypoints = [[1.0, 3.0]]", "").replace(
            "[world.arena]",
            &format!("[robot]\nl = {l:?}\n\n[world]\nchassis = {chassis}\n\n[world.arena]"),
        )
    };
    let boxed = r#"{ kind = "box", half_length = 0.255, half_width = 0.215 }"#;
    Scenario::from_toml(&with(0.215, boxed), "t").unwrap();
    assert_eq!(
        load_error(&with(0.3, boxed)),
        "scenario t: [robot] l = 0.3 m (the half-track: the wheels 0.6 m apart) is wider than the \
         box chassis: [world] chassis half_width = 0.215 m (0.43 m wide); the wheels must lie \
         within the chassis (l <= half_width)"
    );
    let disc = r#"{ kind = "disc", radius = 0.2 }"#;
    Scenario::from_toml(&with(0.3, disc), "t").unwrap();
}

/// Every built-in scenario loads without an error or any of the load-time warnings, and
/// `fopid scenarios` lists them with nothing on stderr.
#[test]
fn every_builtin_loads_without_error_or_warning() {
    for b in all_builtins() {
        let s = Scenario::from_toml(b.toml, b.name).unwrap_or_else(|e| panic!("{e}"));
        let warnings: Vec<String> = s
            .robot_warnings()
            .into_iter()
            .chain(s.default_gains_warnings())
            .chain(s.grip_warnings())
            .collect();
        assert!(warnings.is_empty(), "{}: {warnings:?}", b.name);
    }
    let o = fopid_ok(&["scenarios"]);
    assert_eq!(stderr(&o), "");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).lines().count(),
        all_builtins().count()
    );
}

/// r = 57 (the paper's 0.057 m typed in mm) and M = 24000 (24 kg in g) load and run, with a
/// warning each on stderr naming the key, the value and the range; the range's ends are
/// plausible (no warning).
#[test]
fn an_implausible_wheel_radius_or_mass_warns_and_runs() {
    let base = short_circular();
    let (tmp, file) = temp_file(
        "units.toml",
        format!("{base}\n[robot]\nr = 57.0\nM = 24000.0\n"),
    );
    let out = tmp.path().join("out");
    let e = stderr(&simulate_ok(&file, &["--in-process"], &out));
    let warnings = [
        "scenario circular: [robot] r = 57 m is outside the plausible wheel radius of a wheeled \
         mobile robot, 0.01–0.5 m: check its unit",
        "scenario circular: [robot] M = 24000 kg is outside the plausible mass of a wheeled \
         mobile robot, 0.1–1000 kg: check its unit",
    ];
    assert_contains_all(&e, &warnings, "stderr");
    assert!(out.join("summary.json").is_file());
    for (r, m) in [(0.01, 0.1), (0.5, 1000.0)] {
        let text = format!("{base}\n[robot]\nr = {r:?}\nM = {m:?}\n");
        let s = Scenario::from_toml(&text, "t").unwrap();
        assert_eq!(s.robot_warnings(), Vec::<String>::new(), "r = {r}, M = {m}");
    }
}

/// docs/scenarios.md gives `switch_radius` = 0.2 m, `slow_radius` = 0.5 m and `stop_radius` =
/// 0.01 m as the defaults: a table without them loads with those values (the `bending`
/// built-in with the three lines removed is the built-in itself). `cruise_speed` defaults to
/// the built-ins' 0.25 m/s (docs/scenarios.md), so without it too the table is the built-in's.
#[test]
fn the_waypoint_radii_default_to_the_documented_values() {
    let bending = builtin("bending").unwrap().toml;
    let mut stripped = String::new();
    for line in bending.lines() {
        let radius = ["switch_radius", "slow_radius", "stop_radius"]
            .iter()
            .any(|k| line.starts_with(k));
        if !radius {
            stripped += line;
            stripped += "\n";
        }
    }
    assert_eq!(stripped.lines().count(), bending.lines().count() - 3);
    let s = Scenario::from_toml(&stripped, "t").unwrap();
    let ReferenceSpec::Waypoints {
        switch_radius,
        slow_radius,
        stop_radius,
        ..
    } = s.reference
    else {
        panic!("a waypoint reference")
    };
    assert_eq!((switch_radius, slow_radius, stop_radius), (0.2, 0.5, 0.01));
    assert_eq!(s, Scenario::from_toml(bending, "bending").unwrap());
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/scenarios.md"),
    )
    .unwrap()
    .split_whitespace()
    .collect::<Vec<_>>()
    .join(" ");
    let stated = [
        "`switch_radius` = 0.2 m",
        "`slow_radius` = 0.5 m",
        "`stop_radius` = 0.01 m",
        "`cruise_speed` = 0.25 m/s",
    ];
    assert_contains_all(&docs, &stated, "docs/scenarios.md");
    let no_speed = stripped.replace("cruise_speed = 0.25\n", "");
    assert_eq!(no_speed.lines().count(), stripped.lines().count() - 1);
    assert_eq!(s, Scenario::from_toml(&no_speed, "t").unwrap());
}

/// The rapier plant with no `[world]` has no obstacles and no walls: the run says so instead
/// of "minimum clearance inf m", and summary.json (valid JSON) keeps `min_clearance` null.
/// With obstacles it prints the clearance that summary.json holds, to 3 decimals.
#[test]
fn a_run_without_obstacles_says_so_and_summary_json_stays_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("open");
    let quick = ["--in-process", "--output-interval", "0.1"];
    let o = simulate_ok(
        "circular",
        &[&quick[..], &["--plant", "rapier"]].concat(),
        &out,
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout
            .contains("circular: 0 collision(s), no obstacles or walls (no clearance to measure)"),
        "{stdout}"
    );
    assert!(!stdout.contains("inf"), "{stdout}");
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["collisions"], 0);
    assert!(summary["min_clearance"].is_null(), "{summary}");

    let out = tmp.path().join("box");
    let o = simulate_ok("box_on_path", &quick, &out);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let clearance = json(&out.join("summary.json"))["min_clearance"]
        .as_f64()
        .unwrap();
    assert!(
        stdout.contains(&format!(
            "box_on_path: 0 collision(s), minimum clearance {clearance:.3} m"
        )),
        "{stdout}"
    );
}

/// Without `[velocity]` and `[azimuth]` the loops run on the controller's start values, P-only
/// with Kp = 1 (what summary.json shows): `fopid simulate` warns, naming each table and those
/// values; a gains file that sets the velocity gains leaves only the azimuth warning.
#[test]
fn loops_without_gain_tables_warn_and_run_p_only() {
    let base = short_circular();
    let cut = base.find("[velocity]").expect("circular has [velocity]");
    let (tmp, file) = temp_file("no_gains.toml", &base[..cut]);
    let warning = |table: &str| {
        format!(
            "scenario circular: no gains for the {table} loop: neither [{table}] nor a gains file \
             sets Kp, Ki or Kd, so it runs on the controller's start values, P-only control \
             with Kp = 1, Ki = 0, Kd = 0 (set them in [{table}] or give --gains FILE)"
        )
    };
    let run = |file: &str, gains: &[&str], out: &str| {
        let out = tmp.path().join(out);
        let o = simulate_ok(file, &[&["--in-process"], gains].concat(), &out);
        (stderr(&o), json(&out.join("summary.json")))
    };
    let (e, summary) = run(&file, &[], "p_only");
    assert!(e.contains(&warning("velocity")), "{e}");
    assert!(e.contains(&warning("azimuth")), "{e}");
    for table in ["velocity", "azimuth"] {
        let t = &summary[table];
        assert_eq!(
            (t["Kp"].as_f64(), t["Ki"].as_f64(), t["Kd"].as_f64()),
            (Some(1.0), Some(0.0), Some(0.0))
        );
    }
    let gains = write_file(
        tmp.path(),
        "gains.toml",
        "[velocity]\nKp = 28.3\nKi = 133.0\n",
    );
    let (e, summary) = run(&file, &["--gains", &gains], "velocity_gains");
    assert!(!e.contains(&warning("velocity")), "{e}");
    assert!(e.contains(&warning("azimuth")), "{e}");
    assert_eq!(summary["velocity"]["Kp"], 28.3);
    // The built-in with its tables: no such warning.
    let file = write_file(tmp.path(), "with_gains.toml", &base);
    let (e, _) = run(&file, &[], "with");
    assert!(!e.contains("no gains"), "{e}");
}
