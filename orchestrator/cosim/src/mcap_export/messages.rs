//! The JSON messages of `run.mcap`, one builder per message type (the fields of
//! `schemas`). Lengths in m, angles in rad, in the frames `world` (the scenario's x, y;
//! z up) and `base_link` (the chassis centre, x along the heading).
use rapier_world::{Arena, Chassis, Obstacle};
use serde_json::{Value, json};

use fopid_navigation::{MapCells, PlanRecord};

/// The fixed frame: the scenario's plane.
pub const WORLD_FRAME: &str = "world";
/// The robot's frame: origin at the chassis centre (the axle midpoint), x along the heading.
pub const ROBOT_FRAME: &str = "base_link";

/// Drawn height of walls and obstacles, m (the world is planar).
const OBSTACLE_HEIGHT: f64 = 0.3;
/// Drawn height of the chassis, m.
const ROBOT_HEIGHT: f64 = 0.15;

const WALL_COLOR: [f64; 4] = [0.27, 0.27, 0.27, 1.0];
const OBSTACLE_COLOR: [f64; 4] = [0.63, 0.43, 0.24, 1.0];
const MOVER_COLOR: [f64; 4] = [0.84, 0.15, 0.16, 1.0];
const ROBOT_COLOR: [f64; 4] = [0.12, 0.47, 0.71, 0.8];
const GOAL_COLOR: [f64; 4] = [0.17, 0.63, 0.17, 0.4];
const PLAN_COLOR: [f64; 4] = [0.58, 0.40, 0.74, 1.0];

/// A time of the run, ns, as a `time` (`sec`, `nsec`).
pub fn time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// The rotation by `yaw` about z as a unit quaternion (x, y, z, w) = (0, 0, sin ψ/2, cos ψ/2).
pub fn yaw_quaternion(yaw: f64) -> Value {
    let (s, c) = (0.5 * yaw).sin_cos();
    json!({"x": 0.0, "y": 0.0, "z": s, "w": c})
}

fn vector(x: f64, y: f64, z: f64) -> Value {
    json!({"x": x, "y": y, "z": z})
}

fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Value {
    json!({"position": vector(x, y, z), "orientation": yaw_quaternion(yaw)})
}

fn color([r, g, b, a]: [f64; 4]) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// The robot's pose at `ns`: `world` → `base_link`, translation (x, y, 0), heading θ about z.
pub fn frame_transform(ns: u64, x: f64, y: f64, theta: f64) -> Value {
    json!({
        "timestamp": time(ns), "parent_frame_id": WORLD_FRAME, "child_frame_id": ROBOT_FRAME,
        "translation": vector(x, y, 0.0), "rotation": yaw_quaternion(theta),
    })
}

/// A scene entity `id` in `frame` with `primitives` (`{"cubes": [...]}`, …) laid over the
/// empty lists, and `metadata` as key/value pairs.
fn entity(ns: u64, frame: &str, id: &str, primitives: Value, metadata: &[(&str, String)]) -> Value {
    let mut e = json!({
        "timestamp": time(ns), "frame_id": frame, "id": id, "lifetime": time(0),
        "frame_locked": frame != WORLD_FRAME,
        "metadata": metadata.iter().map(|(k, v)| json!({"key": k, "value": v})).collect::<Vec<_>>(),
        "arrows": [], "cubes": [], "cylinders": [], "lines": [], "triangles": [],
    });
    for (k, v) in primitives.as_object().expect("primitives are an object") {
        e[k] = v.clone();
    }
    e
}

fn cube(x: f64, y: f64, yaw: f64, size: [f64; 2], height: f64, rgba: [f64; 4]) -> Value {
    json!({
        "pose": pose(x, y, 0.5 * height, yaw), "size": vector(size[0], size[1], height),
        "color": color(rgba),
    })
}

fn cylinder(x: f64, y: f64, radius: f64, height: f64, rgba: [f64; 4]) -> Value {
    json!({
        "pose": pose(x, y, 0.5 * height, 0.0),
        "size": vector(2.0 * radius, 2.0 * radius, height),
        "bottom_scale": 1.0, "top_scale": 1.0, "color": color(rgba),
    })
}

