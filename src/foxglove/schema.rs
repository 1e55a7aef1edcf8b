//! The JSON Schemas of the export's channels: Foxglove's well-known schemas, written from their
//! published definitions (docs.foxglove.dev, "Message schemas"), and swivel's own plain records.
//!
//! Foxglove picks a panel's renderer by the schema's name (its `title`), so each well-known
//! schema carries Foxglove's exact name and field layout. Every object lists all its fields as
//! `required`: the conversions always write every field (empty arrays included), and the tests
//! hold each message to that. Times are `{sec, nsec}`, bytes a base64 string
//! (`"contentEncoding": "base64"`), as Foxglove reads JSON.

use serde_json::{Map, Value, json};

/// A channel's schema: its name and its JSON Schema.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    pub name: &'static str,
    pub json: Value,
}

impl Schema {
    fn new(name: &'static str, description: &str, fields: Vec<(&str, Value)>) -> Self {
        let mut json = object(name, description, fields);
        // Only the top level says which encoding it is.
        json["$comment"] = json!("written by swivel export");
        Schema { name, json }
    }

    /// The schema as the bytes of an MCAP Schema record.
    pub fn bytes(&self) -> Vec<u8> {
        serde_json::to_vec(&self.json).expect("a JSON value always serialises")
    }
}

/// An object type whose every field is required.
fn object(title: &str, description: &str, fields: Vec<(&str, Value)>) -> Value {
    let required: Vec<Value> = fields.iter().map(|(name, _)| json!(name)).collect();
    let properties: Map<String, Value> = fields
        .into_iter()
        .map(|(name, schema)| (name.to_owned(), schema))
        .collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn number(description: &str) -> Value {
    json!({"type": "number", "description": description})
}

fn uint(description: &str) -> Value {
    json!({"type": "integer", "minimum": 0, "description": description})
}

fn string(description: &str) -> Value {
    json!({"type": "string", "description": description})
}

fn boolean(description: &str) -> Value {
    json!({"type": "boolean", "description": description})
}

fn bytes(description: &str) -> Value {
    json!({"type": "string", "contentEncoding": "base64", "description": description})
}

fn array(items: Value, description: &str) -> Value {
    json!({"type": "array", "items": items, "description": description})
}

/// An enum as Foxglove's schemas write one: `oneOf` named constants.
fn enumeration(title: &str, description: &str, values: &[(&str, u32)]) -> Value {
    let one_of: Vec<Value> = values
        .iter()
        .map(|(name, value)| json!({"title": name, "const": value}))
        .collect();
    json!({"title": title, "description": description, "oneOf": one_of})
}

fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "description": description,
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "required": ["sec", "nsec"],
    })
}

fn duration(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "description": description,
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "required": ["sec", "nsec"],
    })
}

fn vector2(description: &str) -> Value {
    object(
        "foxglove.Vector2",
        description,
        vec![("x", number("x component")), ("y", number("y component"))],
    )
}

fn vector3(title: &str, description: &str) -> Value {
    object(
        title,
        description,
        vec![
            ("x", number("x component")),
            ("y", number("y component")),
            ("z", number("z component")),
        ],
    )
}

fn quaternion(description: &str) -> Value {
    object(
        "foxglove.Quaternion",
        description,
        vec![
            ("x", number("x value")),
            ("y", number("y value")),
            ("z", number("z value")),
            ("w", number("w value")),
        ],
    )
}

fn pose(description: &str) -> Value {
    object(
        "foxglove.Pose",
        description,
        vec![
            (
                "position",
                vector3("foxglove.Vector3", "Point denoting position in 3D space"),
            ),
            (
                "orientation",
                quaternion("Quaternion denoting orientation in 3D space"),
            ),
        ],
    )
}

fn point3(description: &str) -> Value {
    vector3("foxglove.Point3", description)
}

fn color(description: &str) -> Value {
    object(
        "foxglove.Color",
        description,
        vec![
            ("r", number("Red value between 0 and 1")),
            ("g", number("Green value between 0 and 1")),
            ("b", number("Blue value between 0 and 1")),
            ("a", number("Alpha value between 0 and 1")),
        ],
    )
}

