//! A finished exploring run's evaluation outputs, the same for `swivel explore` (truth in memory)
//! and `swivel run` (truth read back from sim-bridge's recordings): `ground_truth.tum`,
//! `truth.csv`, then through `eval` `metrics.json`, `series.csv`, `map.png` and the plots.

use std::io::Write;
use std::path::Path;

use eval::truth::{DEFAULT_ROW_INTERVAL_S, TruthRow, TruthSample, TruthTrack, write_truth_csv};
use model::grid::OccupancyGrid;
use publishers::msg::ground_truth::GroundTruth;
use publishers::recorder::{Recording, incarnation_file};
use sim_bridge::ground_truth::{TumFrame, write_tum};

/// `truth.csv`'s rows from every ground-truth sample.
pub fn truth_rows(truth: &[GroundTruth]) -> Vec<TruthRow> {
    let mut track = TruthTrack::new(DEFAULT_ROW_INTERVAL_S);
    for g in truth {
        track.push(&TruthSample {
            time_s: g.header.stamp_ns as f64 * 1e-9,
            pose: g.pose,
            camera_angle: g.camera_angle,
            wheel_rotation: g.wheel_rotation,
            joint_rotation: g.joint_rotation,
            collisions: g.collisions,
        });
    }
    track.finish()
}

/// Writes `ground_truth.tum` (camera frame, every sample) and `truth.csv` into `dir`.
pub fn write_truth_files(dir: &Path, truth: &[GroundTruth]) -> Result<(), String> {
    let write = |name: &str, body: &dyn Fn(&mut dyn Write) -> std::io::Result<()>| {
        let path = dir.join(name);
        let run = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(std::fs::File::create(&path)?);
            body(&mut w)?;
            w.flush()
        };
        run().map_err(|e| format!("{}: {e}", path.display()))
    };
    write("ground_truth.tum", &|w| {
        write_tum(&mut &mut *w, truth, TumFrame::Camera)
    })?;
    let rows = truth_rows(truth);
    write("truth.csv", &|w| write_truth_csv(&rows, &mut &mut *w))
}

/// The ground truth sim-bridge recorded in `dir` (`sim.mcap`, then each restarted incarnation's
/// `sim.K.mcap`), in time order; a later incarnation's samples replace nothing, they continue
/// from where the earlier one was resumed.
pub fn recorded_truth(dir: &Path) -> Result<Vec<GroundTruth>, String> {
    let mut out: Vec<GroundTruth> = Vec::new();
    for k in 0.. {
        let path = incarnation_file(dir, "sim", k);
        if !path.is_file() {
            if k == 0 {
                return Err(format!("{}: no simulator recording", path.display()));
            }
            break;
        }
        let recording = Recording::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        for m in &recording.messages {
            if m.topic == publishers::topic::GROUND_TRUTH.name
                && m.payload.len() == std::mem::size_of::<GroundTruth>()
            {
                let g: GroundTruth = bytemuck::pod_read_unaligned(&m.payload);
                // A restarted sim resumes at or after the last instant the earlier one recorded.
                if out
                    .last()
                    .is_none_or(|l| g.header.stamp_ns > l.header.stamp_ns)
                {
                    out.push(g);
                }
            }
        }
    }
    Ok(out)
}

/// Evaluates the exploring run in `dir` (its truth files already written) against the world's
/// ground-truth grid, writes `metrics.json`, `series.csv` and the pictures, and returns the
/// metrics.
pub fn evaluate(
    dir: &Path,
    truth_grid: &OccupancyGrid,
    duration_s: f64,
) -> Result<eval::RunMetrics, String> {
    let evaluation = eval::evaluate_run(dir, truth_grid, duration_s).map_err(|e| e.to_string())?;
    eval::write_evaluation(dir, &evaluation).map_err(|e| e.to_string())?;
    Ok(evaluation.metrics)
}
