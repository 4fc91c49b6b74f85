//! Every built-in obstacle scenario in closed loop through the FMU (our
//! `FopidController.fmu`, the real .so through the importer) on the rapier plant with the
//! obstacle-avoidance layer: goal reached within 0.1 m and the time limit, zero collision
//! events, clearance above the safety margin; the unreachable scenario ends with
//! `goal_reached = false` and a clear reason at its time limit.
//!
//! The clearance is checked twice: by the world (rapier/parry distance queries every step) and
//! independently from the recorded trajectory against the obstacles' analytic geometry
//! (point–circle, point–rotated-box, point–convex-polygon and arena distances minus the chassis
//! radius).
//!
//! Simulation-heavy: `cargo test --release -p fopid-orchestrator --test suite obstacles::`.
use crate::common::{json, our_fmu_controllers, simulate_ok, stderr};

use fopid_cosim::master::{self, Controllers, RunOptions, RunSummary, StepRecord, Stop};
use fopid_navigation::{MapSource, NavigationSpec};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{OBSTACLE_BUILTINS, ResolvedScenario, Scenario};
use rapier_world::{Chassis, Obstacle, WorldDescription};

fn run(r: &ResolvedScenario, c: &Controllers, every: u64) -> (RunSummary, Vec<StepRecord>) {
    let mut m = master::from_scenario(r, c).expect("master builds");
    let mut rows = Vec::new();
    let s = m
        .run(
            RunOptions {
                record_every: every,
                cost_bound: None,
                goal_hold: None,
            },
            &mut |rec| {
                rows.push(*rec);
                Ok(())
            },
        )
        .expect("run ends without an FMU or plant error");
    (s, rows)
}

/// Signed distance from point (x, y) to an obstacle (negative inside).
fn distance_to(o: &Obstacle, x: f64, y: f64) -> f64 {
    match o {
        Obstacle::Circle { center, radius, .. } => (x - center[0]).hypot(y - center[1]) - radius,
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => {
            let (s, c) = angle.sin_cos();
            let (dx, dy) = (x - center[0], y - center[1]);
            let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
            let (qx, qy) = (lx.abs() - half_extents[0], ly.abs() - half_extents[1]);
            qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0)
        }
        Obstacle::Polygon { vertices, .. } => {
            let n = vertices.len();
            let mut best = f64::INFINITY;
            let mut inside = true;
            let mut sign = 0.0;
            for i in 0..n {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let (px, py) = (x - a[0], y - a[1]);
                let t = ((px * ex + py * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
                best = best.min((px - t * ex).hypot(py - t * ey));
                let cross: f64 = ex * py - ey * px;
                if sign == 0.0 {
                    sign = cross.signum();
                } else if cross.signum() != sign {
                    inside = false;
                }
            }
            if inside { -best } else { best }
        }
    }
}

/// Clearance of the chassis at pose (x, y, θ) from every obstacle and the arena walls: for a
/// disc, the distance of its centre minus the radius; for a box, exact against circles (centre
/// to rectangle distance minus the radius) and the arena walls (the lowest corner against each
/// wall); the box built-in has only circles.
fn analytic_clearance(desc: &WorldDescription, x: f64, y: f64, theta: f64) -> f64 {
    match desc.chassis {
        Chassis::Disc { radius } => {
            let mut d = desc
                .obstacles
                .iter()
                .map(|o| distance_to(o, x, y))
                .fold(f64::INFINITY, f64::min);
            if let Some(a) = &desc.arena {
                d = d
                    .min(x - a.x_min)
                    .min(a.x_max - x)
                    .min(y - a.y_min)
                    .min(a.y_max - y);
            }
            d - radius
        }
        Chassis::Box {
            half_length,
            half_width,
        } => {
            let (s, c) = theta.sin_cos();
            let mut d = f64::INFINITY;
            for o in &desc.obstacles {
                let Obstacle::Circle { center, radius, .. } = o else {
                    panic!("the box built-in has circle obstacles only")
                };
                // The circle's centre in the chassis frame, then its distance to the rectangle.
                let (dx, dy) = (center[0] - x, center[1] - y);
                let (f, l) = (dx * c + dy * s, -dx * s + dy * c);
                let gap = ((f.abs() - half_length).max(0.0)).hypot((l.abs() - half_width).max(0.0));
                d = d.min(gap - radius);
            }
            if let Some(a) = &desc.arena {
                for (sf, sl) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    let (f, l) = (sf * half_length, sl * half_width);
                    let (px, py) = (x + f * c - l * s, y + f * s + l * c);
                    d = d
                        .min(px - a.x_min)
                        .min(a.x_max - px)
                        .min(py - a.y_min)
                        .min(a.y_max - py);
                }
            }
            d
        }
    }
}