/// `foxglove.FrameTransform`: one parent → child transform (the `/tf` channel).
pub fn frame_transform() -> Schema {
    Schema::new(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        vec![
            ("timestamp", time("Timestamp of transform")),
            ("parent_frame_id", string("Name of the parent frame")),
            ("child_frame_id", string("Name of the child frame")),
            (
                "translation",
                vector3("foxglove.Vector3", "Translation component of the transform"),
            ),
            (
                "rotation",
                quaternion("Rotation component of the transform"),
            ),
        ],
    )
}

/// `foxglove.PoseInFrame`: one timestamped pose.
pub fn pose_in_frame() -> Schema {
    Schema::new(
        "foxglove.PoseInFrame",
        "A timestamped pose for an object or reference frame in 3D space",
        vec![
            ("timestamp", time("Timestamp of pose")),
            (
                "frame_id",
                string("Frame of reference for pose position and orientation"),
            ),
            ("pose", pose("Pose in 3D space")),
        ],
    )
}

/// `foxglove.PosesInFrame`: an array of poses, drawn as a path.
pub fn poses_in_frame() -> Schema {
    Schema::new(
        "foxglove.PosesInFrame",
        "An array of timestamped poses for an object or reference frame in 3D space",
        vec![
            ("timestamp", time("Timestamp of pose")),
            (
                "frame_id",
                string("Frame of reference for pose position and orientation"),
            ),
            (
                "poses",
                array(pose("A pose in 3D space"), "Poses in 3D space"),
            ),
        ],
    )
}

/// `foxglove.LaserScan`: a planar scan, beams evenly from `start_angle` to `end_angle`.
pub fn laser_scan() -> Schema {
    Schema::new(
        "foxglove.LaserScan",
        "A single scan from a planar laser range-finder",
        vec![
            ("timestamp", time("Timestamp of scan")),
            ("frame_id", string("Frame of reference")),
            (
                "pose",
                pose("Origin of scan relative to frame of reference"),
            ),
            ("start_angle", number("Bearing of first point, in radians")),
            ("end_angle", number("Bearing of last point, in radians")),
            (
                "ranges",
                array(number("Range"), "Distance of detections from origin"),
            ),
            (
                "intensities",
                array(number("Intensity"), "Intensity of detections"),
            ),
        ],
    )
}

/// The fields of a `foxglove.PackedElementField`.
fn packed_element_field() -> Value {
    object(
        "foxglove.PackedElementField",
        "A field present within each element in a byte array of packed elements.",
        vec![
            ("name", string("Name of the field")),
            ("offset", uint("Byte offset from start of data buffer")),
            (
                "type",
                enumeration(
                    "foxglove.NumericType",
                    "Type of data in the field. Integers are stored using little-endian byte order.",
                    &[
                        ("UNKNOWN", 0),
                        ("UINT8", 1),
                        ("INT8", 2),
                        ("UINT16", 3),
                        ("INT16", 4),
                        ("UINT32", 5),
                        ("INT32", 6),
                        ("FLOAT32", 7),
                        ("FLOAT64", 8),
                    ],
                ),
            ),
        ],
    )
}

/// `foxglove.Grid`: a 2-D grid of packed cells, row 0 at the grid's origin corner.
pub fn grid() -> Schema {
    Schema::new(
        "foxglove.Grid",
        "A 2D grid of data",
        vec![
            ("timestamp", time("Timestamp of grid")),
            ("frame_id", string("Frame of reference")),
            (
                "pose",
                pose("Origin of grid's corner relative to frame of reference"),
            ),
            ("column_count", uint("Number of grid columns")),
            (
                "cell_size",
                vector2("Size of single grid cell along x and y axes, relative to `pose`"),
            ),
            ("row_stride", uint("Number of bytes between rows in `data`")),
            (
                "cell_stride",
                uint("Number of bytes between cells within a row in `data`"),
            ),
            ("fields", array(packed_element_field(), "Fields in `data`")),
            (
                "data",
                bytes("Grid cell data, interpreted using `fields`, in row-major (y-major) order"),
            ),
        ],
    )
}