/// A convex polygon extruded to `height`: the top face (a fan) and the sides, as a triangle
/// list.
fn prism(vertices: &[[f64; 2]], height: f64, rgba: [f64; 4]) -> Value {
    let mut points = Vec::new();
    let p = |v: [f64; 2], z: f64| vector(v[0], v[1], z);
    for i in 1..vertices.len().saturating_sub(1) {
        for v in [vertices[0], vertices[i], vertices[i + 1]] {
            points.push(p(v, height));
        }
    }
    for (i, &a) in vertices.iter().enumerate() {
        let b = vertices[(i + 1) % vertices.len()];
        for (v, z) in [
            (a, 0.0),
            (b, 0.0),
            (b, height),
            (a, 0.0),
            (b, height),
            (a, height),
        ] {
            points.push(p(v, z));
        }
    }
    json!({"pose": pose(0.0, 0.0, 0.0, 0.0), "points": points, "color": color(rgba)})
}

/// The entity of obstacle `o` (index `index`) with its centre at `at` (its scenario centre,
/// or a recorded pose of a moving one).
pub fn obstacle(ns: u64, o: &Obstacle, index: usize, at: Option<[f64; 2]>, note: &str) -> Value {
    let moving = o.motion().is_some();
    let rgba = if moving { MOVER_COLOR } else { OBSTACLE_COLOR };
    let name = o.display_name(index);
    let primitives = match o {
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => {
            let c = at.unwrap_or(*center);
            let size = [2.0 * half_extents[0], 2.0 * half_extents[1]];
            json!({"cubes": [cube(c[0], c[1], *angle, size, OBSTACLE_HEIGHT, rgba)]})
        }
        Obstacle::Circle { center, radius, .. } => {
            let c = at.unwrap_or(*center);
            json!({"cylinders": [cylinder(c[0], c[1], *radius, OBSTACLE_HEIGHT, rgba)]})
        }
        Obstacle::Polygon { vertices, .. } => {
            let shift = at.map_or([0.0, 0.0], |a| {
                let c = o.center();
                [a[0] - c[0], a[1] - c[1]]
            });
            let moved: Vec<[f64; 2]> = vertices
                .iter()
                .map(|v| [v[0] + shift[0], v[1] + shift[1]])
                .collect();
            json!({"triangles": [prism(&moved, OBSTACLE_HEIGHT, rgba)]})
        }
    };
    let mut metadata = vec![("name", name.clone())];
    if moving {
        metadata.push(("moving", note.to_string()));
    }
    entity(
        ns,
        WORLD_FRAME,
        &format!("obstacle/{name}"),
        primitives,
        &metadata,
    )
}

/// The arena's four walls (the plot's rectangles, `crate::plot::arena_walls`) as cubes.
pub fn arena(ns: u64, a: &Arena) -> Value {
    let cubes: Vec<Value> = crate::plot::arena_walls(a)
        .iter()
        .map(|[(x0, y0), (x1, y1)]| {
            let centre = [0.5 * (x0 + x1), 0.5 * (y0 + y1)];
            let size = [x1 - x0, y1 - y0];
            cube(centre[0], centre[1], 0.0, size, OBSTACLE_HEIGHT, WALL_COLOR)
        })
        .collect();
    entity(ns, WORLD_FRAME, "arena", json!({"cubes": cubes}), &[])
}

/// The chassis, its true outline (a disc or a box about the axle midpoint), in `base_link`
/// and locked to it, with an arrow along the heading.
pub fn robot(ns: u64, chassis: &Chassis) -> Value {
    let (body, kind, length) = match *chassis {
        Chassis::Disc { radius } => (
            json!({"cylinders": [cylinder(0.0, 0.0, radius, ROBOT_HEIGHT, ROBOT_COLOR)]}),
            format!("disc, radius {radius} m"),
            radius,
        ),
        Chassis::Box {
            half_length,
            half_width,
        } => (
            json!({"cubes": [cube(0.0, 0.0, 0.0, [2.0 * half_length, 2.0 * half_width],
                ROBOT_HEIGHT, ROBOT_COLOR)]}),
            format!("box, {} m x {} m", 2.0 * half_length, 2.0 * half_width),
            half_length,
        ),
    };
    let mut primitives = body;
    primitives["arrows"] = json!([{
        "pose": pose(0.0, 0.0, ROBOT_HEIGHT, 0.0), "shaft_length": 0.7 * length,
        "shaft_diameter": 0.02, "head_length": 0.3 * length, "head_diameter": 0.06,
        "color": color([1.0, 1.0, 1.0, 1.0]),
    }]);
    entity(ns, ROBOT_FRAME, "robot", primitives, &[("chassis", kind)])
}

