//! `eval::report` on small hand-made sweeps: the tables' statistics, incomplete and duplicate
//! trials, sharded sweeps, the embedded paper numbers, the directions, the figures and their bands.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eval::ate::AteStats;
use eval::bac::Bac;
use eval::bucket::{Bucket, write_series_csv};
use eval::explored::Explored;
use eval::metrics::RunMetrics;
use eval::report::{
    Curve, Expect, Metric, ReportError, ScenarioRow, Stat, Verdict, WorldTable, band, collect,
    directions::world_directions, paper_results, parse_paper_results, verdict, write_report,
};
use eval::trial::TrialSpec;

/// A fresh, empty directory under the system's temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swivel-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Metrics with the given BAC and ATE RMSE and wheel rotation per metre; the rest fixed.
fn metrics(bac: f64, ate: f64, wheel: Option<f64>) -> RunMetrics {
    RunMetrics {
        simulated_s: 600.0,
        ate: AteStats {
            rmse: ate,
            mean: ate,
            median: ate,
            std: 0.0,
            min: ate,
            max: ate,
            sse: 0.0,
            matched: 10,
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.0; 3],
        },
        heading: None,
        bac: Bac {
            bac,
            recall_free: None,
            recall_occupied: None,
            recall_unknown: None,
            confusion: [[0; 3]; 3],
        },
        explored: Explored {
            known_area_m2: 100.0,
            reference_area_m2: 200.0,
            share: 0.5,
            free_coverage: Some(0.6),
        },
        loop_closures: 10,
        loop_closures_visual: 6,
        loop_closures_proximity: 4,
        path_length_m: 50.0,
        loops_per_metre: Some(0.2),
        wheel_rotation_rad: wheel.map_or(0.0, |w| w * 50.0),
        wheel_rotation_per_metre: wheel,
        robot_rotation_per_metre: Some(1.0),
        camera_rotation_per_metre: Some(2.0),
        camera_heading_rotation_per_metre: Some(2.5),
        normalized_entropy: 0.3,
        final_known_area_m2: 100.0,
        collisions: 0,
        control: None,
        estimators: None,
        edges: None,
    }
}

/// A three-bucket series whose entropy is `e` and area `a` throughout, path growing by `step`.
fn series(e: f64, a: f64, step: f64) -> Vec<Bucket> {
    (0..3)
        .map(|i| Bucket {
            bin: i,
            time_s: 2.0 * (i + 1) as f64,
            path_length_m: step * (i + 1) as f64,
            known_area_m2: a,
            entropy_bits: e * a / 0.0025,
            normalized_entropy: e,
            padded: false,
        })
        .collect()
}

/// Writes a trial as a sweep lays it out under `root`; `complete` adds `summary.json`.
fn write_trial(
    root: &Path,
    world: &str,
    scenario: &str,
    trial: u32,
    m: &RunMetrics,
    s: &[Bucket],
    complete: bool,
) -> PathBuf {
    let spec = TrialSpec {
        world: world.to_owned(),
        world_source: world.to_owned(),
        start: None,
        scenario: scenario.to_owned(),
        trial,
        seed: u64::from(trial),
        duration_s: 6.0,
    };
    let dir = spec.dir_in(root);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("trial.json"), spec.to_json().unwrap()).unwrap();
    std::fs::write(dir.join("metrics.json"), m.to_json().unwrap()).unwrap();
    let mut csv = Vec::new();
    write_series_csv(s, &mut csv).unwrap();
    std::fs::write(dir.join("series.csv"), csv).unwrap();
    if complete {
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
    }
    dir
}

/// The fields of the line of `csv` whose first field is `key`, by header name.
fn csv_row(csv: &str, key: &str) -> BTreeMap<String, String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let line = lines
        .find(|l| l.split(',').next() == Some(key))
        .unwrap_or_else(|| panic!("no row {key} in\n{csv}"));
    header
        .iter()
        .zip(line.split(','))
        .map(|(h, v)| ((*h).to_owned(), v.to_owned()))
        .collect()
}

