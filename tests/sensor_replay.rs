//! Open-loop sensor replay with the real binaries: a short `swivel run --realtime` recording played
//! back by `swivel run --realtime --sensors-from` publishes every recorded sensor message with the
//! recorded stamp differences, rt-core consumes exactly those messages, and the run completes.
//! Also: replay is refused without `--realtime`, and for a recording without the sensor topics.
//! No timing is asserted: only counts, exact stamp differences and bytes.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};

use common::{child, processes, run_dir, start_run, swivel, wait_exit};
use publishers::recorder::{RecordedMessage, Recording, RecordingEnd};

const ROUTE: &str = "configs/routes/apartment_tour.toml";
/// What sim-bridge publishes and the player plays again.
const PLAYED: [&str; 7] = [
    "imu/base",
    "imu/camera",
    "encoders/wheels",
    "encoders/camera",
    "scan",
    "camera",
    "ground_truth",
];
/// rt-core's sensor inputs, recorded in its control.mcap as it consumed them.
const CONTROL_INPUTS: [&str; 4] = [
    "imu/base",
    "imu/camera",
    "encoders/wheels",
    "encoders/camera",
];
/// The stamp and seq every message starts with.
const HEADER_BYTES: usize = 16;

/// Every message of `path`, per topic, in recorded order (the file must be complete).
fn by_topic(path: &Path) -> BTreeMap<String, Vec<RecordedMessage>> {
    let recording = Recording::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(recording.end, RecordingEnd::Complete, "{}", path.display());
    let mut topics: BTreeMap<String, Vec<RecordedMessage>> = BTreeMap::new();
    for m in recording.messages {
        topics.entry(m.topic.clone()).or_default().push(m);
    }
    topics
}

fn stamp_steps(messages: &[RecordedMessage]) -> Vec<u64> {
    messages
        .windows(2)
        .map(|w| w[1].stamp_ns - w[0].stamp_ns)
        .collect()
}

#[test]
fn a_replay_publishes_every_recorded_sensor_message_and_rt_core_consumes_them() {
    let recorded = run_dir("replay-recorded");
    let mut run = start_run(
        &recorded,
        &["--realtime", "--route", ROUTE, "--duration", "4"],
    );
    assert_eq!(wait_exit(&mut run), Some(0), "the recorded run failed");

    let replay = run_dir("replay-played");
    let mut run = start_run(
        &replay,
        &[
            "--realtime",
            "--route",
            ROUTE,
            "--sensors-from",
            recorded.to_str().unwrap(),
        ],
    );
    assert_eq!(wait_exit(&mut run), Some(0), "the replay failed");
    let p = processes(&replay).expect("processes.json");
    assert_eq!(p["completed"], true);
    let player = child(&p, "sensor-player");
    assert_eq!(player["last_exit"], "code 0", "{p}");
    assert_eq!(player["restarts"], 0);

    let original = by_topic(&recorded.join("sim.mcap"));
    let played = by_topic(&replay.join("sim.mcap"));
    for topic in PLAYED {
        let (a, b) = (&original[topic], &played[topic]);
        // Every recorded message was published (and recorded as published), once, in order.
        assert_eq!(
            a.len(),
            b.len(),
            "{topic}: played {} of {}",
            b.len(),
            a.len()
        );
        assert!(a.len() >= 30, "{topic}: only {} messages", a.len());
        // Exactly the recorded stamp differences, on the new clock.
        assert_eq!(stamp_steps(a), stamp_steps(b), "{topic}");
        assert!(
            b[0].stamp_ns > a.last().unwrap().stamp_ns,
            "{topic}: a new clock base"
        );
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert_eq!(y.seq, k as u64, "{topic}: seq renumbered from 0");
            assert_eq!(
                x.payload[HEADER_BYTES..],
                y.payload[HEADER_BYTES..],
                "{topic} #{k}"
            );
            assert_eq!(y.payload[..8], y.stamp_ns.to_le_bytes(), "{topic} #{k}");
        }
    }
    // The player recorded the commands it received: rt-core was running against it.
    assert!(played.get("cmd/motors").is_some_and(|c| !c.is_empty()));

    // rt-core consumed what the player published: each sensor message in its control.mcap is one
    // the player published (the header too), in publishing order, with the recorded payload.
    let control = by_topic(&replay.join("control.mcap"));
    for topic in CONTROL_INPUTS {
        let consumed = control.get(topic).map_or(&[][..], Vec::as_slice);
        assert!(!consumed.is_empty(), "rt-core consumed no {topic}");
        let published = &played[topic];
        let mut at = 0;
        for m in consumed {
            let k = published[at..]
                .iter()
                .position(|p| p.payload == m.payload)
                .unwrap_or_else(|| panic!("{topic}: rt-core consumed a message never played"));
            at += k;
            assert_eq!(
                m.payload[HEADER_BYTES..],
                original[topic][at].payload[HEADER_BYTES..],
                "{topic}"
            );
            at += 1;
        }
    }
    // The replay ran on the recorded run's configuration, from where its log starts.
    assert_eq!(
        std::fs::read_to_string(recorded.join("config.toml")).unwrap(),
        std::fs::read_to_string(replay.join("config.toml")).unwrap()
    );
}

#[test]
fn sensor_replay_is_wall_clock_only_and_needs_the_sensor_topics() {
    let dir = run_dir("replay-refused");
    let out = Command::new(swivel())
        .args(["run", "--sensors-from"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim_end(),
        "swivel run: --sensors-from needs --realtime: sensor replay is wall-clock only"
    );

    // A lockstep explore recording made without the camera and the scan.
    let recorded = run_dir("replay-no-camera");
    let out = Command::new(swivel())
        .args([
            "explore",
            "--duration",
            "0.5",
            "--no-record-topics",
            "camera,scan",
        ])
        .arg("--out")
        .arg(&recorded)
        .stderr(Stdio::null())
        .output()
        .unwrap();
    assert!(out.status.success());
    let out = Command::new(swivel())
        .args(["run", "--realtime", "--sensors-from"])
        .arg(&recorded)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("swivel run: ")
            && err.contains("the recording has no scan, camera messages"),
        "{err}"
    );
}
