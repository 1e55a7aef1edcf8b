//! Scoring a hand-made run directory: every metric of `metrics.json` from the files alone.

use std::path::PathBuf;

use eval::truth::{TruthRow, write_truth_csv};
use model::grid::{Cell, OccupancyGrid};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swivel-eval-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn truth_grid() -> OccupancyGrid {
    // 20 × 20 cells of 0.05 m: free inside a ring of walls, unknown outside.
    let mut g = OccupancyGrid::new(20, 20, 0.05, [0.0, 0.0], Cell::Unknown).unwrap();
    for y in 2..18 {
        for x in 2..18 {
            let wall = x == 2 || y == 2 || x == 17 || y == 17;
            g.set(
                model::grid::CellIndex::new(x, y),
                if wall { Cell::Occupied } else { Cell::Free },
            );
        }
    }
    g
}

fn row(t: f64, x: f64) -> TruthRow {
    TruthRow {
        time_s: t,
        x,
        y: 0.5,
        yaw: 0.0,
        camera_angle: 0.0,
        path_length_m: x - 0.2,
        robot_rotation_rad: 0.1 * t,
        camera_heading_rotation_rad: 0.0,
        joint_rotation_rad: 0.2 * t,
        wheel_rotation_rad: [10.0 * t, 20.0 * t, 30.0 * t],
        collisions: u64::from(t >= 8.0),
    }
}

/// A 10 s run that drove 0.6 m, mapped the truth exactly, and had 3 accepted closures.
fn write_run(dir: &std::path::Path) {
    let grid = truth_grid();
    std::fs::write(dir.join("map.pgm"), model::map_io::to_pgm(&grid, "test")).unwrap();
    std::fs::write(
        dir.join("map.yaml"),
        model::map_io::to_yaml(&grid, "map.pgm", None, &[]),
    )
    .unwrap();
    let rows: Vec<TruthRow> = (0..=10)
        .map(|k| row(k as f64, 0.2 + 0.06 * k as f64))
        .collect();
    let mut text = Vec::new();
    write_truth_csv(&rows, &mut text).unwrap();
    std::fs::write(dir.join("truth.csv"), text).unwrap();
    // Ground truth and SLAM keyframes: the same camera poses, so the ATE is 0.
    let tum: String = rows
        .iter()
        .map(|r| format!("{:.3} {} {} 0 0 0 0 1\n", r.time_s, r.x, r.y))
        .collect();
    std::fs::write(dir.join("ground_truth.tum"), &tum).unwrap();
    std::fs::write(dir.join("slam.tum"), &tum).unwrap();
    std::fs::write(
        dir.join("loops.csv"),
        "stamp_s,kind,from,to,accepted,reason,score,inliers,error_sigma\n\
         1.0,proximity,3,0,true,accepted,0.9,100,0.1\n\
         2.0,visual,5,1,true,accepted,0.5,40,0.2\n\
         3.0,visual,6,1,false,error_too_large,0.4,20,5.0\n\
         4.0,proximity,8,2,true,accepted,0.9,80,0.3\n",
    )
    .unwrap();
    // The planner's map samples every second; the area grows, 0.5 bit per known cell.
    let mut samples =
        String::from("time_s,known_area_m2,entropy_bits,normalized_entropy,keyframes,closures\n");
    for k in 0..10 {
        let area = 0.1 * (k + 1) as f64;
        samples += &format!("{}.010,{area},{},0.5,{k},0\n", k, 0.5 * area / 0.0025);
    }
    std::fs::write(dir.join("map_samples.csv"), samples).unwrap();
}

#[test]
fn every_metric_comes_from_the_files() {
    let dir = temp_dir("score");
    write_run(&dir);
    let e = eval::evaluate_run(&dir, &truth_grid(), 10.0).unwrap();
    let m = e.metrics;
    assert_eq!(m.bac.bac, 1.0);
    assert!(m.ate.rmse < 1e-9);
    assert_eq!(m.ate.matched, 11);
    assert_eq!((m.loop_closures_visual, m.loop_closures_proximity), (1, 2));
    assert!((m.path_length_m - 0.6).abs() < 1e-9);
    assert!((m.loops_per_metre.unwrap() - 3.0 / 0.6).abs() < 1e-9);
    // Wheels turned 10 + 20 + 30 rad/s for 10 s over 0.6 m.
    assert!((m.wheel_rotation_rad - 600.0).abs() < 1e-6);
    assert!((m.wheel_rotation_per_metre.unwrap() - 1000.0).abs() < 1e-6);
    assert!((m.robot_rotation_per_metre.unwrap() - 1.0 / 0.6).abs() < 1e-6);
    assert!((m.camera_rotation_per_metre.unwrap() - 2.0 / 0.6).abs() < 1e-6);
    assert_eq!(m.collisions, 1);
    assert!((m.simulated_s - 10.0).abs() < 1e-12);
    // 5 buckets of 2 s; the last holds the 9 s sample (the largest area in [8, 10)).
    assert_eq!(e.series.len(), 5);
    assert!((m.final_known_area_m2 - 1.0).abs() < 1e-12);
    assert!((m.normalized_entropy - 0.5).abs() < 1e-12);
    // The bucket's path length is the truth's at the sample's time (9.01 s → the 9 s row).
    assert!((e.series[4].path_length_m - 0.54).abs() < 1e-9);

    eval::write_evaluation(&dir, &e).unwrap();
    let json = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    assert_eq!(eval::RunMetrics::from_json(&json).unwrap(), m);
    assert!(dir.join("series.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_or_broken_file_is_named() {
    let dir = temp_dir("broken");
    write_run(&dir);
    std::fs::remove_file(dir.join("loops.csv")).unwrap();
    let e = eval::evaluate_run(&dir, &truth_grid(), 10.0).unwrap_err();
    assert!(e.to_string().contains("loops.csv"), "{e}");
    write_run(&dir);
    std::fs::write(dir.join("map_samples.csv"), "time_s,known_area_m2\n1,2\n").unwrap();
    let e = eval::evaluate_run(&dir, &truth_grid(), 10.0).unwrap_err();
    assert!(
        e.to_string().contains("map_samples.csv") && e.to_string().contains("entropy_bits"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