fn field(row: &BTreeMap<String, String>, name: &str) -> f64 {
    row[name].parse().unwrap()
}

/// Every file of a directory (not recursive), by name.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// The hand-made sweep: world `w`, scenario `hh` with BACs 0.70, 0.75, 0.80 and scenario `b`
/// (not one of the paper's) with 0.5, 0.6, 0.9; in `hh` trial 2 lacks the wheel rotation.
fn sweep_trials() -> Vec<(&'static str, u32, RunMetrics)> {
    vec![
        ("hh", 0, metrics(0.70, 0.02, Some(50.0))),
        ("hh", 1, metrics(0.75, 0.04, Some(60.0))),
        ("hh", 2, metrics(0.80, 0.06, None)),
        ("b", 0, metrics(0.5, 0.1, Some(10.0))),
        ("b", 1, metrics(0.6, 0.1, Some(10.0))),
        ("b", 2, metrics(0.9, 0.1, Some(10.0))),
    ]
}

/// Writes [`sweep_trials`] as finished trials of `world` under `root`.
fn write_sweep(root: &Path, world: &str) {
    for (scenario, trial, m) in sweep_trials() {
        write_trial(
            root,
            world,
            scenario,
            trial,
            &m,
            &series(0.3, 1.0, 1.0),
            true,
        );
    }
}

