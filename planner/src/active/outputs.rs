//! What a finished exploring run leaves in its directory (DESIGN §7): `map.pgm` + `map.yaml`
//! (the grid re-assembled at the final optimised poses), `slam.tum` (optimised keyframe poses),
//! `loops.csv` (every closure attempt), `plans.csv` (every plan and why) and `series.csv` (map
//! statistics every second).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::node::{ActivePlanner, MapSample, PlanLogEntry};
use crate::mapping::write_map;
use crate::slam::{write_loops_csv, write_slam_tum};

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

/// The header of `series.csv`.
pub const SERIES_HEADER: &str =
    "time_s,path_length_m,known_area_m2,entropy_bits,normalized_entropy,keyframes,closures";

/// Writes the map, `slam.tum`, `loops.csv`, `plans.csv` and `series.csv` into `dir`. `path_length_m(t_ns)` is
/// the robot's path length up to that time (from ground truth, which the planner does not see;
/// `None` leaves the column empty). The map is re-assembled first at `now_ns` if a closure moved
/// keyframes since the last assembly.
pub fn write_run_outputs(
    planner: &mut ActivePlanner,
    now_ns: u64,
    dir: &Path,
    path_length_m: Option<&dyn Fn(u64) -> f64>,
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
    write_file(dir, "plans.csv", |w| write_plans(planner.plan_log(), w))?;
    write_file(dir, "series.csv", |w| {
        write_series(planner.series(), path_length_m, w)
    })
}

/// `plans.csv`: one row per plan sent (map frame), fixed formatting.
pub fn write_plans(plans: &[PlanLogEntry], out: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "stamp_s,plan_id,reason,goal_x,goal_y,robot_x,robot_y,robot_yaw,waypoints"
    )?;
    for p in plans {
        writeln!(
            out,
            "{:.3},{},{},{:.3},{:.3},{:.3},{:.3},{:.4},{}",
            p.stamp_ns as f64 * 1e-9,
            p.plan_id,
            p.reason.as_str(),
            p.goal[0],
            p.goal[1],
            p.robot[0],
            p.robot[1],
            p.robot[2],
            p.waypoints
        )?;
    }
    Ok(())
}

/// `series.csv`: one row per [`MapSample`], fixed formatting.
pub fn write_series(
    samples: &[MapSample],
    path_length_m: Option<&dyn Fn(u64) -> f64>,
    out: &mut impl Write,
) -> std::io::Result<()> {
    writeln!(out, "{SERIES_HEADER}")?;
    for s in samples {
        let path = path_length_m.map_or(String::new(), |f| format!("{:.4}", f(s.stamp_ns)));
        writeln!(
            out,
            "{:.3},{path},{:.4},{:.3},{:.6},{},{}",
            s.stamp_ns as f64 * 1e-9,
            s.known_area_m2,
            s.entropy_bits,
            s.normalized_entropy,
            s.keyframes,
            s.closures
        )?;
    }
    Ok(())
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
    let mut w = BufWriter::new(File::create(&path).map_err(io)?);
    body(&mut w).map_err(io)?;
    w.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_rows_have_fixed_formatting() {
        let samples = [MapSample {
            stamp_ns: 2_000_000_000,
            known_area_m2: 12.5,
            entropy_bits: 1000.0,
            normalized_entropy: 0.25,
            keyframes: 7,
            closures: 1,
        }];
        let mut out = Vec::new();
        write_series(&samples, Some(&|t| t as f64 * 1e-9 * 0.5), &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            format!("{SERIES_HEADER}\n2.000,1.0000,12.5000,1000.000,0.250000,7,1\n")
        );
        let mut out = Vec::new();
        write_series(&samples, None, &mut out).unwrap();
        assert!(
            String::from_utf8(out)
                .unwrap()
                .contains("\n2.000,,12.5000,")
        );
    }
}
