//! The reports a run writes: `latency.json` has every field for every histogram (and the run's
//! counts and privileges), and each `.hgrm` file is HdrHistogram's percentile distribution: the
//! header, rows with non-decreasing values, percentiles and counts ending at the total, and the
//! Mean/Max/Buckets footer, consistent with the JSON.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

mod executive_support;

use executive_support::{Driver, PlantFeed, start_pose, temp_dir};
use model::config::Config;
use publishers::transport::RunId;
use publishers::transport::local::LocalTransport;
use rt_core::executive::{
    ControlLoop, INPUTS, LATENCY_JSON, LatencyReport, RunLimit, hgrm_file_name, write_reports,
};
use rt_core::node::ControlNode;
use serde_json::Value;

const HISTOGRAM_FIELDS: [&str; 8] = [
    "count", "p50_us", "p90_us", "p99_us", "p99_9_us", "max_us", "mean_us", "hgrm",
];

const TOP_LEVEL_FIELDS: [&str; 22] = [
    "node",
    "loop_rate_hz",
    "period_us",
    "best_effort",
    "privileges",
    "ticks",
    "releases",
    "deadline_misses",
    "skipped_releases",
    "holds",
    "safe_stops",
    "max_consecutive_misses",
    "miss_hold_count",
    "miss_safe_stop_count",
    "duration_s",
    "errors",
    "transport",
    "recorder_dropped",
    "allocations_after_warm_up",
    "control",
    "future_stamps",
    "histograms",
];

/// One parsed `.hgrm` file.
struct Hgrm {
    rows: Vec<(f64, f64, u64)>,
    max: f64,
    total: u64,
}

fn parse_hgrm(text: &str) -> Hgrm {
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0].split_whitespace().collect::<Vec<_>>(),
        ["Value", "Percentile", "TotalCount", "1/(1-Percentile)"]
    );
    assert_eq!(lines[1], "");
    let n = lines.len();
    assert!(n >= 5, "too short:\n{text}");
    let footer = &lines[n - 3..];
    assert!(footer[0].starts_with("#[Mean    = ") && footer[0].contains(", StdDeviation   = "));
    assert!(footer[1].starts_with("#[Max     = ") && footer[1].contains(", Total count    = "));
    assert!(footer[2].starts_with("#[Buckets = ") && footer[2].contains(", SubBuckets     = "));
    let field = |line: &str, i: usize| -> String {
        line.trim_start_matches("#[")
            .trim_end_matches(']')
            .split(',')
            .nth(i)
            .unwrap()
            .split('=')
            .nth(1)
            .unwrap()
            .trim()
            .to_owned()
    };
    let max: f64 = field(footer[1], 0).parse().unwrap();
    let total: u64 = field(footer[1], 1).parse().unwrap();
    let mut rows = Vec::new();
    for (i, line) in lines[2..n - 3].iter().enumerate() {
        let cols: Vec<&str> = line.split_whitespace().collect();
        let last = i == n - 6;
        assert_eq!(cols.len(), if last { 3 } else { 4 }, "row {line:?}");
        let value: f64 = cols[0].parse().unwrap();
        let percentile: f64 = cols[1].parse().unwrap();
        let count: u64 = cols[2].parse().unwrap();
        if !last {
            let inverse: f64 = cols[3].parse().unwrap();
            assert!((inverse - 1.0 / (1.0 - percentile)).abs() <= 0.01 * inverse.max(1.0));
        }
        rows.push((value, percentile, count));
    }
    for w in rows.windows(2) {
        assert!(w[1].0 >= w[0].0, "values go down: {w:?}");
        assert!(w[1].1 >= w[0].1, "percentiles go down: {w:?}");
        assert!(w[1].2 >= w[0].2, "counts go down: {w:?}");
    }
    if let Some(&(value, percentile, count)) = rows.last() {
        assert_eq!(percentile, 1.0);
        assert_eq!(count, total);
        assert_eq!(value, max);
    }
    Hgrm { rows, max, total }
}

