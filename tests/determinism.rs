//! The determinism contract, for every scenario of the paper's Table I, with the real binaries:
//! (a) two lockstep runs with the same seed write byte-identical recordings; (b) replaying a
//! recording re-executes every control tick bit-identically; (c) the three-process lockstep run
//! (`swivel run`) and the in-process one (`swivel explore`) give the same control outputs, and in
//! fact the same control recording, byte for byte.

mod common;

use std::path::Path;
use std::process::Command;

use common::{run_dir, swivel};

/// Short runs: the contract is about bits, not about where the robot gets.
const DURATION_S: &str = "3";
const SEED: &str = "11";
const TICKS: u64 = 300;

fn json_stdout(out: &std::process::Output, what: &str) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{what} failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{what} printed no JSON: {e}"))
}

fn explore(scenario: &str, dir: &Path) -> serde_json::Value {
    let out = Command::new(swivel())
        .args(["explore", "--scenario", scenario, "--seed", SEED])
        .args(["--duration", DURATION_S, "--json", "--out"])
        .arg(dir)
        .output()
        .expect("run swivel explore");
    json_stdout(&out, &format!("swivel explore --scenario {scenario}"))
}

fn replay(dir: &Path) -> serde_json::Value {
    let out = Command::new(swivel())
        .args(["replay", "--json"])
        .arg(dir)
        .output()
        .expect("run swivel replay");
    json_stdout(&out, &format!("swivel replay {}", dir.display()))
}

/// The `.mcap` files of `dir`, by name.
fn recordings(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".mcap"))
        .collect();
    names.sort();
    names
}

fn assert_replays_identical(dir: &Path, label: &str) {
    let r = replay(dir);
    assert_eq!(r["identical"], true, "{label}: {r}");
    assert_eq!(r["ticks"], TICKS, "{label}: {r}");
    let file = &r["files"][0];
    assert_eq!(file["end"], "complete", "{label}: {r}");
    assert_eq!(file["clock"], "simulated", "{label}: {r}");
    assert_eq!(file["build_matches"], true, "{label}: {r}");
}

fn contract(scenario: &str) {
    let base = run_dir(&format!("determinism-{scenario}"));
    let parent = base.parent().unwrap();
    let (a, b, c) = (parent.join("a"), parent.join("b"), parent.join("c"));

    // (a) same seed, same recordings.
    let ja = explore(scenario, &a);
    let jb = explore(scenario, &b);
    assert_eq!(ja["control_hash"], jb["control_hash"], "{scenario}");
    let names = recordings(&a);
    assert!(
        names.contains(&"control.mcap".to_owned()),
        "{scenario}: {names:?}"
    );
    assert_eq!(names, recordings(&b), "{scenario}");
    for name in &names {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(
            x == y,
            "{scenario}: {name} differs between two runs with seed {SEED}"
        );
    }

    // (b) replay.
    assert_replays_identical(&a, scenario);

    // (c) three processes, same control outputs and the same control recording.
    let out = Command::new(swivel())
        .args(["run", "--scenario", scenario, "--seed", SEED])
        .args(["--duration", DURATION_S, "--json", "--out"])
        .arg(&c)
        .output()
        .expect("run swivel run");
    let jc = json_stdout(&out, &format!("swivel run --scenario {scenario}"));
    assert_eq!(jc["control_hash"], ja["control_hash"], "{scenario}: {jc}");
    assert!(
        std::fs::read(c.join("control.mcap")).unwrap()
            == std::fs::read(a.join("control.mcap")).unwrap(),
        "{scenario}: the three-process control recording differs from the in-process one"
    );
    assert_replays_identical(&c, scenario);
    std::fs::remove_dir_all(parent).ok();
}

#[test]
fn scenario_a() {
    contract("a");
}

#[test]
fn scenario_a_nc() {
    contract("a_nc");
}

#[test]
fn scenario_hh() {
    contract("hh");
}

#[test]
fn scenario_hh_nc() {
    contract("hh_nc");
}

#[test]
fn scenario_oc() {
    contract("oc");
}

#[test]
fn scenario_oc_nc() {
    contract("oc_nc");
}

#[test]
fn scenario_y0() {
    contract("y0");
}

#[test]
fn scenario_y0_nc() {
    contract("y0_nc");
}