fn arrow_primitive() -> Value {
    object(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        vec![
            (
                "pose",
                pose("Position of the arrow's tail and orientation of the arrow"),
            ),
            ("shaft_length", number("Length of the arrow shaft")),
            ("shaft_diameter", number("Diameter of the arrow shaft")),
            ("head_length", number("Length of the arrow head")),
            ("head_diameter", number("Diameter of the arrow head")),
            ("color", color("Color of the arrow")),
        ],
    )
}

fn cube_primitive() -> Value {
    object(
        "foxglove.CubePrimitive",
        "A primitive representing a cube or rectangular prism",
        vec![
            (
                "pose",
                pose("Position of the center of the cube and orientation of the cube"),
            ),
            (
                "size",
                vector3("foxglove.Vector3", "Size of the cube along each axis"),
            ),
            ("color", color("Color of the cube")),
        ],
    )
}

fn sphere_primitive() -> Value {
    object(
        "foxglove.SpherePrimitive",
        "A primitive representing a sphere or ellipsoid",
        vec![
            (
                "pose",
                pose("Position of the center of the sphere and orientation of the sphere"),
            ),
            (
                "size",
                vector3(
                    "foxglove.Vector3",
                    "Size (diameter) of the sphere along each axis",
                ),
            ),
            ("color", color("Color of the sphere")),
        ],
    )
}

fn cylinder_primitive() -> Value {
    object(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        vec![
            (
                "pose",
                pose("Position of the center of the cylinder and orientation of the cylinder"),
            ),
            (
                "size",
                vector3("foxglove.Vector3", "Size of the cylinder's bounding box"),
            ),
            (
                "bottom_scale",
                number("0-1, ratio of the diameter of the cylinder's bottom face"),
            ),
            (
                "top_scale",
                number("0-1, ratio of the diameter of the cylinder's top face"),
            ),
            ("color", color("Color of the cylinder")),
        ],
    )
}

fn line_primitive() -> Value {
    object(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        vec![
            (
                "type",
                enumeration(
                    "foxglove.LineType",
                    "Drawing primitive to use for lines",
                    &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
                ),
            ),
            ("pose", pose("Origin of lines relative to reference frame")),
            ("thickness", number("Line thickness")),
            (
                "scale_invariant",
                boolean("Whether `thickness` is a fixed size in screen pixels"),
            ),
            ("points", array(point3("A point"), "Points along the line")),
            ("color", color("Solid color to use for the whole line")),
            (
                "colors",
                array(color("A point's color"), "Per-point colors"),
            ),
            (
                "indices",
                array(
                    uint("An index"),
                    "Indices into the `points` and `colors` arrays",
                ),
            ),
        ],
    )
}

fn triangle_list_primitive() -> Value {
    object(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        vec![
            (
                "pose",
                pose("Origin of triangles relative to reference frame"),
            ),
            (
                "points",
                array(
                    point3("A vertex"),
                    "Vertices to use for triangles, interpreted as a list of triples",
                ),
            ),
            ("color", color("Solid color to use for the whole shape")),
            (
                "colors",
                array(color("A vertex's color"), "Per-vertex colors"),
            ),
            (
                "indices",
                array(
                    uint("An index"),
                    "Indices into the `points` and `colors` arrays",
                ),
            ),
        ],
    )
}

fn text_primitive() -> Value {
    object(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        vec![
            (
                "pose",
                pose("Position of the center of the text box and orientation of the text"),
            ),
            (
                "billboard",
                boolean(
                    "Whether the text should respect `pose.orientation` (false) or always face the camera (true)",
                ),
            ),
            (
                "font_size",
                number("Font size (height of one line of text)"),
            ),
            (
                "scale_invariant",
                boolean("Indicates whether `font_size` is a fixed size in screen pixels"),
            ),
            ("color", color("Color of the text")),
            ("text", string("Text")),
        ],
    )
}

fn model_primitive() -> Value {
    object(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file loaded from an external URL or embedded data",
        vec![
            ("pose", pose("Origin of model relative to reference frame")),
            (
                "scale",
                vector3(
                    "foxglove.Vector3",
                    "Scale factor to apply to the model along each axis",
                ),
            ),
            (
                "color",
                color("Solid color to use for the whole model if `override_color` is true"),
            ),
            (
                "override_color",
                boolean("Whether to use the color specified in `color`"),
            ),
            ("url", string("URL pointing to model file")),
            ("media_type", string("Media type of embedded model")),
            ("data", bytes("Embedded model")),
        ],
    )
}

