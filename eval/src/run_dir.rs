//! Evaluating a finished run from the files in its directory (DESIGN §7), the same way for
//! `swivel explore`, `swivel run` and a sweep's trials: nothing is taken from memory, so a run
//! directory can be re-evaluated later, and the in-process and three-process runs are scored by
//! one code path.
//!
//! Reads `map.yaml` + `map.pgm` (the final ternary map), `slam.tum` (optimised keyframes),
//! `ground_truth.tum` (camera, 100 Hz), `truth.csv` (cumulative path and rotations),
//! `loops.csv`, `map_samples.csv` and, when present, `edges.csv` and
//! `estimator_consistency.json`; writes `metrics.json` and `series.csv` (2 s buckets).

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use model::grid::OccupancyGrid;
use thiserror::Error;

use crate::bucket::{Bucket, MapSample, bucket, write_series_csv};
use crate::metrics::RunMetrics;
use crate::rotation::per_metre;
use crate::run_files::{count_accepted, read_loops_csv, read_map_samples_csv};
use crate::truth::{TruthRow, path_length_at, read_truth_csv};

/// The width of the paper's time buckets, s.
pub const BUCKET_S: f64 = 2.0;

/// Largest stamp difference for associating a SLAM keyframe with a ground-truth pose, s (the
/// truth is at 100 Hz, so the nearest one is at most 5 ms away; the paper's TUM tool used 0.02).
pub const ATE_MAX_DIFFERENCE_S: f64 = 0.01;

/// Why a run could not be evaluated: the file and what was wrong with it.
#[derive(Debug, Error)]
#[error("{}: {message}", path.display())]
pub struct RunEvalError {
    pub path: PathBuf,
    pub message: String,
}

/// What evaluating a run gives.
#[derive(Debug, Clone)]
pub struct RunEvaluation {
    pub metrics: RunMetrics,
    /// The 2 s buckets of `series.csv`.
    pub series: Vec<Bucket>,
    /// `truth.csv`'s rows, for the map picture.
    pub truth: Vec<TruthRow>,
}

/// Number of buckets for a run of `duration_s`: 300 for 600 s (at least one).
pub fn bucket_count(duration_s: f64) -> usize {
    ((duration_s / BUCKET_S).ceil() as usize).max(1)
}