/// The goal disc (the tolerance about the goal point), flat on the ground.
pub fn goal(ns: u64, at: [f64; 2], tolerance: f64) -> Value {
    let disc = cylinder(at[0], at[1], tolerance, 0.01, GOAL_COLOR);
    entity(ns, WORLD_FRAME, "goal", json!({"cylinders": [disc]}), &[])
}

/// A scene update of `entities`.
pub fn scene_update(entities: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": entities})
}

/// A plan of the navigator as a line strip through its way points, at its time `ns`.
pub fn plan(ns: u64, p: &PlanRecord) -> Value {
    let points: Vec<Value> = p.points.iter().map(|q| vector(q[0], q[1], 0.02)).collect();
    let line = json!({
        "type": 0, "pose": pose(0.0, 0.0, 0.0, 0.0), "thickness": 0.03,
        "scale_invariant": false, "points": points, "color": color(PLAN_COLOR),
    });
    let metadata = [
        ("reason", p.reason.clone()),
        ("length_m", p.length.to_string()),
    ];
    scene_update(vec![entity(
        ns,
        WORLD_FRAME,
        "plan",
        json!({"lines": [line]}),
        &metadata,
    )])
}

/// A range scan at `ns` in `base_link`: `ranges[i]` at −fov/2 + i·fov/(n−1) (the rays of
/// `rapier_world::SensorParams::ray_angles`, evenly spread).
pub fn laser_scan(ns: u64, fov: f64, ranges: &[f64]) -> Value {
    let (start, end) = if ranges.len() > 1 {
        (-0.5 * fov, 0.5 * fov)
    } else {
        (0.0, 0.0)
    };
    json!({
        "timestamp": time(ns), "frame_id": ROBOT_FRAME, "pose": pose(0.0, 0.0, 0.0, 0.0),
        "start_angle": start, "end_angle": end, "ranges": ranges, "intensities": [],
    })
}

/// The standard base64 alphabet (RFC 4648 §4), with `=` padding.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Cell value of an occupied cell in the `/map` grid (free or unknown: 0).
pub const OCCUPIED: u8 = 100;

/// The navigator's final map as a grid over the occupied cells' bounding box: one UINT8
/// field `occupied`, [`OCCUPIED`] in each occupied cell; `None` without occupied cells.
pub fn grid(ns: u64, map: &MapCells) -> Option<Value> {
    let r = map.resolution;
    let first = map.occupied.first()?;
    let (mut lo, mut hi) = (*first, *first);
    for c in &map.occupied {
        lo = [lo[0].min(c[0]), lo[1].min(c[1])];
        hi = [hi[0].max(c[0]), hi[1].max(c[1])];
    }
    let cells = |a: f64, b: f64| ((b - a) / r).round() as usize + 1;
    let (columns, rows) = (cells(lo[0], hi[0]), cells(lo[1], hi[1]));
    let mut data = vec![0u8; columns * rows];
    for c in &map.occupied {
        let i = ((c[0] - lo[0]) / r).round() as usize;
        let j = ((c[1] - lo[1]) / r).round() as usize;
        data[j * columns + i] = OCCUPIED;
    }
    Some(json!({
        "timestamp": time(ns), "frame_id": WORLD_FRAME,
        "pose": pose(lo[0] - 0.5 * r, lo[1] - 0.5 * r, 0.0, 0.0),
        "column_count": columns, "cell_size": {"x": r, "y": r},
        "row_stride": columns, "cell_stride": 1,
        "fields": [{"name": "occupied", "offset": 0, "type": 1}],
        "data": base64(&data),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648 §10's test vectors.
    #[test]
    fn base64_of_the_rfc_vectors() {
        for (text, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(text.as_bytes()), coded, "{text:?}");
        }
    }

    /// A quarter turn is (0, 0, sin π/4, cos π/4): both √2/2, to within an ulp (π/4 itself is
    /// rounded).
    #[test]
    fn yaw_quaternion_of_a_quarter_turn() {
        let q = yaw_quaternion(std::f64::consts::FRAC_PI_2);
        let half = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q["z"].as_f64().unwrap() - half).abs() <= f64::EPSILON);
        assert!((q["w"].as_f64().unwrap() - half).abs() <= f64::EPSILON);
        assert_eq!((q["x"].as_f64(), q["y"].as_f64()), (Some(0.0), Some(0.0)));
    }
}
