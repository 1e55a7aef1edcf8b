//! `swivel explore`'s recordings: `sim.mcap` and `planner.mcap` hold every topic of the simulator
//! and the planner, byte-identical for equal seeds (lockstep is deterministic), minus the topics
//! named in `--no-record-topics`; `--no-record` writes no recording at all.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{assert_only_run_files, assert_owner_only_tree, run_dir, swivel};
use publishers::recorder::{RecordedMessage, Recording};

fn explore(label: &str, extra: &[&str]) -> (PathBuf, Output) {
    let dir = run_dir(label);
    let out = Command::new(swivel())
        .args(["explore", "--duration", "2", "--seed", "7", "--out"])
        .arg(&dir)
        .args(extra)
        .stderr(Stdio::piped())
        .output()
        .expect("run swivel explore");
    (dir, out)
}

fn channels(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut topics: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    topics.sort();
    topics
}

fn sorted(topics: &[&str]) -> Vec<String> {
    let mut t: Vec<String> = topics.iter().map(|t| (*t).to_owned()).collect();
    t.sort();
    t
}

fn messages(path: &Path) -> Vec<RecordedMessage> {
    Recording::open(path).unwrap().messages
}

const SIM_TOPICS: [&str; 8] = [
    "cmd/motors",
    "imu/base",
    "imu/camera",
    "encoders/wheels",
    "encoders/camera",
    "scan",
    "camera",
    "ground_truth",
];
const PLANNER_TOPICS: [&str; 6] = [
    "plan",
    "obstacles",
    "headings",
    "diagnostics",
    "odom/icp",
    "loc/fix",
];

#[test]
fn equal_seeds_record_identical_bytes_and_the_switch_leaves_topics_out() {
    let (a, out_a) = explore("rec-a", &[]);
    let (b, out_b) = explore("rec-b", &[]);
    assert!(out_a.status.success() && out_b.status.success());
    // `explore` writes owner-only files and directories, as `run` does.
    assert_owner_only_tree(&a);
    assert_only_run_files(&a);
    for file in ["sim.mcap", "planner.mcap"] {
        let (x, y) = (
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
        );
        assert!(x == y, "{file} differs between two equal-seed explores");
    }
    assert_eq!(channels(&a.join("sim.mcap")), sorted(&SIM_TOPICS));
    assert_eq!(channels(&a.join("planner.mcap")), sorted(&PLANNER_TOPICS));
    let sim = messages(&a.join("sim.mcap"));
    for topic in SIM_TOPICS {
        assert!(sim.iter().any(|m| m.topic == topic), "no {topic} recorded");
    }
    let planner = messages(&a.join("planner.mcap"));
    for topic in ["plan", "obstacles", "odom/icp"] {
        assert!(
            planner.iter().any(|m| m.topic == topic),
            "no {topic} recorded"
        );
    }

    // Switched off: no channel, and the rest is what the full recording holds.
    let (c, out_c) = explore("rec-c", &["--no-record-topics", "scan,plan"]);
    assert!(
        out_c.status.success(),
        "{}",
        String::from_utf8_lossy(&out_c.stderr)
    );
    let without = |all: &[&str], off: &str| {
        sorted(
            &all.iter()
                .copied()
                .filter(|t| *t != off)
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(channels(&c.join("sim.mcap")), without(&SIM_TOPICS, "scan"));
    assert_eq!(
        channels(&c.join("planner.mcap")),
        without(&PLANNER_TOPICS, "plan")
    );
    let kept: Vec<RecordedMessage> = sim.into_iter().filter(|m| m.topic != "scan").collect();
    assert_eq!(messages(&c.join("sim.mcap")), kept);

    let (d, out_d) = explore("rec-d", &["--no-record"]);
    assert!(out_d.status.success());
    for file in ["sim.mcap", "planner.mcap", "control.mcap"] {
        assert!(!d.join(file).exists(), "--no-record wrote {file}");
    }

    let (_, bad) = explore("rec-e", &["--no-record-topics", "camera,state"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("swivel explore: --no-record-topics: unknown topic \"state\""),
        "{err}"
    );
}