#[test]
fn every_obstacle_scenario_reaches_its_goal_through_the_fmu_without_touching_anything() {
    let (_dir, controllers) = our_fmu_controllers();
    for b in OBSTACLE_BUILTINS.iter().filter(|b| b.name != "unreachable") {
        let s = Scenario::from_toml(b.toml, b.name).unwrap();
        let r = s.clone().resolve(b.name).unwrap();
        let desc = s.world_description();
        let margin = s.avoidance.expect("[avoidance]").safety_margin;
        let ([gx, gy], tol) = s.goal_point().expect("a goal");
        // The acceptance radius these scenarios are written for (docs/obstacles.md).
        assert_eq!(tol, 0.1, "{}: goal tolerance", b.name);
        let (summary, rows) = run(&r, &controllers, 10);
        assert_eq!(summary.stop, Stop::Completed, "{}", b.name);
        assert_eq!(summary.steps, r.steps, "{}: ran to the time limit", b.name);

        // Goal, judged from the final state (not from the summary's own verdict).
        let o = summary.final_outputs;
        let d_goal = (o.x - gx).hypot(o.y - gy);
        let goal = summary.goal.as_ref().unwrap();
        assert!(d_goal <= 0.1, "{}: {d_goal} m from the goal", b.name);
        assert!(
            goal.reached && goal.reason.is_none(),
            "{}: {goal:?}",
            b.name
        );
        assert_eq!(goal.distance, d_goal);
        let at = goal.reached_at.unwrap();
        assert!(at < s.duration, "{}: reached at {at}", b.name);

        // No collision event, clearance above the margin (world's view).
        let c = summary.contacts.as_ref().unwrap();
        assert_eq!(c.collisions, 0, "{}: {c:?}", b.name);
        assert!(c.min_clearance > margin, "{}: {c:?}", b.name);

        // The same from the analytic geometry along the recorded trajectory (every 10 ms):
        // above the margin, and never below the world's per-step minimum (to 1e-9 m).
        let analytic = rows
            .iter()
            .map(|row| analytic_clearance(&desc, row.plant.x, row.plant.y, row.plant.theta))
            .fold(f64::INFINITY, f64::min);
        assert!(
            analytic > margin,
            "{}: analytic clearance {analytic}",
            b.name
        );
        assert!(
            analytic >= c.min_clearance - 1e-9,
            "{}: analytic {analytic} < world {}",
            b.name,
            c.min_clearance
        );
        // The obstacles mattered: the layer turned away (or, in the corridor whose centre
        // line is the path, at least slowed down: v_d below the cruise speed while still
        // farther from the goal than the reference's own slow-down radius).
        let ReferenceSpec::Waypoints {
            cruise_speed,
            slow_radius,
            ..
        } = s.reference
        else {
            panic!("{}: waypoint reference", b.name)
        };
        let avoiding = rows.iter().filter(|r| r.avoiding).count();
        let slowed = rows
            .iter()
            .filter(|r| {
                r.reference.v_d < cruise_speed
                    && (r.plant.x - gx).hypot(r.plant.y - gy) > slow_radius
            })
            .count();
        assert!(avoiding + slowed > 0, "{}: the layer never acted", b.name);
        if b.name != "corridor" {
            assert!(avoiding > 0, "{}: never turned away", b.name);
        }
        println!(
            "{:<17} goal within {d_goal:.4} m from t = {at:.2} s (limit {} s), min clearance \
             {:.3} m (analytic {analytic:.3} m, margin {margin} m), turning away {:.1} s, slowed {:.1} s",
            b.name,
            s.duration,
            c.min_clearance,
            avoiding as f64 * 0.01,
            slowed as f64 * 0.01
        );
    }
}

