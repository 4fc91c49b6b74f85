//! The JSON the replay page plays: the run's rows decimated for display (the pose at full
//! precision, the plotted signals to 4 significant digits), and every event at its recorded
//! time: the plans, the scans (the schedule of `[world.sensors] rate`), the first contact.
use serde_json::{Map, Value, json};

use super::movers::MoverTrack;
use crate::run_record::RunRecord;
use fopid_navigation::NavigationRecord;
use fopid_robot::scenario::{PlantKind, Scenario};

/// At most this many trajectory rows are embedded (every `stride`-th, plus the rows at the
/// events): a 200 s run at 1 ms steps (200 001 rows) is shown every 17 ms, the main job's
/// 10 ms rows every 20 ms.
pub const MAX_DISPLAY_ROWS: usize = 12_000;

/// The time plots: title, unit and the columns drawn in each (those the trajectory has).
pub const PLOTS: [(&str, &str, &[&str]); 6] = [
    ("tracking errors e_v, e_θ", "m/s, rad", &["e_v", "e_theta"]),
    ("speed v and its reference", "m/s", &["v", "v_ref"]),
    (
        "heading θ and its reference",
        "rad",
        &["theta", "theta_ref"],
    ),
    ("yaw rate ω", "rad/s", &["omega"]),
    ("wheel inputs u_r, u_l", "", &["u_r", "u_l"]),
    ("nearest range reading", "m", &["min_range"]),
];

/// The embedded rows: indices into the trajectory's rows.
pub fn display_rows(time: &[f64], events: &[f64]) -> (Vec<usize>, usize) {
    let n = time.len();
    let stride = n.div_ceil(MAX_DISPLAY_ROWS).max(1);
    let mut rows: Vec<usize> = (0..n).step_by(stride).collect();
    if rows.last() != Some(&(n - 1)) {
        rows.push(n - 1);
    }
    // The row at (or first after) each event time, so the page shows it exactly.
    for &t in events {
        let i = time.partition_point(|&x| x < t - 1e-9);
        if i < n {
            rows.push(i);
        }
    }
    rows.sort_unstable();
    rows.dedup();
    (rows, stride)
}

/// `v` to 4 significant digits (the plots' resolution), as the shortest JSON number.
pub fn rounded(v: f64) -> Value {
    if !v.is_finite() {
        return Value::Null;
    }
    if v == 0.0 {
        return json!(0.0);
    }
    let p = 10f64.powi(3 - v.abs().log10().floor() as i32);
    json!((v * p).round() / p)
}

/// The times of the scans up to `end` on the communication-step grid t_n = n·h: scan k is cast
/// at the end of the first step ending at t ≥ k/rate − 1 ns (`rapier_world::SensorParams::rate`;
/// scan 0 when the world is built), several falling into one step counting once.
pub fn scan_times(rate: f64, h: f64, end: f64) -> Vec<f64> {
    let mut times = vec![0.0];
    let mut k: u64 = 1;
    loop {
        let due = k as f64 / rate - rapier_world::SCAN_TOLERANCE;
        let mut n = (due / h).ceil().max(0.0) as u64;
        while n > 0 && (n - 1) as f64 * h >= due {
            n -= 1;
        }
        while (n as f64) * h < due {
            n += 1;
        }
        let t = n as f64 * h;
        if t > end + 1e-9 {
            break;
        }
        if t > *times.last().expect("scan 0") {
            times.push(t);
        }
        // The next scan due after this step.
        k = (((t + rapier_world::SCAN_TOLERANCE) * rate).floor() as u64 + 1).max(k + 1);
    }
    times
}

/// The scans the trajectory records: for each scheduled scan, its time, the row that holds it
/// (the first row at or after its time and before the next scan) and that row's readings.
fn scans(run: &RunRecord, scenario: &Scenario, time: &[f64], h: f64) -> Value {
    let ranges = run.ranges();
    let sensors = &scenario.world_description().sensors;
    if ranges.is_empty() || sensors.count == 0 {
        return Value::Null;
    }
    let end = *time.last().expect("rows");
    let schedule = scan_times(sensors.rate, h, end);
    let (x, y, theta) = pose_columns(run);
    let (mut t_out, mut rows, mut pose, mut readings) = (vec![], vec![], vec![], vec![]);
    for (k, &t) in schedule.iter().enumerate() {
        let next = schedule.get(k + 1).copied().unwrap_or(f64::INFINITY);
        let i = time.partition_point(|&s| s < t - 1e-9);
        if i >= time.len() || time[i] >= next - 1e-9 {
            continue;
        }
        t_out.push(json!(t));
        rows.push(json!(i));
        // The pose the scan was cast from: the row at its time (exact when a row is there).
        pose.push(json!([x[i], y[i], theta[i]]));
        let r: Vec<Value> = ranges
            .iter()
            .map(|c| json!((c[i] * 1000.0).round() / 1000.0))
            .collect();
        readings.push(Value::Array(r));
    }
    json!({
        "angles": sensors.ray_angles(), "max_range": sensors.max_range, "rate": sensors.rate,
        "scheduled": schedule.len(), "time": t_out, "row_time_exact": true,
        "pose": pose, "ranges": readings,
    })
}

