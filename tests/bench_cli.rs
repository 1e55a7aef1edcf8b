//! `swivel bench` through the real binary: a quick `all --json` run (the real `bench-peer` and
//! the three processes of `swivel run --realtime`) fills every field of every part, writes every
//! file its report names, and prints the same report it writes; bad options are exit 2. No timing
//! is asserted: these are the harness's fields, not the machine's numbers.

mod common;

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// The summary fields of one histogram in `bench.json`.
const SUMMARY: [&str; 8] = [
    "count", "p50_us", "p90_us", "p99_us", "p99_9_us", "max_us", "mean_us", "hgrm",
];

/// `v[key]` exists and is not null.
fn field<'a>(v: &'a Value, key: &str, at: &str) -> &'a Value {
    match v.get(key) {
        Some(Value::Null) | None => panic!("{at}.{key} is missing or null in {v}"),
        Some(x) => x,
    }
}

/// A non-empty histogram summary whose `.hgrm` file exists in `dir`.
fn summary(v: &Value, key: &str, at: &str, dir: &Path) {
    let s = field(v, key, at);
    for f in SUMMARY {
        field(s, f, &format!("{at}.{key}"));
    }
    assert!(s["count"].as_u64().unwrap() > 0, "{at}.{key} is empty: {s}");
    assert!(s["p50_us"].as_f64().unwrap() <= s["max_us"].as_f64().unwrap());
    let hgrm = dir.join(s["hgrm"].as_str().unwrap());
    let text = std::fs::read_to_string(&hgrm).unwrap_or_else(|e| panic!("{}: {e}", hgrm.display()));
    assert!(
        text.contains(&format!(
            "Total count    = {:>12}",
            s["count"].as_u64().unwrap()
        )),
        "{}",
        hgrm.display()
    );
}

/// A summary that rt-core wrote into the e2e run directory.
fn rt_summary(v: &Value, key: &str, run_dir: &Path) {
    summary(v, key, "e2e.rt_core", run_dir);
}

fn fields(v: &Value, keys: &[&str], at: &str) {
    for k in keys {
        field(v, k, at);
    }
}

