//! What a finished exploring run leaves in its directory (DESIGN §7): `map.pgm` + `map.yaml`
//! (the grid re-assembled at the final optimised poses), `slam.tum` (optimised keyframe poses),
//! `loops.csv` (every closure attempt), `edges.csv` (the final graph's edges), `plans.csv` (every plan and why) and `map_samples.csv`
//! (the grid's statistics every second, which `eval` buckets into `series.csv` with the true path
//! length the planner does not see).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::node::{ActivePlanner, MapSample, PlanLogEntry};
use crate::mapping::write_map;
use crate::slam::{write_edges_csv, write_loops_csv, write_slam_tum};

/// Why a run's outputs could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("map: {0}")]
    Map(#[from] crate::mapping::MappingError),
    #[error("SLAM: {0}")]
    Slam(#[from] crate::slam::SlamError),
}

/// The header of `map_samples.csv`.
pub const MAP_SAMPLES_HEADER: &str =
    "time_s,known_area_m2,entropy_bits,normalized_entropy,keyframes,closures";

/// Writes the map, `slam.tum`, `loops.csv`, `edges.csv`, `plans.csv` and `map_samples.csv` into `dir`. The
/// map is re-assembled first at `now_ns` if a closure moved keyframes since the last assembly.
pub fn write_run_outputs(
    planner: &mut ActivePlanner,
    now_ns: u64,
    dir: &Path,
) -> Result<(), OutputError> {
    let grid = planner.slam_mut().grid(now_ns, true)?.to_occupancy_grid();
    write_map(
        &grid,
        dir,
        "swivel planner map (log-odds at the optimised keyframe poses)",
    )?;
    write_file(dir, "slam.tum", |w| {
        write_slam_tum(planner.slam().keyframes(), w)
    })?;
    write_file(dir, "loops.csv", |w| {
        write_loops_csv(planner.slam().closures(), w)
    })?;
    write_file(dir, "edges.csv", |w| {
        write_edges_csv(planner.slam().graph(), w)
    })?;
    write_file(dir, "plans.csv", |w| write_plans(planner.plan_log(), w))?;
    write_file(dir, "map_samples.csv", |w| {
        write_map_samples(planner.series(), w)
    })
}

/// The header of `plans.csv`.
pub const PLANS_HEADER: &str =
    "stamp_s,plan_id,reason,goal_x,goal_y,robot_x,robot_y,robot_yaw,waypoints";

/// `plans.csv` through the `csv` crate: one row per plan sent (map frame), fixed formatting
/// (stamp and positions with three decimals, yaw with four).
pub fn write_plans(plans: &[PlanLogEntry], out: &mut impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(PLANS_HEADER.split(','))?;
    for p in plans {
        w.write_record([
            format!("{:.3}", p.stamp_ns as f64 * 1e-9),
            p.plan_id.to_string(),
            p.reason.as_str().to_owned(),
            format!("{:.3}", p.goal[0]),
            format!("{:.3}", p.goal[1]),
            format!("{:.3}", p.robot[0]),
            format!("{:.3}", p.robot[1]),
            format!("{:.4}", p.robot[2]),
            p.waypoints.to_string(),
        ])?;
    }
    w.flush()
}

/// `map_samples.csv` through the `csv` crate: one row per [`MapSample`], fixed formatting.
pub fn write_map_samples(samples: &[MapSample], out: &mut impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(MAP_SAMPLES_HEADER.split(','))?;
    for s in samples {
        w.write_record([
            format!("{:.3}", s.stamp_ns as f64 * 1e-9),
            format!("{:.4}", s.known_area_m2),
            format!("{:.3}", s.entropy_bits),
            format!("{:.6}", s.normalized_entropy),
            s.keyframes.to_string(),
            s.closures.to_string(),
        ])?;
    }
    w.flush()
}

fn write_file(
    dir: &Path,
    name: &str,
    body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let path = dir.join(name);
    let io = |source| OutputError::Io {
        path: path.clone(),
        source,
    };
    let mut w = BufWriter::new(model::regular_file::create_regular(&path).map_err(io)?);
    body(&mut w).map_err(io)?;
    w.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_sample_rows_have_fixed_formatting() {
        let samples = [MapSample {
            stamp_ns: 2_000_000_000,
            known_area_m2: 12.5,
            entropy_bits: 1000.0,
            normalized_entropy: 0.25,
            keyframes: 7,
            closures: 1,
        }];
        let mut out = Vec::new();
        write_map_samples(&samples, &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            format!("{MAP_SAMPLES_HEADER}\n2.000,12.5000,1000.000,0.250000,7,1\n")
        );
    }
}
