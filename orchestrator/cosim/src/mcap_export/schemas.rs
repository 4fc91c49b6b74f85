//! The JSON Schemas of the channels of `run.mcap` (schema encoding `jsonschema`): Foxglove's
//! well-known message types by their names (`foxglove.FrameTransform`, …), each describing the
//! fields this export writes, and the `/signals` row of a trajectory.
use serde_json::{Value, json};

/// The schema name of the `/signals` channel (not one of Foxglove's: a trajectory row).
pub const SIGNALS_SCHEMA: &str = "fopid.Signals";

/// A number.
fn number() -> Value {
    json!({"type": "number"})
}

/// A `time`: seconds and nanoseconds since the run's start.
fn time() -> Value {
    json!({
        "type": "object", "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "required": ["sec", "nsec"],
    })
}

/// An object titled `title` whose `fields` are all numbers, all required.
fn numbers(title: &str, fields: &[&str]) -> Value {
    let properties: serde_json::Map<String, Value> =
        fields.iter().map(|f| (f.to_string(), number())).collect();
    json!({"type": "object", "title": title, "properties": properties, "required": fields})
}

fn vector3() -> Value {
    numbers("foxglove.Vector3", &["x", "y", "z"])
}

fn quaternion() -> Value {
    numbers("foxglove.Quaternion", &["x", "y", "z", "w"])
}

fn color() -> Value {
    numbers("foxglove.Color", &["r", "g", "b", "a"])
}

fn pose() -> Value {
    json!({
        "type": "object", "title": "foxglove.Pose",
        "properties": {"position": vector3(), "orientation": quaternion()},
        "required": ["position", "orientation"],
    })
}

/// A list of `items`.
fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

/// An object titled `title` with `properties`, all required.
fn object(title: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .expect("properties are an object")
        .keys()
        .cloned()
        .collect();
    json!({"type": "object", "title": title, "properties": properties, "required": required})
}

/// `foxglove.FrameTransform`: the pose of `child_frame_id` in `parent_frame_id`.
pub fn frame_transform() -> Value {
    object(
        "foxglove.FrameTransform",
        json!({
            "timestamp": time(), "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"}, "translation": vector3(),
            "rotation": quaternion(),
        }),
    )
}

/// `foxglove.SceneUpdate` with the primitives this export draws: cubes, cylinders, lines,
/// triangles and arrows.
pub fn scene_update() -> Value {
    let sized = |title: &str| {
        object(
            title,
            json!({"pose": pose(), "size": vector3(), "color": color()}),
        )
    };
    let mut cylinder = sized("foxglove.CylinderPrimitive");
    cylinder["properties"]["bottom_scale"] = number();
    cylinder["properties"]["top_scale"] = number();
    let line = object(
        "foxglove.LinePrimitive",
        json!({
            "type": {"type": "integer", "description": "0 line strip, 1 line loop, 2 line list"},
            "pose": pose(), "thickness": number(), "scale_invariant": {"type": "boolean"},
            "points": array(vector3()), "color": color(),
        }),
    );
    let triangles = object(
        "foxglove.TriangleListPrimitive",
        json!({"pose": pose(), "points": array(vector3()), "color": color()}),
    );
    let arrow = object(
        "foxglove.ArrowPrimitive",
        json!({
            "pose": pose(), "shaft_length": number(), "shaft_diameter": number(),
            "head_length": number(), "head_diameter": number(), "color": color(),
        }),
    );
    let metadata = array(object(
        "foxglove.KeyValuePair",
        json!({"key": {"type": "string"}, "value": {"type": "string"}}),
    ));
    let mut entity = object(
        "foxglove.SceneEntity",
        json!({
            "timestamp": time(), "frame_id": {"type": "string"}, "id": {"type": "string"},
            "frame_locked": {"type": "boolean"},
        }),
    );
    let properties = &mut entity["properties"];
    properties["lifetime"] = time();
    properties["metadata"] = metadata;
    properties["cubes"] = array(sized("foxglove.CubePrimitive"));
    properties["cylinders"] = array(cylinder);
    properties["lines"] = array(line);
    properties["triangles"] = array(triangles);
    properties["arrows"] = array(arrow);
    json!({
        "type": "object", "title": "foxglove.SceneUpdate",
        "properties": {"deletions": array(json!({"type": "object"})), "entities": array(entity)},
    })
}

/// `foxglove.LaserScan`: ranges at bearings evenly spread from `start_angle` to `end_angle`.
pub fn laser_scan() -> Value {
    object(
        "foxglove.LaserScan",
        json!({
            "timestamp": time(), "frame_id": {"type": "string"}, "pose": pose(),
            "start_angle": number(), "end_angle": number(), "ranges": array(number()),
            "intensities": array(number()),
        }),
    )
}

/// `foxglove.Grid`: a 2D grid of cells, `data` base64-encoded bytes.
pub fn grid() -> Value {
    let field = object(
        "foxglove.PackedElementField",
        json!({
            "name": {"type": "string"}, "offset": {"type": "integer", "minimum": 0},
            "type": {"type": "integer", "description": "1 UINT8"},
        }),
    );
    object(
        "foxglove.Grid",
        json!({
            "timestamp": time(), "frame_id": {"type": "string"}, "pose": pose(),
            "column_count": {"type": "integer", "minimum": 0},
            "cell_size": numbers("foxglove.Vector2", &["x", "y"]),
            "row_stride": {"type": "integer", "minimum": 0},
            "cell_stride": {"type": "integer", "minimum": 0},
            "fields": array(field),
            "data": {"type": "string", "contentEncoding": "base64"},
        }),
    )
}

/// The `/signals` row: the run's time and every trajectory column but the range readings
/// (`null` for a value JSON cannot hold: NaN, ±∞).
pub fn signals(columns: &[&str]) -> Value {
    let mut properties = serde_json::Map::new();
    properties.insert("timestamp".into(), time());
    for c in columns {
        properties.insert((*c).into(), json!({"type": ["number", "null"]}));
    }
    object(SIGNALS_SCHEMA, Value::Object(properties))
}