fn pose_columns(run: &RunRecord) -> (&[f64], &[f64], &[f64]) {
    let c = |n| {
        run.column(n)
            .expect("RunRecord::read checks the pose columns")
    };
    (c("x"), c("y"), c("theta"))
}

/// The final map's occupied cells, each with the time of the first recorded scan whose hit
/// (a reading below the maximum range) falls within one cell of it: the map as it grows,
/// reconstructed from the scans (the navigator records only its final map). A cell no
/// recorded hit reaches (`null`) is drawn from the end; on a known map every cell from t = 0.
fn map(nav: &NavigationRecord, scans: &Value) -> Value {
    let cells = &nav.final_map;
    let res = cells.resolution;
    if cells.occupied.is_empty() || res <= 0.0 {
        return Value::Null;
    }
    let origin = cells.occupied[0];
    let key = |p: [f64; 2]| {
        (
            ((p[0] - origin[0]) / res).round() as i64,
            ((p[1] - origin[1]) / res).round() as i64,
        )
    };
    let mut seen: std::collections::HashMap<(i64, i64), f64> = std::collections::HashMap::new();
    let known = nav.map == "known";
    if !known && let Some(times) = scans["time"].as_array() {
        let angles: Vec<f64> = serde_json::from_value(scans["angles"].clone()).unwrap_or_default();
        let max = scans["max_range"].as_f64().unwrap_or(0.0);
        for (k, t) in times.iter().enumerate() {
            let t = t.as_f64().unwrap_or(0.0);
            let p = &scans["pose"][k];
            let (px, py, pt) = (p[0].as_f64(), p[1].as_f64(), p[2].as_f64());
            let (Some(px), Some(py), Some(pt)) = (px, py, pt) else {
                continue;
            };
            for (a, d) in angles
                .iter()
                .zip(scans["ranges"][k].as_array().into_iter().flatten())
            {
                let d = d.as_f64().unwrap_or(max);
                if d >= max - 1e-6 {
                    continue;
                }
                let (s, c) = (pt + a).sin_cos();
                let (i, j) = key([px + d * c, py + d * s]);
                for di in -1..=1 {
                    for dj in -1..=1 {
                        seen.entry((i + di, j + dj)).or_insert(t);
                    }
                }
            }
        }
    }
    let occupied: Vec<Value> = cells
        .occupied
        .iter()
        .map(|&c| {
            let first = if known {
                json!(0.0)
            } else {
                seen.get(&key(c)).map_or(Value::Null, |&t| json!(t))
            };
            json!([c[0], c[1], first])
        })
        .collect();
    json!({"kind": nav.map, "resolution": res, "cells": occupied})
}