/// The goal is inside a closed room (four walls around it, no opening; the geometry of
/// `unreachable.toml`). On the sensed map the robot explores until the walls it has seen close
/// the room, then the run stops before its time limit with the reason; on the known map the
/// planner proves it at t = 0, before a single step.
#[test]
fn an_unreachable_goal_is_reported_as_soon_as_the_map_proves_it() {
    let (_dir, controllers) = our_fmu_controllers();
    let s = Scenario::load("unreachable").unwrap();
    let r = s.clone().resolve("unreachable").unwrap();
    let ([gx, gy], _) = s.goal_point().unwrap();
    let (summary, _) = run(&r, &controllers, 0);
    let Stop::Unreachable { time, reason } = &summary.stop else {
        panic!("{:?}", summary.stop);
    };
    assert!(*time < s.duration, "reported at {time} s");
    assert!(
        reason.starts_with("the map so far leaves no path"),
        "{reason}"
    );
    let o = summary.final_outputs;
    // The walls' inner faces are 1.1 m from the goal: the chassis centre cannot get closer
    // than 1.1 − 0.42 m without a collision.
    let d = (o.x - gx).hypot(o.y - gy);
    assert!(d > 1.1 - 0.42, "{d}");
    assert_eq!(summary.contacts.unwrap().collisions, 0);
    let g = summary.goal.unwrap();
    assert!(!g.reached && g.reached_at.is_none());
    let why = g.reason.unwrap();
    assert!(why.contains("found unreachable at t = "), "{why}");
    let nav = summary.navigation.unwrap();
    assert_eq!(nav.unreachable.as_deref(), Some(reason.as_str()));
    println!("unreachable (sensed) at t = {time} s: {reason}");

    let mut known = s.clone();
    known.navigation = Some(NavigationSpec {
        map: MapSource::Known,
        ..NavigationSpec::default()
    });
    let r = known.resolve("unreachable, known map").unwrap();
    let (summary, _) = run(&r, &controllers, 0);
    assert_eq!(summary.steps, 0);
    let Stop::Unreachable { time, reason } = &summary.stop else {
        panic!("{:?}", summary.stop);
    };
    assert_eq!(*time, 0.0);
    assert!(reason.contains("no path from start to goal"), "{reason}");
}

/// Without the avoidance layer the robot drives straight into the box: the world raises a
/// collision event naming it, and the goal is not reached — the layer is what makes the
/// other scenarios pass.
#[test]
fn without_avoidance_the_box_is_hit() {
    let mut s = Scenario::load("box_on_path").unwrap();
    s.avoidance = None;
    let r = s.resolve("box_on_path").unwrap();
    let (summary, _) = run(&r, &Controllers::InProcess, 0);
    let c = summary.contacts.unwrap();
    assert!(c.collisions >= 1, "{c:?}");
    let (time, name) = c.first_collision.unwrap();
    assert_eq!(name, "box");
    // Straight at ≤ 0.25 m/s from x = 0: the chassis (r = 0.42) meets the box face x = 3.6 at
    // x = 3.18, not before 3.18 / 0.25 = 12.7 s.
    assert!(time > 12.7, "{time}");
    assert_eq!(c.min_clearance, 0.0);
    assert!(!summary.goal.unwrap().reached);
}

