//! Loops per metre on a square path, and `metrics.json` round trips.

use eval::ate::AteStats;
use eval::bac::Bac;
use eval::explored::Explored;
use eval::loops::{LoopsError, loops_per_metre, path_length_m};
use eval::metrics::RunMetrics;
use eval::tum::TumPose;

fn pose(t: f64, x: f64, y: f64, z: f64) -> TumPose {
    TumPose {
        t,
        p: [x, y, z],
        q: [0.0, 0.0, 0.0, 1.0],
    }
}

#[test]
fn loops_per_metre_on_a_square() {
    // Twice around a 5 m square, sampled every 2.5 m: 2 × 20 m = 40 m; z is ignored.
    let corners = [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0), (0.0, 5.0)];
    let mut path = Vec::new();
    for lap in 0..2 {
        for k in 0..4 {
            let (x0, y0) = corners[k];
            let (x1, y1) = corners[(k + 1) % 4];
            for h in 0..2 {
                let f = h as f64 * 0.5;
                let z = if (lap + k + h) % 2 == 0 { 0.0 } else { 3.0 };
                path.push(pose(
                    path.len() as f64,
                    x0 + f * (x1 - x0),
                    y0 + f * (y1 - y0),
                    z,
                ));
            }
        }
    }
    path.push(pose(path.len() as f64, 0.0, 0.0, 0.0));
    let len = path_length_m(&path);
    assert!((len - 40.0).abs() < 1e-12, "length {len}");
    assert_eq!(loops_per_metre(6, len).unwrap(), 0.15);
    assert_eq!(loops_per_metre(0, len).unwrap(), 0.0);

    assert_eq!(path_length_m(&path[..1]), 0.0);
    assert_eq!(
        loops_per_metre(3, path_length_m(&path[..1])),
        Err(LoopsError::PathLength(0.0))
    );
    assert!(loops_per_metre(3, f64::NAN).is_err());
}

#[test]
fn run_metrics_round_trip_through_json() {
    let m = RunMetrics {
        simulated_s: 600.0,
        ate: AteStats {
            rmse: 0.05,
            mean: 0.04,
            median: 0.035,
            std: 0.01,
            min: 0.001,
            max: 0.2,
            sse: 0.5,
            matched: 200,
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.1, -0.2, 0.0],
        },
        heading: Some(eval::HeadingStats {
            rmse_deg: 1.5,
            max_deg: 4.25,
            final_deg: -0.75,
            matched: 200,
        }),
        bac: Bac {
            bac: 0.774,
            recall_free: Some(0.7),
            recall_occupied: Some(0.65),
            recall_unknown: None,
            confusion: [[7, 1, 2], [1, 13, 6], [0, 0, 0]],
        },
        explored: Explored {
            known_area_m2: 150.0,
            reference_area_m2: 183.0,
            share: 150.0 / 183.0,
            free_coverage: Some(0.8),
        },
        loop_closures: 12,
        loop_closures_visual: 5,
        loop_closures_proximity: 7,
        path_length_m: 40.0,
        loops_per_metre: Some(0.3),
        wheel_rotation_rad: 2400.0,
        wheel_rotation_per_metre: Some(60.0),
        robot_rotation_per_metre: Some(1.5),
        camera_rotation_per_metre: Some(2.0),
        camera_heading_rotation_per_metre: None,
        normalized_entropy: 0.2,
        final_known_area_m2: 150.0,
        collisions: 1,
        control: Some(eval::ControlMetrics::new(
            eval::ControlCounters {
                safety_scaled: 12,
                safety_stopped: 3,
                command_ticks: 60_000,
                command_reversals: 40,
                command_variation: 81.25,
                encoder_outliers: 0,
            },
            50.0,
        )),
        estimators: Some({
            let mut track = eval::ConsistencyTrack::default();
            // Binary fractions, so that every derived number prints and parses back exactly.
            track.push(
                &eval::EstimateSample {
                    robot_pose: [1.5, 2.0, 0.5],
                    robot_pose_cov: [0.25, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.5],
                    camera_angle: 0.25,
                    camera_angle_var: 0.015625,
                    camera_heading_var: 0.0625,
                    robot_twist: [0.5, 0.0, 0.25],
                    robot_twist_cov: [0.25, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.25],
                    camera_rate: 0.5,
                    camera_rate_var: 0.25,
                },
                &eval::TrueSample {
                    stamp_ns: 1_000_000_000,
                    pose: [1.0, 2.0, 0.5],
                    twist: [0.0, 0.0, 0.25],
                    camera_angle: 0.125,
                    camera_rate: 0.0,
                },
            );
            track.stats()
        }),
        edges: None,
    };
    let json = m.to_json().unwrap();
    for key in [
        "\"rmse\"",
        "\"bac\"",
        "\"share\"",
        "\"loops_per_metre\"",
        "\"matched\"",
    ] {
        assert!(json.contains(key), "{key} missing from {json}");
    }
    assert_eq!(RunMetrics::from_json(&json).unwrap(), m);
    // A misspelt field is refused rather than silently dropped.
    let bad = json.replace("\"loop_closures\"", "\"loop_closure\"");
    assert!(RunMetrics::from_json(&bad).is_err());
}
