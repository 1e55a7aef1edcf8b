//! `swivel drill` in CI: the lockstep drills on rt-core (kill -9, SIGSTOP 2 s and 5 s), once
//! each, on the real binaries. The full set (both executives, every process, three runs) is
//! docs/reliability.md's.

mod common;

use std::process::Command;

use common::{run_dir, swivel};

#[test]
fn the_lockstep_rt_core_drills_pass() {
    let dir = run_dir("drill");
    let out = Command::new(swivel())
        .args([
            "drill",
            "--runs",
            "1",
            "--mode",
            "lockstep",
            "--only",
            "rt-core",
            "--duration",
            "8",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["drills"], 3, "{r}");
    assert_eq!(r["passed"], 3, "{r}");
    let kill = r["outcomes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["drill"]["fault"] == "Kill")
        .unwrap();
    assert_eq!(kill["restarts"], 1);
    assert!(
        kill["stopped_after_ms"].as_f64().unwrap() <= 110.0,
        "{kill}"
    );
    // The recording ends at most one chunk period (0.25 s) before what rt-core last sent.
    assert!(
        kill["recording_lost_ms"].as_f64().unwrap() <= 250.0,
        "{kill}"
    );
    assert!(dir.join("drills.json").is_file());
}

#[test]
fn an_unknown_process_is_exit_2() {
    let out = Command::new(swivel())
        .args(["drill", "--only", "nobody"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}