/// `fopid simulate --plant rapier` end to end through the packaged FMU: the CSV gains the
/// avoidance flag and one column per ray (the held scan's readings, within [0, max_range]; on
/// rows written at a scan step each is no shorter than the analytic distance from the robot's
/// centre to the nearest obstacle), the summary gains
/// `collisions`, `min_clearance`, `goal_reached`; on an obstacle-free paper scenario the
/// rapier plant writes no range columns and reports zero collisions.
#[test]
fn simulate_with_the_rapier_plant_writes_ranges_collisions_clearance_and_goal() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("wall_gap");
    let o = simulate_ok(
        "wall_gap",
        &["--plant", "rapier", "--output-interval", "0.1"],
        &out,
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("0 collision(s)") && stdout.contains("reached"),
        "{stdout}"
    );

    let s = Scenario::load("wall_gap").unwrap();
    let desc = s.world_description();
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let (header, rows) = fopid_cosim::plot::numeric_rows(&text, "trajectory.csv").unwrap();
    let rays = desc.sensors.count;
    assert_eq!(header.len(), 16 + 1 + rays, "{header:?}");
    assert_eq!(header[16], "avoiding");
    assert_eq!(header[17], "range_0");
    assert_eq!(header[16 + rays], format!("range_{}", rays - 1));
    assert_eq!(rows.len(), 1201, "0, 0.1, …, 120 s");
    let radius = 0.42;
    // A reading is the distance along its ray from where the scan was cast, so it is no
    // shorter than the nearest obstacle *from the scan pose*. The sensors scan at 20 Hz (every
    // 50th step of 1 ms) and the rows are every 0.1 s = two scan periods, so every row is
    // written at a scan step: its pose is the scan pose and the bound holds to rounding. (Between
    // scans a held reading can be shorter than the current nearest distance by as much as the
    // robot moved since the scan.)
    assert_eq!(desc.sensors.rate, 20.0, "the default scan rate");
    for row in &rows {
        let (x, y) = (row[1], row[2]);
        let nearest = analytic_clearance(&desc, x, y, 0.0) + radius;
        for &r in &row[17..] {
            assert!((0.0..=desc.sensors.max_range).contains(&r), "{r}");
            assert!(
                r >= nearest - 1e-6,
                "t = {}: ray {r} < nearest {nearest}",
                row[0]
            );
        }
    }
    assert!(
        rows.iter().any(|r| r[16] == 1.0),
        "the avoiding flag is set somewhere"
    );

    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["plant"], "rapier");
    assert_eq!(summary["collisions"], 0);
    assert_eq!(summary["goal_reached"], true);
    assert!(summary["first_collision"].is_null());
    let clearance = summary["min_clearance"].as_f64().unwrap();
    assert!(clearance > 0.1 && clearance < 1.0, "{clearance}");
    assert_eq!(summary["goal"]["position"], serde_json::json!([8.0, 0.0]));
    assert!(summary["goal"]["distance"].as_f64().unwrap() < 0.1);

    // A paper scenario on the rapier plant: no sensors, no range columns, 0 collisions, no
    // obstacle so no clearance, and no goal for a tracking reference.
    let out = tmp.path().join("circular");
    let args = [
        "--plant",
        "rapier",
        "--in-process",
        "--output-interval",
        "1",
    ];
    simulate_ok("circular", &args, &out);
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let (header, _) = fopid_cosim::plot::numeric_rows(&text, "trajectory.csv").unwrap();
    assert_eq!(header.len(), 16, "{header:?}");
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["plant"], "rapier");
    assert_eq!(summary["collisions"], 0);
    assert!(summary["min_clearance"].is_null());
    assert!(summary["goal_reached"].is_null());
    assert!(summary["final_position_error"].as_f64().unwrap() < 0.02);
}

/// The unreachable scenario through the CLI: exit status 0 (the run itself succeeded), the
/// summary says `goal_reached = false`, the run stopped before its limit with the reason, and
/// stderr says so too.
#[test]
fn simulate_reports_an_unreachable_goal() {
    let tmp = tempfile::tempdir().unwrap();
    let o = simulate_ok(
        "unreachable",
        &["--in-process", "--output-interval", "1"],
        tmp.path(),
    );
    let stderr = stderr(&o);
    assert!(stderr.contains("goal unreachable"), "{stderr}");
    let summary = json(&tmp.path().join("summary.json"));
    assert_eq!(summary["goal_reached"], false);
    assert_eq!(summary["diverged"], false);
    let reason = summary["reason"].as_str().unwrap();
    assert!(
        reason.starts_with("goal unreachable: the map so far leaves no path"),
        "{reason}"
    );
    assert!(summary["stop_time"].as_f64().unwrap() < 150.0);
    let why = summary["goal"]["reason"].as_str().unwrap();
    assert!(why.contains("found unreachable"), "{why}");
    assert_eq!(
        summary["navigation"]["unreachable"].as_str().unwrap(),
        reason.trim_start_matches("goal unreachable: ")
    );
}