/// The page's data: see the module docs; `summary` is `summary.json` when the directory has
/// one, `movers` the moving obstacles' poses at the embedded rows.
pub fn replay_data(
    run: &RunRecord,
    scenario: &Scenario,
    summary: Option<&Value>,
    movers: &[MoverTrack],
    rows: &[usize],
    stride: usize,
) -> Value {
    let desc = scenario.world_description();
    let rapier = scenario.plant == PlantKind::Rapier;
    let h = scenario.communication_step;
    let time = run.column("time").expect("RunRecord::read checks time");
    let (x, y, theta) = pose_columns(run);
    let pick = |c: &[f64]| -> Vec<Value> { rows.iter().map(|&i| json!(c[i])).collect() };
    let mut signals = Map::new();
    let ranges = run.ranges();
    for (name, values) in &run.columns {
        if name.starts_with("range_") || ["time", "x", "y"].contains(&name.as_str()) {
            continue;
        }
        let v: Vec<Value> = rows.iter().map(|&i| rounded(values[i])).collect();
        signals.insert(name.clone(), Value::Array(v));
    }
    if !ranges.is_empty() {
        let v: Vec<Value> = rows
            .iter()
            .map(|&i| rounded(ranges.iter().map(|c| c[i]).fold(f64::INFINITY, f64::min)))
            .collect();
        signals.insert("min_range".into(), Value::Array(v));
    }
    let plots: Vec<Value> = PLOTS
        .iter()
        .filter_map(|(title, unit, cols)| {
            let present: Vec<&str> = cols
                .iter()
                .copied()
                .filter(|c| signals.contains_key(*c))
                .collect();
            (!present.is_empty()).then(|| json!({"title": title, "unit": unit, "series": present}))
        })
        .collect();
    let obstacles: Vec<Value> = if rapier {
        desc.obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let mut v = serde_json::to_value(o).expect("an obstacle serialises");
                v["name"] = json!(o.display_name(i));
                v["moving"] = json!(o.motion().is_some());
                v["centre"] = json!(o.center());
                v
            })
            .collect()
    } else {
        Vec::new()
    };
    let scans = if rapier {
        scans(run, scenario, time, h)
    } else {
        Value::Null
    };
    let nav = run.navigation.as_ref();
    let get = |k: &str| summary.map_or(Value::Null, |s| s[k].clone());
    json!({
        "scenario": scenario.name, "description": scenario.description,
        "plant": scenario.plant, "h": h,
        "source": run.trajectory.file_name().map(|f| f.to_string_lossy().to_string()),
        "source_rows": time.len(), "stride": stride,
        "rows": {"time": pick(time), "x": pick(x), "y": pick(y), "theta": pick(theta)},
        "signals": signals, "plots": plots,
        "arena": if rapier { json!(desc.arena) } else { Value::Null },
        "obstacles": obstacles,
        "chassis": desc.chassis,
        "goal": scenario.goal_point().map(|(at, tol)| json!({"at": at, "tolerance": tol})),
        "scans": scans,
        "plans": nav.map_or(json!([]), |n| json!(n.plans)),
        "map": nav.map_or(Value::Null, |n| map(n, &scans)),
        "movers": movers.iter().map(|m| json!({
            "index": m.index, "name": m.name, "x": m.x, "y": m.y,
        })).collect::<Vec<_>>(),
        "contacts": {
            "count": get("collisions"), "passive": get("passive_collisions"),
            "first": get("first_collision"),
        },
        "summary": {
            "ise_v": get("ise_v"), "ise_theta": get("ise_theta"),
            "min_clearance": get("min_clearance"), "goal_reached": get("goal_reached"),
            "reason": get("reason"),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1 ms steps at 20 Hz: every 50th step, t = 0, 0.05, …; a rate of 1/h or more scans
    /// every step; 30 Hz on 10 ms steps: due at k/30 s, cast at the first 10 ms step at or
    /// after it (0.04, 0.07, 0.1, …).
    #[test]
    fn scans_follow_the_schedule() {
        let t = scan_times(20.0, 1e-3, 0.2);
        assert_eq!(t.len(), 5);
        for (k, &s) in t.iter().enumerate() {
            assert!((s - 0.05 * k as f64).abs() < 1e-12, "{t:?}");
        }
        assert_eq!(scan_times(2000.0, 1e-3, 0.01).len(), 11);
        let t = scan_times(30.0, 0.01, 0.1);
        let want = [0.0, 0.04, 0.07, 0.1];
        assert_eq!(t.len(), want.len(), "{t:?}");
        for (a, b) in t.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{t:?}");
        }
    }

    /// The schedule is the world's own: a rapier world of `square_obstacles` scanning at
    /// 30 Hz, stepped on an awkward 7 ms grid, casts its scans at exactly these times.
    #[test]
    fn scan_times_are_the_worlds() {
        let scenario = Scenario::load("square_obstacles").unwrap();
        let mut desc = scenario.world_description();
        desc.sensors.rate = 30.0;
        let (h, steps) = (0.007, 300);
        let mut world = rapier_world::World::new(&desc).unwrap();
        let mut cast = vec![world.scan_time()];
        let mut index = world.scan_index();
        for _ in 0..steps {
            world.step(0.0, 0.0, h).unwrap();
            if world.scan_index() != index {
                index = world.scan_index();
                cast.push(world.scan_time());
            }
        }
        let ours = scan_times(30.0, h, steps as f64 * h);
        assert_eq!(ours.len(), cast.len());
        for (a, b) in ours.iter().zip(&cast) {
            assert!((a - b).abs() < 1e-12, "{a} vs the world's {b}");
        }
    }

    /// Decimation keeps the first and last rows and every event's row, at most
    /// MAX_DISPLAY_ROWS plus the events.
    #[test]
    fn display_rows_keep_the_events() {
        let time: Vec<f64> = (0..200_001).map(|n| n as f64 * 1e-3).collect();
        let (rows, stride) = display_rows(&time, &[12.3456, 99.9991]);
        assert_eq!(stride, 17);
        assert!(rows.len() <= MAX_DISPLAY_ROWS + 3);
        assert_eq!(rows[0], 0);
        assert_eq!(*rows.last().unwrap(), 200_000);
        assert!(
            rows.contains(&12_346) && rows.contains(&100_000),
            "event rows kept"
        );
    }

    /// Four significant digits, the shortest text.
    #[test]
    fn rounding_keeps_four_digits() {
        assert_eq!(rounded(0.0012345678).to_string(), "0.001235");
        assert_eq!(rounded(-123.456).to_string(), "-123.5");
        assert_eq!(rounded(f64::NAN), Value::Null);
    }
}
