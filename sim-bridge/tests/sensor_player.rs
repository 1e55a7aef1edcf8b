//! sim-bridge's recording of every topic with the per-topic switch, and the sensor player on such
//! recordings (the real binaries): a switched-off topic has no channel, a recording without the
//! sensor topics is refused in one line, a damaged one plays its readable prefix, and a restarted
//! player carries on after what its predecessor recorded.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use publishers::recorder::{RecordedMessage, Recording, RecordingEnd};
use publishers::transport::RunId;
use publishers::transport::run_files::remove_run_files;
use sim_bridge::recording::SimTopic;
use sim_bridge::replay::PLAYED;

fn temp_dir(label: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sensor-player-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(binary: &str, args: &[&str]) -> Output {
    Command::new(binary)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{binary}: {e}"))
}

fn sim_bridge(args: &[&str]) -> Output {
    run(env!("CARGO_BIN_EXE_sim-bridge"), args)
}

/// Runs the player on run `run_id`; the run's shared memory is removed afterwards.
fn player(run_id: &RunId, args: &[&str]) -> Output {
    let mut all = vec!["--run-id", run_id.as_str()];
    all.extend_from_slice(args);
    let out = run(env!("CARGO_BIN_EXE_sensor-player"), &all);
    let _ = remove_run_files(run_id);
    out
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Half a second of the free-running sim recorded into `dir`, with `extra` arguments.
fn record(dir: &Path, extra: &[&str]) {
    let run_id = RunId::unique("rec").unwrap();
    let mut args = vec![
        "--run-id",
        run_id.as_str(),
        "--duration",
        "0.5",
        "--seed",
        "4",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = sim_bridge(&args);
    let _ = remove_run_files(&run_id);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

fn channels(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut topics: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    topics.sort();
    topics
}

fn messages(path: &Path) -> Vec<RecordedMessage> {
    Recording::open(path).unwrap().messages
}

fn played(messages: &[RecordedMessage]) -> Vec<&RecordedMessage> {
    messages
        .iter()
        .filter(|m| SimTopic::from_name(&m.topic).is_some_and(|t| PLAYED.contains(&t)))
        .collect()
}

#[test]
fn every_topic_is_recorded_and_a_switched_off_one_has_no_channel() {
    let dir = temp_dir("switch");
    let (all, no_scan) = (dir.join("all"), dir.join("no-scan"));
    record(&all, &[]);
    record(&no_scan, &["--no-record-topics", "scan"]);
    let mut every: Vec<String> = SimTopic::ALL.map(|t| t.name().to_owned()).to_vec();
    every.sort();
    assert_eq!(channels(&all.join("sim.mcap")), every);
    every.retain(|t| t != "scan");
    assert_eq!(channels(&no_scan.join("sim.mcap")), every);

    // Half a second at each sensor's rate (camera: 15 Hz, samples at 67, 133, … 467 ms), and no
    // command: the free-running sim has nobody to send one.
    let m = messages(&all.join("sim.mcap"));
    let count = |topic: &str| m.iter().filter(|m| m.topic == topic).count();
    assert_eq!(
        [
            "imu/base",
            "imu/camera",
            "encoders/wheels",
            "encoders/camera",
            "scan",
            "camera",
            "ground_truth",
            "cmd/motors"
        ]
        .map(count),
        [75, 75, 50, 50, 5, 7, 50, 0]
    );
    // The same seed records the same messages, minus the one switched off.
    let without: Vec<RecordedMessage> = m.into_iter().filter(|m| m.topic != "scan").collect();
    assert_eq!(messages(&no_scan.join("sim.mcap")), without);

    let out = sim_bridge(&["--run-id", "t", "--no-record-topics", "scan,lidar"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("unknown topic \"lidar\""), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_recording_without_the_sensor_topics_is_refused_in_one_line() {
    let dir = temp_dir("missing");
    let from = dir.join("from");
    record(&from, &["--no-record-topics", "scan,camera,imu/base"]);
    let run_id = RunId::unique("missing").unwrap();
    let out = player(&run_id, &["--from", from.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("sensor-player: ")
            && err.contains("the recording has no imu/base, scan, camera messages"),
        "{err}"
    );

    for (args, says) in [
        (&["--from", "/nonexistent"][..], "no simulator recording"),
        (&[][..], "required arguments were not provided: --from"),
        (
            &[
                "--from",
                from.to_str().unwrap(),
                "--out",
                from.to_str().unwrap(),
            ],
            "would overwrite what it plays",
        ),
        (
            &["--from", from.to_str().unwrap(), "--no-record-topics", "x"],
            "unknown topic \"x\"",
        ),
        (
            &["--from", from.to_str().unwrap(), "--duration", "0"],
            "'--duration <S>': expects seconds",
        ),
    ] {
        let out = player(&run_id, args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_damaged_recording_plays_its_readable_prefix_and_a_restart_carries_on() {
    let dir = temp_dir("damaged");
    let (whole, cut, out) = (dir.join("whole"), dir.join("cut"), dir.join("out"));
    record(&whole, &[]);
    // What a kill -9 leaves: the file stops in the middle of a chunk.
    let bytes = std::fs::read(whole.join("sim.mcap")).unwrap();
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::write(cut.join("sim.mcap"), &bytes[..bytes.len() / 2]).unwrap();
    let readable = Recording::open(cut.join("sim.mcap")).unwrap();
    assert!(matches!(readable.end, RecordingEnd::Truncated { .. }));
    let prefix = played(&readable.messages).len();
    assert!(prefix > 100, "{prefix}");

    let run_id = RunId::unique("damaged").unwrap();
    let args = [
        "--from",
        cut.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let first = player(&run_id, &args);
    let err = stderr(&first);
    assert_eq!(first.status.code(), Some(0), "{err}");
    assert!(err.contains("is cut short at byte"), "{err}");
    assert!(err.contains(&format!("playing the {} messages", readable.messages.len())));
    let sent = messages(&out.join("sim.mcap"));
    assert_eq!(played(&sent).len(), prefix);

    // A restarted player (incarnation 1) whose predecessor recorded only part of what it played
    // carries on after the last message it recorded, with the seqs the schedule gave them.
    let earlier = played(&sent)[..prefix / 3].to_vec();
    std::fs::write(out.join("sim.mcap"), partial_recording(&earlier)).unwrap();
    let mut restart = args.to_vec();
    restart.extend(["--incarnation", "1"]);
    let second = player(&run_id, &restart);
    assert_eq!(second.status.code(), Some(0), "{}", stderr(&second));
    assert!(stderr(&second).contains(&format!("resumed at message {}", prefix / 3)));
    let resumed = messages(&out.join("sim.1.mcap"));
    let resumed = played(&resumed);
    assert_eq!(resumed.len(), prefix - prefix / 3);
    for (a, b) in resumed.iter().zip(&played(&sent)[prefix / 3..]) {
        assert_eq!((&a.topic, a.seq), (&b.topic, b.seq));
        assert_eq!(a.payload[16..], b.payload[16..]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A recording holding `messages` (of sim-bridge's topics), as a predecessor would leave it.
fn partial_recording(messages: &[&RecordedMessage]) -> Vec<u8> {
    publishers::recorder::write_messages(messages.iter().copied()).unwrap()
}