#[test]
fn a_quick_run_of_everything_fills_every_field_and_writes_every_file() {
    let swivel = common::swivel();
    common::binary("latency-tests", "bench-peer");
    let base = common::run_dir("bench");
    let out = base.with_file_name("bench");
    let output = Command::new(&swivel)
        .args(["bench", "all", "--quick", "--json", "--out"])
        .arg(&out)
        .output()
        .expect("run swivel bench");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let report: Value = serde_json::from_slice(&output.stdout).expect("--json prints JSON");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(report, written, "stdout and bench.json differ");
    assert!(
        std::fs::read_to_string(out.join("bench.md"))
            .unwrap()
            .contains("## End to end")
    );

    assert_eq!(report["format"], 1);
    assert_eq!(report["profile"], "quick");
    fields(
        &report["machine"],
        &["cpu_model", "cpus", "virtualised", "kernel", "preempt_rt"],
        "machine",
    );

    let ipc = field(&report, "ipc", "");
    fields(
        ipc,
        &[
            "rate_hz",
            "messages",
            "warm_up",
            "sender_cpu",
            "peer_cpu",
            "privileges",
        ],
        "ipc",
    );
    fields(
        &ipc["privileges"],
        &[
            "sched_fifo",
            "priority",
            "mlockall",
            "cpu_affinity",
            "cpus",
            "timer_slack_1ns",
        ],
        "ipc.privileges",
    );
    let results = ipc["results"].as_array().unwrap();
    let mut seen = Vec::new();
    for r in results {
        let at = format!("ipc[{} {}]", r["transport"], r["payload_bytes"]);
        seen.push((
            r["transport"].as_str().unwrap().to_owned(),
            r["payload_bytes"].as_u64().unwrap(),
        ));
        for key in ["one_way", "round_trip", "send_lateness"] {
            summary(r, key, &at, &out);
        }
        for key in ["one_way_ratio_to_iceoryx2", "round_trip_ratio_to_iceoryx2"] {
            fields(
                &r[key],
                &["p50", "p99", "p99_9", "max"],
                &format!("{at}.{key}"),
            );
        }
        fields(
            r,
            &[
                "sent",
                "echoes_received",
                "peer_received",
                "peer_lost",
                "skipped_sends",
                "peer_sched_fifo",
            ],
            &at,
        );
        if r["transport"] == "iceoryx2-poll" {
            assert_eq!(r["one_way_ratio_to_iceoryx2"]["p50"], 1.0, "{at}");
        }
    }
    for t in ["iceoryx2-poll", "iceoryx2-event", "uds", "udp"] {
        for b in [64, 4_000, 64_000] {
            assert!(
                seen.contains(&(t.to_owned(), b)),
                "no {t} {b} B in {seen:?}"
            );
        }
    }

    let loops = field(&report, "loop", "")["results"].as_array().unwrap();
    assert_eq!(loops.len(), 8, "2 rates × 2 policies × 2 loads");
    for r in loops {
        let at = format!("loop[{} {} {}]", r["rate_hz"], r["policy"], r["load"]);
        summary(r, "wake", &at, &out);
        fields(
            r,
            &[
                "rate_hz",
                "policy",
                "load",
                "ticks",
                "releases",
                "deadline_misses",
                "skipped_releases",
                "cpu",
                "privileges",
            ],
            &at,
        );
        // The policy asked for is what was requested; whether it was granted is reported.
        let fifo = &r["privileges"]["sched_fifo"];
        assert_eq!(fifo["requested"], r["policy"] == "SCHED_FIFO", "{at}");
        field(fifo, "granted", &at);
        assert_eq!(r["hog_cpu"].is_null(), r["load"] == "idle", "{at}");
    }

    let nmpc = field(&report, "nmpc", "");
    let variants = nmpc["variants"].as_array().unwrap();
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v["scenario"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["a", "hh", "oc", "y0"]);
    for v in variants {
        let at = format!("nmpc[{}]", v["scenario"]);
        for key in ["control_step", "nmpc", "estimation"] {
            summary(v, key, &at, &out);
        }
        fields(
            v,
            &[
                "ticks",
                "solves",
                "mean_sqp_iterations",
                "max_sqp_iterations",
                "mean_ipm_iterations",
                "fallbacks",
            ],
            &at,
        );
    }

    let e2e = field(&report, "e2e", "");
    for key in ["e2e", "sensor_to_tick", "tick_to_sim"] {
        summary(e2e, key, "e2e", &out);
    }
    fields(
        e2e,
        &[
            "duration_s",
            "warm_up_s",
            "route",
            "run_dir",
            "restarts",
            "commands",
            "commands_without_sample",
            "commands_not_taken",
        ],
        "e2e",
    );
    assert_eq!(e2e["restarts"], 0);
    assert_eq!(
        e2e["commands"].as_u64(),
        e2e["e2e"]["count"].as_u64(),
        "every recorded command is in the histogram"
    );
    let run_dir = Path::new(e2e["run_dir"].as_str().unwrap());
    assert!(run_dir.join("command_latency.csv").is_file());
    let rt = field(e2e, "rt_core", "e2e");
    fields(
        rt,
        &[
            "best_effort",
            "privileges",
            "ticks",
            "deadline_misses",
            "skipped_releases",
        ],
        "e2e.rt_core",
    );
    for key in [
        "wake",
        "tick",
        "estimation",
        "nmpc",
        "age_imu_base",
        "age_encoders_wheels",
    ] {
        rt_summary(rt, key, run_dir);
    }
    let _ = std::fs::remove_dir_all(base.parent().unwrap());
}

#[test]
fn bad_options_are_exit_2_with_one_line() {
    let swivel = common::swivel();
    for args in [
        &["bench", "loop", "--rate", "0"][..],
        &["bench", "sideways"],
        &["bench", "--long", "--quick"],
    ] {
        let out = Command::new(&swivel).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.trim().is_empty(), "{args:?}");
    }
    let out = Command::new(&swivel)
        .args(["bench", "loop", "--rate", "0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim(),
        "swivel bench: --rate expects 1 to 10000 Hz, got 0",
        "{err}"
    );
}