#[test]
fn latency_json_has_every_field_and_the_hgrm_files_parse() {
    let config = Config::default();
    let transport = LocalTransport::new(&RunId::new("reports").unwrap());
    let node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let mut control = ControlLoop::new(&config, node, &transport, None).unwrap();
    let feed = PlantFeed::new(&config, &transport);
    let mut driver = Driver::new(Some(feed), 64);
    driver.stalls = vec![(10, Duration::from_millis(30))];
    let run = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(40),
        },
        &AtomicBool::new(false),
        &mut driver,
    );
    let report = LatencyReport::new(control.settings(), &run, control.latency());
    let dir = temp_dir("executive-reports");
    let written = write_reports(&dir, &report, control.latency()).unwrap();
    assert_eq!(written.len(), 1 + 4 + INPUTS.len());

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(LATENCY_JSON)).unwrap()).unwrap();
    for key in TOP_LEVEL_FIELDS {
        assert!(json.get(key).is_some(), "latency.json has no {key}");
    }
    assert_eq!(json["ticks"], 40);
    assert_eq!(json["loop_rate_hz"], 100.0);
    assert!(json["deadline_misses"].as_u64().unwrap() >= 1);
    assert!(json["skipped_releases"].as_u64().unwrap() >= 2);
    assert_eq!(
        json["releases"].as_u64().unwrap(),
        40 + json["skipped_releases"].as_u64().unwrap()
    );
    for p in ["sched_fifo", "mlockall", "cpu_affinity"] {
        let p = &json["privileges"][p];
        assert!(
            p["requested"].is_boolean() && p["granted"].is_boolean(),
            "{p}"
        );
    }
    let refused = ["sched_fifo", "mlockall", "cpu_affinity"].iter().any(|p| {
        json["privileges"][p]["requested"] == true && json["privileges"][p]["granted"] == false
    });
    assert_eq!(json["best_effort"], refused);

    let mut names: Vec<String> = ["wake", "estimation", "nmpc", "tick"]
        .map(str::to_owned)
        .to_vec();
    names.extend(INPUTS.iter().map(|i| format!("age/{}", i.topic())));
    let histograms = json["histograms"].as_object().unwrap();
    assert_eq!(histograms.len(), names.len());
    for name in &names {
        let h = &histograms[name.as_str()];
        for f in HISTOGRAM_FIELDS {
            assert!(h.get(f).is_some(), "histogram {name} has no {f}");
        }
        assert_eq!(h["hgrm"], hgrm_file_name(name));
        let count = h["count"].as_u64().unwrap();
        let text = std::fs::read_to_string(dir.join(hgrm_file_name(name))).unwrap();
        let hgrm = parse_hgrm(&text);
        assert_eq!(hgrm.total, count, "{name}");
        if count == 0 {
            assert!(hgrm.rows.is_empty());
            for f in &HISTOGRAM_FIELDS[1..7] {
                assert!(h[f].is_null(), "{name}.{f} of an empty histogram");
            }
            continue;
        }
        let p: Vec<f64> = HISTOGRAM_FIELDS[1..6]
            .iter()
            .map(|f| h[f].as_f64().unwrap())
            .collect();
        assert!(p.windows(2).all(|w| w[0] <= w[1]), "{name}: {p:?}");
        assert!(
            (hgrm.max - h["max_us"].as_f64().unwrap()).abs() < 1e-3,
            "{name}"
        );
    }
    // What ran must have been measured.
    for name in [
        "wake",
        "estimation",
        "nmpc",
        "tick",
        "age/imu/base",
        "age/encoders/wheels",
    ] {
        assert!(
            histograms[name]["count"].as_u64().unwrap() > 0,
            "{name} is empty"
        );
    }
    assert_eq!(
        histograms["wake"]["count"], json["releases"],
        "a wake-up per release, executed or skipped"
    );
    assert!(histograms["tick"]["max_us"].as_f64().unwrap() >= 30_000.0);
    assert!(
        histograms["age/odom/icp"]["count"] == 0,
        "nothing published odom/icp"
    );
    std::fs::remove_dir_all(&dir).ok();
}
