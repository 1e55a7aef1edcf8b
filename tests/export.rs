//! `swivel export` through the real binary on a short `swivel explore` run: the companion MCAP
//! opens with the `mcap` crate's reader; every channel of a Foxglove well-known type carries the
//! official SDK's own schema for it, byte for byte, and swivel's records their derived protobuf
//! schemas; every message decodes under its channel's schema; counts and numbers match the
//! recordings and run files they come from; two exports are byte-identical; a truncated or
//! damaged recording gives its readable prefix with one warning; and a directory without a
//! recording is exit 2.

#[path = "support/protobuf_json.rs"]
mod protobuf_json;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use bytemuck::Zeroable;
use foxglove::Encode;
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::plan::Plan;
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::recorder::{Recording, RecordingEnd, RecordingWriter};
use publishers::{Header, topic};
use serde_json::Value;

fn swivel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swivel"))
        .args(args)
        .output()
        .expect("the swivel binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("export")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// One 10 s exploring run, shared by the tests of this file.
fn run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("run").join("x");
        let out = swivel(&["explore", "--duration", "10", "--out", s(&dir)]);
        assert!(out.status.success(), "{}", stderr(&out));
        dir
    })
}

/// The schema name each exported topic must carry.
fn expected_schema(topic: &str) -> &'static str {
    match topic {
        "/tf" => "foxglove.FrameTransform",
        "/state/pose" | "/state/merged" | "/ground_truth/pose" => "foxglove.PoseInFrame",
        "/plan" | "/slam/path" => "foxglove.PosesInFrame",
        "/scan" => "foxglove.LaserScan",
        "/obstacles" => "foxglove.SceneUpdate",
        "/map" => "foxglove.Grid",
        "/headings" => "headings.Headings",
        "/cmd/motors" => "motorcommand.MotorCommand",
        "/control/status" => "controlstatus.ControlStatus",
        "/diagnostics" => "diagnostics.Diagnostics",
        other => panic!("unexpected channel {other}"),
    }
}

/// The SDK's own schema of a Foxglove well-known type; `None` for swivel's records.
fn sdk_schema(name: &str) -> Option<foxglove::Schema> {
    use foxglove::messages as m;
    match name {
        "foxglove.FrameTransform" => m::FrameTransform::get_schema(),
        "foxglove.PoseInFrame" => m::PoseInFrame::get_schema(),
        "foxglove.PosesInFrame" => m::PosesInFrame::get_schema(),
        "foxglove.LaserScan" => m::LaserScan::get_schema(),
        "foxglove.SceneUpdate" => m::SceneUpdate::get_schema(),
        "foxglove.Grid" => m::Grid::get_schema(),
        _ => None,
    }
}

/// The fields of swivel's records, as the SDK derives them from `src/foxglove/records.rs`.
fn record_fields(name: &str) -> &'static [&'static str] {
    match name {
        "headings.Headings" => &["timestamp", "seq", "headings", "scores"],
        "motorcommand.MotorCommand" => &["timestamp", "seq", "wheel_rates", "joint_rate"],
        "controlstatus.ControlStatus" => &[
            "timestamp",
            "seq",
            "plan_id",
            "waypoint_index",
            "state",
            "state_name",
            "solver_iterations",
            "consecutive_failures",
            "kkt",
            "distance_to_waypoint",
        ],
        "diagnostics.Diagnostics" => &[
            "timestamp",
            "seq",
            "node",
            "received",
            "rejected",
            "dropped",
            "gated",
            "deadline_misses",
            "solver_failures",
            "stale_inputs",
            "restarts",
            "safety_scaled",
            "safety_stopped",
            "command_ticks",
            "command_reversals",
            "command_variation",
        ],
        other => panic!("{other} is not a swivel record"),
    }
}

/// A read-back export: per topic, its schema name and its messages (log time, decoded under the
/// channel's schema).
struct Export {
    schemas: BTreeMap<String, String>,
    messages: BTreeMap<String, Vec<(u64, Value)>>,
    log_times: Vec<u64>,
}

impl Export {
    fn count(&self, topic: &str) -> usize {
        self.messages.get(topic).map_or(0, Vec::len)
    }
}