fn scene_entity() -> Value {
    object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
        vec![
            ("timestamp", time("Timestamp of the entity")),
            ("frame_id", string("Frame of reference")),
            (
                "id",
                string(
                    "Identifier for the entity; it replaces any prior entity on the same topic with the same id",
                ),
            ),
            (
                "lifetime",
                duration("Length of time after which the entity is removed; zero: until replaced"),
            ),
            (
                "frame_locked",
                boolean(
                    "Whether the entity follows `frame_id` as it moves (true) or keeps its place in the fixed frame (false)",
                ),
            ),
            (
                "metadata",
                array(
                    object(
                        "foxglove.KeyValuePair",
                        "A key with its associated value",
                        vec![("key", string("Key")), ("value", string("Value"))],
                    ),
                    "Additional user-provided metadata associated with the entity",
                ),
            ),
            ("arrows", array(arrow_primitive(), "Arrow primitives")),
            ("cubes", array(cube_primitive(), "Cube primitives")),
            ("spheres", array(sphere_primitive(), "Sphere primitives")),
            (
                "cylinders",
                array(cylinder_primitive(), "Cylinder primitives"),
            ),
            ("lines", array(line_primitive(), "Line primitives")),
            (
                "triangles",
                array(triangle_list_primitive(), "Triangle list primitives"),
            ),
            ("texts", array(text_primitive(), "Text primitives")),
            ("models", array(model_primitive(), "Model primitives")),
        ],
    )
}

/// `foxglove.SceneUpdate`: entities to add or replace, and deletions.
pub fn scene_update() -> Schema {
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        vec![
            (
                "timestamp",
                time("Only matching entities earlier than this timestamp will be deleted"),
            ),
            (
                "type",
                enumeration(
                    "foxglove.SceneEntityDeletionType",
                    "Type of deletion action to perform",
                    &[("MATCHING_ID", 0), ("ALL", 1)],
                ),
            ),
            (
                "id",
                string("Identifier which must match if `type` is `MATCHING_ID`"),
            ),
        ],
    );
    Schema::new(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        vec![
            ("deletions", array(deletion, "Scene entities to delete")),
            (
                "entities",
                array(scene_entity(), "Scene entities to add or replace"),
            ),
        ],
    )
}

/// `swivel.MotorCommand`: `cmd/motors` as a plain record, for plots.
pub fn motor_command() -> Schema {
    Schema::new(
        "swivel.MotorCommand",
        "Motor set-points (paper eq. 5): three wheel rates and the camera-joint rate",
        vec![
            ("timestamp", time("Control tick")),
            ("seq", uint("Per-publisher message counter")),
            (
                "wheel_rates",
                array(
                    number("rad/s"),
                    "Wheel angular rates, rad/s, wheel i at i·2π/3",
                ),
            ),
            (
                "joint_rate",
                number("Camera-joint rate relative to the base, rad/s"),
            ),
        ],
    )
}

/// `swivel.ControlStatus`: `control/status` as a plain record.
pub fn control_status() -> Schema {
    Schema::new(
        "swivel.ControlStatus",
        "Status of the control node at one tick",
        vec![
            ("timestamp", time("Control tick")),
            ("seq", uint("Per-publisher message counter")),
            ("plan_id", uint("Id of the plan being followed (0 = none)")),
            (
                "waypoint_index",
                uint("Index of the current waypoint in that plan"),
            ),
            ("state", uint("Plan follower state, wire value")),
            (
                "state_name",
                string("OPERATING, RECEIVED, REACHED, OSCILLATING, INVALID or WAITING"),
            ),
            (
                "solver_iterations",
                uint("SQP iterations the NMPC took this tick"),
            ),
            (
                "consecutive_failures",
                uint("Consecutive failed or late solves"),
            ),
            ("kkt", number("KKT residual of the last solve")),
            (
                "distance_to_waypoint",
                number("Distance to the current waypoint, m"),
            ),
        ],
    )
}

