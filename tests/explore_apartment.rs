//! The exploring planner end to end with the real binaries: `swivel explore` on the default world
//! (apartment, scenario hh, 600 s in lockstep) maps the flat without a collision and writes every
//! output of a run; the three-process lockstep run (`swivel run`) of the exploring planner gives
//! the in-process run's control outputs bit for bit.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{run_dir, start_run, swivel, wait_exit};

/// Share of the apartment's true free cells a working explorer maps as free in 600 s. A planner
/// that never leaves the start room stays below 0.3 (the start room is about a fifth of the
/// flat's free area).
const FREE_COVERAGE_FLOOR: f64 = 0.6;
/// BAC of the final map against the truth that a map with the walls in the wrong place cannot
/// reach (an all-unknown map scores 1/3).
const BAC_FLOOR: f64 = 0.5;

/// Keyframes in the run's `slam.tum`.
fn slam_keyframes(dir: &Path) -> usize {
    eval::read_tum(&dir.join("slam.tum")).unwrap().len()
}

fn json_file(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn exploring_the_apartment_maps_most_of_it_without_a_collision() {
    let dir = run_dir("explore-apartment");
    let out = Command::new(swivel())
        .args([
            "explore",
            "--scenario",
            "hh",
            "--duration",
            "600",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .stderr(Stdio::inherit())
        .output()
        .expect("run swivel explore");
    assert!(out.status.success(), "swivel explore failed");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["mode"], "explore");
    assert_eq!(summary["collisions"], 0, "{summary:#}");

    let metrics = json_file(&dir.join("metrics.json"));
    assert_eq!(metrics, summary["metrics"]);
    let coverage = metrics["explored"]["free_coverage"].as_f64().unwrap();
    assert!(
        coverage >= FREE_COVERAGE_FLOOR,
        "explored only {:.0} % of the free area: {summary:#}",
        100.0 * coverage
    );
    let bac = metrics["bac"]["bac"].as_f64().unwrap();
    assert!(bac >= BAC_FLOOR, "BAC {bac}: {summary:#}");
    assert!(metrics["path_length_m"].as_f64().unwrap() > 10.0);
    // The estimate SLAM builds the map on, against the truth (docs/estimation.md). Before
    // issue 17 the keyframes' heading was up to 36° off (the gyro bias walked, the encoder was
    // outweighed), and with γ interpolated straight across ±π single keyframes were 107° off.
    // Issue 17's bounds for every trial: RMSE ≤ 2°, max ≤ 5° (this run: 0.7° and 2.9°).
    let heading_rmse = metrics["heading"]["rmse_deg"].as_f64().unwrap();
    let heading_max = metrics["heading"]["max_deg"].as_f64().unwrap();
    assert!(
        heading_rmse <= 2.0 && heading_max <= 5.0,
        "keyframe heading RMSE {heading_rmse}°, max {heading_max}°: {summary:#}"
    );
    let gamma_max = metrics["estimators"]["camera_angle"]["max"]
        .as_f64()
        .unwrap();
    assert!(
        gamma_max < 5.0,
        "camera angle {gamma_max}° off: {summary:#}"
    );
    let edges = &metrics["edges"];
    assert_eq!(edges["unmatched"], 0, "{summary:#}");
    assert!(edges["odometry"]["samples"].as_u64().unwrap() as usize >= slam_keyframes(&dir) - 1);
    assert!(
        edges["closure_precision"].as_f64().unwrap() >= 0.95,
        "closures off the truth: {summary:#}"
    );

    // Every output of a run is there and in its tool's format.
    let map = model::map_io::load(&dir.join("map.yaml")).expect("map.yaml + map.pgm load");
    assert!(map.grid.counts().free > 0);
    let slam = eval::read_tum(&dir.join("slam.tum")).expect("slam.tum is TUM");
    assert!(slam.len() > 100, "{} keyframes", slam.len());
    let loops = std::fs::read_to_string(dir.join("loops.csv")).unwrap();
    assert!(loops.starts_with("stamp_s,kind,from,to,accepted"));
    let samples = std::fs::read_to_string(dir.join("map_samples.csv")).unwrap();
    // A map sample a second, for as long as the run went: it may end early, when exploration is
    // complete (no reachable frontier after the recovery turn and the revisits).
    let simulated = summary["simulated_s"].as_f64().unwrap();
    assert!(simulated > 300.0, "ended after {simulated} s: {summary:#}");
    assert!(
        samples.lines().count() as f64 > simulated - 10.0,
        "a map sample a second"
    );
    // series.csv: exactly the paper's 300 two-second buckets, none padded (the map is sampled
    // from the first second), and the known area grows: the last knows far more than the first.
    let series = eval::bucket::read_series_csv(std::io::BufReader::new(
        std::fs::File::open(dir.join("series.csv")).unwrap(),
    ))
    .expect("series.csv reads back");
    assert_eq!(series.len(), 300);
    assert!(series.iter().all(|b| !b.padded));
    assert_eq!(series[299].time_s, 600.0);
    assert!(series[299].known_area_m2 > 4.0 * series[0].known_area_m2.max(1.0));
    // series.csv prints 9 decimals.
    let entropy = metrics["normalized_entropy"].as_f64().unwrap();
    assert!((entropy - series[299].normalized_entropy).abs() < 1e-8);
    let wheels = metrics["wheel_rotation_per_metre"].as_f64().unwrap();
    assert!(
        (20.0..150.0).contains(&wheels),
        "wheel rotation {wheels} rad/m: a 0.04 m wheel turns 25 rad per metre rolled"
    );
    for picture in [
        "map.png",
        "entropy_vs_time.svg",
        "entropy_vs_path.svg",
        "explored_vs_time.svg",
    ] {
        assert!(dir.join(picture).is_file(), "{picture} missing");
    }
}

#[test]
fn exploring_in_three_processes_is_bit_identical_to_in_process() {
    let explore_dir = run_dir("explore-identity");
    let out = Command::new(swivel())
        .args([
            "explore",
            "--duration",
            "40",
            "--seed",
            "3",
            "--json",
            "--out",
        ])
        .arg(&explore_dir)
        .stderr(Stdio::null())
        .output()
        .expect("run swivel explore");
    assert!(out.status.success(), "swivel explore failed");
    let explore: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        explore["planner"]["plans_sent"].as_u64().unwrap() >= 1,
        "no plan in 40 s: the comparison proves little"
    );

    let dir = run_dir("explore-identity-run");
    let mut run = start_run(&dir, &["--duration", "40", "--seed", "3"]);
    assert_eq!(wait_exit(&mut run), Some(0), "swivel run failed");
    let control = json_file(&dir.join("control.json"));
    assert_eq!(
        control["output_hash"], explore["control_hash"],
        "the three-process exploring run's control outputs differ from the in-process run's"
    );
    // The simulator and the planner recorded the same bytes in both executives. The planner
    // process wrote its map and trajectory too, identical to the in-process ones; and
    // the evaluation of the three-process run (its truth read back from sim-bridge's recording)
    // scores it exactly as the in-process run.
    for file in [
        "sim.mcap",
        "planner.mcap",
        "slam.tum",
        "loops.csv",
        "edges.csv",
        "map.pgm",
        "map_samples.csv",
        "estimator_consistency.json",
        "ground_truth.tum",
        "truth.csv",
        "series.csv",
        "metrics.json",
    ] {
        let a = std::fs::read(explore_dir.join(file)).unwrap();
        let b = std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(a == b, "{file} differs between the executives");
    }
}
