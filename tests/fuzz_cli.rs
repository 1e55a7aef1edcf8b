//! `swivel fuzz` in CI: a bounded run over every reader of outside input (issue 18). Nothing may
//! panic or hang, memory stays bounded, and every input is either accepted or rejected with a
//! counted kind. The long run (10⁶ inputs per reader) is docs/reliability.md's.

mod common;

use std::process::Command;

use common::swivel;

#[test]
fn every_reader_takes_mutated_input_without_a_panic() {
    let out = Command::new(swivel())
        .args(["fuzz", "--inputs", "2000", "--seed", "11", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let targets = r["targets"].as_array().unwrap();
    let names: Vec<&str> = targets
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    // Every message type, the recording reader, the world (YAML and image), config and route.
    assert_eq!(
        names.iter().filter(|n| n.starts_with("msg:")).count(),
        17,
        "{names:?}"
    );
    for n in [
        "mcap",
        "world:yaml",
        "world:pgm",
        "config",
        "route",
        "start",
    ] {
        assert!(names.contains(&n), "{n} not fuzzed: {names:?}");
    }
    for t in targets {
        let name = t["name"].as_str().unwrap();
        let count = |k: &str| t[k].as_u64().unwrap();
        assert_eq!(count("panics"), 0, "{name}: {t}");
        assert_eq!(count("accepted") + count("rejected"), 2000, "{name}");
        let kinds: u64 = t["rejects_by_kind"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(kinds, count("rejected"), "{name}: a reject without a kind");
        // Both sides are reached: valid input is taken, and the mutations get past it. The
        // encoders' counts have no invalid value (a glitch is the estimator's to catch).
        assert!(count("accepted") > 0, "{name} accepted nothing");
        if !name.ends_with("Encoder") && !name.ends_with("Encoders") {
            assert!(count("rejected") > 0, "{name} rejected nothing");
        }
        assert!(
            t["slowest_us"].as_f64().unwrap() < 1e6,
            "{name}: an input took 1 s"
        );
    }
    assert!(r["peak_rss_mb"].as_f64().unwrap() < 100.0, "{r}");
}

#[test]
fn an_unknown_reader_is_exit_2() {
    let out = Command::new(swivel())
        .args(["fuzz", "--only", "no-such-reader"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}