#[test]
fn table_has_mean_and_population_std() {
    let root = temp_dir("table");
    write_sweep(&root, "w");
    let out = root.join("out");
    let summary = write_report(std::slice::from_ref(&root), &out).unwrap();
    assert_eq!(summary.complete, 6);
    assert_eq!(summary.incomplete, 0);
    assert_eq!(summary.worlds, ["w"]);

    let csv = std::fs::read_to_string(out.join("table_w.csv")).unwrap();
    // The paper's scenarios first, others after them (alphabetically `b` would come first).
    let order: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(order, ["hh", "b"]);
    assert!(csv.starts_with(
        "scenario,n,bac_mean,bac_std,wheel_rot_per_m_mean,wheel_rot_per_m_std,ate_rmse_m_mean,\
         ate_rmse_m_std,loops_per_m_mean,loops_per_m_std,explored_share_mean,"
    ));

    let hh = csv_row(&csv, "hh");
    assert_eq!(hh["n"], "3");
    assert!((field(&hh, "bac_mean") - 0.75).abs() < 1e-6);
    // Population std: sqrt((0.05² + 0 + 0.05²) / 3); the sample std would be 0.05.
    let pop = (2.0 * 0.05f64.powi(2) / 3.0).sqrt();
    assert!(
        (field(&hh, "bac_std") - pop).abs() < 1e-6,
        "{}",
        hh["bac_std"]
    );
    // The wheel rotation over the two trials that have it: 55 ± 5.
    assert!((field(&hh, "wheel_rot_per_m_mean") - 55.0).abs() < 1e-6);
    assert!((field(&hh, "wheel_rot_per_m_std") - 5.0).abs() < 1e-6);
    assert_eq!(hh["wheel_rot_per_m_n"], "2");
    assert!((field(&hh, "ate_rmse_m_mean") - 0.04).abs() < 1e-6);

    let b = csv_row(&csv, "b");
    let mean = (0.5 + 0.6 + 0.9) / 3.0;
    let std =
        (((0.5f64 - mean).powi(2) + (0.6 - mean).powi(2) + (0.9 - mean).powi(2)) / 3.0).sqrt();
    assert!((field(&b, "bac_mean") - mean).abs() < 1e-6);
    assert!((field(&b, "bac_std") - std).abs() < 1e-6);

    // The markdown has the paper's 3 decimals: 0.750 and 0.041.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(md, summary.markdown);
    assert!(
        md.contains("| hh | 3 | 0.750 | 0.041 | 55.000 (n = 2) | 5.000 |"),
        "{md}"
    );
    assert!(
        md.contains(
            "6 complete trials in 1 world; 0 incomplete trials (no `summary.json`) left out."
        ),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn incomplete_trial_is_counted_and_left_out() {
    let root = temp_dir("incomplete");
    write_sweep(&root, "w");
    // A fourth hh trial with a BAC that would move the mean, but without summary.json.
    write_trial(
        &root,
        "w",
        "hh",
        3,
        &metrics(0.0, 1.0, Some(0.0)),
        &series(0.3, 1.0, 1.0),
        false,
    );
    let collected = collect(std::slice::from_ref(&root)).unwrap();
    assert_eq!(collected.records.len(), 6);
    assert_eq!(collected.incomplete, 1);

    let out = root.join("out");
    let summary = write_report(std::slice::from_ref(&root), &out).unwrap();
    assert_eq!(summary.incomplete, 1);
    let hh = csv_row(
        &std::fs::read_to_string(out.join("table_w.csv")).unwrap(),
        "hh",
    );
    assert_eq!(hh["n"], "3");
    assert!((field(&hh, "bac_mean") - 0.75).abs() < 1e-6);
    assert!(summary.markdown.contains("1 incomplete trial (no"));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn sharded_sweep_reports_the_same_bytes_as_one_directory() {
    let root = temp_dir("shards");
    let (all, one, two) = (root.join("all"), root.join("one"), root.join("two"));
    for (k, (scenario, trial, m)) in sweep_trials().into_iter().enumerate() {
        let s = series(0.1 * k as f64, 1.0 + k as f64, 0.5 + k as f64);
        write_trial(&all, "cafe", scenario, trial, &m, &s, true);
        let shard = if k % 2 == 0 { &one } else { &two };
        write_trial(shard, "cafe", scenario, trial, &m, &s, true);
    }
    // An unfinished trial in one shard.
    let m = metrics(0.1, 0.1, None);
    write_trial(&all, "cafe", "a", 0, &m, &series(0.1, 1.0, 1.0), false);
    write_trial(&two, "cafe", "a", 0, &m, &series(0.1, 1.0, 1.0), false);

    let (out_all, out_shards) = (root.join("out-all"), root.join("out-shards"));
    let a = write_report(std::slice::from_ref(&all), &out_all).unwrap();
    let b = write_report(&[two.clone(), one.clone()], &out_shards).unwrap();
    assert_eq!((a.complete, a.incomplete), (6, 1));
    assert_eq!((b.complete, b.incomplete), (6, 1));
    assert_eq!(a.markdown, b.markdown);
    let (fa, fb) = (files(&out_all), files(&out_shards));
    for name in [
        "report.md",
        "table_cafe.csv",
        "comparison.csv",
        "directions.csv",
        "entropy_vs_path_cafe.svg",
        "entropy_vs_time_cafe.svg",
        "known_area_vs_time_cafe.svg",
    ] {
        assert!(fa.contains_key(name), "{name} missing: {:?}", fa.keys());
    }
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (name, bytes) in &fa {
        assert!(fb[name] == *bytes, "{name} differs");
    }
    // And a second run gives the same bytes again.
    let again = root.join("out-again");
    write_report(&[two, one], &again).unwrap();
    assert_eq!(files(&again), fb);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_trial_unfinished_in_one_shard_and_complete_in_another_is_not_incomplete() {
    let root = temp_dir("rerun");
    let (one, two) = (root.join("one"), root.join("two"));
    let m = metrics(0.7, 0.02, Some(50.0));
    write_trial(&one, "w", "hh", 0, &m, &series(0.3, 1.0, 1.0), false);
    write_trial(&two, "w", "hh", 0, &m, &series(0.3, 1.0, 1.0), true);
    write_trial(&two, "w", "hh", 1, &m, &series(0.3, 1.0, 1.0), false);
    let c = collect(&[one, two]).unwrap();
    assert_eq!(c.records.len(), 1);
    assert_eq!(c.incomplete, 1);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn equal_duplicates_are_kept_once_and_different_ones_are_an_error() {
    let root = temp_dir("duplicates");
    let (one, two, three) = (root.join("one"), root.join("two"), root.join("three"));
    write_sweep(&one, "w");
    // `two` overlaps `one` on hh trial 1 with the same metrics.
    let (_, _, m1) = sweep_trials()[1];
    write_trial(&two, "w", "hh", 1, &m1, &series(0.3, 1.0, 1.0), true);
    let c = collect(&[one.clone(), two]).unwrap();
    assert_eq!(c.records.len(), 6);
    assert_eq!(c.of("w", "hh").count(), 3);

    // `three` has hh trial 1 with another BAC.
    let other = write_trial(
        &three,
        "w",
        "hh",
        1,
        &metrics(0.9, 0.04, Some(60.0)),
        &series(0.3, 1.0, 1.0),
        true,
    );
    let err = collect(&[one.clone(), three]).unwrap_err();
    assert!(
        matches!(err, ReportError::Conflict { trial: 1, .. }),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains(&one.join("w/hh/trial-01").display().to_string()),
        "{text}"
    );
    assert!(text.contains(&other.display().to_string()), "{text}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn malformed_and_missing_files_are_errors_naming_the_file() {
    let root = temp_dir("malformed");
    let dir = write_trial(
        &root,
        "w",
        "hh",
        0,
        &metrics(0.7, 0.02, None),
        &series(0.3, 1.0, 1.0),
        true,
    );
    std::fs::write(dir.join("metrics.json"), "{ not json").unwrap();
    let err = collect(std::slice::from_ref(&root)).unwrap_err();
    assert!(
        err.to_string()
            .contains(&dir.join("metrics.json").display().to_string()),
        "{err}"
    );

    std::fs::write(
        dir.join("metrics.json"),
        metrics(0.7, 0.02, None).to_json().unwrap(),
    )
    .unwrap();
    std::fs::remove_file(dir.join("series.csv")).unwrap();
    let err = collect(std::slice::from_ref(&root)).unwrap_err();
    assert!(
        err.to_string()
            .contains(&dir.join("series.csv").display().to_string()),
        "{err}"
    );

    std::fs::write(dir.join("trial.json"), "[]").unwrap();
    let err = collect(std::slice::from_ref(&root)).unwrap_err();
    assert!(
        err.to_string()
            .contains(&dir.join("trial.json").display().to_string()),
        "{err}"
    );

    let missing = root.join("no-such-dir");
    let err = collect(std::slice::from_ref(&missing)).unwrap_err();
    assert!(
        err.to_string().contains(&missing.display().to_string()),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn paper_results_parse_into_sixteen_rows() {
    let rows = paper_results().unwrap();
    assert_eq!(rows.len(), 16);
    let hh = rows
        .iter()
        .find(|r| r.world == "small_house" && r.scenario == "hh")
        .unwrap();
    assert_eq!(hh.stat(Metric::Bac).unwrap().mean, 0.825);
    assert_eq!(hh.stat(Metric::Bac).unwrap().std, 0.017);
    assert_eq!(hh.stat(Metric::LoopsPerMetre).unwrap().mean, 4.788);
    assert_eq!(hh.stat(Metric::NormalizedEntropy), None);
    let y0_nc = rows
        .iter()
        .find(|r| r.world == "cafe" && r.scenario == "y0_nc")
        .unwrap();
    assert_eq!(
        y0_nc.stat(Metric::WheelRotationPerMetre).unwrap().std,
        6.904
    );
    assert_eq!(rows.iter().filter(|r| r.world == "cafe").count(), 8);

    assert!(parse_paper_results("world,scenario\ncafe,a").is_err());
    let bad_number = "world,scenario,bac_mean,bac_std,wheel_rot_per_m_mean,wheel_rot_per_m_std,\
                      ate_rmse_m_mean,ate_rmse_m_std,loops_per_m_mean,loops_per_m_std\n\
                      cafe,a,0.7,x,1,1,1,1,1,1";
    assert!(matches!(
        parse_paper_results(bad_number),
        Err(ReportError::PaperCsv { line: 2, .. })
    ));
}

#[test]
fn comparison_gives_the_relative_difference_to_the_paper() {
    let root = temp_dir("comparison");
    // small_house hh: paper BAC 0.825; ours 0.75 ± … over three trials.
    write_sweep(&root, "small_house");
    let out = root.join("out");
    let summary = write_report(std::slice::from_ref(&root), &out).unwrap();
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    let line = csv
        .lines()
        .find(|l| l.starts_with("small_house,hh,bac,"))
        .unwrap_or_else(|| panic!("{csv}"));
    let f: Vec<&str> = line.split(',').collect();
    assert_eq!(f[3], "3");
    assert_eq!(f[6], "0.825000");
    let d: f64 = f[8].parse().unwrap();
    assert!((d - (0.75 - 0.825) / 0.825).abs() < 1e-6, "{d}");
    // `b` is not one of the paper's scenarios: not compared.
    assert!(!csv.contains("small_house,b,"));
    assert!(summary.markdown.contains("Table III"));
    let _ = std::fs::remove_dir_all(&root);
}

/// A hand-made table row with the given means (std 0, n 3) for the given metrics.
fn row(scenario: &str, means: &[(Metric, f64)]) -> ScenarioRow {
    ScenarioRow {
        scenario: scenario.to_owned(),
        n: 3,
        stats: Metric::ALL.map(|m| {
            means.iter().find(|(k, _)| *k == m).map(|(_, v)| Stat {
                mean: *v,
                std: 0.0,
                n: 3,
            })
        }),
    }
}

#[test]
fn verdict_follows_the_sign_and_the_tolerance() {
    assert_eq!(verdict(Some(-0.2), Expect::Lower), Verdict::Reproduced);
    assert_eq!(verdict(Some(0.2), Expect::Lower), Verdict::NotReproduced);
    assert_eq!(verdict(Some(0.0), Expect::Higher), Verdict::NotReproduced);
    assert_eq!(verdict(Some(0.01), Expect::Higher), Verdict::Reproduced);
    let same = Expect::NoChange { tolerance: 0.05 };
    assert_eq!(verdict(Some(-0.04), same), Verdict::Reproduced);
    assert_eq!(verdict(Some(0.06), same), Verdict::NotReproduced);
    assert_eq!(verdict(None, same), Verdict::Undetermined);
}

#[test]
fn directions_on_hand_made_numbers() {
    let table = WorldTable {
        world: "cafe".to_owned(),
        rows: vec![
            row(
                "a",
                &[(Metric::WheelRotationPerMetre, 62.5), (Metric::Bac, 0.80)],
            ),
            row(
                "a_nc",
                &[(Metric::WheelRotationPerMetre, 70.0), (Metric::Bac, 0.81)],
            ),
            row(
                "hh",
                &[(Metric::WheelRotationPerMetre, 50.0), (Metric::Bac, 0.75)],
            ),
            row("y0", &[(Metric::Bac, 0.70)]),
        ],
    };
    let paper = paper_results().unwrap();
    let rows = world_directions(&table, &paper);
    let find = |id: &str| {
        rows.iter()
            .find(|r| r.claim.id() == id)
            .unwrap_or_else(|| panic!("no {id} in {rows:#?}"))
    };

    // HH vs A wheel rotation: (50 − 62.5) / 62.5 = −20 %: lower, as the paper says.
    let hh = find("hh_vs_a_wheel_rot_per_m");
    assert!((hh.ours.unwrap() + 0.2).abs() < 1e-12);
    assert_eq!(hh.ours_verdict, Verdict::Reproduced);
    // The paper's own cafe numbers: 57.927 vs 66.423.
    assert!((hh.paper.unwrap() - (57.927 - 66.423) / 66.423).abs() < 1e-12);
    assert_eq!(hh.paper_verdict, Verdict::Reproduced);

    // A vs A_NC: BAC −1.2 % is within 2 %, wheel −10.7 % is not within 5 %.
    assert_eq!(find("a_vs_a_nc_bac").ours_verdict, Verdict::Reproduced);
    assert_eq!(
        find("a_vs_a_nc_wheel_rot_per_m").ours_verdict,
        Verdict::NotReproduced
    );
    // No ATE in the table: listed, but undetermined.
    assert_eq!(
        find("a_vs_a_nc_ate_rmse_m").ours_verdict,
        Verdict::Undetermined
    );
    assert_eq!(
        find("a_vs_a_nc_ate_rmse_m").paper_verdict,
        Verdict::Reproduced
    );

    // Y0 against the lowest other BAC, hh's 0.75.
    let y0 = find("y0_vs_lowest_other_bac");
    assert_eq!(y0.baseline, "hh");
    assert!((y0.ours.unwrap() - (0.70 - 0.75) / 0.75).abs() < 1e-12);
    assert_eq!(y0.ours_verdict, Verdict::Reproduced);

    // Claims whose scenarios are not both here are not listed.
    assert!(
        rows.iter()
            .all(|r| r.claim.scenario != "oc" && r.baseline != "hh_nc")
    );
    assert!(!rows.iter().any(|r| r.claim.id() == "y0_vs_y0_nc_bac"));
}

#[test]
fn band_is_the_mean_and_population_std_at_each_bucket() {
    let one = series(0.2, 10.0, 1.0);
    let mut two = series(0.4, 20.0, 3.0);
    two.push(Bucket {
        bin: 3,
        time_s: 8.0,
        path_length_m: 12.0,
        known_area_m2: 30.0,
        entropy_bits: 0.0,
        normalized_entropy: 0.5,
        padded: false,
    });
    let b = band(&[&one, &two], Curve::EntropyVsPath);
    assert_eq!(b.len(), 4);
    // Bucket 1: paths 2 and 6 → x 4; entropy 0.2 and 0.4 → 0.3 ± 0.1 (population).
    assert!((b[1].x - 4.0).abs() < 1e-12);
    assert!((b[1].mean - 0.3).abs() < 1e-12);
    assert!((b[1].std - 0.1).abs() < 1e-12);
    assert_eq!(b[1].n, 2);
    // Bucket 3 only in the second series.
    assert_eq!((b[3].x, b[3].mean, b[3].std, b[3].n), (12.0, 0.5, 0.0, 1));

    let area = band(&[&one, &two], Curve::KnownAreaVsTime);
    assert!((area[0].x - 2.0).abs() < 1e-12);
    assert!((area[0].mean - 15.0).abs() < 1e-12);
    assert!((area[0].std - 5.0).abs() < 1e-12);
}

#[test]
fn report_writes_and_links_one_figure_per_curve_and_world() {
    let root = temp_dir("figures");
    write_sweep(&root, "w");
    write_sweep(&root, "v x");
    let out = root.join("out");
    let summary = write_report(std::slice::from_ref(&root), &out).unwrap();
    assert_eq!(summary.worlds, ["v x", "w"]);
    for label in ["v_x", "w"] {
        for stem in ["entropy_vs_path", "entropy_vs_time", "known_area_vs_time"] {
            let name = format!("{stem}_{label}.svg");
            let path = out.join(&name);
            assert!(
                summary.written.contains(&path),
                "{name} not in {:?}",
                summary.written
            );
            let svg = std::fs::read_to_string(&path).unwrap();
            assert!(svg.starts_with("<svg"), "{name}");
            // The legend names both scenarios.
            assert!(svg.contains("hh") && svg.contains("\nb\n"), "{name}");
            assert!(
                summary.markdown.contains(&format!("]({name})")),
                "{name} not linked"
            );
        }
        assert!(out.join(format!("table_{label}.csv")).is_file());
    }
    let _ = std::fs::remove_dir_all(&root);
}
