//! `swivel sweep` and `swivel report` with the real binary: a tiny sweep (2 scenarios × 2 trials
//! × 30 s on the default world) runs, is resumable, re-runs an interrupted trial to the same
//! bytes, splits into shards whose union is the unsharded sweep, and the report of the shards
//! equals the report of the whole.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{run_dir, swivel};

const GRID: [&str; 10] = [
    "--worlds",
    "apartment",
    "--scenarios",
    "a,hh",
    "--trials",
    "2",
    "--duration",
    "30",
    "--jobs",
    "2",
];

fn sweep(out: &Path, extra: &[&str]) -> Output {
    Command::new(swivel())
        .arg("sweep")
        .args(GRID)
        .args(extra)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .stderr(Stdio::inherit())
        .output()
        .expect("run swivel sweep")
}

fn outcome(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "swivel sweep failed: {:?}",
        out.status
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

/// Every trial directory under `root` (those holding trial.json), relative, sorted.
fn trials(root: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for world in std::fs::read_dir(root).unwrap().flatten() {
        if !world.path().is_dir() {
            continue;
        }
        for scenario in std::fs::read_dir(world.path()).unwrap().flatten() {
            for trial in std::fs::read_dir(scenario.path()).unwrap().flatten() {
                if trial.path().join("trial.json").is_file() {
                    found.push(trial.path().strip_prefix(root).unwrap().to_path_buf());
                }
            }
        }
    }
    found.sort();
    found
}

#[test]
fn a_tiny_sweep_resumes_shards_and_reports() {
    let whole = run_dir("sweep-whole");
    let first = outcome(&sweep(&whole, &[]));
    assert_eq!(
        (first["trials"].as_u64(), first["ran"].as_u64()),
        (Some(4), Some(4))
    );
    let list = trials(&whole);
    common::assert_owner_only_tree(&whole);
    assert_eq!(
        list,
        ["a/trial-00", "a/trial-01", "hh/trial-00", "hh/trial-01"]
            .map(|t| Path::new("apartment").join(t))
            .to_vec()
    );
    for t in &list {
        for f in [
            "metrics.json",
            "series.csv",
            "summary.json",
            "map.png",
            "truth.csv",
        ] {
            assert!(
                whole.join(t).join(f).is_file(),
                "{}/{f} missing",
                t.display()
            );
        }
        assert!(
            !whole.join(t).join("control.mcap").exists(),
            "trials run without a recording"
        );
        let spec: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(whole.join(t).join("trial.json")).unwrap(),
        )
        .unwrap();
        let trial = spec["trial"].as_u64().unwrap();
        assert_eq!(spec["seed"].as_u64(), Some(trial), "seed = trial index");
    }
    // Seeds differ, so trials differ.
    let metrics = |root: &Path, t: &Path| std::fs::read(root.join(t).join("metrics.json")).unwrap();
    assert_ne!(metrics(&whole, &list[2]), metrics(&whole, &list[3]));

    // Resumable: nothing left to do.
    let again = outcome(&sweep(&whole, &[]));
    assert_eq!(
        (again["skipped"].as_u64(), again["ran"].as_u64()),
        (Some(4), Some(0))
    );
    // An interrupted trial (no summary.json) is run again, to the same bytes.
    let before = metrics(&whole, &list[1]);
    std::fs::remove_file(whole.join(&list[1]).join("summary.json")).unwrap();
    let resumed = outcome(&sweep(&whole, &[]));
    assert_eq!(
        (resumed["skipped"].as_u64(), resumed["ran"].as_u64()),
        (Some(3), Some(1))
    );
    assert_eq!(metrics(&whole, &list[1]), before);

    // Two shards: disjoint halves whose union is the whole sweep, trial for trial.
    let halves = [run_dir("sweep-shard1"), run_dir("sweep-shard2")];
    let mut union = Vec::new();
    for (i, dir) in halves.iter().enumerate() {
        let shard = format!("{}/2", i + 1);
        let o = outcome(&sweep(dir, &["--shard", &shard]));
        assert_eq!(o["trials"].as_u64(), Some(2), "shard {shard}");
        for t in trials(dir) {
            assert_eq!(metrics(dir, &t), metrics(&whole, &t), "{}", t.display());
            union.push(t);
        }
    }
    union.sort();
    assert_eq!(union, list);

    // The report of the two shard directories is the report of the whole sweep, byte for byte.
    let report = |dirs: &[&Path], out: &Path| {
        let status = Command::new(swivel())
            .arg("report")
            .args(dirs)
            .arg("--out")
            .arg(out)
            .stdout(Stdio::null())
            .status()
            .expect("run swivel report");
        assert!(status.success(), "swivel report failed");
    };
    let (r_whole, r_shards) = (run_dir("report-whole"), run_dir("report-shards"));
    report(&[&whole], &r_whole);
    report(&[&halves[0], &halves[1]], &r_shards);
    let read = |dir: &Path, f: &str| {
        std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", dir.display()))
    };
    for f in ["report.md", "table_apartment.csv"] {
        assert!(read(&r_whole, f) == read(&r_shards, f), "{f} differs");
    }
    // The table's BAC mean is the mean of the trials' BACs.
    let bac = |t: &Path| {
        let m: serde_json::Value = serde_json::from_slice(&metrics(&whole, t)).unwrap();
        m["bac"]["bac"].as_f64().unwrap()
    };
    let table = String::from_utf8(read(&r_whole, "table_apartment.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "bac_mean")
        .expect("bac_mean column");
    let hh = table
        .lines()
        .find(|l| l.starts_with("hh,"))
        .expect("an hh row");
    let hh_bac: f64 = hh.split(',').nth(col).unwrap().parse().unwrap();
    let expected = 0.5 * (bac(&list[2]) + bac(&list[3]));
    assert!((hh_bac - expected).abs() < 1e-3, "{hh_bac} vs {expected}");
}

#[test]
fn bad_sweep_arguments_exit_2_with_one_line() {
    let dir = run_dir("sweep-bad");
    for extra in [
        &["--shard", "3/2"][..],
        &["--shard", "0/2"],
        &["--scenarios", "a,bogus"],
        &["--trials", "0"],
    ] {
        let out = Command::new(swivel())
            .arg("sweep")
            .args(["--worlds", "apartment", "--duration", "1", "--out"])
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{extra:?}: {err}");
    }
    let out = Command::new(swivel())
        .args([
            "sweep",
            "--worlds",
            "no/such/world.yaml",
            "--duration",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        !dir.join("world").exists(),
        "nothing runs before every world loads"
    );
}