fn read_export(path: &Path) -> Export {
    let bytes = std::fs::read(path).unwrap();
    let mut export = Export {
        schemas: BTreeMap::new(),
        messages: BTreeMap::new(),
        log_times: Vec::new(),
    };
    let mut decoders: BTreeMap<String, protobuf_json::Schema> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "protobuf", "{topic}");
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf", "{topic}");
        if !decoders.contains_key(&topic) {
            assert_eq!(schema.name, expected_schema(&topic), "{topic}");
            match sdk_schema(&schema.name) {
                Some(sdk) => {
                    assert_eq!(sdk.encoding, schema.encoding, "{topic}");
                    assert!(
                        *sdk.data == *schema.data,
                        "{topic}: not the SDK's schema of {}",
                        schema.name
                    );
                }
                None => {
                    let fields = record_fields(&schema.name);
                    let empty = protobuf_json::Schema::parse(&schema.name, &schema.data)
                        .unwrap()
                        .decode(&[])
                        .unwrap();
                    let names: Vec<&str> = empty
                        .as_object()
                        .unwrap()
                        .keys()
                        .map(String::as_str)
                        .collect();
                    let mut want = fields.to_vec();
                    want.sort_unstable();
                    assert_eq!(names, want, "{topic}: the record's fields");
                }
            }
            let decoder = protobuf_json::Schema::parse(&schema.name, &schema.data)
                .unwrap_or_else(|e| panic!("{topic}: {e}"));
            decoders.insert(topic.clone(), decoder);
            export.schemas.insert(topic.clone(), schema.name.clone());
        }
        let value = decoders[&topic]
            .decode(&m.data)
            .unwrap_or_else(|e| panic!("{topic}: a message does not decode under its schema: {e}"));
        export.log_times.push(m.log_time);
        export
            .messages
            .entry(topic)
            .or_default()
            .push((m.log_time, value));
    }
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count as usize, export.log_times.len());
    export
}

/// Messages on `topic` in `dir`'s recordings of `stem` (all incarnations).
fn recorded(dir: &Path, stem: &str, topic: &str) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for k in 0..10 {
        let path = publishers::recorder::incarnation_file(dir, stem, k);
        if let Ok(rec) = Recording::open(&path) {
            out.extend(
                rec.messages
                    .into_iter()
                    .filter(|m| m.topic == topic)
                    .map(|m| m.payload),
            );
        }
    }
    out
}

fn yaw(q: &Value) -> f64 {
    2.0 * q["z"].as_f64().unwrap().atan2(q["w"].as_f64().unwrap())
}