/// `swivel.Headings`: the feature-based camera headings (iRotate level 3).
pub fn headings() -> Schema {
    Schema::new(
        "swivel.Headings",
        "Best world camera headings from the features seen, with their scores",
        vec![
            ("timestamp", time("Time of the headings")),
            ("seq", uint("Per-publisher message counter")),
            (
                "headings",
                array(number("rad"), "World camera headings, rad, wrapped"),
            ),
            (
                "scores",
                array(number("features"), "Feature count in each heading's window"),
            ),
        ],
    )
}

/// `swivel.Diagnostics`: a node's cumulative health counters.
pub fn diagnostics() -> Schema {
    Schema::new(
        "swivel.Diagnostics",
        "Cumulative counters of one node since it started",
        vec![
            ("timestamp", time("Time of the counters")),
            ("seq", uint("Per-publisher message counter")),
            ("node", string("sim, control or planner")),
            ("received", uint("Messages received on all subscriptions")),
            ("rejected", uint("Messages rejected by validation")),
            (
                "dropped",
                uint("Messages lost to overflow before they were read"),
            ),
            ("gated", uint("Measurements rejected by Mahalanobis gating")),
            (
                "deadline_misses",
                uint("Ticks that finished after the next release"),
            ),
            ("solver_failures", uint("Failed or late solves")),
            (
                "stale_inputs",
                uint("Ticks on which a motor-critical input was stale"),
            ),
            ("restarts", uint("Restarts of the node's process")),
            (
                "safety_scaled",
                uint("Control ticks the safety layer scaled the translation down"),
            ),
            (
                "safety_stopped",
                uint("Control ticks the safety layer stopped the translation"),
            ),
            (
                "command_ticks",
                uint("Commands the smoothness counters counted"),
            ),
            (
                "command_reversals",
                uint("Ticks whose Δu reversed the previous one, both > 10 % of range"),
            ),
            (
                "command_variation",
                number("Σ |Δu| / range over ticks and the four body controls"),
            ),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<Schema> {
        vec![
            frame_transform(),
            pose_in_frame(),
            poses_in_frame(),
            laser_scan(),
            grid(),
            scene_update(),
            motor_command(),
            control_status(),
            headings(),
            diagnostics(),
        ]
    }

    #[test]
    fn every_schema_is_a_titled_object_requiring_all_its_properties() {
        for s in all() {
            assert_eq!(s.json["title"], s.name);
            assert_eq!(s.json["type"], "object", "{}", s.name);
            let props = s.json["properties"].as_object().unwrap();
            let required: Vec<&str> = s.json["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            let mut names: Vec<&str> = props.keys().map(String::as_str).collect();
            let mut sorted = required.clone();
            names.sort_unstable();
            sorted.sort_unstable();
            assert_eq!(names, sorted, "{}", s.name);
        }
    }

    #[test]
    fn foxglove_field_layouts() {
        let fields = |s: Schema| -> Vec<String> {
            s.json["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_owned())
                .collect()
        };
        assert_eq!(
            fields(frame_transform()),
            [
                "timestamp",
                "parent_frame_id",
                "child_frame_id",
                "translation",
                "rotation"
            ]
        );
        assert_eq!(
            fields(laser_scan()),
            [
                "timestamp",
                "frame_id",
                "pose",
                "start_angle",
                "end_angle",
                "ranges",
                "intensities"
            ]
        );
        assert_eq!(
            fields(grid()),
            [
                "timestamp",
                "frame_id",
                "pose",
                "column_count",
                "cell_size",
                "row_stride",
                "cell_stride",
                "fields",
                "data"
            ]
        );
        assert_eq!(fields(scene_update()), ["deletions", "entities"]);
        let grid = grid().json;
        assert_eq!(grid["properties"]["data"]["contentEncoding"], "base64");
        let time = &grid["properties"]["timestamp"];
        assert_eq!(time["required"], json!(["sec", "nsec"]));
    }

    #[test]
    fn schema_bytes_are_the_same_every_time() {
        assert_eq!(scene_update().bytes(), scene_update().bytes());
        let parsed: Value = serde_json::from_slice(&grid().bytes()).unwrap();
        assert_eq!(parsed, grid().json);
    }
}