/// Evaluates the run in `dir` against the world's ground-truth grid, over `duration_s` (the
/// requested duration, which fixes the number of buckets).
pub fn evaluate_run(
    dir: &Path,
    truth_grid: &OccupancyGrid,
    duration_s: f64,
) -> Result<RunEvaluation, RunEvalError> {
    let err = |name: &str, message: String| RunEvalError {
        path: dir.join(name),
        message,
    };
    let open = |name: &str| {
        File::open(dir.join(name))
            .map(BufReader::new)
            .map_err(|e| err(name, e.to_string()))
    };

    let map =
        model::map_io::load(&dir.join("map.yaml")).map_err(|e| err("map.yaml", e.to_string()))?;
    let bac = crate::bac(&map.grid, truth_grid).map_err(|e| err("map.pgm", e.to_string()))?;
    let explored =
        crate::explored(&map.grid, truth_grid, None).map_err(|e| err("map.pgm", e.to_string()))?;

    let slam =
        crate::read_tum(&dir.join("slam.tum")).map_err(|e| err("slam.tum", e.to_string()))?;
    let truth_tum = crate::read_tum(&dir.join("ground_truth.tum"))
        .map_err(|e| err("ground_truth.tum", e.to_string()))?;
    let ate = crate::ate(&truth_tum, &slam, ATE_MAX_DIFFERENCE_S)
        .map_err(|e| err("slam.tum", format!("ATE: {e}")))?;
    let heading = crate::heading_error(&truth_tum, &slam, ATE_MAX_DIFFERENCE_S, &ate)
        .map_err(|e| err("slam.tum", format!("heading error: {e}")))?;

    // The graph's edges against the truth; a run from before `edges.csv` has none.
    let edges = match File::open(dir.join("edges.csv")) {
        Ok(f) => Some(crate::edge_consistency(
            &crate::read_edges_csv(BufReader::new(f))
                .map_err(|e| err("edges.csv", e.to_string()))?,
            &truth_tum,
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(err("edges.csv", e.to_string())),
    };

    let truth = read_truth_csv(open("truth.csv")?).map_err(|e| err("truth.csv", e.to_string()))?;
    let (Some(first), Some(last)) = (truth.first(), truth.last()) else {
        return Err(err("truth.csv", "no ground-truth rows".to_owned()));
    };
    let path_length_m = last.path_length_m - first.path_length_m;
    let wheel_rotation_rad: f64 = (0..3)
        .map(|i| last.wheel_rotation_rad[i] - first.wheel_rotation_rad[i])
        .sum();

    let loops = read_loops_csv(open("loops.csv")?).map_err(|e| err("loops.csv", e.to_string()))?;
    let closures = count_accepted(&loops);

    let samples = read_map_samples_csv(open("map_samples.csv")?)
        .map_err(|e| err("map_samples.csv", e.to_string()))?;
    let samples: Vec<MapSample> = samples
        .iter()
        .map(|s| MapSample {
            time_s: s.time_s,
            path_length_m: path_length_at(&truth, s.time_s) - first.path_length_m,
            known_area_m2: s.known_area_m2,
            entropy_bits: s.entropy_bits.max(0.0),
        })
        .collect();
    // A run that ended early (exploration complete) keeps its last map until the requested
    // duration: the curve is forward-filled to its end, not padded in front as a late start is.
    let mut samples = samples;
    if let Some(last) = samples.last().copied() {
        let end_s = duration_s - 1e-6;
        if end_s > last.time_s {
            samples.push(MapSample {
                time_s: end_s,
                ..last
            });
        }
    }
    let series = bucket(
        &samples,
        BUCKET_S,
        bucket_count(duration_s),
        map.grid.cell_area(),
    )
    .map_err(|e| err("map_samples.csv", e.to_string()))?;
    let final_bucket = series.last().copied();

    let metrics = RunMetrics {
        simulated_s: last.time_s - first.time_s,
        ate,
        heading: Some(heading),
        bac,
        explored,
        loop_closures: closures.total(),
        loop_closures_visual: closures.visual,
        loop_closures_proximity: closures.proximity,
        path_length_m,
        loops_per_metre: per_metre(closures.total() as f64, path_length_m),
        wheel_rotation_rad,
        wheel_rotation_per_metre: per_metre(wheel_rotation_rad, path_length_m),
        robot_rotation_per_metre: per_metre(
            last.robot_rotation_rad - first.robot_rotation_rad,
            path_length_m,
        ),
        camera_rotation_per_metre: per_metre(
            last.joint_rotation_rad - first.joint_rotation_rad,
            path_length_m,
        ),
        camera_heading_rotation_per_metre: per_metre(
            last.camera_heading_rotation_rad - first.camera_heading_rotation_rad,
            path_length_m,
        ),
        normalized_entropy: final_bucket.map_or(0.0, |b| b.normalized_entropy),
        final_known_area_m2: final_bucket.map_or(0.0, |b| b.known_area_m2),
        collisions: last.collisions - first.collisions.min(last.collisions),
        control: crate::control::read_control_counters(dir)
            .map_err(|e| err(crate::control::CONTROL_COUNTERS_JSON, e))?
            .map(|c| crate::control::ControlMetrics::new(c, path_length_m)),
        estimators: crate::consistency::read_estimator_consistency(dir)
            .map_err(|e| err(crate::consistency::ESTIMATOR_CONSISTENCY_JSON, e))?,
        edges,
    };
    Ok(RunEvaluation {
        metrics,
        series,
        truth,
    })
}

/// Writes `metrics.json` and `series.csv` of an evaluation into `dir`.
pub fn write_evaluation(dir: &Path, evaluation: &RunEvaluation) -> Result<(), RunEvalError> {
    let err = |name: &str, message: String| RunEvalError {
        path: dir.join(name),
        message,
    };
    let json = evaluation
        .metrics
        .to_json()
        .map_err(|e| err("metrics.json", e.to_string()))?;
    model::regular_file::write_regular(dir.join("metrics.json"), json + "\n")
        .map_err(|e| err("metrics.json", e.to_string()))?;
    let path = dir.join("series.csv");
    let write = || -> std::io::Result<()> {
        let mut w = BufWriter::new(model::regular_file::create_regular(&path)?);
        write_series_csv(&evaluation.series, &mut w)?;
        w.flush()
    };
    write().map_err(|e| err("series.csv", e.to_string()))
}