#[test]
fn export_opens_conforms_and_matches_the_run() {
    let dir = run();
    let out = swivel(&["export", s(dir), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let path = dir.join("foxglove.mcap");
    assert_eq!(report["out"], s(&path));
    let export = read_export(&path);

    // Every channel under its schema (read_export checks them and decodes every message).
    for (topic, name) in &export.schemas {
        assert_eq!(name, expected_schema(topic), "{topic}");
    }
    for topic in [
        "/tf",
        "/state/pose",
        "/state/merged",
        "/ground_truth/pose",
        "/plan",
        "/obstacles",
        "/headings",
        "/cmd/motors",
        "/control/status",
        "/diagnostics",
        "/map",
        "/slam/path",
    ] {
        assert!(export.count(topic) > 0, "{topic} is missing");
    }
    // Written in time order, and --json says what was written.
    assert!(export.log_times.windows(2).all(|w| w[0] <= w[1]));
    let channels = report["channels"].as_array().unwrap();
    assert_eq!(channels.len(), export.messages.len());
    for c in channels {
        assert_eq!(
            c["messages"].as_u64().unwrap() as usize,
            export.count(c["topic"].as_str().unwrap())
        );
    }
    assert_eq!(
        report["messages"].as_u64().unwrap() as usize,
        export.log_times.len()
    );

    // Counts equal the sources'.
    let states: Vec<State> = recorded(dir, "control", "state")
        .iter()
        .map(|p| bytemuck::pod_read_unaligned(p))
        .collect();
    assert_eq!(export.count("/state/pose"), states.len());
    assert_eq!(export.count("/state/merged"), states.len());
    for (topic, source) in [
        ("/cmd/motors", "cmd/motors"),
        ("/control/status", "control/status"),
    ] {
        assert_eq!(
            export.count(topic),
            recorded(dir, "control", source).len(),
            "{topic}"
        );
    }
    for (topic, source) in [
        ("/plan", "plan"),
        ("/obstacles", "obstacles"),
        ("/headings", "headings"),
    ] {
        let planner = recorded(dir, "planner", source).len();
        let expected = if planner > 0 {
            planner
        } else {
            recorded(dir, "control", source).len()
        };
        assert_eq!(export.count(topic), expected, "{topic}");
    }
    let sim_truth = recorded(dir, "sim", "ground_truth").len();
    let truth = if sim_truth > 0 {
        sim_truth
    } else {
        std::fs::read_to_string(dir.join("truth.csv"))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    assert_eq!(export.count("/ground_truth/pose"), truth);
    assert_eq!(export.count("/tf"), 2 * (states.len() + truth));
    assert_eq!(export.count("/scan"), recorded(dir, "sim", "scan").len());

    // A pose's numbers are the source's.
    let k = states.len() / 2;
    let (t, pose) = &export.messages["/state/pose"][k];
    let state = &states[k];
    assert_eq!(*t, state.header.stamp_ns);
    assert_eq!(
        pose["timestamp"]["seconds"].as_u64().unwrap(),
        state.header.stamp_ns / 1_000_000_000
    );
    assert_eq!(
        pose["timestamp"]["nanos"].as_u64().unwrap(),
        state.header.stamp_ns % 1_000_000_000
    );
    let position = &pose["pose"]["position"];
    assert_eq!(
        position["x"].as_f64().unwrap().to_bits(),
        state.robot_pose[0].to_bits()
    );
    assert_eq!(
        position["y"].as_f64().unwrap().to_bits(),
        state.robot_pose[1].to_bits()
    );
    let dyaw = model::angle::wrap(yaw(&pose["pose"]["orientation"]) - state.robot_pose[2]);
    assert!(dyaw.abs() < 1e-12, "yaw off by {dyaw}");
    let merged = &export.messages["/state/merged"][k].1;
    let dyaw = model::angle::wrap(yaw(&merged["pose"]["orientation"]) - state.merged_pose[2]);
    assert!(dyaw.abs() < 1e-12, "merged yaw off by {dyaw}");

    // The map grid is map.pgm's cells at map.yaml's resolution, at the run's first and last stamp.
    let map = model::map_io::load(&dir.join("map.yaml")).unwrap();
    let grids = &export.messages["/map"];
    assert_eq!(grids.len(), 2);
    assert_eq!(grids[0].0, *export.log_times.first().unwrap());
    assert_eq!(grids[1].0, *export.log_times.last().unwrap());
    let grid = &grids[1].1;
    let data = BASE64.decode(grid["data"].as_str().unwrap()).unwrap();
    assert_eq!(data.len(), map.grid.width() * map.grid.height());
    assert_eq!(
        grid["column_count"].as_u64().unwrap() as usize,
        map.grid.width()
    );
    assert_eq!(
        grid["cell_size"]["x"].as_f64().unwrap(),
        map.yaml.resolution
    );
    assert_eq!(
        grid["cell_size"]["y"].as_f64().unwrap(),
        map.yaml.resolution
    );
    let occupied = data.iter().filter(|&&v| v == 100).count();
    assert_eq!(occupied, map.grid.counts().occupied);
    assert_eq!(
        grid["pose"]["position"]["x"].as_f64().unwrap(),
        map.grid.origin()[0]
    );

    // The SLAM path is slam.tum.
    let slam = eval::read_tum(&dir.join("slam.tum")).unwrap();
    let path_msg = &export.messages["/slam/path"][1].1;
    assert_eq!(path_msg["poses"].as_array().unwrap().len(), slam.len());
    assert_eq!(
        path_msg["poses"][0]["position"]["x"].as_f64().unwrap(),
        slam[0].p[0]
    );
}

#[test]
fn two_exports_are_byte_identical() {
    let dir = run();
    let out_dir = scratch("identical");
    let (a, b) = (out_dir.join("a.mcap"), out_dir.join("b.mcap"));
    for path in [&a, &b] {
        let out = swivel(&["export", s(dir), "--out", s(path)]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    // Owner-only, as everything swivel writes (issue 18 item 7).
    let mode =
        std::os::unix::fs::PermissionsExt::mode(&std::fs::metadata(&a).unwrap().permissions());
    assert_eq!(mode & 0o077, 0, "the export has mode {mode:o}");
    let (a, b) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(a.len() > 1000);
    assert!(a == b, "two exports of one run differ");
}

/// Copies `control.mcap` of the run into a fresh directory, changed by `damage`.
fn damaged_copy(name: &str, damage: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let dir = scratch(name);
    let mut bytes = std::fs::read(run().join("control.mcap")).unwrap();
    damage(&mut bytes);
    std::fs::write(dir.join("control.mcap"), &bytes).unwrap();
    dir
}

fn export_damaged(dir: &Path, expect_end: &str) {
    let recording = Recording::open(dir.join("control.mcap")).unwrap();
    assert!(
        !matches!(recording.end, RecordingEnd::Complete),
        "the damage went unnoticed"
    );
    let prefix_states = recording
        .messages
        .iter()
        .filter(|m| m.topic == "state")
        .count();
    let full_states = recorded(run(), "control", "state").len();
    assert!(
        prefix_states > 0 && prefix_states < full_states,
        "{prefix_states} of {full_states}"
    );

    let out = swivel(&["export", s(dir)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("control.mcap") && warnings[0].contains(expect_end),
        "{err}"
    );
    let export = read_export(&dir.join("foxglove.mcap"));
    assert_eq!(export.count("/state/pose"), prefix_states);
    assert_eq!(export.count("/tf"), 2 * prefix_states);
}

#[test]
fn a_truncated_recording_exports_its_prefix_with_one_warning() {
    let dir = damaged_copy("truncated", |b| b.truncate(b.len() * 3 / 5));
    export_damaged(&dir, "truncated");
}

#[test]
fn a_damaged_recording_exports_the_chunks_before_the_damage() {
    let dir = damaged_copy("flipped", |b| {
        let at = b.len() * 3 / 5;
        b[at] ^= 0xFF;
    });
    export_damaged(&dir, "damaged");
}

#[test]
fn a_directory_without_a_recording_is_exit_2() {
    let empty = scratch("empty");
    std::fs::write(empty.join("map.yaml"), "not a recording").unwrap();
    let missing = empty.join("no-such-run");
    for dir in [&empty, &missing] {
        let out = swivel(&["export", s(dir)]);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("swivel export: "), "{err}");
        assert!(!empty.join("foxglove.mcap").exists());
    }
}

#[test]
fn recordings_of_garbage_are_exit_2_and_write_nothing() {
    // Bytes that are not MCAP (issue 18: this exported 0 messages and exited 0).
    let dir = damaged_copy("garbage", |b| {
        let mut x = 0x9e37_79b9_u32;
        for byte in b.iter_mut().take(4096) {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            *byte = x as u8;
        }
        b.truncate(4096);
    });
    std::fs::copy(dir.join("control.mcap"), dir.join("sim.mcap")).unwrap();
    let out = swivel(&["export", s(&dir)]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("no readable message") && err.contains("bad magic"),
        "{err}"
    );
    assert!(!dir.join("foxglove.mcap").exists());
}

#[test]
fn the_export_never_overwrites_a_recording() {
    let dir = damaged_copy("overwrite", |_| {});
    let recording = dir.join("control.mcap");
    let before = std::fs::read(&recording).unwrap();
    let out = swivel(&["export", s(&dir), "--out", s(&recording)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(stderr(&out).lines().count(), 1, "{}", stderr(&out));
    assert!(std::fs::read(&recording).unwrap() == before);
}

/// Writes `messages` into the recording `dir/name` under their topics.
fn write_recording(
    dir: &Path,
    name: &str,
    write: impl FnOnce(&mut RecordingWriter<std::io::BufWriter<std::fs::File>>),
) {
    let mut w = RecordingWriter::create(dir.join(name)).unwrap();
    write(&mut w);
    w.finish().unwrap();
}

fn header(stamp_ns: u64, seq: u64) -> Header {
    Header { stamp_ns, seq }
}

#[test]
fn scans_ground_truth_and_restarts_come_from_the_simulator_and_the_planner() {
    let dir = scratch("synthetic");
    let scan = |k: u64| {
        let mut s = Scan::zeroed();
        s.header = header(100_000_000 * k, k);
        s.angle_min = -std::f64::consts::PI;
        s.angle_increment = std::f64::consts::TAU / 360.0;
        s.range_min = 0.1;
        s.range_max = 50.0;
        s.count = 360;
        for (i, r) in s.ranges.iter_mut().enumerate() {
            *r = if i == 0 {
                f64::INFINITY
            } else {
                1.0 + k as f64
            };
        }
        s
    };
    let truth = |k: u64| {
        let mut g = GroundTruth::zeroed();
        g.header = header(10_000_000 * k, k);
        g.pose = [k as f64, -(k as f64), 0.1 * k as f64];
        g
    };
    let plan = |k: u64| {
        let mut p = Plan::zeroed();
        p.header = header(50_000_000 * k, k);
        p.plan_id = k;
        p.count = 1;
        p.waypoints[0].position = [k as f64, 0.0];
        p
    };
    write_recording(&dir, "sim.mcap", |w| {
        let (t, sc) = (
            w.add_message_topic(&topic::GROUND_TRUTH).unwrap(),
            w.add_message_topic(&topic::SCAN).unwrap(),
        );
        for k in 1..=3 {
            w.write_message(t, &truth(k)).unwrap();
        }
        for k in 1..=2 {
            w.write_message(sc, &scan(k)).unwrap();
        }
    });
    // The simulator's restart: its recording continues in sim.1.mcap.
    write_recording(&dir, "sim.1.mcap", |w| {
        let (t, sc) = (
            w.add_message_topic(&topic::GROUND_TRUTH).unwrap(),
            w.add_message_topic(&topic::SCAN).unwrap(),
        );
        for k in 4..=5 {
            w.write_message(t, &truth(k)).unwrap();
        }
        w.write_message(sc, &scan(3)).unwrap();
    });
    // Plans as published (planner) win over plans as consumed (control).
    write_recording(&dir, "planner.mcap", |w| {
        let p = w.add_message_topic(&topic::PLAN).unwrap();
        w.write_message(p, &plan(1)).unwrap();
    });
    write_recording(&dir, "control.mcap", |w| {
        let p = w.add_message_topic(&topic::PLAN).unwrap();
        for k in 1..=2 {
            w.write_message(p, &plan(k)).unwrap();
        }
    });

    let out = swivel(&["export", s(&dir)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let export = read_export(&dir.join("foxglove.mcap"));
    assert_eq!(
        export
            .messages
            .keys()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        ["/ground_truth/pose", "/plan", "/scan", "/tf"]
    );
    assert_eq!(export.count("/ground_truth/pose"), 5);
    assert_eq!(export.count("/tf"), 10);
    assert_eq!(export.count("/plan"), 1);
    let scans = &export.messages["/scan"];
    assert_eq!(scans.len(), 3);
    assert_eq!(export.schemas["/scan"], "foxglove.LaserScan");
    let last = &scans[2].1;
    assert_eq!(last["frame_id"], "base_link");
    assert_eq!(last["ranges"][0], 0.0, "no return is written as 0");
    assert_eq!(last["ranges"][1], 4.0);
    assert_eq!(last["start_angle"], -std::f64::consts::PI);
    let truth_last = &export.messages["/ground_truth/pose"][4].1;
    assert_eq!(truth_last["pose"]["position"]["x"], 5.0);
    let tf_children: Vec<&str> = export.messages["/tf"][..2]
        .iter()
        .map(|(_, m)| m["child_frame_id"].as_str().unwrap())
        .collect();
    assert_eq!(
        tf_children,
        ["ground_truth/base_link", "ground_truth/camera"]
    );
}
